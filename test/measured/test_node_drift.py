"""
The live node finds a drift and says it in the alert; replay of its log says the same.

A real rclpy graph on loopback (:mod:`fc_monitor.ros.harness`), the node on simulated
time (the peer publishes /clock), fed joint states, a wave spectrum and the barge's and
the load's IMUs of a "true" crane (:mod:`fc_monitor.measured.truth`) whose wire is 13 %
longer than the hoist says (14.5 m for 12.837 m), with wind gusts on the load. Its
wire-load counter-swing modes are then 7-9 % slower than the model's (identified to
0.5-2 % in 10 min windows; seeds 4-6 of 0.3 m and 1 m seas found them all off, beyond
the 5 % tolerance), so the second window that does not overlap the first gives the drift
WARN in ``fc_monitor: model`` and its clause in the alert; the wave spectrum being fresh,
the alert's sea is the spectrum's, not the estimate. ``fc-monitor replay`` of the node's
MCAP log (read back by the mcap reader) gives the same alert sentences in the same order
from the first that says the drift.
"""

import signal

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.measured import truth as T
from fc_monitor.model.configuration import Configuration
from fc_monitor.monitor.alert_gate import words_of
import pytest

from .conftest import alert_rows, BARGE_MOUNT, clock_message, CLOCK_REMAP, imu_messages, LOAD_MOUNT

pytestmark = [pytest.mark.dds, pytest.mark.slow]

RATE_HZ = 2.0
WINDOW_S = 600.0
SEA = jonswap(0.3, 8.0)
START_S = 1000.0
TRUTH = T.Truth(wire_length_m=14.5, load_gust_force_n=2e4)
CLAUSE = "check the load and the barge's loading"


def _records(model):
    """Return the barge's and the load's Imu messages of the true crane (2 Hz)."""
    cfg = Configuration(slew_deg=180.0)
    g = model.gravity_m_s2
    duration = 2 * WINDOW_S + 120.0
    x, a = T.simulate_coordinates(model, TRUTH, cfg, SEA, 135.0, duration, RATE_HZ, 4)
    barge = T.imu_record(x, a, RATE_HZ, BARGE_MOUNT, g, 1004)
    load = T.imu_record(x, a, RATE_HZ, LOAD_MOUNT, g, 2004, body='load',
                        transform=T.load_imu_transform(model, TRUTH, cfg))
    return imu_messages(barge), imu_messages(load)


@pytest.mark.timeout(420)
def test_the_node_says_a_drift_in_the_alert_and_replay_says_the_same(processes, model):
    from fc_monitor.assessment import AlarmThresholds
    from fc_monitor.monitor.settings import MonitorSettings
    from fc_monitor.replay import replay
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu
    node, peer = processes.graph({
        'use_sim_time': 'true', 'measured_window_s': WINDOW_S,
        'measured_update_period_s': 60.0,
        'barge_imu_x_m': BARGE_MOUNT.position_m[0], 'barge_imu_y_m': BARGE_MOUNT.position_m[1],
        'barge_imu_z_m': BARGE_MOUNT.position_m[2], 'barge_imu_yaw_deg': BARGE_MOUNT.yaw_deg,
        'load_imu_yaw_deg': LOAD_MOUNT.yaw_deg, 'joint_state_max_age_s': 5.0,
        'wave_heading_deg': 135.0}, ros_args=CLOCK_REMAP)
    clock = peer.node.create_publisher(Clock, 'clock', 10)
    barge_pub = peer.node.create_publisher(Imu, 'barge/imu', 50)
    load_pub = peer.node.create_publisher(Imu, 'load/imu', 50)
    from fc_monitor.ros.outputs import LATCHED
    measured = []
    peer.node.create_subscription(DiagnosticStatus, 'fc_monitor/measured', measured.append,
                                  LATCHED)
    barge, load = _records(model)
    sim = {'i': 0}

    def advance():
        """Step simulated time by one IMU sample: /clock, joints, the sea, both IMUs."""
        i = sim['i']
        sim['i'] += 1
        t = START_S + i / RATE_HZ
        clock.publish(clock_message(t))
        peer.joint_state(180.0)
        if i % 20 == 0:
            peer.spectrum(SEA)
        barge_pub.publish(barge[i % len(barge)])
        load_pub.publish(load[i % len(load)])
        peer.executor.spin_once(timeout_sec=0.01)

    assert peer.spin_until(lambda: load_pub.get_subscription_count() > 0, 20.0)
    for _ in range(int(2 * WINDOW_S * RATE_HZ) + 8):     # two windows that do not overlap
        advance()
    assert peer.spin_until(lambda: CLAUSE in peer.alerts[-1].message, 120.0,
                           publish=advance), (node.output()[-2000:], peer.alerts[-1].message, [
                               [(kv.key, kv.value) for kv in m.values] for m in measured[-2:]])
    alert = peer.alerts[-1]
    assert 'measured wire-load counter-swing' in alert.message, alert.message
    assert 'estimated' not in alert.message           # the spectrum is fresh: its sea
    values = {kv.key: kv.value for kv in alert.values}
    assert values['sea_source'] == 'wave spectrum' and CLAUSE in values['model_check']
    assert peer.spin_until(lambda: (peer.status('fc_monitor: model') or alert).level
                           == DiagnosticStatus.WARN, 20.0, publish=advance)
    assert 'measured wire-load counter-swing' in peer.values('fc_monitor: model')['model_drift']
    for _ in range(int(20 * RATE_HZ)):
        advance()
    assert node.stop(signal.SIGTERM) == 0, node.output()
    live = sorted((processes.folder / 'ros_home' / 'fc_monitor').iterdir())[-1]
    offline = processes.folder / 'offline.mcap'
    replay(live, model, MonitorSettings(wave_heading_deg=135.0, thresholds=(
        AlarmThresholds(configuration_max_age_s=5.0))), out=offline)

    def from_drift(rows):
        said_at = [i for i, (_, m) in enumerate(rows) if CLAUSE in m]
        assert said_at, rows[-3:]
        out = []
        for _, m in rows[said_at[0]:]:
            if not out or out[-1] != m:
                out.append(m)
        return out
    live_said, offline_said = from_drift(alert_rows(live)), from_drift(alert_rows(offline))
    # the same sentences in the same order (figures as printed: both runs take the same
    # inputs and the same logged window results)
    assert [words_of(m) for m in offline_said] == [words_of(m) for m in live_said]
    assert offline_said[-1] == live_said[-1]
