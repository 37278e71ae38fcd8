"""
``fc-monitor report LOG LOG... --out FILE``: several decision logs and their episode summary.

Each log is drawn as ``fc-monitor report`` draws one (its timeline and alert changes);
one more figure counts the alert episodes of all of them per mode and sea state
(:mod:`fc_monitor.plots.episodes`). ``.html``: one page with every log's figure and
alert table, then the episode figure and one row per episode. ``.png``: the episode
figure in FILE and each log's timeline beside it (``FILE-<n>-<log>.png``).
"""

import argparse
import base64
import html
from pathlib import Path
from typing import Any, Dict, List

from fc_monitor.assessment import Level
from fc_monitor.cli.outputs import check_new_output, new_output
from fc_monitor.cli.report_log import (check_joint_names, mode_labels, titles,
                                       unfinished_notes)
from fc_monitor.errors import LogError
from fc_monitor.replay.episodes import COLUMNS


def run_several(args: argparse.Namespace) -> int:
    """Read every log, draw them and the episode summary, write the report."""
    from fc_monitor.plots import png_bytes, save
    from fc_monitor.plots.episodes import episode_counts, episodes_figure
    from fc_monitor.plots.timeline import alert_changes, timeline_figure
    from fc_monitor.replay.log_series import read_decisions
    from fc_monitor.replay.log_episodes import log_episodes

    out = check_new_output(args.out, args.force)
    drawn = []
    rows: List[Dict[str, Any]] = []
    for log in args.log:
        series = read_decisions(log, args.namespace, args.slew_joint, args.hoist_joint)
        check_joint_names(args, series)
        unfinished_notes(series)
        title, subtitle = titles(series)
        figure, _ = timeline_figure(series, title, subtitle, mode_labels(series, args.config))
        drawn.append((log, series, title, subtitle, figure))
        rows += [e.as_row() for e in log_episodes(log, args.namespace)]
    summary = episodes_figure(episode_counts(rows, len(args.log)))
    if out.suffix.lower() == '.png':
        figures = [(out, summary)] + [
            (out.with_name(f'{out.stem}-{n}-{_name(log)}.png'), figure)
            for n, (log, _, _, _, figure) in enumerate(drawn, start=1)]
        for target, _ in figures:         # refuse before anything is written
            check_new_output(target, args.force)
        for target, figure in figures:
            with new_output(target, args.force) as partial:
                save(figure, partial)
        where = f'{out} (episodes) and {len(drawn)} timelines beside it'
    else:
        page = _page(drawn, png_bytes(summary), rows, png_bytes, alert_changes)
        with new_output(out, args.force) as partial:
            try:
                partial.write_text(page, encoding='utf-8')
            except OSError as err:
                raise LogError(f'cannot write the report {out}: {err.strerror or err}') \
                    from err
        where = str(out)
    print(f'wrote {where}: {len(drawn)} decision logs, {len(rows)} alert episodes')
    return 0


def _name(log: str) -> str:
    name = Path(log).name
    for suffix in ('.mcap.zstd', '.mcap'):
        if name.endswith(suffix):
            return name[:-len(suffix)]
    return name


def _img(png: bytes, alt: str) -> str:
    return (f'<img alt="{html.escape(alt)}" '
            f'src="data:image/png;base64,{base64.b64encode(png).decode("ascii")}">')


def _page(drawn, summary_png: bytes, rows, png_bytes, alert_changes) -> str:
    from fc_monitor.plots.style import LEVEL_COLOURS

    sections = []
    for log, series, title, subtitle, figure in drawn:
        changes = alert_changes(series)
        lines = ''.join(
            f'<tr><td class="n">{t:.1f}</td><td style="background:'
            f'{LEVEL_COLOURS.get(level, "#fff")}">'
            f'{Level(level).name if level in tuple(Level) else level}</td>'
            f'<td>{html.escape(message)}</td></tr>' for t, level, message in changes)
        sections.append(f'<h2>{html.escape(str(log))}</h2>\n<p>{html.escape(title)}: '
                        f'{html.escape(subtitle)}</p>\n'
                        f'{_img(png_bytes(figure), "timeline of " + str(log))}\n'
                        '<table><tr><th>time, s</th><th>level</th><th>message</th></tr>'
                        f'{lines or "<tr><td colspan=3>no alert change</td></tr>"}</table>')
    head = ''.join(f'<th>{c}</th>' for c in COLUMNS)
    body = ''.join('<tr>' + ''.join(f'<td>{html.escape("" if r[c] is None else str(r[c]))}'
                                    '</td>' for c in COLUMNS) + '</tr>' for r in rows)
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>fc_monitor: {len(drawn)} decision logs and their alert episodes</title>
<style>
body {{ font-family: DejaVu Sans, Verdana, sans-serif; margin: 1.5em; color: #222; }}
img {{ max-width: 100%; height: auto; border: 1px solid #ddd; }}
table {{ border-collapse: collapse; margin: 1em 0; }}
th, td {{ border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: left; }}
th {{ background: #f0f0f0; }}
td.n {{ text-align: right; }}
</style>
</head>
<body>
<h1>{len(drawn)} decision logs, {len(rows)} alert episodes</h1>
<h2>Alert episodes by mode and sea state</h2>
{_img(summary_png, 'alert episodes per mode and sea state')}
<table><tr>{head}</tr>
{body or f'<tr><td colspan="{len(COLUMNS)}">no alert episode</td></tr>'}
</table>
{chr(10).join(sections)}
</body>
</html>
"""
