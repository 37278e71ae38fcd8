"""
The measured motions in the operator's alert (issue 24): the drift, the calibration, the sea.

Pure: the monitor of the consistent model, times passed in. What the node hands it after
each IMU window (and what replay applies from the log): the clause of the drift and the
calibration (:meth:`Monitor.on_model_check`), and the sea estimated from the barge's
motion (:meth:`Monitor.on_estimated_sea`), used while no wave spectrum is fresh.
"""

import math
from pathlib import Path

from fc_monitor.assessment import jonswap, Level
from fc_monitor.measured.identify import IdentifiedMode
from fc_monitor.measured.request import WindowResult
from fc_monitor.model import load_model
from fc_monitor.monitor.core import Monitor, with_thresholds
from fc_monitor.monitor.measured import (ALERT_CLAUSE_KEY, MeasuredSettings,
                                         MeasuredState)
from fc_monitor.monitor.settings import MonitorSettings
from fc_monitor.monitor.status import SEA_ESTIMATED, SEA_MEASURED
import pytest

CONSISTENT_FILE = Path(__file__).resolve().parents[2] / 'config' / 'omae2011_consistent.yaml'
WIND_SEA = jonswap(0.3, 8.0, 3.3)
ESTIMATED = jonswap(0.25, 9.0, 3.3)
DRIFT = "measured barge roll period 10.8 s, model 10.1 s: check the load and the barge's loading"


@pytest.fixture(scope='module')
def consistent():
    """Load the consistent model (barge excitation over headings)."""
    return load_model(CONSISTENT_FILE)


def fields(sea):
    """Return (dims, data) of a wave_spectrum (or ~/estimated_sea) message of ``sea``."""
    n = len(sea.omega_rad_s)
    return ([('omega_rad_s;S_m2s_rad', 2, 2 * n), ('bin', n, n)],
            list(sea.omega_rad_s) + list(sea.s_m2s_rad))


def joints(slew_deg=180.0, wire_m=12.837):
    """Return (names, positions) of a joint-state message."""
    return ['slew', 'hoist'], [math.radians(slew_deg), wire_m]


def monitor_of(model, spectrum_max_age_s=600.0):
    """Return a monitor at heading 135 deg, each new sea decided at once (0.01 s apart)."""
    return Monitor(model, with_thresholds(
        MonitorSettings(wave_heading_deg=135.0, sea_decision_period_s=0.01),
        off_delay_s=5.0, spectrum_max_age_s=spectrum_max_age_s,
        configuration_max_age_s=1e6))


def test_the_drift_and_the_calibration_clause_goes_into_every_sentence(consistent):
    """The clause before the full stop, live with the next assessment; '' takes it out."""
    monitor = monitor_of(consistent)
    monitor.on_joint_state(0.0, *joints())
    before = monitor.on_spectrum(0.5, *fields(WIND_SEA)).alert
    assert before.level == Level.OK and before.message.startswith('Within limits:')
    clause = f'{DRIFT}; roll damping ratio 0.056 measured from the barge'
    update = monitor.on_model_check(10.0, clause)
    assert update.alert is not None
    head = before.message[:before.message.index('allowable Hs')]
    # "Within limits: ...; allowable Hs 1.23 m; measured barge roll period ...; roll damping
    # ratio 0.056 measured from the barge." (one sentence: the clause before its stop)
    assert update.alert.message.startswith(head), update.alert.message
    assert update.alert.message.endswith(f'; {clause}.'), update.alert.message
    assert '. ' not in update.alert.message                 # one sentence
    assert dict(update.alert.values)['model_check'] == clause
    assert monitor.on_model_check(11.0, clause).alert is None      # the same: nothing new
    cleared = monitor.on_model_check(20.0, '').alert
    assert cleared is not None and cleared.message == before.message


def test_the_clause_is_in_a_warn_sentence_and_a_held_one(consistent):
    """A swell on the pendulum: ERROR with the clause; its held sentence keeps it."""
    monitor = monitor_of(consistent)
    monitor.on_joint_state(0.0, *joints(0.0, 30.0))
    monitor.on_model_check(0.2, DRIFT)
    alert = monitor.on_spectrum(0.5, *fields(jonswap(1.0, 26.0))).alert
    assert alert.level in (Level.WARN, Level.ERROR)
    assert alert.message.startswith('Predicted ')
    assert f'; {DRIFT}.' in alert.message, alert.message


def test_the_estimated_sea_stands_in_until_a_spectrum_comes_and_then_loses(consistent):
    """No wave spectrum: the estimated sea decides, said; a fresh spectrum always wins."""
    monitor = monitor_of(consistent, spectrum_max_age_s=600.0)
    monitor.on_joint_state(0.0, *joints())
    assert monitor.alert(0.0).level == Level.STALE          # waiting for a wave spectrum
    update = monitor.on_estimated_sea(1.0, *fields(ESTIMATED))
    alert = update.alert
    assert alert.level != Level.STALE, alert.message
    # the estimate's own Hs and Tp (its peak bin), to their 2 and 3 digits
    assert alert.message.endswith('; sea estimated from barge motion (Hs 0.25 m, Tp 9 s; no '
                                  'wave spectrum is fresh).'), alert.message
    assert dict(alert.values)['sea_source'] == SEA_ESTIMATED
    inputs = monitor.statuses(1.0)[1]
    assert inputs.level == Level.OK, inputs.message
    assert dict(inputs.values)['sea_source'].startswith(SEA_ESTIMATED)
    assert inputs.message.startswith('Sea estimated from barge motion (Hs 0.25 m'), inputs.message
    estimated_utilisation = monitor.prediction.max_utilisation
    # a wave spectrum comes: it is the sea, the estimate is not said
    alert = monitor.on_spectrum(30.0, *fields(WIND_SEA)).alert
    assert 'estimated' not in alert.message and dict(alert.values)['sea_source'] == SEA_MEASURED
    assert monitor.prediction.max_utilisation != pytest.approx(estimated_utilisation, rel=1e-3)
    assert dict(monitor.statuses(30.0)[1].values)['sea_source'] == SEA_MEASURED
    # a new estimate while the spectrum is fresh changes nothing
    assert monitor.on_estimated_sea(60.0, *fields(ESTIMATED)).alert is None
    assert monitor.sea_source == SEA_MEASURED
    # the spectrum goes stale (600 s); an estimate is fresh: it stands in, and the inputs
    # say the spectrum is old at WARN (not STALE: the alert still has a sea)
    monitor.on_joint_state(700.0, *joints())
    alert = monitor.on_estimated_sea(700.0, *fields(ESTIMATED)).alert
    assert alert is not None and alert.level != Level.STALE
    assert 'sea estimated from barge motion' in alert.message
    inputs = monitor.statuses(700.0)[1]
    assert inputs.level == Level.WARN, inputs.message
    assert 'wave spectrum 670 s old' in inputs.message, inputs.message
    # the estimate stops too: STALE as with no sea (its age past the same limit)
    monitor.on_joint_state(1400.0, *joints())
    stale = monitor.tick(1400.0).alert
    assert stale is not None and stale.level == Level.STALE, stale


def test_an_estimated_sea_that_is_no_spectrum_is_refused(consistent):
    monitor = monitor_of(consistent)
    monitor.on_joint_state(0.0, *joints())
    dims, data = fields(ESTIMATED)
    update = monitor.on_estimated_sea(1.0, dims, data[:-1])
    assert update.rejected and monitor.estimated is None


def _result(key, end_s, period_s, ratio=math.nan, std=math.nan):
    roll = IdentifiedMode('barge roll', 10.1, True, period_s, 0.05, 0.06, 0.01)
    return WindowResult(key, end_s, 60.0, (roll,), None, {'barge_roll': 0.4},
                        roll_damping_ratio=ratio, roll_damping_std=std)


def test_the_measured_state_gives_the_clause_and_logs_it_in_its_status():
    """Two non-overlapping windows 7 % off and a certain roll damping: both in the clause."""
    state = MeasuredState(MeasuredSettings(window_s=60.0, roll_damping_source='measured'),
                          9.81)
    state.on_imu('barge_imu', 0.0, (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 9.81), 'barge/imu')
    state.apply(_result(1, 60.0, 10.8))
    assert state.alert_clause() == ''
    assert dict(state.status(60.0, 'hw').values)[ALERT_CLAUSE_KEY] == ''
    state.apply(_result(2, 120.0, 10.8, ratio=0.0561, std=0.01))
    assert state.alert_clause() == f'{DRIFT}; roll damping ratio 0.0561 measured from the barge'
    assert dict(state.status(120.0, 'hw').values)[ALERT_CLAUSE_KEY] == state.alert_clause()


def test_the_clause_is_in_the_stale_sentence_too(consistent):
    """A stale input: 'Assessment stale: ...; <the drift clause>.', one sentence."""
    monitor = monitor_of(consistent, spectrum_max_age_s=600.0)
    monitor.on_joint_state(0.0, *joints())
    assert monitor.on_spectrum(0.5, *fields(WIND_SEA)).alert.level == Level.OK
    monitor.on_model_check(10.0, DRIFT)
    monitor.on_joint_state(700.0, *joints())
    stale = monitor.tick(700.0).alert
    assert stale is not None and stale.level == Level.STALE, stale
    assert stale.message.startswith('Assessment stale: wave spectrum '), stale.message
    assert stale.message.endswith(f' old, limit 600 s; {DRIFT}.'), stale.message
    assert '. ' not in stale.message
    # the clause withdrawn: the stale sentence as before
    cleared = monitor.on_model_check(701.0, '').alert
    assert cleared is not None and cleared.level == Level.STALE
    assert cleared.message.endswith('old, limit 600 s.'), cleared.message
