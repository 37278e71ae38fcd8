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
import html
from typing import Any, Sequence, Tuple

from fc_monitor.assessment import Level
from fc_monitor.cli.outputs import check_new_output, file_with_suffix, new_output, warn
from fc_monitor.cli.report_fleet import run_several
from fc_monitor.cli.report_log import (check_joint_names, mode_labels, separate_logs, titles,
                                       unfinished_notes, utc)
from fc_monitor.errors import LogError
from fc_monitor.monitor.settings import MonitorSettings
from fc_monitor.replay.log_series import read_decisions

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
                        'one .mcap file; several (or a folder of logs without metadata.yaml, '
                        'as replay --jobs writes them): each drawn on its own, and their '
                        'alert episodes counted per mode and sea state in one more figure')
    p.add_argument('--out', required=True, metavar='FILE.png|.html',
                   type=file_with_suffix(REPORT_SUFFIXES, 'the report format'),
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
    p.add_argument('--config', metavar='PATH',
                   help='the model file the log was decided with, to name its modes as the '
                        'model labels them (default: the file the log names, or the shipped '
                        'model of the name it names)')
    p.add_argument('--force', action='store_true', help='replace --out if it exists')
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Read the log, draw it and write the report."""
    args.log = [log for given in args.log for log in separate_logs(given)]
    if len(args.log) > 1:                  # several logs and their episode summary
        return run_several(args)
    args.log = args.log[0]
    from fc_monitor.plots import png_bytes, save             # matplotlib only here
    from fc_monitor.plots.timeline import alert_changes, timeline_figure

    out = check_new_output(args.out, args.force)
    series = read_decisions(args.log, args.namespace, args.slew_joint, args.hoist_joint)
    check_joint_names(args, series)
    unfinished_notes(series)
    if series.modes_time_s.size == 0 and series.alert_time_s.size == 0:
        warn('report', f'{series.source} holds no output of the monitor (natural '
                       'frequencies, alerts): a recording of its inputs? fc-monitor replay '
                       f'{series.source} --out DECISIONS.mcap decides on it')
    title, subtitle = titles(series)
    figure, drawn = timeline_figure(series, title, subtitle, mode_labels(series, args.config))
    with new_output(out, args.force) as partial:
        if out.suffix.lower() == '.png':
            save(figure, partial)
        else:
            page = report_html(title, subtitle, png_bytes(figure), alert_changes(series),
                               series)
            try:
                partial.write_text(page, encoding='utf-8')
            except OSError as err:
                raise LogError(f'cannot write the report {out}: {err.strerror or err}') \
                    from err
    print(f'wrote {out}: {series.duration_s:.1f} s of {series.source}, '
          f'{series.joint_time_s.size} joint states, {series.sea_time_s.size} spectra, '
          f'{series.modes_time_s.size} mode updates, {len(alert_changes(series))} alert '
          'changes')
    return 0


def report_html(title: str, subtitle: str, png: bytes,
                changes: Sequence[Tuple[float, int, str]], series) -> str:
    """Return the HTML page: the figure embedded as base64 PNG, then every alert change."""
    from fc_monitor.plots.style import LEVEL_COLOURS

    rows = []
    for number, (t, level, message) in enumerate(changes, start=1):
        name = Level(level).name if level in tuple(Level) else str(level)
        colour = LEVEL_COLOURS.get(level, '#ffffff')
        rows.append(f'<tr><td class="n">{number}</td><td class="n">{t:.1f}</td>'
                    f'<td>{utc(series.start_ns, t)}</td>'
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
