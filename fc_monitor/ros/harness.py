"""
A node, a publisher and a receiver on loopback: the one harness of tests and benchmarks.

:class:`NodeProcess` starts the live node (``python -m fc_monitor.ros.node``, or any
command line) in a process of its own, on a DDS domain of its own with discovery on
this machine only; :class:`Peer` is the other side in this process: it publishes
crane joint states and wave spectra and records what the node says. The ROS tests
(``test/ros``, ``test/reliability``, ``test/log``) and the node, soak and faults
benchmarks all use these, so there is one way to bring up a graph.
"""

import itertools
import math
import os
from pathlib import Path
import resource
import signal
import subprocess
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

_GRAPHS = itertools.count()


def loopback_env(domain_id: int, **extra: str) -> Dict[str, str]:
    """Return this process's environment for a child on ``domain_id``, DDS on loopback."""
    return {**os.environ, 'ROS_DOMAIN_ID': str(domain_id), 'PYTHONUNBUFFERED': '1',
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', **extra}


def loopback_only() -> None:
    """Keep DDS discovery of this process (and the ones it starts) on this machine."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_STATIC_PEERS', None)


#: the DDS domains the graphs use: 1 to this
DOMAINS = 100
#: the environment variable that gives a process a share of them: ``ROS_DOMAIN_ID`` and
#: the next (this many - 1) domains (a test worker of ``pytest -n``; test/conftest.py)
DOMAIN_SPAN_ENV = 'FC_MONITOR_DOMAIN_SPAN'


def worker_domains(worker: str, workers: int) -> Tuple[int, int]:
    """
    Return the first DDS domain and the span of a ``pytest -n`` worker's share of them.

    ``worker``: its name (``gw0``, ``gw1``, ...); ``workers``: how many there are. The
    shares of the workers do not overlap, and all lie within 1 to :data:`DOMAINS`.
    """
    span = DOMAINS // max(workers, 1)
    return 1 + int(worker[2:]) * span, span


def next_graph(base: Optional[int] = None):
    """
    Return a DDS domain and a namespace for one node process and its peer.

    The domain (from ``ROS_DOMAIN_ID``, stepped for each graph) keeps this graph
    apart from others on the machine; the namespace (unique to this process) keeps
    it apart even if another run picked the same domain. With :data:`DOMAIN_SPAN_ENV`
    set, the graphs step through the domains after ``ROS_DOMAIN_ID`` within that span
    only (a test worker's share: no other worker's graph is ever on them).
    """
    k = next(_GRAPHS)
    if base is None:
        base = int(os.environ.get('ROS_DOMAIN_ID', '30'))
    span = int(os.environ.get(DOMAIN_SPAN_ENV, '0') or 0)
    if span > 1:
        return base + 1 + k % (span - 1), f'/t{os.getpid()}_{k}'
    return 1 + (base + 7 * k) % DOMAINS, f'/t{os.getpid()}_{k}'


def node_command(parameters: Mapping[str, Any] = {}, namespace: Optional[str] = None,
                 ros_args: Sequence[str] = ()) -> List[str]:
    """Return the command line of the live node with ``-p`` parameters and a namespace."""
    args = [sys.executable, '-m', 'fc_monitor.ros.node', '--ros-args']
    if namespace:
        args += ['-r', f'__ns:={namespace}']
    for key, value in parameters.items():
        args += ['-p', f'{key}:={value}']
    return args + list(ros_args)


def _file_size_limit(limit: int) -> Callable[[], None]:
    def preexec() -> None:
        # a write past the limit fails with EFBIG instead of killing with SIGXFSZ
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (int(limit), int(limit)))
    return preexec


class NodeProcess:
    """
    A node in its own process, on its own domain; its output kept in a file.

    Parameters
    ----------
    domain_id : int
        Its DDS domain.
    namespace : str or None
        Its ROS namespace.
    parameters : mapping
        ``-p name:=value`` parameters.
    folder : Path
        Where its output (``node_<ns>.log``) and ``ROS_HOME`` go.
    command : sequence of str, optional
        Another command line instead of the node's (``fc-monitor run ...``).
    file_size_limit : int, optional
        ``RLIMIT_FSIZE`` of the process, bytes: writes past it fail with EFBIG.
    env : mapping, optional
        More environment variables.

    """

    def __init__(self, domain_id: int, namespace: Optional[str],
                 parameters: Mapping[str, Any], folder: Path, *,
                 command: Optional[Sequence[str]] = None,
                 file_size_limit: Optional[int] = None,
                 env: Optional[Mapping[str, str]] = None,
                 ros_args: Sequence[str] = ()) -> None:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        self.command = list(command) if command is not None else node_command(
            parameters, namespace, ros_args)
        tag = (namespace or 'node').strip('/') or 'node'
        self.log_path = folder / f'node_{tag}.log'
        self.log = open(self.log_path, 'w', encoding='utf-8')
        self.env = loopback_env(domain_id, ROS_HOME=str(folder / 'ros_home'), **(env or {}))
        self.process = subprocess.Popen(
            self.command, stdout=self.log, stderr=subprocess.STDOUT, env=self.env,
            preexec_fn=None if file_size_limit is None else _file_size_limit(file_size_limit))

    @property
    def pid(self) -> int:
        """Return the process id."""
        return self.process.pid

    def output(self) -> str:
        """Return what the node printed so far (also after :meth:`stop`)."""
        if not self.log.closed:
            self.log.flush()
        return self.log_path.read_text(encoding='utf-8', errors='replace')

    def stop(self, sig: int = signal.SIGINT, timeout_s: float = 15.0) -> int:
        """Stop the node with ``sig``; return its exit code."""
        if self.process.poll() is None:
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if not self.log.closed:
            self.log.close()
            if self.process.returncode != 0:      # say how it ended, for the assertion
                with open(self.log_path, 'a', encoding='utf-8') as f:
                    f.write(f'\n[harness] exit code {self.process.returncode} after {sig!r}\n')
        return self.process.returncode

    def kill(self) -> None:
        """``kill -9`` the node and wait for it."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGKILL)
            self.process.wait(10)
        if not self.log.closed:
            self.log.close()


class Peer:
    """
    The other side of the graph: publishes crane and sea, records what the node says.

    Parameters
    ----------
    domain_id : int
        The node's DDS domain.
    namespace : str
        The node's namespace ('' or '/': none).
    name : str
        This peer's node name.
    subscribe : bool
        Record the node's outputs (a benchmark's publisher does not).

    """

    def __init__(self, domain_id: int, namespace: str = '', name: str = 'test_peer',
                 subscribe: bool = True) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray
        loopback_only()
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.namespace = namespace.rstrip('/')
        self.node = rclpy.create_node(name, namespace=namespace or '/', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.alerts: List[Any] = []
        self.frequencies: List[list] = []
        self.shapes: List[Any] = []
        self.diagnostics: List[Any] = []
        self.responses: List[Any] = []
        self.joints = self.node.create_publisher(JointState, 'crane/joint_states', 10)
        self.spectra = self.node.create_publisher(Float64MultiArray, 'wave_spectrum', 10)
        from std_msgs.msg import Float64
        self.directions = self.node.create_publisher(Float64, 'wave_direction', 10)
        if subscribe:
            self.subscribe()

    def subscribe(self) -> None:
        """Subscribe to the node's outputs (again: a late joiner)."""
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
        from fc_monitor.ros.outputs import LATCHED
        from rclpy.qos import QoSProfile
        from std_msgs.msg import Float64MultiArray
        n = self.node
        n.create_subscription(DiagnosticStatus, 'fc_monitor/resonance_alert',
                              self.alerts.append, LATCHED)
        n.create_subscription(Float64MultiArray, 'fc_monitor/natural_frequencies',
                              lambda m: self.frequencies.append(list(m.data)), LATCHED)
        n.create_subscription(Float64MultiArray, 'fc_monitor/mode_shapes',
                              self.shapes.append, LATCHED)
        n.create_subscription(Float64MultiArray, 'fc_monitor/response',
                              self.responses.append, LATCHED)
        n.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append,
                              QoSProfile(depth=50))

    def wait_for_node(self, timeout_s: float = 20.0) -> bool:
        """Wait until the node subscribes to both inputs."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if self.joints.get_subscription_count() and self.spectra.get_subscription_count():
                return True
            time.sleep(0.05)
        return False

    def spin_until(self, predicate: Callable[[], bool], timeout_s: float = 20.0,
                   publish: Optional[Callable[[], Any]] = None) -> bool:
        """Spin until ``predicate()`` holds; call ``publish()`` every 0.1 s meanwhile."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if publish is not None:
                publish()
            self.executor.spin_once(timeout_sec=0.1)
            if predicate():
                return True
        return False

    def spin_for(self, seconds: float, publish: Optional[Callable[[], Any]] = None) -> None:
        """Spin for ``seconds``, publishing as :meth:`spin_until` does."""
        self.spin_until(lambda: False, seconds, publish)

    def joint_state(self, slew_deg: float, wire_m: Optional[float] = 12.837, *,
                    stamp_ns: Optional[int] = None, luff: bool = True) -> None:
        """Publish the crane at ``slew_deg`` with ``wire_m`` of wire (None: no hoist)."""
        from sensor_msgs.msg import JointState
        names, positions = ['slew'], [math.radians(slew_deg)]
        if wire_m is not None:
            names.append('hoist')
            positions.append(float(wire_m))
        if luff:
            names.append('luff')
            positions.append(0.3)
        msg = JointState(name=names, position=positions, velocity=[0.0] * len(names),
                         effort=[0.0] * len(names))
        if stamp_ns is not None:
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(stamp_ns), 10**9)
        self.joints.publish(msg)

    def wave_direction(self, heading_deg: float) -> None:
        """Publish a wave direction, deg (waves from, relative to the bow, counter-clockwise)."""
        from std_msgs.msg import Float64
        self.directions.publish(Float64(data=float(heading_deg)))

    def raw_joint_state(self, names: Sequence[str], positions: Sequence[float]) -> None:
        """Publish a joint-state message as given (for bad input)."""
        from sensor_msgs.msg import JointState
        msg = JointState()
        msg.name = list(names)
        msg.position = [float(p) for p in positions]
        self.joints.publish(msg)

    def spectrum(self, spectrum: Any = None, *, label: str = 'omega_rad_s;S_m2s_rad',
                 dims: Optional[Sequence[tuple]] = None,
                 data: Optional[Sequence[float]] = None) -> None:
        """Publish a wave spectrum in the documented layout (or the given one)."""
        from std_msgs.msg import Float64MultiArray, MultiArrayDimension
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

    def values(self, name: str) -> Dict[str, str]:
        """Return the key-values of the latest status ``name`` ({} before one came)."""
        s = self.status(name)
        return {} if s is None else {kv.key: kv.value for kv in s.values}

    def close(self) -> None:
        """Leave the graph."""
        import rclpy
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def start_graph(folder: Path, parameters: Mapping[str, Any] = {}, *,
                timeout_s: float = 30.0, **node_options: Any):
    """
    Start a node process and its peer on a new graph; wait for the node's first alert.

    Returns
    -------
    (NodeProcess, Peer)

    Raises
    ------
    RuntimeError
        The node did not come up (its output is in the message).

    """
    domain, namespace = next_graph()
    node = NodeProcess(domain, namespace, parameters, folder, **node_options)
    peer = Peer(domain, namespace)
    if not peer.spin_until(lambda: peer.alerts, timeout_s):
        out = node.output()
        peer.close()
        node.stop()
        raise RuntimeError('the node did not come up:\n' + out)
    return node, peer
