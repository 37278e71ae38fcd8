"""The drift rule on hand-made identifications: two windows that do not overlap."""

from fc_monitor.measured.drift import Drift, drift_clause, drifts, DriftTracker
from fc_monitor.measured.identify import IdentifiedMode
import pytest


def _roll(period_s, std_s=0.1):
    return IdentifiedMode('barge roll', 9.9, True, period_s, std_s, 0.06, 0.01)


@pytest.mark.parametrize('mode, expected', [
    (_roll(10.6), True),                        # 7 % off, 7 sigma
    (_roll(10.3), False),                       # 4 % off: within the tolerance
    (_roll(10.6, 0.4), False),                  # 1.75 sigma: not significant
    (_roll(12.0, 0.3), False),                  # sigma 3 %: too loose to tell 5 %
    (IdentifiedMode('barge roll', 9.9, False), False),
])
def test_one_window_drifts_when_off_significant_and_resolved(mode, expected):
    """More than 5 %, 2 sigma or more, and sigma below 2.5 % of the model's period."""
    assert drifts(mode) is expected


def test_warn_after_two_windows_that_do_not_overlap():
    """Windows each minute: the ones sharing samples are not counted; WARN, then clears."""
    t = DriftTracker()
    assert t.update(1200.0, 1200.0, [_roll(10.6)])
    for end in range(1260, 2400, 60):                       # overlapping: not counted
        assert not t.update(float(end), 1200.0, [_roll(10.6)])
        assert t.active() == ()
    assert t.update(2400.0, 1200.0, [_roll(10.6)])
    assert t.active() == (Drift('barge roll', 10.6, 9.9, 2),)
    assert t.active()[0].clause() == ('measured barge roll period 10.6 s, model 9.9 s: '
                                      "check the load and the barge's loading")
    assert t.update(3600.0, 1200.0, [_roll(9.95)])
    assert t.active() == ()


def test_a_clock_that_steps_back_starts_again():
    """An input time before the last counted window forgets the count."""
    t = DriftTracker()
    t.update(1200.0, 1200.0, [_roll(10.6)])
    assert t.update(600.0, 600.0, [_roll(10.6)])
    assert t.active() == ()


@pytest.mark.parametrize('tolerance', [0.0, 1.0, float('nan')])
def test_tolerance_is_checked(tolerance):
    """A tolerance outside 0 to 1 is refused."""
    with pytest.raises(ValueError, match='drift tolerance'):
        DriftTracker(tolerance=tolerance)


def test_two_modes_that_drift_are_one_clause_with_the_advice_said_once():
    both = (Drift('wire-load counter-swing, longitudinal', 4.25, 3.93, 2),
            Drift('wire-load counter-swing, transverse', 4.21, 3.9, 2))
    assert drift_clause(both) == (
        'measured wire-load counter-swing, longitudinal period 4.25 s, model 3.93 s; '
        'wire-load counter-swing, transverse period 4.21 s, model 3.9 s: '
        "check the load and the barge's loading")
    assert drift_clause(()) == ''


def test_the_load_mass_is_judged_against_its_own_tolerance():
    """A load mass 1.2 (std 0.01) drifts at 10 %, in two windows; 1.05 does not."""
    t = DriftTracker()
    assert t.update(1200.0, 1200.0, [_roll(9.95)], (1.2, 0.01))
    assert t.active() == ()
    assert t.update(2400.0, 1200.0, [_roll(9.95)], (1.21, 0.012))
    (drift,) = t.active()
    assert drift.label == 'load mass'
    assert drift.clause() == ('measured load mass 1.2 x configured (from the wire-load '
                              "counter-swing periods): check the load and the barge's loading")
    assert t.update(3600.0, 1200.0, [_roll(9.95)], (1.05, 0.01))
    assert t.active() == ()
    # not identified (NaN) or too loose (std 6 %, above half the tolerance): not judged
    for mass in ((float('nan'), float('nan')), (1.3, 0.06), None):
        t = DriftTracker()
        t.update(1200.0, 1200.0, [], mass)
        t.update(2400.0, 1200.0, [], mass)
        assert t.active() == (), mass


@pytest.mark.parametrize('tolerance, warns', [(0.10, True), (0.25, False)])
def test_the_load_mass_tolerance_parameter_reaches_the_tracker(tolerance, warns):
    """The node's load_mass_tolerance, read as the node and replay read it (one reader)."""
    from fc_monitor.monitor.measured import MeasuredState
    from fc_monitor.monitor.measured import measured_settings
    state = MeasuredState(measured_settings({'load_mass_tolerance': tolerance}), 9.81)
    assert state.drift.mass_tolerance == tolerance
    for end in (1200.0, 2400.0):                 # a load 20 % heavier, two windows
        state.drift.update(end, 1200.0, [_roll(9.95)], (1.2, 0.01))
    assert bool(state.drift.active()) is warns
