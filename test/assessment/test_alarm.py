"""Tests of the alarm levels, thresholds and state machine."""

import dataclasses
import math

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment.alarm import (
    AlarmState, AlarmThresholds, Level, mode_levels, stale_inputs, update_alarm)
from fc_monitor.errors import AssessmentError
import numpy as np
import pytest

THRESHOLDS = AlarmThresholds()


def test_levels_are_the_diagnostic_status_bytes():
    for level in Level:
        assert bytes([level]) == getattr(DiagnosticStatus, level.name)
    assert [int(level) for level in Level] == [0, 1, 2, 3]


def test_mode_levels_at_and_around_the_thresholds():
    t = THRESHOLDS
    amplification = [t.warn_amplification - 1e-9, t.warn_amplification,
                     t.error_amplification, 1.0, 1.0]
    band_energy = [0.0, 0.0, 0.0, t.warn_band_energy, t.error_band_energy]
    levels = mode_levels(amplification, band_energy, 2.0, t)
    assert levels.tolist() == [Level.OK, Level.WARN, Level.ERROR, Level.WARN, Level.ERROR]


def test_holding_thresholds_are_lower_by_the_deadbands():
    t = THRESHOLDS
    just_inside = [t.warn_amplification - 0.99 * t.amplification_deadband]
    just_outside = [t.warn_amplification - 1.01 * t.amplification_deadband]
    assert mode_levels(just_inside, [0.0], 2.0, t)[0] == Level.OK
    assert mode_levels(just_inside, [0.0], 2.0, t, holding=True)[0] == Level.WARN
    assert mode_levels(just_outside, [0.0], 2.0, t, holding=True)[0] == Level.OK
    band = [t.error_band_energy - 0.5 * t.band_energy_deadband]
    assert mode_levels([0.0], band, 2.0, t, holding=True)[0] == Level.ERROR


def test_a_small_sea_never_alarms():
    t = THRESHOLDS
    huge = np.array([100.0, 100.0])
    assert np.all(mode_levels(huge, [1.0, 1.0], t.min_hs_m * 0.999, t) == Level.OK)
    assert np.all(mode_levels(huge, [1.0, 1.0], t.min_hs_m, t) == Level.ERROR)
    below_holding = t.min_hs_m - t.hs_deadband_m * 1.01
    assert np.all(mode_levels(huge, [1.0, 1.0], below_holding, t, holding=True) == Level.OK)


def _step(state, rising, holding, time_s, thresholds=THRESHOLDS, stale=False):
    return update_alarm(state, int(rising), int(holding), time_s, thresholds, stale)


def test_level_rises_at_once_and_falls_after_the_off_delay():
    t = THRESHOLDS
    state = _step(AlarmState(), Level.ERROR, Level.ERROR, 100.0)
    assert state.level == Level.ERROR
    state = _step(state, Level.OK, Level.OK, 101.0)
    state = _step(state, Level.OK, Level.OK, 101.0 + t.off_delay_s - 1e-6)
    assert state.level == Level.ERROR
    state = _step(state, Level.OK, Level.OK, 101.0 + t.off_delay_s)
    assert state.level == Level.OK
    assert state.clearing_since_s is None


def test_a_metric_inside_the_deadband_holds_the_level_indefinitely():
    state = _step(AlarmState(), Level.WARN, Level.WARN, 0.0)
    for time_s in np.arange(1.0, 20 * THRESHOLDS.off_delay_s, 7.0):
        state = _step(state, Level.OK, Level.WARN, time_s)
        assert state.level == Level.WARN


def test_a_return_above_the_holding_threshold_restarts_the_off_delay():
    t = THRESHOLDS
    state = _step(AlarmState(), Level.WARN, Level.WARN, 0.0)
    state = _step(state, Level.OK, Level.OK, 1.0)
    state = _step(state, Level.OK, Level.WARN, 1.0 + 0.9 * t.off_delay_s)
    state = _step(state, Level.OK, Level.OK, 1.0 + 1.1 * t.off_delay_s)
    assert state.level == Level.WARN
    assert state.clearing_since_s == pytest.approx(1.0 + 1.1 * t.off_delay_s)


def test_error_falls_to_the_highest_level_seen_during_the_off_delay_then_steps_on():
    t = THRESHOLDS
    state = _step(AlarmState(), Level.ERROR, Level.ERROR, 0.0)
    state = _step(state, Level.OK, Level.OK, 1.0)
    state = _step(state, Level.OK, Level.WARN, 2.0)
    state = _step(state, Level.OK, Level.OK, 3.0)
    state = _step(state, Level.OK, Level.OK, 1.0 + t.off_delay_s)
    assert state.level == Level.WARN
    state = _step(state, Level.OK, Level.OK, 1.0 + 1.5 * t.off_delay_s)
    assert state.level == Level.WARN
    state = _step(state, Level.OK, Level.OK, 1.0 + 2.0 * t.off_delay_s)
    assert state.level == Level.OK


def _changes(levels, times):
    return [(times[i], levels[i]) for i in range(1, len(levels)) if levels[i] != levels[i - 1]]


@pytest.mark.parametrize('period_s', [4.0, 10.0, 25.0, 55.0])
def test_a_metric_oscillating_across_a_threshold_changes_the_level_at_most_once_per_off_delay(
        period_s):
    # The metric swings across the WARN threshold, and below threshold minus
    # deadband, with a period shorter than the off-delay, plus noise; then it
    # drops for good at quiet_s.
    t = THRESHOLDS
    rng = np.random.default_rng(int(period_s))
    times = np.arange(0.0, 600.0, 1.0)
    quiet_s = 400.0
    swing = t.warn_amplification + 0.6 * np.sin(2.0 * math.pi * times / period_s)
    amplification = np.where(times < quiet_s, swing + rng.normal(0.0, 0.05, times.size), 1.0)
    state = AlarmState()
    levels = []
    for time_s, value in zip(times, amplification):
        rising = mode_levels([value], [0.0], 2.0, t).max()
        holding = mode_levels([value], [0.0], 2.0, t, holding=True).max()
        state = _step(state, rising, holding, time_s)
        levels.append(state.level)
    changes = _changes([Level.OK] + levels, np.concatenate(([-1.0], times)))
    gaps = np.diff([time_s for time_s, _ in changes])
    assert len(changes) == 2, changes
    assert np.all(gaps >= t.off_delay_s)
    last_above = times[(times < quiet_s) & (amplification >= t.warn_amplification
                                            - t.amplification_deadband)].max()
    assert changes[-1] == (last_above + 1.0 + t.off_delay_s, Level.OK)


def test_stale_shows_at_once_keeps_the_alarm_and_restarts_the_off_delay():
    t = THRESHOLDS
    state = _step(AlarmState(), Level.ERROR, Level.ERROR, 0.0)
    state = _step(state, Level.OK, Level.OK, 10.0)
    assert state.clearing_since_s == 10.0
    state = _step(state, Level.OK, Level.OK, 20.0, stale=True)
    assert state.level == Level.STALE
    assert state.alarm_level == Level.ERROR
    assert state.clearing_since_s is None
    state = _step(state, Level.OK, Level.OK, 10.0 + t.off_delay_s)
    assert state.level == Level.ERROR
    state = _step(state, Level.OK, Level.OK, 10.0 + 2.0 * t.off_delay_s)
    assert state.level == Level.OK


def test_a_stale_period_with_a_rising_metric_rises_once_fresh():
    state = _step(AlarmState(), Level.OK, Level.OK, 0.0)
    state = _step(state, Level.ERROR, Level.ERROR, 1.0, stale=True)
    assert (state.level, state.alarm_level) == (Level.STALE, Level.OK)
    state = _step(state, Level.ERROR, Level.ERROR, 2.0)
    assert state.level == Level.ERROR


def test_time_going_backwards_does_not_run_the_off_delay():
    t = THRESHOLDS
    state = _step(AlarmState(), Level.WARN, Level.WARN, 1000.0)
    state = _step(state, Level.OK, Level.OK, 1000.0)
    state = _step(state, Level.OK, Level.OK, 0.0)
    state = _step(state, Level.OK, Level.OK, 1000.0 + t.off_delay_s / 2.0)
    assert state.level == Level.WARN
    assert state.time_s == 1000.0 + t.off_delay_s / 2.0


def test_update_does_not_change_the_previous_state():
    before = _step(AlarmState(), Level.WARN, Level.WARN, 0.0)
    snapshot = dataclasses.asdict(before)
    _step(before, Level.OK, Level.OK, 1.0)
    assert dataclasses.asdict(before) == snapshot
    with pytest.raises(dataclasses.FrozenInstanceError):
        before.level = Level.OK


@pytest.mark.parametrize('rising, holding, time_s, pattern', [
    (Level.STALE, Level.STALE, 0.0, r'rising_level must be OK, WARN or ERROR'),
    (0, 7, 0.0, r'holding_level must be OK, WARN or ERROR'),
    (Level.ERROR, Level.WARN, 0.0, r'holding_level WARN is below rising_level ERROR'),
    (0, 0, math.nan, r'time_s must be finite'),
])
def test_bad_updates_are_rejected(rising, holding, time_s, pattern):
    with pytest.raises(AssessmentError, match=pattern):
        update_alarm(AlarmState(), rising, holding, time_s, THRESHOLDS)


def test_stale_inputs_name_each_old_input():
    t = THRESHOLDS
    now_s = 10_000.0
    assert stale_inputs(now_s, now_s - t.spectrum_max_age_s,
                        now_s - t.configuration_max_age_s, t) == ()
    assert stale_inputs(now_s, now_s + 5.0, now_s + 5.0, t) == ()
    reasons = stale_inputs(now_s, now_s - 2400.0, now_s - 5.0, t)
    assert reasons == ('wave spectrum 2400 s old, limit 1800 s',
                       'crane joint states 5.0 s old, limit 2.0 s')


@pytest.mark.parametrize('kwargs, pattern', [
    ({'min_hs_m': 0.0}, r'min_hs_m must be a finite number > 0'),
    ({'off_delay_s': -1.0}, r'off_delay_s must be a finite number > 0'),
    ({'spectrum_max_age_s': math.inf}, r'spectrum_max_age_s must be a finite number'),
    ({'amplification_deadband': -0.1}, r'amplification_deadband must be a finite number >= 0'),
    ({'warn_amplification': 6.0}, r'warn_amplification = 6.0 is above error_amplification'),
    ({'warn_band_energy': 0.3}, r'warn_band_energy = 0.3 is above error_band_energy'),
    ({'band_energy_deadband': 0.1}, r'band_energy_deadband = 0.1 must be below'),
    ({'hs_deadband_m': 0.25}, r'hs_deadband_m = 0.25 must be below min_hs_m'),
    ({'min_hs_m': 'high'}, r'min_hs_m must be a finite number'),
])
def test_bad_thresholds_are_rejected(kwargs, pattern):
    with pytest.raises(AssessmentError, match=pattern):
        AlarmThresholds(**kwargs)


def test_zero_deadbands_are_allowed():
    thresholds = AlarmThresholds(amplification_deadband=0.0, band_energy_deadband=0.0,
                                 hs_deadband_m=0.0)
    assert mode_levels([thresholds.warn_amplification], [0.0], 1.0, thresholds,
                       holding=True)[0] == Level.WARN
