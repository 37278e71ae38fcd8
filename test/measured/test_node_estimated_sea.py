"""
The live node with a barge IMU and no wave sensor: the sea from the barge's motion decides.

A real rclpy graph on loopback (:mod:`fc_monitor.ros.harness`), the node on simulated
time (the peer publishes /clock: a window of 5 min of input time fills in some 10 s),
fed joint states and the barge IMU of a "true" crane (:mod:`fc_monitor.measured.truth`),
never a wave spectrum. Checked: the alert waits for a sea until the first window, then
decides on the sea estimated from the barge's motion and says so (with the measured roll
damping it uses, ``roll_damping_source: measured``), ``fc_monitor: inputs`` says which
sea is used; and ``fc-monitor replay`` of the node's MCAP log (read back by the mcap
reader) applies the logged window results at their log times and says the same: the
same alert sentences in the same order once the first window has come.
"""

import signal

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.measured import truth as T
from fc_monitor.model.configuration import Configuration
from fc_monitor.monitor.alert_gate import words_of
import pytest

from .conftest import alert_rows, BARGE_MOUNT, clock_message, CLOCK_REMAP, imu_messages

pytestmark = [pytest.mark.dds, pytest.mark.slow]

RATE_HZ = 2.0
WINDOW_S = 300.0
SEA = jonswap(0.3, 8.0)
START_S = 1000.0
CLAUSE_SEA = 'sea estimated from barge motion (Hs '


def _imu_messages(model):
    x, a = T.simulate_coordinates(model, T.Truth(), Configuration(slew_deg=180.0), SEA, 135.0,
                                  WINDOW_S + 60.0, RATE_HZ, 4)
    return imu_messages(T.imu_record(x, a, RATE_HZ, BARGE_MOUNT, model.gravity_m_s2, 5))


@pytest.mark.timeout(300)
def test_the_estimated_sea_decides_without_a_wave_sensor_and_replay_says_the_same(
        processes, model):
    from fc_monitor.monitor.settings import MonitorSettings
    from fc_monitor.assessment import AlarmThresholds
    from fc_monitor.replay import replay
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu
    node, peer = processes.graph({
        'use_sim_time': 'true', 'measured_window_s': WINDOW_S,
        'measured_update_period_s': 20.0,
        'barge_imu_x_m': BARGE_MOUNT.position_m[0], 'barge_imu_y_m': BARGE_MOUNT.position_m[1],
        'barge_imu_z_m': BARGE_MOUNT.position_m[2], 'barge_imu_yaw_deg': BARGE_MOUNT.yaw_deg,
        'joint_state_max_age_s': 5.0, 'roll_damping_source': 'measured',
        'roll_damping_max_std': 0.5, 'wave_heading_deg': 135.0}, ros_args=CLOCK_REMAP)
    clock = peer.node.create_publisher(Clock, 'clock', 10)
    imu = peer.node.create_publisher(Imu, 'barge/imu', 50)
    messages = _imu_messages(model)
    sim = {'i': 0}

    def advance():
        """Step simulated time by one IMU sample: /clock, the joints, the IMU; no sea."""
        i = sim['i']
        sim['i'] += 1
        t = START_S + i / RATE_HZ
        clock.publish(clock_message(t))
        peer.joint_state(180.0)
        imu.publish(messages[i % len(messages)])
        peer.executor.spin_once(timeout_sec=0.01)

    assert peer.spin_until(lambda: imu.get_subscription_count() > 0, 20.0)
    for _ in range(8):
        advance()
    assert peer.spin_until(lambda: peer.alerts, 20.0, publish=advance), node.output()
    assert peer.alerts[-1].level == DiagnosticStatus.STALE      # no sea: waiting for one
    assert 'a wave spectrum' in peer.alerts[-1].message
    for _ in range(int(WINDOW_S * RATE_HZ)):     # one window
        advance()

    def said():
        a = peer.alerts[-1]
        return CLAUSE_SEA in a.message and 'measured from the barge' in a.message
    assert peer.spin_until(said, 120.0, publish=advance), (node.output(),
                                                           peer.alerts[-1].message)
    alert = peer.alerts[-1]
    assert alert.level != DiagnosticStatus.STALE, alert.message
    values = {kv.key: kv.value for kv in alert.values}
    assert values['sea_source'] == 'sea estimated from barge motion', values
    assert 'roll damping ratio' in values['model_check'], values
    assert peer.spin_until(lambda: peer.values('fc_monitor: inputs').get(
        'sea_source', '').startswith('sea estimated from barge motion'), 20.0,
        publish=advance)
    for _ in range(int(45 * RATE_HZ)):          # two windows more (every 20 s)
        advance()
    assert node.stop(signal.SIGTERM) == 0, node.output()
    live = sorted((processes.folder / 'ros_home' / 'fc_monitor').iterdir())[-1]
    offline = processes.folder / 'offline.mcap'
    summary = replay(live, model, MonitorSettings(wave_heading_deg=135.0, thresholds=(
        AlarmThresholds(configuration_max_age_s=5.0))), out=offline)
    skipped = {s.topic: s.reason for s in summary.topics_skipped}
    imu_topic = [t for t in skipped if t.endswith('/barge/imu')]
    assert imu_topic and 'logged results' in skipped[imu_topic[0]], skipped
    # the same sentences, in the same order, from the first that says the estimated sea
    # (their figures compared to the last digit each prints: the drag linearization
    # converges to 1e-3 and both runs take the same inputs, so they print alike)
    live_alerts, offline_alerts = alert_rows(live), alert_rows(offline)

    def from_estimate(rows):
        said_at = [i for i, (_, m) in enumerate(rows) if CLAUSE_SEA in m]
        assert said_at, rows[-3:]
        out = []
        for _, m in rows[said_at[0]:]:
            if not out or out[-1] != m:
                out.append(m)
        return out
    live_said, offline_said = from_estimate(live_alerts), from_estimate(offline_alerts)
    assert [words_of(m) for m in offline_said] == [words_of(m) for m in live_said]
    assert offline_said[-1] == live_said[-1]
    assert 'measured from the barge' in offline_said[-1]
