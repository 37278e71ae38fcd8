"""
Alarm levels, thresholds and the alarm state machine of the resonance monitor.

Alarm handling follows ISA-18.2 / EEMUA 191 practice: a level rises at once
when a metric passes its threshold, and falls only after every metric has
stayed below its threshold minus a deadband for an off-delay, so that a metric
wandering around a threshold gives one alarm, not a stream of them.  The
state machine is a pure function: time [s] is always an argument.
"""

from dataclasses import dataclass, fields
import enum
import math
from typing import Optional

from fc_monitor.errors import AssessmentError
import numpy as np
from numpy.typing import ArrayLike, NDArray


class Level(enum.IntEnum):
    """Alert level; the values are the ``diagnostic_msgs/DiagnosticStatus`` level bytes."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


@dataclass(frozen=True)
class AlarmThresholds:
    """
    When a mode alarms, and how the alarm settles; every value is configuration.

    The alarm uses the *effective* metrics of
    :mod:`fc_monitor.assessment.metrics` (with the barge transfer), so that the
    tail of a short sea on a fast mode does not alarm.

    Attributes
    ----------
    min_hs_m : float
        Below this significant wave height [m] nothing alarms: 0.25 m is the
        middle of WMO sea state 2 ("smooth", 0.1 to 0.5 m).  Motions scale with
        Hs, so a resonance that swings the load 1 m in a 2.5 m sea swings it
        0.1 m here, less than the load's own handling motions.
    hs_deadband_m : float
        An alarm raised above ``min_hs_m`` is kept until Hs is below
        ``min_hs_m - hs_deadband_m`` [m] for the off-delay (0.05 m, 20 %).
    warn_amplification, error_amplification : float
        Effective spectral amplification at which a mode warns (2.5) or errs
        (5.0): its RMS motion is 2.5 or 5 times what it would be following the
        waves quasi-statically.  With zeta = 0.02 a JONSWAP sea (gamma 1 to 7)
        gives more than 5 when the mode's frequency is about 0.9 to 1.25 times
        the peak frequency, more than 2.5 from about 0.75 to twice the peak
        frequency (the flank and the tail), and less than 1 at half of it.
    amplification_deadband : float
        The amplification must fall below the threshold minus 0.25 (10 % of
        the WARN threshold) before the level can fall.
    warn_band_energy, error_band_energy : float
        Effective share of the sea's m0 within the band around the mode at
        which it warns (0.10) or errs (0.25).  A JONSWAP peak on the mode puts
        0.37 (gamma 1) to 0.70 (gamma 7) in a +-15 % band: this catches a
        well-damped mode in the peak, where the amplification stays modest.
    band_energy_deadband : float
        0.02 (20 % of the WARN threshold).
    off_delay_s : float
        How long [s] the metrics must stay below threshold minus deadband before
        the level falls: 60 s, about three periods of the slowest (18 s)
        pendulum mode, and the delay the ISA-18.2 guidance tables give for slow
        process variables (level, temperature); short against a lift.
    spectrum_max_age_s : float
        A wave spectrum older than this [s] makes the assessment STALE: 1800 s,
        the 20 to 30 min record length of buoy and radar spectra, so one missed
        update is tolerated before the sea state counts as unknown.
    configuration_max_age_s : float
        Crane joint states older than this [s] make the assessment STALE: 2 s,
        a few degrees of slew at full slewing speed; joint states come at
        10 Hz or more.

    Raises
    ------
    fc_monitor.errors.AssessmentError
        For a value that is not finite and > 0 (``hs_deadband_m`` and the
        deadbands may be 0), a WARN threshold above its ERROR threshold, or a
        deadband not below its WARN threshold.

    """

    min_hs_m: float = 0.25
    hs_deadband_m: float = 0.05
    warn_amplification: float = 2.5
    error_amplification: float = 5.0
    amplification_deadband: float = 0.25
    warn_band_energy: float = 0.10
    error_band_energy: float = 0.25
    band_energy_deadband: float = 0.02
    off_delay_s: float = 60.0
    spectrum_max_age_s: float = 1800.0
    configuration_max_age_s: float = 2.0

    def __post_init__(self) -> None:
        for field in fields(self):
            value = getattr(self, field.name)
            may_be_zero = field.name.endswith('deadband') or field.name.endswith('deadband_m')
            if not (isinstance(value, (int, float)) and math.isfinite(value)
                    and (value > 0.0 or (may_be_zero and value == 0.0))):
                raise AssessmentError(
                    f'alarm threshold {field.name} must be a finite number '
                    f'{">=" if may_be_zero else ">"} 0, got {value!r}')
        for warn, error, deadband in (
                ('warn_amplification', 'error_amplification', 'amplification_deadband'),
                ('warn_band_energy', 'error_band_energy', 'band_energy_deadband'),
                ('min_hs_m', 'min_hs_m', 'hs_deadband_m')):
            if getattr(self, warn) > getattr(self, error):
                raise AssessmentError(
                    f'alarm threshold {warn} = {getattr(self, warn)!r} is above '
                    f'{error} = {getattr(self, error)!r}')
            if getattr(self, deadband) >= getattr(self, warn):
                raise AssessmentError(
                    f'alarm threshold {deadband} = {getattr(self, deadband)!r} must be below '
                    f'{warn} = {getattr(self, warn)!r}')


@dataclass(frozen=True)
class AlarmState:
    """
    What the alarm remembers between two assessments.

    Attributes
    ----------
    level : Level
        The level shown: STALE while the inputs are stale, else ``alarm_level``.
    alarm_level : Level
        The metric alarm (OK, WARN or ERROR), kept unchanged while STALE.
    clearing_since_s : float or None
        Time [s] since which the metrics have been below the current level's
        thresholds minus deadband; None when they are not.
    clearing_to : Level
        The highest level the metrics (with deadband) have asked for since
        ``clearing_since_s``: where the level falls when the off-delay ends.
    time_s : float or None
        Latest time [s] seen; None before the first update.

    """

    level: Level = Level.OK
    alarm_level: Level = Level.OK
    clearing_since_s: Optional[float] = None
    clearing_to: Level = Level.OK
    time_s: Optional[float] = None


def mode_levels(effective_amplification: ArrayLike, effective_band_energy_fraction: ArrayLike,
                hs_m: float, thresholds: AlarmThresholds,
                holding: bool = False) -> NDArray[np.int_]:
    """
    Level that each mode's metrics call for.

    Parameters
    ----------
    effective_amplification, effective_band_energy_fraction : array_like, shape (...)
        The modes' effective metrics (see :mod:`fc_monitor.assessment.metrics`).
    hs_m : float
        Significant wave height of the sea [m].
    thresholds : AlarmThresholds
        The WARN and ERROR limits, deadbands and minimum Hs.
    holding : bool, optional
        False: the thresholds a level rises at.  True: the thresholds minus
        their deadbands, which keep a level that is already up.

    Returns
    -------
    numpy.ndarray of int, shape (...)
        ``Level.OK``, ``Level.WARN`` or ``Level.ERROR`` per mode; all OK when
        Hs is below ``min_hs_m`` (minus ``hs_deadband_m`` when holding).

    """
    amplification = np.asarray(effective_amplification, dtype=np.float64)
    band_energy = np.asarray(effective_band_energy_fraction, dtype=np.float64)
    t = thresholds
    amplification_margin = t.amplification_deadband if holding else 0.0
    band_energy_margin = t.band_energy_deadband if holding else 0.0
    hs_margin = t.hs_deadband_m if holding else 0.0
    levels = np.full(np.broadcast(amplification, band_energy).shape, int(Level.OK))
    if hs_m < t.min_hs_m - hs_margin:
        return levels
    for level, amplification_limit, band_energy_limit in (
            (Level.WARN, t.warn_amplification, t.warn_band_energy),
            (Level.ERROR, t.error_amplification, t.error_band_energy)):
        passed = ((amplification >= amplification_limit - amplification_margin)
                  | (band_energy >= band_energy_limit - band_energy_margin))
        levels[passed] = int(level)
    return levels


def stale_inputs(time_s: float, spectrum_time_s: float, configuration_time_s: float,
                 thresholds: AlarmThresholds) -> tuple[str, ...]:
    """
    Say which inputs are older than their limits.

    Parameters
    ----------
    time_s : float
        Time of the assessment [s].
    spectrum_time_s, configuration_time_s : float
        Times [s] of the wave spectrum and of the crane configuration (joint
        states) used.  An input stamped after ``time_s`` counts as fresh.
    thresholds : AlarmThresholds
        For ``spectrum_max_age_s`` and ``configuration_max_age_s``.

    Returns
    -------
    tuple of str
        One phrase per stale input ("wave spectrum 2400 s old, limit 1800 s");
        empty when every input is fresh.

    """
    reasons = []
    for name, input_time_s, limit_s in (
            ('wave spectrum', spectrum_time_s, thresholds.spectrum_max_age_s),
            ('crane joint states', configuration_time_s,
             thresholds.configuration_max_age_s)):
        age_s = time_s - input_time_s
        if age_s > limit_s:
            reasons.append(f'{name} {seconds_text(age_s)} old, limit {seconds_text(limit_s)}')
    return tuple(reasons)


def seconds_text(value_s: float) -> str:
    """Format a duration for people: '2.5 s', '42 s', '1800 s'."""
    return f'{value_s:.1f} s' if value_s < 10.0 else f'{value_s:.0f} s'


def update_alarm(state: AlarmState, rising_level: int, holding_level: int, time_s: float,
                 thresholds: AlarmThresholds, stale: bool = False) -> AlarmState:
    """
    Advance the alarm by one assessment.

    Parameters
    ----------
    state : AlarmState
        The state after the previous assessment (``AlarmState()`` at start).
    rising_level : int
        The highest level the metrics call for at the thresholds
        (:func:`mode_levels` with ``holding=False``, maximum over the modes).
    holding_level : int
        The same with the thresholds minus deadbands (``holding=True``); it is
        never below ``rising_level``.
    time_s : float
        Time of this assessment [s], from the input that caused it.  A time
        before ``state.time_s`` is taken as ``state.time_s``: the off-delay
        never runs backwards.
    thresholds : AlarmThresholds
        For ``off_delay_s``.
    stale : bool, optional
        True if an input is older than its limit: the level is STALE, the metric
        alarm is kept, and any off-delay in progress starts again afterwards.

    Returns
    -------
    AlarmState
        The new state; ``state`` is not changed.

    Raises
    ------
    fc_monitor.errors.AssessmentError
        For a level that is not OK, WARN or ERROR, a holding level below the
        rising level, or a time that is not finite.

    """
    if not math.isfinite(time_s):
        raise AssessmentError(f'alarm: time_s must be finite, got {time_s!r}')
    for name, value in (('rising_level', rising_level), ('holding_level', holding_level)):
        if value not in (Level.OK, Level.WARN, Level.ERROR):
            raise AssessmentError(f'alarm: {name} must be OK, WARN or ERROR, got {value!r}')
    if holding_level < rising_level:
        raise AssessmentError(
            f'alarm: holding_level {Level(holding_level).name} is below rising_level '
            f'{Level(rising_level).name}; the holding thresholds are the lower ones')
    now_s = time_s if state.time_s is None else max(time_s, state.time_s)
    if stale:
        return AlarmState(level=Level.STALE, alarm_level=state.alarm_level, time_s=now_s)

    current = state.alarm_level
    if rising_level > current:
        return _settled(Level(rising_level), now_s)
    if holding_level >= current:
        return _settled(current, now_s)
    if state.clearing_since_s is None:
        since_s, clearing_to = now_s, Level(holding_level)
    else:
        since_s, clearing_to = state.clearing_since_s, max(state.clearing_to,
                                                           Level(holding_level))
    if now_s < since_s + thresholds.off_delay_s:         # alarm_release_s: the same sum
        return AlarmState(level=current, alarm_level=current, clearing_since_s=since_s,
                          clearing_to=clearing_to, time_s=now_s)
    if holding_level < clearing_to:
        # Fallen one step; the next step down needs an off-delay of its own.
        return AlarmState(level=clearing_to, alarm_level=clearing_to, clearing_since_s=now_s,
                          clearing_to=Level(holding_level), time_s=now_s)
    return _settled(clearing_to, now_s)


def alarm_release_s(state: AlarmState, thresholds: AlarmThresholds) -> Optional[float]:
    """
    Return when the off-delay of a level held while clearing ends, s (None: none held).

    An assessment at this time or later lets the level fall (:func:`update_alarm`
    compares with this very sum, so an assessment made at it releases, whatever the
    rounding of the times).
    """
    if state.clearing_since_s is None:
        return None
    return state.clearing_since_s + thresholds.off_delay_s


def _settled(level: Level, time_s: float) -> AlarmState:
    return AlarmState(level=level, alarm_level=level, time_s=time_s)
