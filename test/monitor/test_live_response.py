"""The monitor's alert driven by the predicted response, with the consistent model."""

import math
from pathlib import Path

from fc_monitor.assessment import jonswap, Level
from fc_monitor.errors import ConfigurationError
from fc_monitor.model import Configuration, load_model
from fc_monitor.monitor.core import (BASIS_RESONANCE, BASIS_UTILISATION, Monitor,
                                     with_thresholds)
from fc_monitor.monitor.live_response import live_prediction, response_rows
from fc_monitor.monitor.settings import MonitorSettings
from fc_monitor.response import predict, RESPONSE_NAMES, ResponseSettings
import numpy as np
import pytest

CONSISTENT_FILE = Path(__file__).resolve().parents[2] / 'config' / 'omae2011_consistent.yaml'
SWELL = jonswap(1.0, 26.0, 3.3)
CALM = jonswap(0.2, 26.0, 3.3)


@pytest.fixture(scope='module')
def consistent():
    """Load the consistent model (barge excitation over headings)."""
    return load_model(CONSISTENT_FILE)


def spectrum_fields(sea):
    """Return (dims, data) of a wave_spectrum message carrying ``sea``."""
    n = len(sea.omega_rad_s)
    return ([('omega_rad_s;S_m2s_rad', 2, 2 * n), ('bin', n, n)],
            list(sea.omega_rad_s) + list(sea.s_m2s_rad))


def joints(slew_deg, wire_m):
    """Return (names, positions) of a joint-state message."""
    return ['slew', 'hoist'], [math.radians(slew_deg), wire_m]


def monitor_of(model, **settings):
    """Return a monitor with a 5 s off-delay and the given settings."""
    return Monitor(model, with_thresholds(MonitorSettings(**settings), off_delay_s=5.0))


def values(status):
    """Return a status's key-values as a dict."""
    return dict(status.values)


def test_a_fixed_heading_alerts_on_the_utilisation_predict_gives(consistent):
    monitor = monitor_of(consistent, wave_heading_deg=0.0)
    monitor.on_joint_state(0.0, *joints(0.0, 30.0))
    update = monitor.on_spectrum(0.5, *spectrum_fields(SWELL))
    ref = predict(consistent, Configuration(0.0, 30.0), SWELL, 0.0)
    assert ref.max_utilisation > 1.0 and ref.governing == 'hook_x'
    assert update.alert.level == Level.ERROR
    assert update.alert.message == ref.message         # the operator's sentence of predict
    # the counter-swing (8 s) carries the hook's swing in the long swell's tail: it is named
    # by its share, and said not to resonate (the sea has under 1 % of its energy there)
    assert ref.message.startswith('Predicted hook swing (x) 2.27 m (assumed limit 1 m) within '
                                  '3 h: driven by the waves, mostly through wire-load '
                                  'counter-swing, longitudinal (7.97 s, 94 % of it), outside '
                                  "the sea's energetic band")
    kv = values(update.alert)
    assert kv['alert_basis'] == BASIS_UTILISATION
    assert kv['heading_source'] == 'parameter wave_heading_deg'
    assert float(kv['max_utilisation']) == pytest.approx(ref.max_utilisation, rel=1e-5)
    assert float(kv['allowable_hs_m']) == pytest.approx(ref.allowable_hs_m, rel=1e-5)
    # the resonance metrics stay, and the critical mode is the one behind the response
    decision = monitor.decision
    assert decision.modes[decision.critical_mode].label == ref.resonant_mode
    assert kv['critical_mode_label'] == ref.resonant_mode == kv['resonant_mode']
    assert 'mode_0_effective_amplification' in kv
    rows = response_rows(update.response)
    assert rows.shape == (len(RESPONSE_NAMES), 4)
    np.testing.assert_allclose(rows[:, 1], [r.mpm for r in ref.responses], rtol=1e-6)
    assert rows[0, 2] == math.inf and rows[0, 3] == 0.0 and rows[6, 2] == 1.0
    _, _, model = monitor.statuses(1.0)
    assert values(model)['alert_basis'] == BASIS_UTILISATION
    assert 'alerts on predicted response utilisation' in model.message


def test_without_a_heading_it_takes_the_worst_and_says_so(consistent):
    monitor = monitor_of(consistent)
    monitor.on_joint_state(0.0, *joints(0.0, 20.0))
    update = monitor.on_spectrum(0.5, *spectrum_fields(SWELL))
    ref = predict(consistent, Configuration(0.0, 20.0), SWELL, None)
    assert update.response.heading_deg == ref.heading_deg == 90.0
    assert update.response.max_utilisation == pytest.approx(ref.max_utilisation, rel=1e-4)
    assert update.alert.message.endswith('Waves assumed from 90 deg, the worst heading (no '
                                         'wave direction known).')
    assert values(update.alert)['heading_source'] == 'worst heading'
    # slewing on: only the worst heading and its neighbours are solved again (no scan)
    assert monitor.heading_scans == 1
    update = monitor.on_joint_state(1.0, *joints(3.0, 20.0))
    assert update.response is not None and monitor.heading_scans == 1
    ref = predict(consistent, Configuration(3.0, 20.0), SWELL, None)
    assert update.response.heading_deg == ref.heading_deg
    assert update.response.max_utilisation == pytest.approx(ref.max_utilisation, rel=1e-4)
    # a tick predicts nothing anew, nor does the same spectrum again (the same sea:
    # a wave sensor that repeats itself); a new sea scans again
    assert monitor.tick(1.5).response is None
    again = monitor.on_spectrum(2.0, *spectrum_fields(SWELL))
    assert again.response is None and monitor.heading_scans == 1
    assert values(monitor.statuses(2.0)[1])['wave_spectrum_received'] == '2'
    new = monitor.on_spectrum(2.5, *spectrum_fields(jonswap(1.05, 26.0, 3.3)))
    assert new.response is not None and monitor.heading_scans == 2


def test_the_roll_damping_parameter_is_the_prediction_s(consistent):
    rolls = []
    for ratio in (0.05, 0.10):
        monitor = monitor_of(consistent, wave_heading_deg=90.0, roll_damping_ratio=ratio)
        monitor.on_joint_state(0.0, *joints(0.0, 20.0))
        beam = jonswap(0.3, 9.9, 3.3)
        update = monitor.on_spectrum(0.5, *spectrum_fields(beam))
        ref = predict(consistent, Configuration(0.0, 20.0), beam, 90.0,
                      ResponseSettings(roll_damping_ratio=ratio))
        roll = update.response.response('barge_roll').mpm
        assert roll == pytest.approx(ref.response('barge_roll').mpm, rel=1e-4)
        rolls.append(roll)
    assert rolls[1] < 0.8 * rolls[0]               # twice the damping: less roll
    with pytest.raises(ConfigurationError, match='roll_damping_ratio'):
        MonitorSettings(roll_damping_ratio=1.0)


def test_a_wave_direction_overrides_the_parameter_and_bad_ones_are_refused(consistent):
    monitor = monitor_of(consistent, wave_heading_deg=90.0)
    monitor.on_joint_state(0.0, *joints(0.0, 20.0))
    monitor.on_spectrum(0.5, *spectrum_fields(SWELL))
    assert monitor.prediction.heading_deg == 90.0
    update = monitor.on_wave_direction(1.0, -360.0)          # head seas, wrapped
    assert update.response.heading_deg == 0.0
    assert values(monitor.alert(1.0))['heading_source'] == 'wave_direction'
    ref = predict(consistent, Configuration(0.0, 20.0), SWELL, 0.0)
    assert update.response.max_utilisation == pytest.approx(ref.max_utilisation, rel=1e-6)
    for bad, why in ((math.nan, 'not a finite number'), (math.inf, 'not a finite number'),
                     (1e6, 'more than 4 turns')):
        refused = monitor.on_wave_direction(1.5, bad)
        assert why in refused.rejected and refused.response is None
        assert monitor.prediction.heading_deg == 0.0         # the last good heading kept
    _, inputs, _ = monitor.statuses(2.0)
    kv = values(inputs)
    assert inputs.level == Level.WARN
    assert 'Rejected 3 wave direction message(s), latest: wave_direction: wave direction ' \
           '1e+06 deg is more than 4 turns' in inputs.message
    assert (kv['wave_direction_received'], kv['wave_direction_rejected']) == ('1', '3')
    assert (kv['heading_deg'], kv['heading_source']) == ('0', 'wave_direction')


def test_the_utilisation_alarm_has_its_deadband_and_off_delay(consistent):
    monitor = monitor_of(consistent, wave_heading_deg=0.0)
    monitor.on_joint_state(0.0, *joints(0.0, 30.0))
    assert monitor.on_spectrum(0.5, *spectrum_fields(SWELL)).alert.level == Level.ERROR
    calm = monitor.on_spectrum(1.0, *spectrum_fields(CALM))
    assert monitor.prediction.max_utilisation < 0.7 - 0.05
    assert calm.alert.level == Level.ERROR and calm.alert.message.startswith(
        'Clearing: predicted hook swing (x)')
    assert 'ERROR held until it has stayed low for 5 s.' in calm.alert.message
    assert monitor.on_joint_state(5.0, *joints(0.0, 30.0)).alert is None
    monitor.on_joint_state(6.4, *joints(0.0, 30.0))
    cleared = monitor.tick(6.5)
    assert cleared.alert.level == Level.OK
    assert cleared.alert.message.startswith('Within limits: predicted ')


def test_the_thresholds_are_parameters_and_checked(consistent):
    monitor = monitor_of(consistent, wave_heading_deg=0.0, warn_utilisation=0.95,
                         error_utilisation=3)
    monitor.on_joint_state(0.0, *joints(0.0, 20.0))                  # utilisation 0.44
    assert monitor.on_spectrum(0.5, *spectrum_fields(SWELL)).alert.level == Level.OK
    monitor.on_joint_state(1.0, *joints(0.0, 30.0))                  # utilisation 2.26
    assert monitor.alert(1.0).level == Level.WARN
    for bad, why in (({'warn_utilisation': 1.2}, 'is above error_utilisation'),
                     ({'warn_utilisation': math.nan}, 'warn_utilisation must be a finite'),
                     ({'utilisation_deadband': 0.8}, 'below warn_utilisation'),
                     ({'wave_heading_deg': math.inf}, 'wave_heading_deg must be a heading')):
        with pytest.raises(ConfigurationError, match=why):
            MonitorSettings(**bad)


def test_the_paper_model_keeps_the_resonance_alerts_and_says_so(paper_model):
    monitor = monitor_of(paper_model)
    assert not monitor.response_enabled
    monitor.on_joint_state(0.0, ['slew', 'hoist'], [math.pi, 12.837])
    raised = monitor.on_spectrum(0.5, *spectrum_fields(jonswap(2.0, 2 * math.pi / 0.3418)))
    assert raised.alert.message.startswith('Resonance: load pendulum')
    assert raised.response is None and monitor.prediction is None
    assert values(raised.alert)['alert_basis'] == BASIS_RESONANCE
    _, _, model = monitor.statuses(1.0)
    assert values(model)['alert_basis'] == BASIS_RESONANCE
    assert 'alerts on resonance metrics (the model file has no wave excitation data)' \
        in model.message


def test_the_live_prediction_reuses_the_drag_state_and_matches_predict(consistent):
    settings = ResponseSettings()
    first, state = live_prediction(consistent, Configuration(40.0, 25.0), SWELL, 45.0,
                                   settings)
    again, _ = live_prediction(consistent, Configuration(41.0, 25.0), SWELL, 45.0, settings,
                               state)
    assert again.solution.drag_iterations < first.solution.drag_iterations
    ref = predict(consistent, Configuration(41.0, 25.0), SWELL, 45.0)
    for mine, theirs in zip(again.responses, ref.responses):
        assert mine.mpm == pytest.approx(theirs.mpm, rel=1e-4)
    # below half the WARN utilisation the allowable Hs is not worked out
    small, _ = live_prediction(consistent, Configuration(41.0, 25.0), jonswap(0.05, 26.0),
                               45.0, settings,
                               state, allowable_from=0.35)
    assert small.max_utilisation < 0.35 and math.isnan(small.allowable_hs_m)
    # a neighbour's allowable Hs is taken, unless it contradicts this utilisation
    kept, _ = live_prediction(consistent, Configuration(41.0, 25.0), SWELL, 45.0, settings,
                              state, allowable_hs_m=ref.allowable_hs_m * 1.01)
    assert kept.allowable_hs_m == ref.allowable_hs_m * 1.01
    assert ref.max_utilisation > 1.0 and ref.allowable_hs_m < 1.0      # Hs 1 m is beyond it
    again, _ = live_prediction(consistent, Configuration(41.0, 25.0), SWELL, 45.0, settings,
                               state, allowable_hs_m=1.2)
    assert again.allowable_hs_m == pytest.approx(ref.allowable_hs_m, rel=1e-3)


def test_advice_on_limits_is_asked_once_and_said_when_it_comes(consistent):
    from fc_monitor.response.limit_advice import advise_limits
    monitor = monitor_of(consistent, wave_heading_deg=0.0)
    monitor.on_joint_state(0.0, *joints(0.0, 30.0))
    monitor.on_spectrum(0.5, *spectrum_fields(SWELL))
    request = monitor.advice_request()
    key, (pred, sea, settings) = request.key, request.args
    assert monitor.advice_request() is None                 # asked once per key
    advice = advise_limits(consistent, pred, sea, settings).sentence
    update = monitor.apply_advice(1.0, key, advice)
    ref = predict(consistent, Configuration(0.0, 30.0), SWELL, 0.0)
    assert update.alert.message.startswith(ref.message.split('; allowable Hs')[0])
    assert f'; {advice}; allowable Hs' in update.alert.message
    # the same advice again (the next 5 deg sector, say) reads as the alert published:
    # it is not published a second time
    assert monitor.apply_advice(1.5, key, advice).alert is None
    # the same spectrum again is the same sea: no advice is asked, nothing is said
    assert monitor.on_spectrum(1.55, *spectrum_fields(SWELL)).alert is None
    assert monitor.advice_request() is None
    # a new sea's advice is said, even in the same words: held back by the alert's
    # interval (0.5 s after the new sea's own alert), then due (Hs 10 % higher: beyond the
    # 5 % within which the last sea's advice stands for it)
    assert monitor.on_spectrum(1.6, *spectrum_fields(jonswap(1.1, 26.0, 3.3))).alert
    key = monitor.advice_request().key
    monitor.on_joint_state(1.65, *joints(0.0, 30.0))     # the crane goes on publishing
    assert monitor.apply_advice(1.7, key, advice).alert is None
    assert monitor.due_s == pytest.approx(2.1, abs=1e-9)
    assert monitor.flush(2.0) is None
    due = monitor.flush(2.2)
    assert due.time_s == pytest.approx(2.1, abs=1e-9) and f'; {advice};' in due.alert.message
    # advice of a configuration that has moved on is kept, not said
    monitor.flush(2.3)
    monitor.on_joint_state(2.3, *joints(30.0, 30.0))
    assert advice not in monitor.alert(2.3).message
