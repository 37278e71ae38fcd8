"""
``fc-monitor view``: a decision log on the operator's view, as the operator saw the lift.

Reads a decision log (a bag folder the node wrote, a replay's output, one ``.mcap``
file), turns its messages into the view's frames as the live node does
(:mod:`fc_monitor.view.state`) and serves them on the same channels with the Foxglove
app's playback controls (:mod:`fc_monitor.view.playback`), until Ctrl-C.
"""

import argparse
from pathlib import Path
from typing import Any

from fc_monitor.cli.common import add_config_option, model_from
from fc_monitor.cli.outputs import warn
from fc_monitor.errors import LogError, ViewError
from fc_monitor.monitor.settings import MonitorSettings
from fc_monitor.replay.log_series import monitor_messages

#: the Foxglove app's default connection is ws://localhost:8765
DEFAULT_PORT = 8765


def _port(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        port = -1
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f'{text!r} is not a TCP port (0 to 65535; 0: a free '
                                         'one)')
    return port


def _speed(text: str) -> float:
    try:
        speed = float(text)
    except ValueError:
        speed = float('nan')
    if not 0.01 <= speed <= 100.0:
        raise argparse.ArgumentTypeError(f'{text!r} is not a playback speed from 0.01 to 100')
    return speed


def add_parser(sub: Any) -> None:
    """Register the sub-command."""
    p = sub.add_parser(
        'view', help="serve a decision log on the operator's view (the Foxglove app)",
        description="Serve a decision log on the channels of the node's operator view "
                    "(docs/view.md) with the Foxglove app's playback controls: open the "
                    'app, Open connection, the address printed; Ctrl-C stops.')
    p.add_argument('log', metavar='DECISIONS',
                   help='the decision log: a bag folder (metadata.yaml and .mcap files), a '
                        "replay's output or one .mcap file")
    p.add_argument('--port', type=_port, default=DEFAULT_PORT, metavar='N',
                   help=f"TCP port (default {DEFAULT_PORT}, the app's default; 0: a free one)")
    p.add_argument('--address', default='127.0.0.1', metavar='IP',
                   help='IP address to listen on (default 127.0.0.1: this machine only)')
    p.add_argument('--namespace', metavar='NS',
                   help="the monitor's namespace in the log (needed only when it holds more "
                        'than one)')
    add_config_option(p)
    defaults = MonitorSettings()
    p.add_argument('--slew-joint', default=defaults.slew_joint, metavar='NAME',
                   help=f'JointState name of the slew joint, rad (default {defaults.slew_joint})')
    p.add_argument('--hoist-joint', default=defaults.hoist_joint, metavar='NAME',
                   help='JointState name of the hoist joint, m of wire (default '
                        f'{defaults.hoist_joint})')
    p.add_argument('--speed', type=_speed, default=1.0, metavar='X',
                   help='playback speed, log seconds per second (default 1; the app can '
                        'change it)')
    p.add_argument('--play', action='store_true',
                   help="start playing when the first client subscribes, without the app's "
                        'play button (a screen, or a client without playback controls)')
    p.set_defaults(run=run)


def _model(args: argparse.Namespace, custom: dict, source: str):
    """Return the model of the scene: --config, else the log's model file if it is here."""
    if args.config is None:
        named = custom.get('model_file', '')
        if named and Path(named).is_file():
            args.config = named
        elif named:
            warn('view', f'{source} was made with the model file {named}, which is not '
                         'here: the scene is drawn with the default model (--config names '
                         'another)')
    return model_from(args)


def run(args: argparse.Namespace) -> int:
    """Read the log, make its frames and serve them until interrupted."""
    from fc_monitor.view.server import check_address, url
    address = check_address(args.address, '--address')
    try:
        from fc_monitor.view import playback
    except ImportError as err:
        raise ViewError('fc-monitor view needs the optional extra view (pip install '
                        f"'fc_monitor[view]', the Foxglove SDK): {err}") from None
    log = monitor_messages(args.log, args.namespace)
    model = _model(args, log.custom, log.source)
    from fc_monitor.view.state import ViewState
    state = ViewState(model, args.slew_joint, args.hoist_joint)
    frames = playback.log_frames(log.messages, state)
    if not frames:
        raise LogError(f'{log.source} holds nothing the view shows (no alert, modes, '
                       'prediction, readable spectrum or joint state of the slew joint '
                       f'{args.slew_joint!r})')
    player = playback.LogPlayer(frames, args.speed, play_on_subscribe=args.play)
    alerts = sum(1 for f in frames if f.channel == 'alert')
    duration_s = (player.end_ns - player.start_ns) * 1e-9

    def started(port: int) -> None:
        how = ('playing from the first client that subscribes' if args.play else
               "paused until the app's play button")
        print(f'serving {log.source}: {len(frames)} messages ({alerts} alerts) over '
              f'{duration_s:.1f} s on {url(address, port)}, at {args.speed:g}x, {how}; '
              'Ctrl-C stops', flush=True)

    try:
        playback.serve(player, state, address, args.port,
                       f'fc_monitor view {Path(log.source).name}', started=started)
    except RuntimeError as err:
        raise ViewError(f'cannot listen on {url(address, args.port)}: {err}') from None
    except KeyboardInterrupt:
        pass                         # Ctrl-C or SIGTERM: the way a server is stopped
    print(f'stopped: {player.sent} messages sent')
    return 0
