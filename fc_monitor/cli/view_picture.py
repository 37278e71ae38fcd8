"""
The picture of the operator's view (docs/view.png), from what a real client received.

    python -m fc_monitor.cli.view_picture DECISIONS OUT.png [--speed X] [--force]

Serves a decision log as ``fc-monitor view`` does (in this process, on loopback, a free
port), lets the Node client of test/view_client receive and decode every message, and
draws the panels of the operator's layout from those messages with matplotlib
(:func:`fc_monitor.plots.view.view_figure`): the Foxglove app cannot run here. ``make
view-picture`` makes docs/view.png so.
"""

import argparse
from pathlib import Path
import sys
import threading
import time
from typing import List, Optional

from fc_monitor.cli.outputs import check_new_output, new_output
from fc_monitor.errors import FcMonitorError, ViewError
from fc_monitor.model import load_model
from fc_monitor.replay.log_series import monitor_messages
from fc_monitor.view import playback
from fc_monitor.view.client import ViewClient
from fc_monitor.view.state import ViewState


def record(log_path: str, speed: float = 20.0, timeout_s: float = 300.0) -> tuple:
    """Serve the log and return (the client's messages, the log's model, its source)."""
    log = monitor_messages(log_path)
    named = log.custom.get('model_file', '')
    model = load_model(named if named and Path(named).is_file() else None)
    state = ViewState(model)
    player = playback.LogPlayer(playback.log_frames(log.messages, state), speed,
                                play_on_subscribe=True)
    ports: List[int] = []
    done = threading.Event()
    server = threading.Thread(target=playback.serve, daemon=True, args=(
        player, state, '127.0.0.1', 0, 'fc_monitor view picture'),
        kwargs={'started': ports.append, 'should_stop': done.is_set})
    server.start()
    client: Optional[ViewClient] = None
    try:
        if not _wait(lambda: bool(ports), 30.0):
            raise ViewError('the view of the log did not start listening')
        client = ViewClient(f'ws://127.0.0.1:{ports[0]}')
        if not client.wait_for(lambda: player.sent and len(client.messages()) >= player.sent
                               and player.sent == len(player.frames), timeout_s):
            raise ViewError(f'the client received {len(client.messages())} of the '
                            f'{len(player.frames)} messages')
        return client.messages(), model, log.source
    finally:
        if client is not None:
            client.close()
        done.set()
        server.join(5.0)


def _wait(predicate, timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return predicate()


def main(argv: Optional[List[str]] = None) -> int:
    """Draw the picture; exit 2 with one sentence on bad input."""
    parser = argparse.ArgumentParser(prog='python -m fc_monitor.cli.view_picture',
                                     description=__doc__.strip().splitlines()[0])
    parser.add_argument('log', metavar='DECISIONS')
    parser.add_argument('out', metavar='OUT.png')
    parser.add_argument('--speed', type=float, default=20.0,
                        help='playback speed (default 20)')
    parser.add_argument('--force', action='store_true', help='replace OUT if it exists')
    args = parser.parse_args(argv)
    from fc_monitor.plots import save
    from fc_monitor.plots.view import view_figure
    try:
        out = check_new_output(args.out, args.force, 'OUT')
        messages, model, source = record(args.log, args.speed)
        figure = view_figure(messages, f"The operator's view of {Path(source).name}, "
                                       f'{model.name}\ndrawn with matplotlib from the '
                                       'messages a Foxglove client (@foxglove/ws-protocol) '
                                       'received')
        with new_output(out, args.force, 'OUT') as partial:
            save(figure, partial)
    except FcMonitorError as err:
        print(f'{parser.prog}: error: {err}', file=sys.stderr)
        return 2
    print(f'wrote {out}: {len(messages)} messages received by the client')
    return 0


if __name__ == '__main__':
    sys.exit(main())
