"""
A real rclpy graph on loopback: the node in its own process, a peer node in the test.

Each node process gets a domain of its own (``ROS_DOMAIN_ID``) and discovery stays on
this machine (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, set in ``test/conftest.py``).
"""

import itertools
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from fc_monitor.ros.outputs import LATCHED
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

_GRAPHS = itertools.count()
#: the node of these tests runs the paper's example, by name: their numbers are its Tables 1-2
PAPER_MODEL_FILE = Path(__file__).resolve().parents[2] / 'config' / 'omae2011_barge.yaml'


def next_graph():
    """
    Return a DDS domain and a namespace for one node process and its peer.

    The domain keeps this graph apart from others on the machine; the namespace
    (unique to this test process) keeps it apart even if another run picked the
    same domain.
    """
    k = next(_GRAPHS)
    base = int(os.environ.get('ROS_DOMAIN_ID', '30'))
    return 1 + (base + 7 * k) % 100, f'/t{os.getpid()}_{k}'


class Peer:
    """The other side of the graph: publishes crane and sea, records what the node says."""

    def __init__(self, domain_id: int, namespace: str) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.namespace = namespace
        self.node = rclpy.create_node('test_peer', namespace=namespace, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.alerts, self.frequencies, self.shapes, self.diagnostics = [], [], [], []
        self.joints = self.node.create_publisher(JointState, 'crane/joint_states', 10)
        self.spectra = self.node.create_publisher(Float64MultiArray, 'wave_spectrum', 10)
        self.subscribe()

    def subscribe(self) -> None:
        """Subscribe to the node's outputs (again: a late joiner)."""
        n = self.node
        n.create_subscription(DiagnosticStatus, 'fc_monitor/resonance_alert',
                              self.alerts.append, LATCHED)
        n.create_subscription(Float64MultiArray, 'fc_monitor/natural_frequencies',
                              lambda m: self.frequencies.append(list(m.data)), LATCHED)
        n.create_subscription(Float64MultiArray, 'fc_monitor/mode_shapes',
                              self.shapes.append, LATCHED)
        n.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append,
                              QoSProfile(depth=50))

    def spin_until(self, predicate, timeout_s: float = 20.0, publish=None) -> bool:
        """Spin until ``predicate()`` holds; call ``publish()`` every 0.1 s meanwhile."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if publish is not None:
                publish()
            self.executor.spin_once(timeout_sec=0.1)
            if predicate():
                return True
        return False

    def spin_for(self, seconds: float, publish=None) -> None:
        """Spin for ``seconds``, publishing as :meth:`spin_until` does."""
        self.spin_until(lambda: False, seconds, publish)

    def joint_state(self, slew_deg: float, wire_m: float = 12.837) -> None:
        """Publish the crane at ``slew_deg`` with ``wire_m`` of wire."""
        msg = JointState(name=['slew', 'hoist', 'luff'],
                         position=[math.radians(slew_deg), wire_m, 0.3])
        self.joints.publish(msg)

    def raw_joint_state(self, names, positions) -> None:
        """Publish a joint-state message as given (for bad input)."""
        msg = JointState()
        msg.name = list(names)
        msg.position = [float(p) for p in positions]
        self.joints.publish(msg)

    def spectrum(self, spectrum=None, *, label='omega_rad_s;S_m2s_rad', dims=None,
                 data=None) -> None:
        """Publish a wave spectrum in the documented layout (or the given one)."""
        msg = Float64MultiArray()
        if spectrum is not None:
            n = len(spectrum.omega_rad_s)
            dims = [(label, 2, 2 * n), ('bin', n, n)]
            data = list(spectrum.omega_rad_s) + list(spectrum.s_m2s_rad)
        msg.layout.dim = [MultiArrayDimension(label=lb, size=sz, stride=st)
                          for lb, sz, st in dims]
        msg.data = [float(x) for x in data]
        self.spectra.publish(msg)

    def status(self, name: str):
        """Return the latest /diagnostics status called ``name``, or None."""
        for array in reversed(self.diagnostics):
            for status in array.status:
                if status.name == name:
                    return status
        return None

    def close(self) -> None:
        """Leave the graph."""
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


class NodeProcess:
    """``python -m fc_monitor.ros.node`` in its own process, on its own domain."""

    def __init__(self, domain_id: int, namespace: str, parameters: dict, tmp_path) -> None:
        args = [sys.executable, '-m', 'fc_monitor.ros.node', '--ros-args',
                '-r', f'__ns:={namespace}']
        for key, value in {'model_file': str(PAPER_MODEL_FILE), **parameters}.items():
            args += ['-p', f'{key}:={value}']
        self.log_path = tmp_path / f'node_{namespace.strip("/")}.log'
        self.log = open(self.log_path, 'w', encoding='utf-8')
        env = {**os.environ, 'ROS_DOMAIN_ID': str(domain_id), 'PYTHONUNBUFFERED': '1',
               'ROS_HOME': str(tmp_path / 'ros_home')}
        self.process = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT,
                                        env=env)

    def output(self) -> str:
        """Return what the node printed so far (also after :meth:`stop`)."""
        if not self.log.closed:
            self.log.flush()
        return self.log_path.read_text(encoding='utf-8')

    def stop(self, sig=signal.SIGINT, timeout_s: float = 15.0) -> int:
        """Stop the node with ``sig``; return its exit code."""
        if self.process.poll() is None:
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.log.close()
        if self.process.returncode != 0:          # say how it ended, for the assertion
            with open(self.log_path, 'a', encoding='utf-8') as f:
                f.write(f'\n[test] exit code {self.process.returncode} after {sig!r}\n')
        return self.process.returncode


@pytest.fixture()
def graph(tmp_path):
    """Return a function that starts the node (with parameters) and a peer on one domain."""
    started = []

    def start(**parameters):
        domain, namespace = next_graph()
        node = NodeProcess(domain, namespace, parameters, tmp_path)
        peer = Peer(domain, namespace)
        started.append((node, peer))
        assert peer.spin_until(lambda: peer.alerts, 30.0), (
            'the node did not come up:\n' + node.output())
        return node, peer

    yield start
    for node, peer in started:
        peer.close()
        node.stop()
