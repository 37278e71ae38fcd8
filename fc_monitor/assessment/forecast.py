"""
A wave forecast: sea states at times, each one or more partitions (wind sea, swell).

A forecast is a sequence of :class:`ForecastState`, strictly increasing in time (s since
the Unix epoch, UTC: the reader converts its ISO 8601 times), each the partitions of one
sea state (JONSWAP Hs, Tp, gamma, where the waves come from, cos-2s spreading). Here the
directions are compass directions, as forecasts give them: waves FROM, deg clockwise
from true north (NaN: not known); the weather window places them relative to the barge's
heading (:func:`relative_partitions`). At most 10 days, at most 16 partitions a time.
Pure: no files, no clock.
"""

from dataclasses import dataclass
import math
from typing import Sequence, Tuple

from fc_monitor.assessment.directional import check_partition, MAX_PARTITIONS, SeaPartition
from fc_monitor.errors import SpectrumError

#: The longest forecast read, s: 10 days (what forecasts of sea states reach).
MAX_FORECAST_SPAN_S = 10.0 * 86400.0
#: At most this many sea states (10 days every minute).
MAX_FORECAST_STATES = 14400


@dataclass(frozen=True)
class ForecastState:
    """The forecast sea state at one time: its partitions (compass directions)."""

    time_s: float                              # s since the Unix epoch, UTC
    partitions: Tuple[SeaPartition, ...]
    line: int = 0                              # the first line of the file it came from

    @property
    def hs_m(self) -> float:
        """Return the sea state's significant wave height, m: sqrt of the sum of Hs^2."""
        return math.sqrt(sum(p.hs_m ** 2 for p in self.partitions))


@dataclass(frozen=True)
class Forecast:
    """A forecast: its sea states in time order, and where it came from."""

    states: Tuple[ForecastState, ...]
    source: str = ''

    @property
    def directions_known(self) -> bool:
        """Say whether any partition of the forecast has a known direction."""
        return any(p.known for s in self.states for p in s.partitions)


def forecast_of_rows(rows: Sequence[Tuple[int, float, SeaPartition]],
                     source: str = 'forecast', unit: str = 'line') -> Forecast:
    """
    Return the forecast of rows (line, time_s, partition): rows of one time are one sea state.

    The one set of checks of a forecast, whoever read it: the CSV file of ``fc-monitor
    window`` (``unit`` 'line': its lines named) and the node's ``wave_forecast`` message
    (:func:`fc_monitor.monitor.inputs.read_wave_forecast`, ``unit`` 'row').

    Raises
    ------
    SpectrumError
        No rows; a partition refused (:func:`check_partition`, named by its line); a time
        that is not finite or goes back (rows of one time must follow each other); more
        than 16 partitions at one time; a forecast longer than 10 days or of more than
        :data:`MAX_FORECAST_STATES` times.

    """
    if not rows:
        raise SpectrumError(f'{source}: no sea state (a header line, then one row per '
                            'partition per time)')
    states = []
    for line, time_s, part in rows:
        where = f'{source} {unit} {line}'
        if not math.isfinite(time_s):
            raise SpectrumError(f'{where}: the time is not a finite time')
        for name, value in (('hs_m', part.hs_m), ('tp_s', part.tp_s), ('gamma', part.gamma)):
            if not (math.isfinite(value) and value > 0.0):
                raise SpectrumError(f'{where}: {name} {value!r} is not a number above 0 (a '
                                    'partition of no sea is left out)')
        checked = check_partition(part, where)
        if states and time_s == states[-1][1]:
            states[-1][2].append(checked)
            if len(states[-1][2]) > MAX_PARTITIONS:
                raise SpectrumError(f'{where}: more than {MAX_PARTITIONS} partitions at one '
                                    'time')
            continue
        if states and time_s < states[-1][1]:
            raise SpectrumError(f'{where}: the time goes back (rows must be in time order, '
                                'the partitions of one time on consecutive rows)')
        states.append((line, time_s, [checked]))
        if len(states) > MAX_FORECAST_STATES:
            raise SpectrumError(f'{where}: more than {MAX_FORECAST_STATES} forecast times')
    span = states[-1][1] - states[0][1]
    if span > MAX_FORECAST_SPAN_S + 1e-6:
        raise SpectrumError(f'{source} {unit} {states[-1][0]}: the forecast spans '
                            f'{span / 86400.0:.3g} days; at most '
                            f'{MAX_FORECAST_SPAN_S / 86400.0:g} days are read')
    return Forecast(tuple(ForecastState(t, tuple(parts), line) for line, t, parts in states),
                    source)


def utc_text(time_s: float) -> str:
    """
    Return a time (s since the Unix epoch) as ISO 8601 UTC: '2026-12-22T06:00:00Z'.

    Whole seconds (a fraction is cut off, as ``strftime`` does), by the proleptic
    Gregorian calendar's arithmetic (days from civil, H. Hinnant), without a clock.
    """
    y, mo, d, h, mi, s = utc_fields(time_s)
    return f'{y:04d}-{mo:02d}-{d:02d}T{h:02d}:{mi:02d}:{s:02d}Z'


def utc_fields(time_s: float) -> Tuple[int, int, int, int, int, int]:
    """Return (year, month, day, hour, minute, second) of a time, s since the epoch, UTC."""
    days, second = divmod(int(math.floor(time_s)), 86400)
    z = days + 719468
    era = z // 146097
    doe = z - era * 146097
    yoe = (doe - doe // 1460 + doe // 36524 - doe // 146096) // 365
    doy = doe - (365 * yoe + yoe // 4 - yoe // 100)
    mp = (5 * doy + 2) // 153
    day = doy - (153 * mp + 2) // 5 + 1
    month = mp + 3 if mp < 10 else mp - 9
    year = yoe + era * 400 + (month <= 2)
    return year, month, day, second // 3600, second // 60 % 60, second % 60


def relative_partitions(partitions: Sequence[SeaPartition],
                        barge_heading_deg: float) -> Tuple[SeaPartition, ...]:
    """
    Return partitions with their directions relative to the bow (the response's convention).

    Compass directions (waves from, clockwise from north) and a barge heading (the bow's
    compass direction) give the direction relative to the bow, counter-clockwise (90:
    from port): (heading - from) mod 360. A partition of unknown direction stays unknown.
    """
    return tuple(p if not p.known else
                 SeaPartition(p.hs_m, p.tp_s, p.gamma, (barge_heading_deg - p.from_deg) % 360.0,
                              p.spreading_s)
                 for p in partitions)
