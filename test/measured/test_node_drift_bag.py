"""
The shipped drift bag played to the live node: the decisions its golden file holds.

``bags/load_heavier_drift.mcap`` (a load 20 % heavier than configured, IMUs on the barge
and the load, no logged window results) is played to a real node on loopback
(:mod:`fc_monitor.ros.harness`) on simulated time, every message of the bag at its log
time (the peer publishes /clock at each IMU sample's time, then the bag's messages up to
it), with the node's default parameters, as replay reads the bag for the golden file
(which works the windows out itself: :mod:`fc_monitor.replay.windows`). The live node's
worker hands each window's result back seconds of input time after the window asked
for it; the sentences are the same: the first alert that says the drift and the last
one are the golden file's (their figures within their last printed digit), and the live
``fc_monitor: model`` WARNs with the load mass's clause.
"""

import json
import signal

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.replay.golden import texts_agree
import pytest

from .conftest import clock_message, CLOCK_REMAP, REPO

pytestmark = [pytest.mark.dds, pytest.mark.slow]

BAG = REPO / 'bags' / 'load_heavier_drift.mcap'
CLAUSE = 'measured load mass '
WINDOWS = 'fc_monitor: measured windows'      # the node's window worker's status
WINDOW_S = 1200.0            # the node's default measured_window_s
#: before each IMU sample the peer waits until the node has taken all but BEHIND of the
#: barge samples sent (as its latest diagnostics say): the node stamps each IMU sample
#: with its clock as it takes it, and its /clock subscription keeps only the latest
#: (depth 1), so samples it still holds when a later /clock comes are stamped with that
#: clock: bins merged and bins skipped (a window of 2400 bins then spans more than
#: 20 min, window_filled_s 1487 s with 3 samples let ahead, and the windows overlap
#: more than replay's: no drift said); more than 4 (2 s) behind, a gap of more than 4
#: bins restarts the window, and its IMU queue (depth 5) drops (a peer let 40 samples
#: ahead restarted it twice beside two busy processes: no window was ever full)
BEHIND = 1
#: the node's diagnostics period in this test, s: how fresh the intake it shows is
#: (default 1 s): the peer sends at most BEHIND + 1 samples per period (a node that
#: keeps up: 40 a second; 20 diagnostics a second cost the node 2 % of a core)
DIAGNOSTICS_PERIOD_S = 0.05


def _bag_messages():
    """Return the bag's (log time s, topic, message) in time order."""
    from fc_monitor.replay.player import message_class
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message
    rows = []
    with open(BAG, 'rb') as f:
        reader = make_reader(f)
        classes = {}
        for schema, channel, m in reader.iter_messages(log_time_order=True):
            if channel.topic not in classes:
                classes[channel.topic] = message_class(schema.name)
            rows.append((m.log_time * 1e-9, channel.topic,
                         deserialize_message(bytes(m.data), classes[channel.topic])))
    return rows


def _said(peer, node):
    """Return what the node said of its windows: the statuses, its worker's, its output."""
    def line(name):
        return f'{name}: ' + ' '.join(f'{k}={v}' for k, v in peer.values(name).items())
    return '\n'.join((line('fc_monitor: measured'), line(WINDOWS),
                      'node output: ' + node.output()[-3000:]))


@pytest.mark.timeout(600)
def test_the_live_node_says_the_drift_of_the_shipped_bag_as_its_golden_file(processes):
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu
    golden = json.loads(BAG.with_suffix('').with_suffix('.expected.json').read_text(
        encoding='utf-8'))
    said = [a['message'] for a in golden['alerts'] if CLAUSE in a['message']]
    assert said, golden['alerts']
    node, peer = processes.graph({'use_sim_time': 'true', 'log_enabled': False,
                                  'diagnostics_period_s': DIAGNOSTICS_PERIOD_S},
                                 ros_args=CLOCK_REMAP)
    clock = peer.node.create_publisher(Clock, 'clock', 10)
    imus = {'/barge/imu': peer.node.create_publisher(Imu, 'barge/imu', 50),
            '/load/imu': peer.node.create_publisher(Imu, 'load/imu', 50)}
    publishers = {'/crane/joint_states': peer.joints, '/wave_spectrum': peer.spectra,
                  '/wave_direction': peer.directions, **imus}
    rows = _bag_messages()
    assert {topic for _, topic, _ in rows} == set(publishers)
    assert peer.spin_until(lambda: all(p.get_subscription_count() > 0
                                       for p in imus.values()), 20.0)
    steps = sorted({t for t, topic, _ in rows if topic in imus})
    i = sent = 0

    def caught_up():
        taken = peer.values('fc_monitor: measured').get('barge_imu_taken', '0')
        return int(taken) >= sent - BEHIND

    def window_done(step):
        return lambda: float(peer.values('fc_monitor: measured').get(
            'window_end_s', 'nan')) >= step - 61.0
    for n, step in enumerate(steps):
        if not caught_up():                       # the node keeps up (see BEHIND)
            assert peer.spin_until(caught_up, 60.0), _said(peer, node)
        if step - steps[0] >= WINDOW_S + 60.0 and n % 120 == 0:
            # the node's worker has the window asked for a minute ago: its windows each
            # minute, as replay's (a loaded host would otherwise skip some)
            assert peer.spin_until(window_done(step), 120.0), (
                f'at {step - steps[0]:g} s of the bag, no window ending after '
                f'{step - steps[0] - 61.0:g} s within 120 s:\n{_said(peer, node)}')
        # one step: /clock at an IMU sample's time, then the bag's messages up to it
        clock.publish(clock_message(step))
        while i < len(rows) and rows[i][0] <= step:
            _, topic, msg = rows[i]
            publishers[topic].publish(msg)
            sent += topic == '/barge/imu'
            i += 1
        peer.executor.spin_once(timeout_sec=0.01)
    for _, topic, msg in rows[i:]:                  # the bag's last messages (no IMU)
        publishers[topic].publish(msg)

    def drift_said():
        return peer.alerts and CLAUSE in peer.alerts[-1].message
    assert peer.spin_until(drift_said, 120.0), _said(peer, node)
    alert = peer.alerts[-1]
    assert texts_agree(alert.message, said[0]), (alert.message, said[0])
    assert texts_agree(alert.message, golden['alerts'][-1]['message'])
    assert peer.spin_until(lambda: (peer.status('fc_monitor: model') or alert).level
                           == DiagnosticStatus.WARN, 20.0)
    assert CLAUSE in peer.values('fc_monitor: model')['model_drift']
    assert peer.values('fc_monitor: measured')['window_restarts'] == '0'
    # no window was taken for hung or failed, however slowly the niced worker went
    worker = peer.values(WINDOWS)
    assert (worker['restarts'], worker['failed']) == ('0', '0'), _said(peer, node)
    assert node.stop(signal.SIGTERM) == 0, node.output()
