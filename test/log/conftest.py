"""Helpers for the decision-log tests: messages of every logged type and readers of the log."""

import os
from pathlib import Path
import subprocess
import sys
from types import SimpleNamespace

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout

REPO = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent

#: the live node's QoS for latched outputs and the sensor-data QoS of an input
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
SENSOR = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT,
                    durability=DurabilityPolicy.VOLATILE)

#: topic -> (type, QoS) of the log written by the tests
TOPICS = {
    '/crane/joint_states': ('sensor_msgs/msg/JointState', SENSOR),
    '/fc_monitor/natural_frequencies': ('std_msgs/msg/Float64MultiArray', LATCHED),
    '/fc_monitor/resonance_alert': ('diagnostic_msgs/msg/DiagnosticStatus', LATCHED),
    '/diagnostics': ('diagnostic_msgs/msg/DiagnosticArray', QoSProfile(depth=1)),
}


def joint_state(i):
    """
    Return the i-th JointState of a slewing crane (slew rad, hoist m).

    velocity and effort are filled: Fast-CDR (rclpy's serializer here) pads an empty
    float64 sequence at the end of a message with up to 7 bytes, and rosbags 0.11.9
    refuses more than 3 trailing bytes ('CDR message size mismatch').
    """
    msg = JointState(name=['slew', 'hoist'], position=[0.01 * i, 20.0 + 0.001 * i],
                     velocity=[0.01, 0.0], effort=[0.0, 0.0])
    msg.header.stamp.sec, msg.header.frame_id = 1000 + i, 'crane'
    return msg


def frequencies(i):
    """Return the i-th natural-frequency message (rad/s)."""
    return Float64MultiArray(
        layout=MultiArrayLayout(dim=[MultiArrayDimension(label='mode', size=3, stride=3)]),
        data=[0.3 + 1e-3 * i, 0.72, 1.5])


def alert(i):
    """Return the i-th operator alert."""
    return DiagnosticStatus(level=DiagnosticStatus.WARN, name='fc_monitor: resonance',
                            message=f'mode 2 at {8.0 + 0.01 * i:.2f} s near the wave peak',
                            hardware_id='omae2011_barge',
                            values=[KeyValue(key='mode', value='2')])


def diagnostics(i):
    """Return the i-th /diagnostics array."""
    msg = DiagnosticArray(status=[alert(i), DiagnosticStatus(level=DiagnosticStatus.OK,
                                                             name='fc_monitor: inputs')])
    msg.header.stamp.sec = 1000 + i
    return msg


MAKERS = {
    '/crane/joint_states': joint_state,
    '/fc_monitor/natural_frequencies': frequencies,
    '/fc_monitor/resonance_alert': alert,
    '/diagnostics': diagnostics,
}


def add_topics(log):
    """Declare the test topics on a DecisionLog."""
    for topic, (type_name, qos) in TOPICS.items():
        log.add_topic(topic, type_name, qos)


def read_mcap_ros2(path):
    """Return [(topic, schema name, log time, publish time, decoded message)] via mcap_ros2."""
    with open(path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [(c.topic, s.name, m.log_time, m.publish_time, d)
                for s, c, m, d in reader.iter_decoded_messages(log_time_order=False)]


def child_env(domain_id):
    """Return the environment of a child process: DDS on loopback, its own domain."""
    return {**os.environ, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
            'ROS_DOMAIN_ID': str(domain_id)}


@pytest.fixture()
def fc_monitor_cli():
    """Call ``fc-monitor ARGS...`` in a child process; return the completed process."""
    def run(*args, timeout=120):
        exe = BIN / 'fc-monitor'
        cmd = [str(exe)] if exe.exists() else [sys.executable, '-m', 'fc_monitor.cli.main']
        return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True,
                              timeout=timeout, env={**child_env(64), 'PYTHONWARNINGS': 'error'})
    return run


@pytest.fixture(scope='session')
def logdata():
    """Return the helpers above (messages, topics, readers) as one namespace."""
    return SimpleNamespace(
        REPO=REPO, TOPICS=TOPICS, MAKERS=MAKERS, LATCHED=LATCHED, SENSOR=SENSOR,
        add_topics=add_topics, read_mcap_ros2=read_mcap_ros2, child_env=child_env)
