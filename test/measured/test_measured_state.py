"""The monitor's side of the measured motions: windows asked for, results, STALE, drift."""

import math

from fc_monitor.assessment import Level
from fc_monitor.measured.identify import IdentifiedMode
from fc_monitor.measured.request import WindowResult
from fc_monitor.model import Configuration, load_model
from fc_monitor.model.modes import solve
from fc_monitor.monitor.measured import MeasuredSettings, MeasuredState, with_drift
from fc_monitor.monitor.status import Status, STATUS_MODEL
import pytest

from .conftest import CONSISTENT_FILE

LEVEL = (0.0, 0.0, 0.0, 1.0)
G = 9.81


@pytest.fixture(scope='module')
def modes():
    return solve(load_model(CONSISTENT_FILE), Configuration(slew_deg=180.0))


def _feed(state, key, start_s, end_s, rate_hz=4.0):
    n = int(round((end_s - start_s) * rate_hz))
    for k in range(n):
        state.on_imu(key, start_s + k / rate_hz, LEVEL, (0.0, 0.0, G), key)


def _result(key, end_s, period_s, roll_ratio=math.nan, roll_std=math.nan):
    roll = IdentifiedMode('barge roll', 10.1, True, period_s, 0.05, 0.06, 0.01)
    return WindowResult(key, end_s, 60.0, (roll,), None, {'barge_roll': 0.4},
                        roll_damping_ratio=roll_ratio, roll_damping_std=roll_std)


def test_a_full_window_is_asked_for_every_update_period(modes):
    """Not before it is full; then once per period of input time, one at a time."""
    state = MeasuredState(MeasuredSettings(window_s=60.0, update_period_s=10.0), G)
    _feed(state, 'barge_imu', 0.0, 30.0)
    assert state.request(30.0, modes, 0.05, 'consistent') is None          # not full
    _feed(state, 'barge_imu', 30.0, 61.0)
    req = state.request(61.0, modes, 0.05, 'consistent')
    assert req is not None and req.barge.shape == (120, 3) and req.load is None
    assert req.slew_deg == pytest.approx(180.0)
    _feed(state, 'barge_imu', 61.0, 75.0)
    assert state.request(75.0, modes, 0.05, 'consistent') is None          # one running
    state.apply(_result(req.key, req.end_s, 10.1))
    assert state.request(70.9, modes, 0.05, 'consistent') is None          # not due
    assert state.request(75.0, modes, 0.05, 'consistent') is not None
    assert state.request(80.0, None, 0.05, 'consistent') is None           # no modes


def test_the_load_window_goes_with_the_barge_window_on_the_same_bins(modes):
    """A load IMU over the same time: its bins beside the barge's."""
    state = MeasuredState(MeasuredSettings(window_s=60.0, update_period_s=10.0), G)
    _feed(state, 'barge_imu', 0.0, 70.0)
    _feed(state, 'load_imu', 5.0, 70.0)
    req = state.request(70.0, modes, 0.05, '')
    assert req.load is not None and req.load.shape == (len(req.barge), 2)


def test_status_is_stale_when_the_barge_imu_stops_and_says_refusals():
    """STALE before the first sample and once older than imu_max_age_s; refusals counted."""
    state = MeasuredState(MeasuredSettings(window_s=60.0, imu_max_age_s=2.0), G)
    assert state.status(0.0, 'hw').level == Level.STALE
    assert state.on_imu('barge_imu', 0.0, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, G), 'barge/imu')
    _feed(state, 'barge_imu', 0.0, 5.0)
    status = state.status(5.0, 'hw')
    assert status.level == Level.OK and 'filling the window' in status.message
    assert dict(status.values)['barge_imu_refused'] == '1'
    stale = state.status(8.0, 'hw')
    assert stale.level == Level.STALE and 'stopped' in stale.message


def test_drift_is_a_warn_of_the_model_status_after_two_separate_windows():
    """Two non-overlapping windows 7 % off: the model status WARNs with the clause."""
    state = MeasuredState(MeasuredSettings(window_s=60.0), G)
    ok = Status(Level.OK, STATUS_MODEL, 'model: 7 modes.', 'hw', (('model', 'm'),))
    state.apply(_result(1, 60.0, 10.8))
    assert with_drift(ok, state) == ok
    state.apply(_result(2, 120.0, 10.8))
    warned = with_drift(ok, state)
    assert warned.level == Level.WARN
    assert 'measured barge roll period 10.8 s, model 10.1 s' in warned.message
    assert dict(warned.values)['model_drift'].startswith('measured barge roll')
    assert with_drift(ok, None) == ok


@pytest.mark.parametrize('source, std, used', [
    ('assumed', 0.01, 0.05), ('measured', 0.01, 0.031), ('measured', 0.03, 0.05)])
def test_roll_damping_calibration_only_when_measured_and_certain(source, std, used):
    """roll_damping_source measured and a std below roll_damping_max_std (0.02)."""
    state = MeasuredState(MeasuredSettings(window_s=60.0, roll_damping_source=source), G)
    state.apply(_result(1, 60.0, 10.1, roll_ratio=0.031, roll_std=std))
    assert state.calibrated(0.05) == pytest.approx(used)


CUTS = [(70.0, 0), (69.5, 1), (68.5, 3), (66.0, 8), (65.0, None)]


@pytest.mark.parametrize('load_end_s, bins_cut', CUTS)
def test_a_load_window_a_few_bins_behind_goes_with_the_barge_window_cut(
        modes, load_end_s, bins_cut):
    """The load's latest sample not yet in (DDS orders no topics): both cut to common bins."""
    state = MeasuredState(MeasuredSettings(window_s=60.0, update_period_s=10.0,
                                           imu_max_age_s=10.0), G)
    _feed(state, 'barge_imu', 0.0, 70.0)
    _feed(state, 'load_imu', 5.0, load_end_s)
    full = len(state.barge.samples()[1])
    req = state.request(70.0, modes, 0.05, '')
    if bins_cut is None:                   # over 4 s behind: the barge's window alone
        assert req.load is None and len(req.barge) == full
        return
    assert req.load is not None and req.load.shape == (len(req.barge), 2)
    assert len(req.barge) == full - bins_cut
    assert req.end_s == pytest.approx(state.barge.samples()[0] + len(req.barge) / 2.0,
                                      abs=1e-9)


def test_a_load_window_a_bin_short_of_full_goes_with_the_first_barge_window(modes):
    """Both IMUs from 0 s; the barge's window is due before the load's last sample came."""
    state = MeasuredState(MeasuredSettings(window_s=60.0, update_period_s=10.0), G)
    _feed(state, 'barge_imu', 0.0, 60.0)
    _feed(state, 'load_imu', 0.0, 59.5)
    assert state.barge.full and not state.load.full
    req = state.request(60.0, modes, 0.05, '')
    assert req.load is not None and req.load.shape == (len(req.barge), 2)
