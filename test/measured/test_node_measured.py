"""
The live node with IMUs: barge/imu in, a window identified off the executor, ~/measured out.

A real rclpy graph on loopback (:mod:`fc_monitor.ros.harness`): the node in its own
process with the consistent model, on simulated time (``use_sim_time``: the peer
publishes /clock, so a window of 10 min of input time fills in some 20 s), fed the
IMU of a "true" crane (:mod:`fc_monitor.measured.truth`). What is checked is the
plumbing and the rules, not the identification's accuracy (test_truth_windows.py):
the window's result arrives on ``~/measured``, ``~/estimated_sea`` and in
``fc_monitor: measured``; with
``roll_damping_source: measured`` the identified roll damping goes into the response; a
refused IMU message is counted; a stopped IMU makes ``fc_monitor: measured`` STALE and
leaves the alert as it was; replay of the node's log decides as the node did.
"""

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.measured import truth as T
from fc_monitor.model.configuration import Configuration
import numpy as np
import pytest

from .conftest import BARGE_MOUNT, clock_message, CLOCK_REMAP, imu_messages

pytestmark = [pytest.mark.dds, pytest.mark.slow]

RATE_HZ = 2.0
RECORD_S = 600.0
WINDOW_S = 600.0
SEA = jonswap(1.0, 8.0)
START_S = 1000.0


def _imu_messages(model):
    x, a = T.simulate_coordinates(model, T.Truth(), Configuration(slew_deg=180.0), SEA, 135.0,
                                  RECORD_S, RATE_HZ, 4)
    return imu_messages(T.imu_record(x, a, RATE_HZ, BARGE_MOUNT, model.gravity_m_s2, 5))


def _status(peer, name):
    s = peer.status(name)
    return None if s is None else (s.level, s.message, {kv.key: kv.value for kv in s.values})


@pytest.mark.timeout(240)
def test_node_identifies_a_window_and_a_stopped_imu_is_stale_alone(processes, model):
    from fc_monitor.ros.outputs import LATCHED
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Float64MultiArray
    node, peer = processes.graph({
        'use_sim_time': 'true', 'measured_window_s': WINDOW_S, 'measured_update_period_s': 10.0,
        'barge_imu_x_m': BARGE_MOUNT.position_m[0], 'barge_imu_y_m': BARGE_MOUNT.position_m[1],
        'barge_imu_z_m': BARGE_MOUNT.position_m[2], 'barge_imu_yaw_deg': BARGE_MOUNT.yaw_deg,
        'imu_max_age_s': 2.0, 'joint_state_max_age_s': 5.0,
        'roll_damping_source': 'measured', 'roll_damping_max_std': 0.5,
        'wave_heading_deg': 135.0}, ros_args=CLOCK_REMAP)
    clock = peer.node.create_publisher(Clock, 'clock', 10)
    imu = peer.node.create_publisher(Imu, 'barge/imu', 50)
    measured, seas = [], []
    peer.node.create_subscription(DiagnosticStatus, 'fc_monitor/measured', measured.append,
                                  LATCHED)
    peer.node.create_subscription(Float64MultiArray, 'fc_monitor/estimated_sea',
                                  seas.append, LATCHED)
    messages = _imu_messages(model)
    sim = {'i': 0}

    def advance(with_imu=True):
        """Step simulated time by one IMU sample: /clock, joints and sea, the IMU."""
        i = sim['i']
        sim['i'] += 1
        t = START_S + i / RATE_HZ
        clock.publish(clock_message(t))
        peer.joint_state(180.0)
        if i % 20 == 0:
            peer.spectrum(SEA)
        if with_imu:
            imu.publish(messages[i % len(messages)])
        peer.executor.spin_once(timeout_sec=0.01)

    assert peer.spin_until(lambda: imu.get_subscription_count() > 0, 20.0)
    for _ in range(8):
        advance()
    assert peer.spin_until(lambda: peer.responses, 30.0, publish=advance), node.output()
    roll_before = peer.responses[-1].data[1 * 4]          # barge_roll std, deg
    # a bad message: no orientation (a quaternion of zeros): refused and counted
    bad = Imu()
    bad.orientation.w = 0.0
    imu.publish(bad)
    for _ in range(int(WINDOW_S * RATE_HZ) + 8):     # one window and a little
        advance()
    assert peer.spin_until(lambda: measured, 120.0, publish=advance), node.output()
    first = measured[-1]
    values = {kv.key: kv.value for kv in first.values}
    assert first.name == 'fc_monitor: measured'
    assert first.level == DiagnosticStatus.OK, first.message
    assert 'barge roll: period_s' in values, sorted(values.items())
    assert 'estimated_hs_m' in values and 'barge_roll: measured_std' in values, values
    assert 'barge_roll: predicted_std' in values and 'barge_roll: skill' in values, values
    # ~/estimated_sea: the estimated JONSWAP in the wave_spectrum layout, its Hs the status's
    assert peer.spin_until(lambda: seas, 10.0, publish=advance)
    sea = seas[-1]
    assert sea.layout.dim[0].label == 'omega_rad_s;S_m2s_rad'
    n = sea.layout.dim[1].size
    hs = 4.0 * np.sqrt(np.trapezoid(sea.data[n:], sea.data[:n]))
    assert hs == pytest.approx(float(values['estimated_hs_m']), rel=0.01)
    # roll_damping_source measured: the identified ratio replaces the assumed 0.05 in the
    # response (5.6 % for this record), and the prediction is made again with it
    used = float(values['roll_damping_ratio_used'])
    assert used != pytest.approx(0.05, abs=1e-4) and 0.0 <= used <= 0.9, values
    assert 'the response uses the measured roll damping ratio' in first.message
    assert peer.spin_until(lambda: peer.responses[-1].data[4] != roll_before, 30.0,
                           publish=advance)
    assert int(values['barge_imu_refused']) == 1, values
    assert 'norm 0' in values['last_refusal'], values
    assert peer.spin_until(lambda: (_status(peer, 'fc_monitor: measured') or (None,))[0]
                           == DiagnosticStatus.OK, 20.0, publish=advance)
    alert_before = peer.alerts[-1].level
    # the IMU stops, everything else goes on: only fc_monitor: measured goes STALE
    assert peer.spin_until(lambda: (_status(peer, 'fc_monitor: measured') or (None,))[0]
                           == DiagnosticStatus.STALE, 60.0,
                           publish=lambda: advance(with_imu=False))
    level, message, _ = _status(peer, 'fc_monitor: measured')
    assert 'barge IMU stopped' in message, message
    assert peer.alerts[-1].level == alert_before
    assert _status(peer, 'fc_monitor: inputs')[0] != DiagnosticStatus.STALE
    assert _status(peer, 'fc_monitor: model')[0] != DiagnosticStatus.STALE
    # replay of the node's decision log applies the logged roll damping change at its
    # time: the last predicted response is the live node's (to the drag linearization's
    # tolerance, 1e-3)
    import signal
    from fc_monitor.assessment import AlarmThresholds
    from fc_monitor.monitor.settings import MonitorSettings
    from fc_monitor.replay import replay
    from fc_monitor.replay.player import message_class
    from rclpy.serialization import deserialize_message
    from mcap.reader import make_reader
    assert node.stop(signal.SIGTERM) == 0, node.output()
    live = sorted((processes.folder / 'ros_home' / 'fc_monitor').iterdir())[-1]
    offline = processes.folder / 'offline.mcap'
    settings = MonitorSettings(wave_heading_deg=135.0, thresholds=AlarmThresholds(
        spectrum_max_age_s=300.0, configuration_max_age_s=5.0))
    replay(live, model, settings, out=offline)

    def last_roll_std(path):
        files = sorted(path.glob('*.mcap')) if path.is_dir() else [path]
        rows = []
        for file in files:
            with open(file, 'rb') as f:
                rows += [(m.log_time, bytes(m.data)) for _, channel, m in
                         make_reader(f).iter_messages()
                         if channel.topic.endswith('fc_monitor/response')]
        msg = deserialize_message(max(rows)[1],
                                  message_class('std_msgs/msg/Float64MultiArray'))
        return msg.data[4]
    assert last_roll_std(offline) == pytest.approx(last_roll_std(live), rel=1e-3)
    assert last_roll_std(live) != pytest.approx(roll_before, rel=1e-3)
