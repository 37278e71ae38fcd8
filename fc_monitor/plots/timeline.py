"""
The report of a decision log: what the crane, the sea and the monitor did, over time.

Four panels share the time axis: slew angle and wire length; the wave peak
period Tp and significant height Hs; the natural periods of the modes with Tp
laid over them (a mode on the dashed line is in the peak of the sea); and the
alert level as a coloured band, each change numbered and its message listed
under the figure. The series are a :class:`DecisionSeries`, read from the log
by :func:`fc_monitor.replay.log_series.read_decisions`.
"""

from dataclasses import dataclass
import math
import textwrap
from typing import List, Optional, Sequence, Tuple

from fc_monitor.assessment import AlarmThresholds, Level
from fc_monitor.plots.style import (
    figure_style, LEVEL_COLOURS, mode_colour, new_figure, SEA_COLOUR)
from fc_monitor.replay.log_series import DecisionSeries
from fc_monitor.response.predict import WARN_UTILISATION
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import FixedLocator, NullFormatter, NullLocator
import numpy as np

#: size of the figure, pixels (width, height)
SIZE_PX = (1200, 1300)
#: at most this many alert changes, on this many lines, are listed under the figure
#: (the HTML table lists all)
MAX_LISTED = 10
MAX_LISTED_LINES = 12
#: a listed message is wrapped at this many characters, and cut after MESSAGE_LINES lines
#: (the HTML table has every message whole)
MESSAGE_LINE_CHARS = 135
MESSAGE_LINES = 2

_PERIOD_TICKS = (0.5, 1, 2, 3, 5, 7, 10, 15, 20, 30, 50)
#: the monitor's default ages: a joint-state gap longer than its limit breaks the crane's
#: lines; a spectrum is drawn held for as long as the monitor would use it
_DEFAULTS = AlarmThresholds()

__all__ = ['DecisionSeries', 'TimelineDrawn', 'alert_changes', 'alert_spans', 'time_unit',
           'timeline_figure']


@dataclass(frozen=True)
class TimelineDrawn:
    """
    What the report figure draws besides the series' own lines.

    Attributes
    ----------
    time_unit : str
        's', 'min' or 'h': the time axis shows time_s divided by ``time_scale_s``.
    time_scale_s : float
        Seconds per unit of the time axis.
    spans : tuple of (float, float, int)
        (start s, end s, level) of each stretch of the alert band.
    listed : tuple of (int, float, int, str)
        (number, time s, level, message) of each alert change listed.
    unlisted : int
        Alert changes left out of the list (more than :data:`MAX_LISTED`).

    """

    time_unit: str
    time_scale_s: float
    spans: Tuple[Tuple[float, float, int], ...]
    listed: Tuple[Tuple[int, float, int, str], ...]
    unlisted: int


def time_unit(duration_s: float) -> Tuple[str, float]:
    """Return the unit of the time axis for a log this long: seconds up to 15 min."""
    if duration_s <= 900.0:
        return 's', 1.0
    if duration_s <= 12 * 3600.0:
        return 'min', 60.0
    return 'h', 3600.0


def alert_changes(series: DecisionSeries) -> List[Tuple[float, int, str]]:
    """Return (time s, level, message) of each alert that differs from the one before."""
    changes = []
    for t, level, message in zip(series.alert_time_s, series.alert_level,
                                 series.alert_message):
        if not changes or (int(level), message) != changes[-1][1:]:
            changes.append((float(t), int(level), message))
    return changes


def alert_spans(series: DecisionSeries) -> Tuple[Tuple[float, float, int], ...]:
    """Return (start s, end s, level) of the alert band: each level holds until the next."""
    if series.alert_time_s.size == 0:
        return ()
    starts = series.alert_time_s
    ends = np.append(starts[1:], max(series.duration_s, float(starts[-1])))
    spans: List[Tuple[float, float, int]] = []
    for start, end, level in zip(starts, ends, series.alert_level):
        if spans and spans[-1][2] == int(level):
            spans[-1] = (spans[-1][0], float(end), int(level))
        else:
            spans.append((float(start), float(end), int(level)))
    return tuple(spans)


def timeline_figure(series: DecisionSeries, title: str, subtitle: str = '',
                    mode_labels: Optional[Sequence[str]] = None
                    ) -> Tuple[Figure, TimelineDrawn]:
    """
    Draw the report of a decision log.

    Parameters
    ----------
    series : DecisionSeries
        What the log holds.
    title : str
        First title line (the model).
    subtitle : str
        Second title line (the log, its start and length, the sea's range).
    mode_labels : sequence of str, optional
        The name of the j-th slowest mode, as the model labels it ('1 load pendulum,
        transverse' in the legend); without, 'mode 1', 'mode 2', ...

    Returns
    -------
    matplotlib.figure.Figure
        Of :data:`SIZE_PX`. Lines have gids: ``slew``, ``wire``, ``hs``, ``tp``,
        ``mode-<j>`` (period of the j-th slowest mode) and ``tp-over-modes``.
    TimelineDrawn
        The time axis' unit, the alert band and the list of alert changes.

    """
    unit, scale = time_unit(series.duration_s)
    changes = alert_changes(series)
    listed = []
    lines = 0
    for i, (t, level, message) in enumerate(changes[:MAX_LISTED]):
        lines += len(_wrapped(message))
        if lines > MAX_LISTED_LINES:
            break
        listed.append((i + 1, t, level, message))
    drawn = TimelineDrawn(unit, scale, alert_spans(series), tuple(listed),
                          len(changes) - len(listed))
    with figure_style():
        figure = new_figure(SIZE_PX)
        # a log of a model with wave excitation has the predicted response: its panel too
        predicted = series.response_time_s.size > 0
        # room above each panel for its legend, clear of the tick labels of the one above;
        # an empty row above the modes for their legend of three lines
        ratios = (3, 3, 0.45, 4, 2.6, 0.8) if predicted else (3, 3, 0.45, 4, 0.8)
        grid = figure.add_gridspec(len(ratios), 1, height_ratios=ratios, hspace=0.6,
                                   left=0.105, right=0.92, top=0.895, bottom=0.27)
        crane = figure.add_subplot(grid[0])
        sea = figure.add_subplot(grid[1], sharex=crane)
        modes = figure.add_subplot(grid[3], sharex=crane)
        above = [crane, sea, modes]
        if predicted:
            above.append(figure.add_subplot(grid[4], sharex=crane))
        band = figure.add_subplot(grid[len(ratios) - 1], sharex=crane)
        crane.set_xlim(0.0, max(series.duration_s, 1e-9) / scale)
        _crane_panel(crane, series, scale)
        _sea_panel(sea, series, scale)
        _modes_panel(modes, series, scale, mode_labels)
        if predicted:
            _utilisation_panel(above[3], series, scale)
        _alert_band(band, drawn, scale, unit)
        for ax in above:
            ax.tick_params(labelbottom=False)
        crane.set_xlim(0.0, max(series.duration_s, 1e-9) / scale)
        figure.suptitle(title, x=0.02, ha='left', y=0.985, fontsize=13.5, fontweight='bold')
        if subtitle:
            figure.text(0.02, 0.952, subtitle, ha='left', va='center', fontsize=11)
        _message_list(figure, drawn)
    return figure, drawn


def _break_wraps(slew_deg: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Return slew in [0, 360) and a mask of where the line must not join (a wrap)."""
    wrapped = np.mod(slew_deg, 360.0)
    jumps = np.abs(np.diff(wrapped)) > 180.0
    return wrapped, np.concatenate(([False], jumps))


def held(time_s: np.ndarray, value: np.ndarray, end_s: float,
         max_age_s: float = math.inf) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return a step series (drawn ``steps-post``) held to the end of the log, or gapped.

    Each value holds until the next, or for ``max_age_s`` when the next comes later
    (a NaN step then shows the gap); the last holds to ``end_s``, or for ``max_age_s``.

    Parameters
    ----------
    time_s : numpy.ndarray, shape (n,)
        Times of the values, s, ascending.
    value : numpy.ndarray, shape (n,)
        The values.
    end_s : float
        Time of the log's last message, s.
    max_age_s : float, optional
        How long a value stays valid without a newer one, s.

    Returns
    -------
    time_s, value : numpy.ndarray, shape (m,)

    """
    if time_s.size == 0:
        return time_s, value
    t, v = [], []
    for i in range(time_s.size):
        t.append(time_s[i])
        v.append(value[i])
        until = time_s[i + 1] if i + 1 < time_s.size else end_s
        if until - time_s[i] > max_age_s:
            t += [time_s[i] + max_age_s, time_s[i] + max_age_s]
            v += [value[i], math.nan]
        elif i + 1 == time_s.size and end_s > time_s[i]:
            t.append(end_s)
            v.append(value[i])
    return np.asarray(t, dtype=float), np.asarray(v, dtype=float)


def broken(time_s: np.ndarray, value: np.ndarray, max_gap_s: float
           ) -> Tuple[np.ndarray, np.ndarray]:
    """Return a line series with a NaN wherever two samples are more than ``max_gap_s`` apart."""
    at = np.flatnonzero(np.diff(time_s) > max_gap_s) + 1
    return np.insert(time_s.astype(float), at, np.nan), np.insert(value.astype(float), at, np.nan)


def _crane_panel(ax, series: DecisionSeries, scale: float) -> None:
    slew, jumps = _break_wraps(series.slew_deg)
    t = series.joint_time_s / scale
    if jumps.any():       # a NaN before each wrap keeps the line from crossing the panel
        at = np.flatnonzero(jumps)
        t = np.insert(t, at, np.nan)
        slew = np.insert(slew, at, np.nan)
    # a joint-state gap (a sensor that stopped) is not drawn through
    t_gapped, slew = broken(t * scale, slew, _DEFAULTS.configuration_max_age_s)
    t = t_gapped / scale
    line, = ax.plot(t, slew, color=mode_colour(0), gid='slew', label='slew angle, deg')
    ax.set_ylabel('slew, deg')
    ax.set_ylim(0.0, 360.0)
    ax.yaxis.set_major_locator(FixedLocator([0, 90, 180, 270, 360]))
    ax.set_yticks([0, 90, 180, 270, 360], ['0 bow', '90 port', '180 stern', '270 stbd',
                                           '360 bow'])
    twin = ax.twinx()
    t_wire, wire_m = broken(series.joint_time_s, series.wire_length_m,
                            _DEFAULTS.configuration_max_age_s)
    wire, = twin.plot(t_wire / scale, wire_m, color=mode_colour(5), gid='wire',
                      label='wire length, m')
    twin.set_ylabel('wire length, m')
    twin.grid(False)
    _colour_axis(ax, 'y', mode_colour(0))
    _colour_axis(twin, 'y', mode_colour(5))
    finite = series.wire_length_m[np.isfinite(series.wire_length_m)]
    if finite.size:
        low, high = float(finite.min()), float(finite.max())
        pad = max(0.1 * (high - low), 1.0)
        twin.set_ylim(max(low - pad, 0.0), high + pad)
    _legend_above(ax, [line, wire], 'crane:')


def _sea(series: DecisionSeries, values: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Hold each spectrum's value until the next, for as long as the monitor uses it."""
    return held(series.sea_time_s, values, series.duration_s, _DEFAULTS.spectrum_max_age_s)


def _sea_panel(ax, series: DecisionSeries, scale: float) -> None:
    t, tp_s = _sea(series, series.tp_s)
    t = t / scale
    tp, = ax.plot(t, tp_s, color=SEA_COLOUR, ls='--', drawstyle='steps-post', gid='tp',
                  label='peak period Tp, s')
    ax.set_ylabel('Tp, s')
    ax.set_ylim(bottom=0.0, top=max(float(np.nanmax(series.tp_s, initial=0.0)) * 1.15, 5.0))
    twin = ax.twinx()
    hs, = twin.plot(t, _sea(series, series.hs_m)[1], color=mode_colour(1),
                    drawstyle='steps-post', gid='hs', label='significant height Hs, m')
    twin.set_ylabel('Hs, m')
    # Hs drawn lower than Tp, so that the two lines do not lie on each other
    twin.set_ylim(bottom=0.0, top=max(float(np.nanmax(series.hs_m, initial=0.0)) * 1.8, 0.5))
    twin.grid(False)
    _colour_axis(ax, 'y', SEA_COLOUR)
    _colour_axis(twin, 'y', mode_colour(1))
    _legend_above(ax, [tp, hs], 'sea:')


def _modes_panel(ax, series: DecisionSeries, scale: float,
                 mode_labels: Optional[Sequence[str]] = None) -> None:
    periods = series.period_s
    handles = []
    for j in range(periods.shape[1]):
        # the modes hold until the next recompute, to the end of the log
        t, period_s = held(series.modes_time_s, periods[:, j], series.duration_s)
        name = (f'{j + 1} {mode_labels[j]}' if mode_labels is not None
                and j < len(mode_labels) else f'mode {j + 1}')
        line, = ax.plot(t / scale, period_s, color=mode_colour(j), drawstyle='steps-post',
                        gid=f'mode-{j}', label=name)
        handles.append(line)
    t, tp_s = _sea(series, series.tp_s)
    tp, = ax.plot(t / scale, tp_s, color=SEA_COLOUR, ls='--', lw=1.6,
                  drawstyle='steps-post', gid='tp-over-modes', label='wave peak Tp')
    handles.append(tp)
    ax.set_ylabel('natural period, s (log)')
    ax.set_yscale('log')
    finite = np.concatenate((periods[np.isfinite(periods)], series.tp_s[np.isfinite(
        series.tp_s)]))
    if finite.size:
        ax.set_ylim(float(finite.min()) / 1.2, min(float(finite.max()) * 1.2, 60.0))
    ax.yaxis.set_major_locator(FixedLocator(_PERIOD_TICKS))
    ax.yaxis.set_major_formatter('{x:g}')
    ax.yaxis.set_minor_locator(NullLocator())
    ax.yaxis.set_minor_formatter(NullFormatter())
    _legend_above(ax, handles, 'natural periods, slowest first:', columns=3)


def _utilisation_panel(ax, series: DecisionSeries, scale: float) -> None:
    """Draw the largest predicted utilisation (MPM / limit), held, and the thresholds."""
    umax = series.utilisation.max(axis=1)
    t, u = held(series.response_time_s, umax, series.duration_s)
    line, = ax.plot(t / scale, u, color=mode_colour(0), drawstyle='steps-post',
                    gid='utilisation', label='largest utilisation (MPM / limit)')
    handles = [line]
    for value, level in ((WARN_UTILISATION, Level.WARN), (1.0, Level.ERROR)):
        handles.append(ax.axhline(value, color=LEVEL_COLOURS[level], ls=':', lw=1.4,
                                  label=f'{level.name} {value:g}'))
    if series.heading_time_s.size:
        first = series.heading_deg[0] % 360.0
        same = bool(np.all(np.isclose(series.heading_deg % 360.0, first)))
        handles[0].set_label(handles[0].get_label() + (
            f', waves from {first:.0f} deg' if same else ', waves from the wave_direction'))
    top = float(np.nanmax(umax, initial=0.0))
    ax.set_ylim(0.0, max(1.25, min(top * 1.1, 10.0)))
    ax.set_ylabel('utilisation')
    _legend_above(ax, handles, 'predicted response:')


def _alert_band(ax, drawn: TimelineDrawn, scale: float, unit: str) -> None:
    for start, end, level in drawn.spans:
        ax.axvspan(start / scale, end / scale, color=LEVEL_COLOURS[Level(level)], lw=0)
    for numbers, t in _number_groups(drawn, ax.get_xlim()):
        ax.axvline(t / scale, color='black', lw=0.8)
        ax.text(t / scale, 0.5, f' {numbers}', ha='left', va='center', fontsize=10,
                fontweight='bold', color='black',
                bbox={'facecolor': 'white', 'edgecolor': 'none', 'pad': 0.8, 'alpha': 0.8})
    ax.set_yticks([])
    ax.grid(False)
    ax.set_ylim(0.0, 1.0)
    ax.set_ylabel('alert', rotation=0, ha='right', va='center')
    ax.set_xlabel(f'time since the start of the log, {unit}')
    _legend_above(ax, [Patch(color=LEVEL_COLOURS[level], label=level.name) for level in Level],
                  'alert level:')


def _colour_axis(ax, which: str, colour: str) -> None:
    """Colour an axis' label and tick labels as its line, to tell twin axes apart."""
    ax.tick_params(axis=which, labelcolor=colour)
    ax.yaxis.label.set_color(colour)


def _wrapped(message: str) -> List[str]:
    """Wrap a message into at most MESSAGE_LINES lines, '...' where it is cut."""
    lines = textwrap.wrap(message, width=MESSAGE_LINE_CHARS) or ['']
    if len(lines) > MESSAGE_LINES:
        lines = lines[:MESSAGE_LINES]
        lines[-1] = textwrap.shorten(lines[-1], width=MESSAGE_LINE_CHARS - 4,
                                     placeholder='') + ' ...'
    return lines


def _legend_above(ax, handles: list, title: str, columns: Optional[int] = None) -> None:
    """Put a legend above the panel, its title on the left: one line, or ``columns`` wide."""
    legend = ax.legend(handles=handles, loc='lower left', bbox_to_anchor=(0.0, 1.0),
                       ncols=columns or len(handles), title=title, frameon=False,
                       borderaxespad=0.1,
                       handlelength=1.8, columnspacing=1.2, borderpad=0.1,
                       alignment='left')
    legend.set_title(title, prop={'weight': 'bold', 'size': 9.5})


def _number_groups(drawn: TimelineDrawn, xlim: Tuple[float, float]) -> List[Tuple[str, float]]:
    """Join the numbers of alert changes closer than 2 % of the axis: ('1,2', t)."""
    groups: List[Tuple[List[int], float]] = []
    width = max(xlim[1] - xlim[0], 1e-12) * drawn.time_scale_s
    for number, t, _, _ in drawn.listed:
        if groups and t - groups[-1][1] < 0.02 * width:
            groups[-1][0].append(number)
        else:
            groups.append(([number], t))
    return [(','.join(str(n) for n in numbers), t) for numbers, t in groups]


def _message_list(figure: Figure, drawn: TimelineDrawn) -> None:
    """List the alert changes under the figure: number, time, level, message (wrapped)."""
    unit, scale = drawn.time_unit, drawn.time_scale_s
    figure.text(0.02, 0.212, 'alert changes', fontsize=11, fontweight='bold', va='bottom')
    y = 0.205
    for number, t, level, message in drawn.listed:
        figure.text(0.035, y, f'{number:>2}', fontsize=9.5, fontweight='bold', va='top',
                    ha='right')
        figure.text(0.042, y, f'{_clock(t / scale, unit)} {Level(level).name}', fontsize=9.5,
                    va='top', bbox={'facecolor': LEVEL_COLOURS[Level(level)],
                                    'edgecolor': 'none', 'pad': 1.5, 'alpha': 0.5})
        lines = _wrapped(message)
        figure.text(0.165, y, '\n'.join(lines), fontsize=9.5, va='top', linespacing=1.25)
        y -= 0.013 * len(lines) + 0.0035
    if drawn.unlisted:
        figure.text(0.042, y, f'... and {drawn.unlisted} more changes (all are in the HTML '
                              'report)', fontsize=9.5, va='top', style='italic')
    if not drawn.listed:
        figure.text(0.042, y, 'no alert in this log', fontsize=9.5, va='top', style='italic')


def _clock(value: float, unit: str) -> str:
    """Format a time on the axis' unit: '12.0 s', '3.5 min'."""
    if not math.isfinite(value):
        return '?'
    return f'{value:.1f} {unit}'
