"""Tests of the advice: levels around the configuration, checked against single solves."""

import dataclasses
import math
import re

from fc_monitor.assessment import resonance_advice as advice_module
from fc_monitor.assessment.alarm import AlarmState, AlarmThresholds, Level, mode_levels
from fc_monitor.assessment.decision import assess
from fc_monitor.assessment.metrics import mode_metrics
from fc_monitor.assessment.resonance_advice import (
    advice_sentence, advise, advise_sentence, default_wire_lengths, REFUSED, sector_ranges)
from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.errors import AssessmentError, ConfigurationError, SolverError
from fc_monitor.model import Configuration, solve
import numpy as np
import pytest

THRESHOLDS = AlarmThresholds()
STERN_DEG = 180.0
SECTORS_DEG = np.arange(0.0, 360.0, 5.0)


@pytest.fixture(scope='module')
def pendulum(paper_model):
    """Return the slow pendulum mode at slew 180 deg, the paper's wire length."""
    return solve(paper_model, Configuration(STERN_DEG)).modes[0]


@pytest.fixture(scope='module')
def swell(pendulum):
    """Return a swell whose peak sits on the slow pendulum mode (Hs 2 m, gamma 3.3)."""
    return jonswap(2.0, pendulum.period_s, 3.3)


@pytest.fixture(scope='module')
def swell_advice(paper_model, swell):
    return advise(paper_model, swell, STERN_DEG)


def _settled_level(model, sea, slew_deg, wire_length_m):
    """Solve one configuration on its own and grade it as the alarm's holding level does."""
    result = solve(model, Configuration(slew_deg, wire_length_m))
    metrics = mode_metrics(result.omega_rad_s, [m.zeta for m in result.modes],
                           [m.label for m in result.modes], sea)
    levels = mode_levels([m.effective_amplification for m in metrics],
                         [m.effective_band_energy_fraction for m in metrics],
                         4.0 * math.sqrt(np.trapezoid(sea.s_m2s_rad, sea.omega_rad_s)),
                         THRESHOLDS, holding=True)
    return int(levels.max())


def _alarm_after_moving(model, sea, slew_deg, wire_length_m):
    """Start in ERROR, move to the configuration and run assess until the alarm settles."""
    result = solve(model, Configuration(slew_deg, wire_length_m))
    modes = (result.omega_rad_s, [m.zeta for m in result.modes],
             [m.label for m in result.modes], sea, THRESHOLDS)
    state = AlarmState(level=Level.ERROR, alarm_level=Level.ERROR, time_s=0.0)
    for step in range(5):
        decision, state = assess(*modes, state, step * (THRESHOLDS.off_delay_s + 1.0),
                                 slew_deg=slew_deg, wire_length_m=wire_length_m)
    return decision


def _wire_runs(sentence):
    return [(float(a), float(b)) for a, b in re.findall(r'(\d+)-(\d+) m', sentence)]


def test_swell_on_the_pendulum_gives_error_everywhere_at_this_wire(swell_advice):
    advice = swell_advice
    assert advice.current_level == Level.ERROR
    assert advice.alarm_level == Level.ERROR
    np.testing.assert_array_equal(advice.sector_slew_deg, SECTORS_DEG)
    assert (advice.sector_levels == Level.ERROR).all()
    assert advice.sentence.startswith('no slew sector or wire length clears it; wire ')
    assert 'lowers it to WARN (statically unstable above 39 m)' in advice.sentence


def test_every_level_of_the_advice_is_that_of_an_independent_single_solve(
        paper_model, swell, swell_advice):
    advice = swell_advice
    for slew_deg, level in zip(advice.sector_slew_deg, advice.sector_levels):
        assert level == _settled_level(paper_model, swell, slew_deg, 12.837), slew_deg
    refused = {r.wire_length_m: r.detail for r in advice.refusals}
    for wire_m, level in zip(advice.wire_lengths_m, advice.wire_levels):
        if level == REFUSED:
            # the solve on its own refuses it as the advice says: unstable, or wire slack
            with pytest.raises((SolverError, ConfigurationError),
                               match=re.escape(refused[wire_m])):
                solve(paper_model, Configuration(STERN_DEG, wire_m))
        else:
            assert level == _settled_level(paper_model, swell, STERN_DEG, wire_m), wire_m


def test_the_wire_lengths_the_swell_advice_names_really_lower_the_alarm(
        paper_model, swell, swell_advice):
    (first, last), = _wire_runs(swell_advice.sentence)
    named = [first, round((first + last) / 2.0), last]
    for wire_m in named:
        fresh, _ = assess(*_modes(paper_model, STERN_DEG, wire_m), swell, THRESHOLDS, None,
                          0.0, slew_deg=STERN_DEG, wire_length_m=wire_m)
        assert fresh.level < Level.ERROR, wire_m
        assert _alarm_after_moving(paper_model, swell, STERN_DEG, wire_m).level == Level.WARN
    for wire_m in (1.0, 12.837, first - 1.0):
        assert _alarm_after_moving(paper_model, swell, STERN_DEG, wire_m).level == Level.ERROR
    for slew_deg in (0.0, 90.0, 270.0):
        fresh, _ = assess(*_modes(paper_model, slew_deg, 12.837), swell, THRESHOLDS, None,
                          0.0, slew_deg=slew_deg, wire_length_m=12.837)
        assert fresh.level == Level.ERROR
    assert first - 1.0 in swell_advice.wire_lengths_m
    assert last + 1.0 in [r.wire_length_m for r in swell_advice.refusals]


def _modes(model, slew_deg, wire_length_m):
    result = solve(model, Configuration(slew_deg, wire_length_m))
    return result.omega_rad_s, [m.zeta for m in result.modes], [m.label for m in result.modes]


def test_refused_configurations_are_marked_and_explained(paper_model, swell_advice):
    refused = swell_advice.wire_levels == REFUSED
    wires = swell_advice.wire_lengths_m
    assert wires[0] == 1.0 and wires[-1] == 99.0
    np.testing.assert_array_equal(wires, default_wire_lengths(paper_model))
    assert wires[refused].min() == 40.0 and wires[refused].max() == 99.0
    reasons = {r.wire_length_m: r.reason for r in swell_advice.refusals}
    assert set(reasons) == set(wires[refused])
    assert reasons[45.0] == 'statically unstable'
    assert reasons[80.0] == 'wire slack'
    assert all(r.slew_deg == STERN_DEG and r.detail for r in swell_advice.refusals)


def test_a_4_s_wind_sea_needs_no_advice(paper_model):
    advice = advise(paper_model, jonswap(2.0, 4.0, 3.3), STERN_DEG)
    assert advice.current_level == Level.OK
    assert (advice.sector_levels == Level.OK).all()
    assert advice.sentence == 'nothing to change: the crane is clear of resonance here'


def test_a_tiny_sea_is_ok_in_every_configuration(paper_model, pendulum):
    advice = advise(paper_model, jonswap(0.05, pendulum.period_s, 3.3), STERN_DEG)
    valid = advice.wire_levels != REFUSED
    assert (advice.sector_levels == Level.OK).all() and (advice.wire_levels[valid] == 0).all()
    assert advice.current_level == Level.OK


def test_a_physical_sector_range_through_zero_is_merged_and_checked(paper_model):
    # A 15.25 s sea: the pendulum modes are slower when the boom is over the bow.
    sea = jonswap(2.0, 15.25, 3.3)
    advice = advise(paper_model, sea, STERN_DEG, alarm_level=Level.ERROR)
    match = re.search(r'slew (\d+)-(\d+) deg', advice.sentence)
    assert match, advice.sentence
    first, last = float(match.group(1)), float(match.group(2))
    assert first > last  # the range runs through 0
    assert 'lowers it to WARN' in advice.sentence
    for slew_deg in (first, 0.0, last):
        assert _settled_level(paper_model, sea, slew_deg, 12.837) == Level.WARN
    for slew_deg in (first - 5.0, last + 5.0, STERN_DEG):
        assert _settled_level(paper_model, sea, slew_deg, 12.837) == Level.ERROR
    # Shown as WARN, the alarm cannot be brought lower by this sea.
    assert advise(paper_model, sea, STERN_DEG, alarm_level=Level.WARN).sentence == (
        'no slew sector or wire length clears it')


@pytest.mark.parametrize('selected, slew_deg, expected', [
    (lambda a: (a >= 300.0) | (a <= 65.0), 180.0, ((300.0, 65.0),)),
    (lambda a: (a >= 95.0) & (a <= 160.0) | (a >= 200.0) & (a <= 265.0), 185.0,
     ((200.0, 265.0), (95.0, 160.0))),
    (lambda a: (a >= 95.0) & (a <= 160.0) | (a >= 200.0) & (a <= 265.0), 130.0,
     ((95.0, 160.0), (200.0, 265.0))),
    (lambda a: (a >= 95.0) & (a <= 160.0) | (a >= 350.0) | (a <= 10.0), 20.0,
     ((350.0, 10.0), (95.0, 160.0))),
    (lambda a: a == 355.0, 0.0, ((355.0, 355.0),)),
    (lambda a: a >= 0.0, 42.0, ((0.0, 355.0),)),
    (lambda a: a < 0.0, 42.0, ()),
])
def test_sector_ranges_merge_through_zero_and_come_nearest_first(
        selected, slew_deg, expected):
    assert sector_ranges(SECTORS_DEG, selected(SECTORS_DEG), slew_deg) == expected


WIRES_M = np.arange(1.0, 41.0)


def _levels(values, clear):
    return np.where(clear(values), int(Level.OK), int(Level.ERROR))


@pytest.mark.parametrize('sectors, wires, expected', [
    (lambda a: (a >= 95.0) & (a <= 160.0), lambda w: w <= 9.0,
     'slew 95-160 deg or wire <= 9 m clears it'),
    (lambda a: (a >= 300.0) | (a <= 65.0), lambda w: w < 0.0,
     'slew 300-65 deg clears it'),
    (lambda a: a < 0.0, lambda w: (w >= 25.0) & (w <= 30.0),
     'no slew sector clears it; wire 25-30 m does'),
    (lambda a: a < 0.0, lambda w: (w == 3.0) | (w >= 20.0) & (w <= 30.0),
     'no slew sector clears it; wire 20-30 m, 3 m does'),
    (lambda a: a < 0.0, lambda w: w < 0.0, 'no slew sector or wire length clears it'),
    (lambda a: a >= 0.0, lambda w: w < 0.0, 'any slew clears it'),
])
def test_the_sentence_an_operator_can_act_on(sectors, wires, expected):
    assert advice_sentence(Level.ERROR, SECTORS_DEG, _levels(SECTORS_DEG, sectors), 180.0,
                           WIRES_M, _levels(WIRES_M, wires), 12.0) == expected


def test_the_sentence_lowers_to_warn_and_says_why_a_wire_range_stops():
    wire_levels = np.full(WIRES_M.size, int(Level.ERROR))
    wire_levels[(WIRES_M >= 21.0) & (WIRES_M <= 35.0)] = int(Level.WARN)
    wire_levels[WIRES_M > 35.0] = REFUSED
    reasons = dict.fromkeys(np.flatnonzero(WIRES_M > 35.0), 'statically unstable')
    sentence = advice_sentence(Level.ERROR, SECTORS_DEG, np.full(72, int(Level.ERROR)),
                               180.0, WIRES_M, wire_levels, 12.0, reasons)
    assert sentence == ('no slew sector or wire length clears it; wire 21-35 m lowers it to '
                        'WARN (statically unstable above 35 m)')
    assert advice_sentence(Level.OK, SECTORS_DEG, np.zeros(72, int), 180.0, WIRES_M,
                           np.zeros(40, int), 12.0).startswith('nothing to change')


def test_all_configurations_are_solved_in_one_batch(paper_model, swell, monkeypatch):
    calls = []
    real = advice_module.solve_batch

    def counting(model, geo, formulation='paper'):
        calls.append(len(geo))
        return real(model, geo, formulation)

    monkeypatch.setattr(advice_module, 'solve_batch', counting)
    advice = advise(paper_model, swell, STERN_DEG, wire_lengths_m=np.arange(1.0, 40.0))
    assert calls == [72 + 1 + 39]
    assert (advice.wire_levels != REFUSED).all() and advice.refusals == ()


def test_the_advice_is_a_frozen_record_with_read_only_arrays(swell_advice):
    with pytest.raises(dataclasses.FrozenInstanceError):
        swell_advice.sentence = ''
    with pytest.raises(ValueError, match='read-only'):
        swell_advice.sector_levels[0] = 0


def test_bad_advice_inputs_are_rejected(paper_model, swell):
    with pytest.raises(AssessmentError, match='does not divide 360'):
        advise(paper_model, swell, STERN_DEG, sector_step_deg=7.0)
    with pytest.raises(AssessmentError, match='strictly increasing'):
        advise(paper_model, swell, STERN_DEG, wire_lengths_m=[5.0, 4.0])
    with pytest.raises(AssessmentError, match='finite and > 0'):
        advise(paper_model, swell, STERN_DEG, wire_lengths_m=[0.0, 4.0])
    with pytest.raises(AssessmentError, match='slew_deg must be finite'):
        advise(paper_model, swell, math.nan)
    with pytest.raises(SolverError, match='statically unstable'):
        advise(paper_model, swell, STERN_DEG, 45.0)


def test_the_monitor_gets_the_same_sentence(paper_model, swell, swell_advice):
    assert advise_sentence(paper_model, STERN_DEG, 12.837, swell, THRESHOLDS,
                           'paper') == swell_advice.sentence
