"""
Scenario files with ``truth:``: the IMUs of a true crane that differs from the model.

``fc-monitor simulate`` writes the barge's (and the load's) ``sensor_msgs/Imu`` beside
the joint states and spectra; read back here by the mcap reader (not the package's),
they are the synthetic truth's own IMU record (:mod:`fc_monitor.measured.truth`), and
what they measure is the true crane's motion, not the model's.
"""

import math

from fc_monitor.assessment import jonswap
from fc_monitor.measured import truth as T
from fc_monitor.measured.channels import read_imu
from fc_monitor.model import load_model
from fc_monitor.model.configuration import Configuration
from fc_monitor.replay import replay, scenario_from_dict, ScenarioError
from fc_monitor.replay.simulate import write_scenario_bag
from fc_monitor.response import predict, ResponseSettings
import numpy as np
import pytest

from .conftest import decoded_log

pytestmark = pytest.mark.slow

LIFT = {'name': 'true crane', 'duration_s': 1200, 'slew_deg': [[0, 180]],
        'wire_length_m': [[0, 12.837]], 'spectrum_period_s': 60, 'joint_state_rate_hz': 1,
        'seas': [{'start_s': 0, 'hs_m': 1.0, 'tp_s': 8.0, 'heading_deg': 135}],
        'truth': {'roll_damping_ratio': 0.025},
        'imu': {'rate_hz': 4, 'barge_position_m': [10, -5, 4], 'barge_yaw_deg': 30,
                'load': True}}


@pytest.fixture(scope='module')
def model():
    return load_model()


def _imus(path):
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import Imu
    out = {}
    with open(path, 'rb') as f:
        for _, channel, m in make_reader(f).iter_messages():
            if channel.topic.endswith('/imu'):
                out.setdefault(channel.topic, []).append(
                    (m.log_time, deserialize_message(bytes(m.data), Imu)))
    return out


def test_the_bag_holds_the_true_cranes_imus_and_they_roll_as_the_truth(model, tmp_path):
    scenario = scenario_from_dict(LIFT)
    bag = write_scenario_bag(scenario, tmp_path / 'truth.mcap', model=model)
    assert bag.messages['/barge/imu'] == bag.messages['/load/imu'] == 4800
    imus = _imus(bag.path)
    barge = imus['/barge/imu']
    start = scenario.extra['start_time_ns']
    # log time = header stamp = the sample time, 0.25 s apart
    assert [t for t, _ in barge[:3]] == [start, start + 250_000_000, start + 500_000_000]
    assert all(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == t for t, m in barge)
    # the synthetic truth's own record (same seed: the scenario's seed + 1), to 1e-12
    # (the same arithmetic, a float64 through CDR unchanged)
    cfg = Configuration(slew_deg=180.0, wire_length_m=12.837)
    x, a = T.simulate_coordinates(model, T.Truth(roll_damping_ratio=0.025), cfg,
                                  jonswap(1.0, 8.0), 135.0, 1200.0, 4.0, 1)
    rec = T.imu_record(x, a, 4.0, T.ImuMount((10.0, -5.0, 4.0), 30.0), model.gravity_m_s2, 2)
    got = np.array([[m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w]
                    for _, m in barge])
    np.testing.assert_allclose(got, rec.orientation_xyzw, rtol=0, atol=1e-12)
    # what the IMU measures is the true crane's roll (half the model's roll damping), not
    # the model's: its std within 12 % of the truth's predicted one (a 20 min record's
    # std scatters some 8 %), which is 24 % above the model's
    roll = np.array([read_imu((m.orientation.x, m.orientation.y, m.orientation.z,
                               m.orientation.w),
                              (m.linear_acceleration.x, m.linear_acceleration.y,
                               m.linear_acceleration.z), 30.0, model.gravity_m_s2,
                              'barge/imu').roll_deg for _, m in barge])
    true = predict(model, cfg, jonswap(1.0, 8.0), 135.0,
                   settings=ResponseSettings(roll_damping_ratio=0.025))
    assumed = predict(model, cfg, jonswap(1.0, 8.0), 135.0)
    true_std, model_std = (p.response('barge_roll').std for p in (true, assumed))
    assert true_std > 1.2 * model_std
    assert float(roll.std()) == pytest.approx(true_std, rel=0.12)
    # the load IMU measures the load's tilt: small angles, quaternions of norm 1 (1e-9)
    load = np.array([[m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w]
                     for _, m in imus['/load/imu']])
    np.testing.assert_allclose(np.linalg.norm(load, axis=1), 1.0, atol=1e-9)
    # replay of the bag: no live node's logged window results, so replay works the
    # IMU windows out itself (fc_monitor.replay.windows), and says so
    summary = replay(bag.path, model, advice=False, out=tmp_path / 'decisions.mcap')
    skipped = {s.topic: s.reason for s in summary.topics_skipped}
    assert '/barge/imu' not in skipped and '/load/imu' not in skipped, skipped
    assert any('worked out by the replay' in note for note in summary.notes), summary.notes
    assert summary.decisions > 0
    # ... and its /diagnostics say the measured motions as the live node's do: after the
    # monitor's three (fc_monitor: model with the drift's WARN when there is one), the
    # measured motions' status last
    arrays = [m for topic, _, _, _, m in decoded_log(tmp_path / 'decisions.mcap')
              if topic == '/diagnostics']
    names = [[s.name for s in a.status] for a in arrays]
    assert names[0] == ['fc_monitor: resonance', 'fc_monitor: inputs', 'fc_monitor: model']
    assert names[-1] == names[0] + ['fc_monitor: measured'], names[-1]
    measured = {kv.key: kv.value for kv in arrays[-1].status[-1].values}
    assert int(measured['barge_imu_taken']) > 0, measured


@pytest.mark.parametrize('change, words', [
    ({'truth': {'load_mass': 1}}, 'truth is'),
    ({'truth': {'roll_damping_ratio': 2}}, 'truth roll_damping_ratio = 2.0 is outside'),
    ({'truth': {'load_mass_kg': 'heavy'}}, "truth.load_mass_kg is 'heavy'"),
    ({'imu': {'rate_hz': 0}}, 'imu.rate_hz is 0; expected a number > 0'),
    ({'imu': {'rate_hz': 1000}}, 'expected at most 100 Hz'),
    ({'imu': {'load': 'yes'}}, "imu.load is 'yes'; expected true or false"),
    ({'imu': {'barge_position_m': [1, 2]}}, 'imu.barge_position_m is [1, 2]'),
    ({'slew_deg': [[0, 90], [600, 180]]}, 'with truth, slew_deg must hold one value'),
    ({'seas': [{'start_s': 0, 'hs_m': 1.0, 'tp_s': 8.0}]}, 'truth needs a heading_deg'),
])
def test_a_bad_truth_or_imu_is_refused_with_the_key_named(change, words):
    with pytest.raises(ScenarioError, match='scenario: ') as err:
        scenario_from_dict({**LIFT, **change})
    assert words in str(err.value)


def test_imu_without_truth_is_refused_and_no_truth_no_imu_topics():
    data = {k: v for k, v in LIFT.items() if k != 'truth'}
    with pytest.raises(ScenarioError, match='imu is given without truth'):
        scenario_from_dict(data)
    del data['imu']
    topics = scenario_from_dict(data).extra['topics']
    assert 'barge_imu' not in topics and 'truth' not in scenario_from_dict(data).extra
    assert math.isclose(scenario_from_dict({**LIFT, 'truth': {}}).extra['truth'].load_gust_force_n,
                        0.0)
