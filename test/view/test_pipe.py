"""What crosses to the view process: the fields the view reads, and the same records there."""

import math
import pickle

from fc_monitor.assessment import jonswap, Level
from fc_monitor.model import Configuration, load_model, solve
from fc_monitor.monitor.core import Status
from fc_monitor.response import predict
from fc_monitor.ros import messages
from fc_monitor.view import records
from fc_monitor.view.channels import KEYS
from fc_monitor.view.pipe import from_wire, to_wire
from fc_monitor.view.state import ViewState
import pytest
from sensor_msgs.msg import JointState

SWELL = jonswap(1.0, 26.0, 3.3)


@pytest.fixture(scope='module')
def node_messages():
    """One message of every key the view reads, as the node publishes or receives it."""
    model = load_model()
    configuration = Configuration(30.0, 25.0)
    alert = messages.status_message(Status(
        Level.ERROR, 'fc_monitor: resonance', 'Predicted hook swing (x) 2.26 m; wire 6-26 m '
        'brings it within limits; allowable Hs 0.43 m.', 'hw',
        (('heading_deg', '0'), ('max_utilisation', '2.26'), ('allowable_hs_m', 'inf'))))
    return model, {
        'resonance_alert': alert,
        'natural_frequencies': messages.frequencies_message(solve(model, configuration)),
        'response': messages.response_message(predict(model, configuration, SWELL, 0.0)),
        'joint_states': JointState(name=['slew', 'hoist'],
                                   position=[math.radians(30.0), 25.0]),
        'wave_spectrum': messages.spectrum_message(SWELL.omega_rad_s, SWELL.s_m2s_rad),
    }


def test_every_message_the_view_reads_crosses_without_ros_types(node_messages):
    _, by_key = node_messages
    assert set(by_key) == KEYS
    for key, msg in by_key.items():
        data = pickle.dumps(to_wire(key, msg))
        # plain data: unpickled with nothing of ROS (no module of a message type named)
        assert b'msg' not in data and b'rclpy' not in data and b'rosidl' not in data, key


def test_the_view_process_makes_the_same_records_of_what_crossed(node_messages):
    _, by_key = node_messages
    there = {key: from_wire(key, pickle.loads(pickle.dumps(to_wire(key, msg))))
             for key, msg in by_key.items()}
    alert = by_key['resonance_alert']
    assert records.sea_record(by_key['wave_spectrum']) is not None     # a sea, not None
    assert records.utilisation_record(by_key['response'], 0.7, 1.0) is not None
    assert records.alert_records(there['resonance_alert']) == records.alert_records(alert)
    assert records.periods_record(there['natural_frequencies']) == records.periods_record(
        by_key['natural_frequencies'])
    assert records.utilisation_record(there['response'], 0.7, 1.0) == \
        records.utilisation_record(by_key['response'], 0.7, 1.0)
    assert records.sea_record(there['wave_spectrum']) == records.sea_record(
        by_key['wave_spectrum'])
    assert records.crane_reading(there['joint_states'], 'slew', 'hoist') == \
        records.crane_reading(by_key['joint_states'], 'slew', 'hoist')


def test_a_view_state_fed_across_sends_the_frames_it_is_sent_here(node_messages):
    model, by_key = node_messages
    here, there = ViewState(model), ViewState(model)
    order = ('joint_states', 'natural_frequencies', 'response', 'resonance_alert',
             'wave_spectrum')
    for k, key in enumerate(order):
        msg = by_key[key]
        crossed = from_wire(key, pickle.loads(pickle.dumps(to_wire(key, msg))))
        assert here.offer(key, msg, k * 10**8) == there.offer(key, crossed, k * 10**8), key
    assert here.latest() == there.latest()
    (scene,) = [f for f in here.latest() if f.channel == 'scene']
    assert here.scene_of(scene.record) == there.scene_of(scene.record)


def test_a_key_the_view_does_not_read_is_refused():
    with pytest.raises(ValueError, match="no message 'wave_partitions'"):
        to_wire('wave_partitions', None)
    with pytest.raises(ValueError, match="no message 'imu'"):
        from_wire('imu', None)
