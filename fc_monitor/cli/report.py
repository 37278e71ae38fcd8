"""
``fc-monitor report``: one page of what a decision log holds, as PNG or HTML.

Reads a decision log (a rosbag2 bag folder of MCAP files as the node writes it,
or one ``.mcap`` file) and draws over time the slew angle and wire length, the
wave peak period and height, the natural periods and the alert level with the
alert messages (:mod:`fc_monitor.plots.timeline`). ``.html`` embeds the figure
and lists every alert change in a table.
"""

import argparse
import base64
import datetime
import html
from pathlib import Path
import struct
from typing import Any, Dict, List, Optional, Sequence, Tuple

from fc_monitor.assessment import Level, summarize
from fc_monitor.errors import FcMonitorError, InputError, LogError
from fc_monitor.log.compression import DecompressingDecoders, seekable_mcap
from fc_monitor.monitor.core import MonitorSettings, STATUS_RESONANCE
from fc_monitor.monitor.inputs import read_joint_state, read_spectrum
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import numpy as np
import yaml

#: what the report reads, by the end of the topic name (any namespace in front)
SUFFIXES = {
    'joint_states': 'crane/joint_states',
    'wave_spectrum': 'wave_spectrum',
    'natural_frequencies': 'fc_monitor/natural_frequencies',
    'resonance_alert': 'fc_monitor/resonance_alert',
}
REPORT_SUFFIXES = ('.png', '.html')


def add_parser(sub: Any) -> None:
    """Register the sub-command."""
    p = sub.add_parser(
        'report', help='draw a decision log over time (PNG, or HTML with the alert table)',
        description='Draw what a decision log holds over time: slew angle and wire length, '
                    'wave peak period and height, the natural periods, and the alert level '
                    'with its messages.')
    p.add_argument('log', metavar='DECISIONS', nargs='+',
                   help='the decision log: a bag folder (metadata.yaml and .mcap files) or '
                        'one .mcap file; several: each drawn, and their alert episodes '
                        'counted per mode and sea state in one more figure')
    p.add_argument('--out', required=True, type=_report_file, metavar='FILE.png|.html',
                   help='the report to write: a PNG figure, or an HTML page with the figure '
                        'embedded and every alert in a table')
    p.add_argument('--namespace', metavar='NS',
                   help="the monitor's namespace in the log, e.g. /barge1 (needed only when "
                        'the log holds more than one)')
    defaults = MonitorSettings()
    p.add_argument('--slew-joint', default=defaults.slew_joint, metavar='NAME',
                   help=f'JointState name of the slew joint, rad (default {defaults.slew_joint})')
    p.add_argument('--hoist-joint', default=defaults.hoist_joint, metavar='NAME',
                   help='JointState name of the hoist joint, m of wire (default '
                        f'{defaults.hoist_joint})')
    p.set_defaults(run=run)


def _report_file(text: str) -> str:
    """Check the suffix of --out (argparse reports the error in one sentence)."""
    if Path(text).suffix.lower() not in REPORT_SUFFIXES:
        raise argparse.ArgumentTypeError(
            f'{text!r} must end in {" or ".join(REPORT_SUFFIXES)} (the report format)')
    return text


def run(args: argparse.Namespace) -> int:
    """Read the log, draw it and write the report."""
    if len(args.log) > 1:                  # several logs and their episode summary
        from fc_monitor.cli.report_fleet import run_several
        return run_several(args)
    args.log = args.log[0]
    from fc_monitor.plots import png_bytes, save             # matplotlib only here
    from fc_monitor.plots.timeline import alert_changes, timeline_figure

    series = read_decisions(args.log, args.namespace, args.slew_joint, args.hoist_joint)
    title, subtitle = titles(series)
    figure, drawn = timeline_figure(series, title, subtitle)
    out = Path(args.out)
    if out.suffix.lower() == '.png':
        save(figure, out)
    else:
        page = report_html(title, subtitle, png_bytes(figure), alert_changes(series), series)
        try:
            out.write_text(page, encoding='utf-8')
        except OSError as err:
            raise LogError(f'cannot write the report {out}: {err.strerror or err}') from err
    print(f'wrote {out}: {series.duration_s:.1f} s of {series.source}, '
          f'{series.joint_time_s.size} joint states, {series.sea_time_s.size} spectra, '
          f'{series.modes_time_s.size} mode updates, {len(alert_changes(series))} alert '
          'changes')
    return 0


# --- reading the log ------------------------------------------------------------------

def log_files(path: str) -> List[Path]:
    """
    Return the MCAP files of a decision log: a bag folder's in order, or the one file.

    Raises
    ------
    LogError
        For a path that does not exist, a folder without ``.mcap`` files, or a file
        that is not ``.mcap``.

    """
    where = Path(path)
    if where.is_dir():
        files = _files_in_order(where)
        if not files:
            raise LogError(f'{where} holds no .mcap files; give the bag folder the monitor '
                           'wrote (with metadata.yaml) or one .mcap file')
        return files
    if not where.exists():
        raise LogError(f'decision log {where} does not exist')
    if where.suffix.lower() != '.mcap' and not where.name.lower().endswith('.mcap.zstd'):
        raise LogError(f'{where} is not a decision log: give a bag folder or a .mcap file')
    return [where]


def _files_in_order(folder: Path) -> List[Path]:
    """Order the files as metadata.yaml lists them (rotation order), else by name."""
    found = sorted(set(folder.glob('*.mcap')) | set(folder.glob('*.mcap.zstd')))
    try:
        meta = yaml.safe_load((folder / 'metadata.yaml').read_text(encoding='utf-8'))
        listed = meta['rosbag2_bagfile_information']['relative_file_paths']
        ordered = [folder / name for name in listed if (folder / name).is_file()]
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return found
    return ordered + [f for f in found if f not in ordered]


def _topic_names(topics: Sequence[str], namespace: Optional[str], source: str
                 ) -> Dict[str, str]:
    """Map each key of :data:`SUFFIXES` to the log's topic of that monitor's namespace."""
    found: Dict[str, Dict[str, str]] = {}
    for topic in topics:
        for key, suffix in SUFFIXES.items():
            if topic == suffix or topic.endswith('/' + suffix):
                ns = topic[:-len(suffix)].rstrip('/') or '/'
                found.setdefault(ns, {})[key] = topic
    if namespace is not None:
        ns = '/' + namespace.strip('/') if namespace.strip('/') else '/'
        if ns not in found:
            raise LogError(f'{source} holds no topic of the monitor under namespace {ns!r}'
                           + (f' (namespaces: {", ".join(sorted(found))})' if found else ''))
        return found[ns]
    if not found:
        raise LogError(f"{source} holds none of the monitor's topics "
                       f'({", ".join(SUFFIXES.values())}, under any namespace)')
    if len(found) > 1:
        raise LogError(f'{source} holds the topics of {len(found)} monitors (namespaces '
                       f'{", ".join(sorted(found))}); choose one with --namespace')
    return next(iter(found.values()))


def _level(value: Any) -> int:
    """Return a DiagnosticStatus level as an int (bytes from rclpy, int from mcap_ros2)."""
    return value[0] if isinstance(value, (bytes, bytearray)) else int(value)


def _read_file(path: Path) -> Tuple[List[Tuple[str, int, Any]], Dict[str, str]]:
    """Return (topic, log time ns, decoded message) of every message and the custom data."""
    messages = []
    custom: Dict[str, str] = {}
    try:
        with seekable_mcap(path) as stream:      # also rosbag2's file and message zstd
            reader = make_reader(stream, decoder_factories=[
                DecompressingDecoders(DecoderFactory())])
            for record in reader.iter_metadata():
                if record.name == 'rosbag2':
                    meta = yaml.safe_load(record.metadata.get('serialized_metadata', '')) or {}
                    custom.update(meta.get('custom_data') or {})
            for _, channel, message, decoded in reader.iter_decoded_messages(
                    log_time_order=True):
                if any(channel.topic == s or channel.topic.endswith('/' + s)
                       for s in SUFFIXES.values()):
                    messages.append((channel.topic, message.log_time, decoded))
    except OSError as err:
        raise LogError(f'cannot read the decision log {path}: {err.strerror or err}') from err
    except (McapError, struct.error, ValueError, KeyError, yaml.YAMLError) as err:
        raise LogError(f'{path} is not a readable MCAP file ({type(err).__name__}: {err}); '
                       f'if the monitor was killed, fc-monitor recover {path} makes a '
                       'readable copy') from err
    return messages, custom


def read_decisions(path: str, namespace: Optional[str] = None, slew_joint: str = 'slew',
                   hoist_joint: str = 'hoist'):
    """
    Read a decision log into a :class:`~fc_monitor.plots.timeline.DecisionSeries`.

    Parameters
    ----------
    path : str
        A bag folder or one ``.mcap`` file.
    namespace : str, optional
        The monitor's namespace, when the log holds several.
    slew_joint, hoist_joint : str
        Joint names of slew (rad) and hoist (m) in the joint states.

    Returns
    -------
    DecisionSeries
        Times in seconds from the log's first message of any topic read. Joint
        states and spectra the monitor would reject are left out.

    Raises
    ------
    LogError
        For a log that cannot be found or read, or holds none of the monitor's topics.

    """
    from fc_monitor.plots.timeline import DecisionSeries

    files = log_files(path)
    source = str(Path(path))
    messages: List[Tuple[str, int, Any]] = []
    custom: Dict[str, str] = {}
    for file in files:
        found, data = _read_file(file)
        messages += found
        custom.update(data)
    names = _topic_names(sorted({t for t, _, _ in messages}), namespace, source)
    messages.sort(key=lambda m: m[1])
    if not messages:
        raise LogError(f'{source} holds no message of the monitor')
    start_ns = messages[0][1]
    joints: List[Tuple[float, float, float]] = []
    seas: List[Tuple[float, float, float]] = []
    modes: List[Tuple[float, List[float]]] = []
    alerts: List[Tuple[float, int, str]] = []
    hardware = ''
    wire = float('nan')
    for topic, time_ns, msg in messages:
        t = (time_ns - start_ns) * 1e-9
        if topic == names.get('joint_states'):
            try:
                reading = read_joint_state(list(msg.name), list(msg.position), slew_joint,
                                           hoist_joint)
            except InputError:
                continue
            if reading.wire_length_m is not None:
                wire = reading.wire_length_m
            joints.append((t, reading.slew_deg, wire))
        elif topic == names.get('wave_spectrum'):
            dims = [(d.label, int(d.size), int(d.stride)) for d in msg.layout.dim]
            try:
                summary = summarize(read_spectrum(dims, list(msg.data), topic))
            except (InputError, FcMonitorError):
                continue
            seas.append((t, summary.hs_m, summary.tp_s))
        elif topic == names.get('natural_frequencies'):
            modes.append((t, [float(w) for w in msg.data]))
        elif topic == names.get('resonance_alert') and msg.name in ('', STATUS_RESONANCE):
            alerts.append((t, _level(msg.level), str(msg.message)))
            hardware = hardware or str(msg.hardware_id)
    k = max((len(w) for _, w in modes), default=0)
    omega = np.full((len(modes), k), np.nan)
    for i, (_, w) in enumerate(modes):
        omega[i, :len(w)] = w
    return DecisionSeries(
        joint_time_s=_column(joints, 0), slew_deg=_column(joints, 1),
        wire_length_m=_column(joints, 2),
        sea_time_s=_column(seas, 0), hs_m=_column(seas, 1), tp_s=_column(seas, 2),
        modes_time_s=np.array([t for t, _ in modes], dtype=float), omega_rad_s=omega,
        alert_time_s=np.array([t for t, _, _ in alerts], dtype=float),
        alert_level=np.array([level for _, level, _ in alerts], dtype=int),
        alert_message=tuple(m for _, _, m in alerts),
        duration_s=(messages[-1][1] - start_ns) * 1e-9, start_ns=start_ns,
        model=custom.get('model', '') or hardware, source=source)


def _column(rows: List[Tuple[float, ...]], j: int) -> np.ndarray:
    return np.array([row[j] for row in rows], dtype=float)


# --- the page -------------------------------------------------------------------------

def _utc(start_ns: int, offset_s: float = 0.0) -> str:
    moment = datetime.datetime.fromtimestamp(start_ns * 1e-9 + offset_s, datetime.timezone.utc)
    return moment.strftime('%Y-%m-%d %H:%M:%S UTC')


def titles(series) -> Tuple[str, str]:
    """Return the figure's title (the model) and subtitle (the log and its sea)."""
    title = series.model or 'fc_monitor decision log'
    parts = [f'decision log {Path(series.source).name}', f'from {_utc(series.start_ns)}',
             f'{series.duration_s:.1f} s']
    if series.hs_m.size:
        parts.append(f'sea Hs {np.nanmin(series.hs_m):.2f} to {np.nanmax(series.hs_m):.2f} m, '
                     f'Tp {np.nanmin(series.tp_s):.1f} to {np.nanmax(series.tp_s):.1f} s')
    return title, ', '.join(parts)


def report_html(title: str, subtitle: str, png: bytes,
                changes: Sequence[Tuple[float, int, str]], series) -> str:
    """Return the HTML page: the figure embedded as base64 PNG, then every alert change."""
    from fc_monitor.plots.style import LEVEL_COLOURS

    rows = []
    for number, (t, level, message) in enumerate(changes, start=1):
        name = Level(level).name if level in tuple(Level) else str(level)
        colour = LEVEL_COLOURS.get(level, '#ffffff')
        rows.append(f'<tr><td class="n">{number}</td><td class="n">{t:.1f}</td>'
                    f'<td>{_utc(series.start_ns, t)}</td>'
                    f'<td class="level" style="background:{colour}">{name}</td>'
                    f'<td>{html.escape(message)}</td></tr>')
    table = '\n'.join(rows) or '<tr><td colspan="5">no alert in this log</td></tr>'
    image = base64.b64encode(png).decode('ascii')
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{html.escape(title)}: decision log report</title>
<style>
body {{ font-family: DejaVu Sans, Verdana, sans-serif; margin: 1.5em; color: #222; }}
img {{ max-width: 100%; height: auto; border: 1px solid #ddd; }}
table {{ border-collapse: collapse; margin-top: 1em; }}
th, td {{ border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: left;
          vertical-align: top; }}
th {{ background: #f0f0f0; }}
td.n {{ text-align: right; }}
td.level {{ font-weight: bold; }}
</style>
</head>
<body>
<h1>{html.escape(title)}</h1>
<p>{html.escape(subtitle)}</p>
<img alt="slew, wire, sea, natural periods and alert level over time"
     src="data:image/png;base64,{image}">
<h2>Alert changes</h2>
<table>
<tr><th>#</th><th>time, s</th><th>clock</th><th>level</th><th>message</th></tr>
{table}
</table>
</body>
</html>
"""
