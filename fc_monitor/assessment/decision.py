"""
The resonance decision: modes and a wave spectrum in, an alert an operator can act on out.

:func:`assess` is the pure core that the live node, bag replay and the CLI
share: no ROS, no clock, no files.  It returns a :class:`Decision` record and
the new :class:`~fc_monitor.assessment.alarm.AlarmState` to pass to the next call.
"""

from dataclasses import dataclass, replace
import math
from typing import Optional, Sequence

from fc_monitor.assessment.alarm import (
    AlarmState, AlarmThresholds, Level, mode_levels, stale_inputs, update_alarm)
from fc_monitor.assessment.metrics import MetricSettings, mode_metrics, ModeMetrics
from fc_monitor.assessment.spectrum import SpectrumSummary, summarize, WaveSpectrum
from fc_monitor.errors import AssessmentError
import numpy as np
from numpy.typing import ArrayLike

_METRIC_KEYS = (
    'omega_rad_s', 'period_s', 'zeta', 'frequency_ratio', 'band_energy_fraction',
    'amplification', 'barge_transfer', 'effective_band_energy_fraction',
    'effective_amplification')


@dataclass(frozen=True)
class Decision:
    """
    One resonance assessment, as the operator sees it and the log keeps it.

    Attributes
    ----------
    time_s : float
        Time of the input that caused the assessment [s].
    slew_deg : float
        Slew angle of the crane [deg] (0 = boom over the bow, 90 = over port).
    wire_length_m : float
        Wire paid out from boom tip to hook [m].
    spectrum : SpectrumSummary
        The sea the modes were assessed against.
    modes : tuple of ModeMetrics, length k
        Every non-zero mode with its metrics, in the order given to :func:`assess`.
    level : Level
        OK, WARN, ERROR or STALE, as shown.
    critical_mode : int or None
        Index into ``modes`` of the mode behind a WARN or ERROR; None for OK
        and STALE.
    message : str
        One sentence for the operator.
    advice : str or None
        What would move the crane out of resonance ("slew 95-160 deg or wire
        <= 9 m clears it"), filled by the advice module; part of the message
        for WARN and ERROR.
    stale_inputs : tuple of str
        The inputs older than their limits, one phrase each; empty when fresh.
    key_values : tuple of (str, str)
        The record as ``diagnostic_msgs/KeyValue`` pairs.

    """

    time_s: float
    slew_deg: float
    wire_length_m: float
    spectrum: SpectrumSummary
    modes: tuple[ModeMetrics, ...]
    level: Level
    critical_mode: Optional[int]
    message: str
    advice: Optional[str]
    stale_inputs: tuple[str, ...]
    key_values: tuple[tuple[str, str], ...]
    holding_level: Level = Level.OK
    off_delay_s: float = 0.0


def is_clearing(decision: Decision) -> bool:
    """
    Say whether a WARN or ERROR is only held by the off-delay.

    Parameters
    ----------
    decision : Decision
        The decision to look at.

    Returns
    -------
    bool
        True when the metrics (with deadband) call for less than the level shown:
        the resonance has passed and the level falls once the off-delay is over.

    """
    return (decision.level in (Level.WARN, Level.ERROR)
            and decision.holding_level < decision.level)


def assess(omega_rad_s: ArrayLike, zeta: ArrayLike, labels: Sequence[str],
           spectrum: WaveSpectrum, thresholds: AlarmThresholds,
           state: Optional[AlarmState], time_s: float, *,
           slew_deg: float, wire_length_m: float,
           spectrum_time_s: Optional[float] = None,
           configuration_time_s: Optional[float] = None,
           settings: MetricSettings = MetricSettings(),
           advice: Optional[str] = None,
           metrics: Optional[tuple[tuple[ModeMetrics, ...], SpectrumSummary]] = None
           ) -> tuple[Decision, AlarmState]:
    """
    Assess the modes of one crane configuration against a wave spectrum.

    Parameters
    ----------
    omega_rad_s : array_like, shape (k,)
        Non-zero natural frequencies [rad/s], k >= 1.
    zeta : array_like, shape (k,) or scalar
        Damping ratios in (0, 1).
    labels : sequence of str, length k
        What each mode is, for a person ("load pendulum, longitudinal").
    spectrum : WaveSpectrum
        The measured or forecast sea.
    thresholds : AlarmThresholds
        When a mode alarms, and how the alarm settles.
    state : AlarmState or None
        The state returned by the previous call; None at start.
    time_s : float
        Time of the input that caused this assessment [s].
    slew_deg : float
        Slew angle [deg] of the configuration the modes belong to.
    wire_length_m : float
        Wire length [m] of that configuration.
    spectrum_time_s, configuration_time_s : float, optional
        Times [s] of the spectrum and of the joint states used, for staleness;
        ``time_s`` when omitted (a one-off assessment).
    settings : MetricSettings, optional
        Band width and barge breadth of the metrics.
    advice : str, optional
        Advice text to carry and, for WARN and ERROR, to end the message with.
    metrics : (tuple of ModeMetrics, SpectrumSummary), optional
        :func:`assessment_metrics` of these modes and this spectrum, when the caller
        kept them: only time has moved (a tick), so the metrics are the same.

    Returns
    -------
    decision : Decision
    state : AlarmState
        To pass to the next call.

    Raises
    ------
    fc_monitor.errors.AssessmentError
        For bad modes, labels, configuration or times.

    """
    for name, value in (('time_s', time_s), ('slew_deg', slew_deg),
                        ('wire_length_m', wire_length_m)):
        if not math.isfinite(value):
            raise AssessmentError(f'assess: {name} must be finite, got {value!r}')
    if wire_length_m < 0.0:
        raise AssessmentError(f'assess: wire_length_m must be >= 0, got {wire_length_m!r} m')
    if metrics is None:
        metrics = assessment_metrics(omega_rad_s, zeta, labels, spectrum, settings)
    modes, summary = metrics
    amplification = np.array([mode.effective_amplification for mode in modes])
    band_energy = np.array([mode.effective_band_energy_fraction for mode in modes])
    rising = mode_levels(amplification, band_energy, summary.hs_m, thresholds)
    holding = mode_levels(amplification, band_energy, summary.hs_m, thresholds, holding=True)
    stale = stale_inputs(
        time_s,
        time_s if spectrum_time_s is None else spectrum_time_s,
        time_s if configuration_time_s is None else configuration_time_s,
        thresholds)
    new_state = update_alarm(state if state is not None else AlarmState(),
                             int(rising.max()), int(holding.max()), time_s, thresholds,
                             stale=bool(stale))
    level = new_state.level
    critical_mode = None
    if level in (Level.WARN, Level.ERROR):
        score = np.maximum(amplification / thresholds.warn_amplification,
                           band_energy / thresholds.warn_band_energy)
        critical_mode = int(np.lexsort((score, holding))[-1])
    decision = Decision(
        time_s=float(time_s), slew_deg=float(slew_deg), wire_length_m=float(wire_length_m),
        spectrum=summary, modes=modes, level=level, critical_mode=critical_mode,
        message='', advice=None, stale_inputs=stale, key_values=(),
        holding_level=Level(int(holding.max())), off_delay_s=float(thresholds.off_delay_s))
    return with_advice(decision, advice, thresholds), new_state


def assessment_metrics(omega_rad_s: ArrayLike, zeta: ArrayLike, labels: Sequence[str],
                       spectrum: WaveSpectrum, settings: MetricSettings = MetricSettings()
                       ) -> tuple[tuple[ModeMetrics, ...], SpectrumSummary]:
    """
    Compute the per-mode metrics and the spectrum summary that :func:`assess` uses.

    Parameters
    ----------
    omega_rad_s, zeta, labels, spectrum, settings
        As for :func:`assess`.

    Returns
    -------
    (tuple of ModeMetrics, SpectrumSummary)
        They depend on the modes and the sea only, not on time or thresholds.

    """
    return mode_metrics(omega_rad_s, zeta, labels, spectrum, settings), summarize(spectrum)


def with_advice(decision: Decision, advice: Optional[str],
                thresholds: AlarmThresholds) -> Decision:
    """
    Return the decision with its advice set and its message and key-values redone.

    Parameters
    ----------
    decision : Decision
        The decision from :func:`assess`.
    advice : str or None
        Advice text, without a final full stop; None for none.
    thresholds : AlarmThresholds
        The thresholds the decision was made with (for the small-sea sentence).

    Returns
    -------
    Decision

    """
    advised = replace(decision, advice=advice)
    advised = replace(advised, message=operator_message(advised, thresholds))
    return replace(advised, key_values=key_values(advised))


def operator_message(decision: Decision, thresholds: AlarmThresholds) -> str:
    """
    Write the one sentence the operator reads.

    Parameters
    ----------
    decision : Decision
        Its ``message`` and ``key_values`` are not used.
    thresholds : AlarmThresholds
        The thresholds the decision was made with (for the small-sea sentence).

    Returns
    -------
    str
        Names the critical mode, its period, the wave peak period and Hs (and
        the advice) for WARN and ERROR; why nothing alarms for OK; which inputs
        are stale for STALE.

    """
    sea = decision.spectrum
    sea_text = f'wave peak period {sea.tp_s:.1f} s, Hs {_height(sea.hs_m)} m'
    if decision.level == Level.STALE:
        return f'Assessment stale: {"; ".join(decision.stale_inputs)}.'
    if decision.critical_mode is not None and is_clearing(decision):
        mode = decision.modes[decision.critical_mode]
        held = (f'{decision.level.name} held until the metrics have stayed low for '
                f'{decision.off_delay_s:g} s')
        if decision.holding_level == Level.OK:
            return (f'Clearing: no crane mode is in the energetic part of the sea now '
                    f'({sea_text}); {held}.')
        return (f'Clearing to {decision.holding_level.name}: {mode.label} (period '
                f'{mode.period_s:.1f} s) is still close to the energetic part of the sea '
                f'({sea_text}); {held}.')
    if decision.critical_mode is not None:
        mode = decision.modes[decision.critical_mode]
        advice = f'; {decision.advice}' if decision.advice else ''
        if decision.level == Level.ERROR:
            where = 'Resonance: {} (period {:.1f} s) is in the energetic part of the sea'
        else:
            where = ('Near resonance: {} (period {:.1f} s) is close to the energetic part '
                     'of the sea')
        return f'{where.format(mode.label, mode.period_s)} ({sea_text}){advice}.'
    if sea.hs_m < thresholds.min_hs_m:
        return (f'Sea too small to excite the crane: Hs {_height(sea.hs_m)} m is below '
                f'{_height(thresholds.min_hs_m)} m (wave peak period {sea.tp_s:.1f} s).')
    return f'No crane mode is in the energetic part of the sea ({sea_text}).'


def key_values(decision: Decision) -> tuple[tuple[str, str], ...]:
    """
    Flatten a decision into ``diagnostic_msgs/KeyValue`` pairs.

    Parameters
    ----------
    decision : Decision
        Its ``key_values`` are not used.

    Returns
    -------
    tuple of (str, str)
        ``level``, the configuration, the spectrum summary, the critical mode,
        the advice and the stale inputs, then ``mode_<i>_<metric>`` for every mode.

    """
    sea = decision.spectrum
    critical = decision.critical_mode
    pairs = [
        ('level', decision.level.name),
        # to the millisecond: a receipt time since the epoch in 6 digits was 1.76584e+09
        ('time_s', f'{decision.time_s:.3f}'),
        ('slew_deg', _number(decision.slew_deg)),
        ('wire_length_m', _number(decision.wire_length_m)),
        ('hs_m', _number(sea.hs_m)),
        ('tp_s', _number(sea.tp_s)),
        ('omega_peak_rad_s', _number(sea.omega_peak_rad_s)),
        ('tz_s', _number(sea.tz_s)),
        ('spectral_width', _number(sea.spectral_width)),
        ('critical_mode', 'none' if critical is None else str(critical)),
        ('clearing', 'true' if is_clearing(decision) else 'false'),
        ('critical_mode_label', '' if critical is None else decision.modes[critical].label),
        ('advice', decision.advice or ''),
        ('stale_inputs', '; '.join(decision.stale_inputs)),
    ]
    for i, mode in enumerate(decision.modes):
        pairs.append((f'mode_{i}_label', mode.label))
        pairs.extend((f'mode_{i}_{key}', _number(getattr(mode, key))) for key in _METRIC_KEYS)
    return tuple(pairs)


def _height(hs_m: float) -> str:
    return f'{hs_m:.2f}' if hs_m < 1.0 else f'{hs_m:.1f}'


def key_value_number(text: Optional[str]) -> Optional[float]:
    """Read a number of :func:`key_values` back: None when absent, empty or not finite."""
    if text is None or text == '':
        return None
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def _number(value: float) -> str:
    return f'{value:.6g}'
