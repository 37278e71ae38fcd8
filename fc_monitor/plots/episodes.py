"""
The episode summary of many decision logs: how many alert episodes, per mode and sea state.

:func:`episode_counts` bins the episodes by the mode behind them and the sea at their
peak (Hs and Tp bands, the ones a lift engineer plans with); :func:`episodes_figure`
draws the table as a grid of counts, one row per mode, one column per sea state that
had an episode, each cell split into its WARN and ERROR peaks by colour.
"""

from dataclasses import dataclass
import math
from typing import Dict, Optional, Sequence, Tuple

from fc_monitor.assessment import Level
from fc_monitor.plots.style import figure_style, LEVEL_COLOURS, new_figure
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

#: Hs band edges [m] and Tp band edges [s] of the sea states counted
HS_EDGES_M = (0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0)
TP_EDGES_S = (0.0, 6.0, 10.0, 14.0, 18.0, 22.0)


def _band(value: Optional[float], edges: Sequence[float], unit: str, name: str) -> str:
    if value is None or not math.isfinite(value):
        return f'{name} ?'
    for lo, hi in zip(edges, edges[1:]):
        if lo <= value < hi:
            return f'{name} {lo:g}-{hi:g} {unit}'
    return f'{name} >= {edges[-1]:g} {unit}'


def sea_state(hs_m: Optional[float], tp_s: Optional[float]) -> Tuple[str, str]:
    """Return the (Hs band, Tp band) labels of a sea, e.g. ('Hs 1.5-2 m', 'Tp 18-22 s')."""
    return _band(hs_m, HS_EDGES_M, 'm', 'Hs'), _band(tp_s, TP_EDGES_S, 's', 'Tp')


def _band_key(label: str, edges: Sequence[float]) -> float:
    """Return a sort key of a band label (its lower edge; unknown last)."""
    text = label.split(' ', 1)[1]
    if text == '?':
        return math.inf
    if text.startswith('>='):
        return float(text[2:].split()[0])
    return float(text.split('-')[0])


@dataclass(frozen=True)
class EpisodeCounts:
    """
    Alert episodes counted per mode and sea state.

    Attributes
    ----------
    modes : tuple of str, length m
        The modes behind the episodes, most episodes first.
    seas : tuple of (str, str), length s
        The sea states (Hs band, Tp band) that had an episode, by Tp then Hs.
    counts : dict
        ``(mode, sea, level name) -> episodes`` for the peak levels WARN and ERROR.
    logs : int
        Logs the episodes came from.

    """

    modes: Tuple[str, ...]
    seas: Tuple[Tuple[str, str], ...]
    counts: Dict[Tuple[str, Tuple[str, str], str], int]
    logs: int

    def total(self, mode: str, sea: Tuple[str, str]) -> int:
        """Return the episodes of ``mode`` in ``sea``, both peak levels."""
        return sum(self.counts.get((mode, sea, level), 0) for level in ('WARN', 'ERROR'))


def episode_counts(rows: Sequence[dict], logs: int) -> EpisodeCounts:
    """
    Count the episodes (rows of the fleet summary) per mode and sea state.

    Parameters
    ----------
    rows
        ``Episode.as_row()`` dicts: ``mode``, ``hs_m``, ``tp_s``, ``peak_level``.
    logs
        How many logs were read (for the title).

    """
    counts: Dict[Tuple[str, Tuple[str, str], str], int] = {}
    per_mode: Dict[str, int] = {}
    for row in rows:
        mode = row.get('mode') or 'mode not named'
        sea = sea_state(row.get('hs_m'), row.get('tp_s'))
        key = (mode, sea, row.get('peak_level', 'WARN'))
        counts[key] = counts.get(key, 0) + 1
        per_mode[mode] = per_mode.get(mode, 0) + 1
    modes = tuple(sorted(per_mode, key=lambda m: (-per_mode[m], m)))
    seas = tuple(sorted({sea for _, sea, _ in counts},
                        key=lambda s: (_band_key(s[1], TP_EDGES_S), _band_key(s[0], HS_EDGES_M))))
    return EpisodeCounts(modes, seas, counts, logs)


def episodes_figure(counts: EpisodeCounts, title: str = 'Alert episodes') -> Figure:
    """
    Draw the counts: a row per mode, a column per sea state, the count in each cell.

    Each cell is shaded in two parts, ERROR peaks (crimson) above WARN peaks (amber),
    in proportion to their counts; an empty cell stays white.
    """
    m, s = max(len(counts.modes), 1), max(len(counts.seas), 1)
    left_px = 40 + 8 * max((len(mode) for mode in counts.modes), default=10)
    width = int(min(max(left_px + 130 * s + 40, 760), 2400))
    height = int(min(max(200 + 70 * m, 360), 1600))
    with figure_style():
        figure = new_figure((width, height))
        ax = figure.add_axes((left_px / width, 130 / height, 1 - (left_px + 30) / width,
                              1 - 230 / height))
        ax.grid(False)
        ax.set_xlim(0, s)
        ax.set_ylim(0, m)
        ax.invert_yaxis()
        biggest = max((counts.total(md, sea) for md in counts.modes for sea in counts.seas),
                      default=1)
        for i, mode in enumerate(counts.modes):
            for j, sea in enumerate(counts.seas):
                error = counts.counts.get((mode, sea, 'ERROR'), 0)
                warn = counts.counts.get((mode, sea, 'WARN'), 0)
                total = error + warn
                if total:
                    fill = 0.25 + 0.75 * total / biggest      # taller for more episodes
                    top = i + (1 - fill) / 2
                    for level, n, below in ((Level.ERROR, error, 0), (Level.WARN, warn, error)):
                        if n:
                            ax.add_patch(Rectangle(
                                (j + 0.05, top + fill * below / total), 0.9, fill * n / total,
                                facecolor=LEVEL_COLOURS[level], alpha=0.85, linewidth=0))
                ax.text(j + 0.5, i + 0.5, str(total) if total else '', ha='center',
                        va='center', fontsize=12, fontweight='bold', gid=f'count-{i}-{j}')
        ax.set_xticks([j + 0.5 for j in range(len(counts.seas))])
        ax.set_xticklabels([f'{tp}\n{hs}' for hs, tp in counts.seas], fontsize=9)
        ax.set_yticks([i + 0.5 for i in range(len(counts.modes))])
        ax.set_yticklabels(counts.modes)
        ax.set_xlabel('sea state at the peak (Tp band, Hs band)')
        episodes = sum(counts.counts.values())
        ax.set_title(f'{title}: {episodes} in {counts.logs} logs, by mode and sea state\n'
                     'peak level: ERROR crimson, WARN amber', fontsize=11)
        if not counts.modes:
            ax.text(s / 2, m / 2, 'no alert episode in these logs', ha='center', va='center')
    return figure
