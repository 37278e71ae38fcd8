"""
End-to-end benchmark of the live node, against a bare echo node in the same topology.

Three processes on loopback DDS: this one publishes ``crane/joint_states``, the node
under test (``fc_monitor`` or a bare echo node) turns each into an output, and a
receiver process records when each output arrives. Every joint state moves the slew
beyond the deadband, so each one is a full recompute (the node's ``decision_period_s`` is
set below the joint states' spacing: a decision per message, its cost measured). Latency
is receipt time minus publish time on this machine's clock, matched message by message
(an output is recognised by its values, so a dropped message does not shift the others).
"""

import math
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, Optional, Sequence

from fc_monitor.errors import FcMonitorError
from fc_monitor.ros.harness import loopback_env, node_command, NodeProcess, Peer
import numpy as np

#: the node's decision_period_s here, s: below the joint states' spacing (20 ms at 50 Hz)
DECISION_PERIOD_S = 0.01
#: the benchmark cycles the slew through 0 to 170 deg, where every angle gives other
#: natural frequencies (by which an output is matched to the joint state behind it)
SLEW_RANGE_DEG = 170.0

ECHO = """
import sys, rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from fc_monitor.ros.outputs import INPUTS, LATCHED
rclpy.init()
n = Node('fc_monitor')
pub = n.create_publisher(Float64MultiArray, '~/natural_frequencies', LATCHED)
def echo(msg):
    pub.publish(Float64MultiArray(data=[msg.position[0]]))
n.create_subscription(JointState, INPUTS['joint_states'].name, echo, INPUTS['joint_states'].qos)
try:
    rclpy.spin(n)
except BaseException:
    pass
"""

RECEIVER = """
import sys, time, rclpy
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray
from fc_monitor.benchmarks.node import say_when_heard, spin_until_sent
from fc_monitor.ros.outputs import LATCHED
rclpy.init()
n = Node('bench_receiver')
out = []
sub = n.create_subscription(Float64MultiArray, '/fc_monitor/natural_frequencies',
                            lambda m: out.append((time.time(), m.data[0])), LATCHED)
say_when_heard(n, sub)
spin_until_sent(n, lambda: out[-1][0] if out else 0.0, float(sys.argv[1]))
sys.stdout.write('\\n'.join(f'{t!r} {v!r}' for t, v in out))
"""
#: before the measured joint states, this long of others, s (their slews are not measured)
WARM_UP_S = 1.0
WARM_UP_SLEWS_DEG = tuple(range(171, 180))
#: the node with its operator's view on (view_port) and a client on it: one that reads
#: everything, one that stops reading once subscribed
VIEW_KINDS = ('node_view', 'node_view_stalled')
#: the view's cost at p99 the issue asks for at most, ms
VIEW_GOAL_MS = 0.5
#: a receiver told that everything was sent (its standard input closed) listens on until
#: no output came for this long, s: a node still working off a backlog is heard to the end
QUIET_S = 2.0


#: the line a receiver prints once its subscription has matched the node's publisher
READY = 'ready'
#: how long a receiver may take to hear the node under test, s
HEAR_LIMIT_S = 30.0


def say_when_heard(node, subscription, limit_s: float = HEAR_LIMIT_S) -> None:
    """
    Spin a receiver until ``subscription`` has matched a publisher, then print :data:`READY`.

    The benchmark waits for that line (:func:`wait_until_heard`) instead of a fixed time
    for discovery, which a loaded machine may need more of (none of the node's outputs
    were then heard at all).
    """
    import rclpy
    end = time.time() + limit_s
    while subscription.get_publisher_count() < 1 and time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    sys.stdout.write(READY + '\n')
    sys.stdout.flush()


def wait_until_heard(receiver: subprocess.Popen, limit_s: float = HEAR_LIMIT_S + 5.0) -> None:
    """Wait for a receiver's :data:`READY` line (its standard output, text mode)."""
    import select
    end = time.time() + limit_s
    while time.time() < end:
        if select.select([receiver.stdout], [], [], 0.1)[0]:
            line = receiver.stdout.readline()
            if line.strip() == READY:
                return
            if not line:
                raise RuntimeError('the receiver ended before it heard the node')
    raise RuntimeError(f'the receiver did not hear the node within {limit_s:g} s')


def spin_until_sent(node, last_output, limit_s: float, quiet_s: float = QUIET_S) -> None:
    """
    Spin a benchmark's receiver until everything sent has been answered (or ``limit_s``).

    The benchmark closes the receiver's standard input when it has sent its last message
    and waited a second; from then on the receiver stops as soon as no output came for
    ``quiet_s`` (``last_output()``: the time of the last one, 0 without one), instead of
    listening for a fixed time that must allow for the slowest start of the node.
    """
    import rclpy
    import select
    end = time.time() + limit_s
    sent = False
    while time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
        sent = sent or bool(select.select([sys.stdin], [], [], 0.0)[0])
        if sent and time.time() - last_output() >= quiet_s:
            break


def _proc_stats(pid: int):
    """Return (cpu seconds, resident MiB) of a process, from /proc."""
    with open(f'/proc/{pid}/stat', encoding='ascii') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    cpu_s = (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')
    rss_mib = 0.0
    with open(f'/proc/{pid}/status', encoding='ascii') as f:
        for line in f:
            if line.startswith('VmRSS:'):
                rss_mib = int(line.split()[1]) / 1024.0
    return cpu_s, rss_mib


def _view_process(pid: int) -> Optional[int]:
    """Return the pid of the node ``pid``'s view process (a child of it), or None."""
    for children in Path(f'/proc/{pid}/task').glob('*/children'):
        for child in children.read_text(encoding='ascii').split():
            try:
                cmdline = Path(f'/proc/{child}/cmdline').read_bytes()
            except OSError:
                continue
            if b'fc_monitor.view.process' in cmdline:
                return int(child)
    return None


def _keys(kind: str, slews_deg: np.ndarray) -> Dict[float, int]:
    """Map an output's first value to the index of the slew that caused it."""
    if kind == 'echo':
        return {math.radians(s): i for i, s in enumerate(slews_deg)}
    from fc_monitor.model import geometry, load_model, solve_batch
    model = load_model()
    batch = solve_batch(model, geometry(model, np.degrees(np.radians(slews_deg))))
    return {w: i for i, w in enumerate(batch.omega_rad_s[:, 0].tolist())}


def run_one(kind: str, rate_hz: float, duration_s: float, domain_id: int,
            step_deg: float = 1.0, command: Optional[Sequence[str]] = None) -> dict:
    """
    Time ``kind`` ('node' or 'echo') at ``rate_hz`` for ``duration_s``.

    Each joint state turns the slew by ``step_deg``: 1 deg is a recompute per
    message (beyond the 0.5 deg deadband); 0.1 deg one recompute in six. ``command``:
    another command line for the process under test (the node's ``--ros-args`` are
    appended to it for a node kind; :mod:`fc_monitor.benchmarks.node_trace`).
    """
    slews_deg = np.arange(0.0, SLEW_RANGE_DEG, step_deg)
    from sensor_msgs.msg import JointState

    client = None
    with tempfile.TemporaryDirectory() as tmp:
        if kind in ('node', 'node_no_fsync') or kind in VIEW_KINDS:
            # every joint state a decision of its own: at the rate benchmarked (50 Hz) the
            # default decision period (0.1 s) would hold four in five for up to 0.1 s by
            # design (decisions on the newest state); this measures the cost of one
            params = {'log_dir': tmp, 'log_sync_period_s': 0.0 if kind == 'node_no_fsync'
                      else 1.0, 'decision_period_s': DECISION_PERIOD_S}
            if kind in VIEW_KINDS:
                from fc_monitor.view.client import free_port
                port = free_port()
                params['view_port'] = port
            ros_args = ['--log-level', 'warn']
            server = NodeProcess(domain_id, None, params, Path(tmp) / 'out', ros_args=ros_args,
                                 command=None if command is None else list(command)
                                 + node_command(params, None, ros_args)[3:])
        else:
            server = NodeProcess(domain_id, None, {}, Path(tmp) / 'out',
                                 command=list(command or [sys.executable, '-c', ECHO]))
        receiver = subprocess.Popen([sys.executable, '-c', RECEIVER, str(duration_s + 8.0)],
                                    env=loopback_env(domain_id), stdin=subprocess.PIPE,
                                    stdout=subprocess.PIPE, text=True)
        peer = Peer(domain_id, '', name='bench_crane', subscribe=False)
        try:
            pub = peer.joints
            deadline = time.time() + 20.0
            while pub.get_subscription_count() < 1:
                if time.time() > deadline:
                    raise RuntimeError(f'the {kind} process did not subscribe:\n'
                                       + server.output())
                time.sleep(0.05)
            if kind in VIEW_KINDS:            # the operator's view, with a client on it
                from fc_monitor.view.client import ViewClient, wait_until_listening
                if not wait_until_listening('127.0.0.1', port):
                    raise RuntimeError("the node's view did not listen:\n" + server.output())
                client = ViewClient(f'ws://127.0.0.1:{port}', summary=True,
                                    stall=kind == 'node_view_stalled')
                if not client.wait_for(lambda: client.of('subscribed'), 20.0):
                    raise RuntimeError(f'the view client did not subscribe: {client.events}')
            wait_until_heard(receiver)        # the receiver has discovered the server too
            # a warm-up, not measured: the first recomputes (and the view's first frames to
            # its client) carry one-time costs; slews outside the measured ones
            for k in range(int(WARM_UP_S * rate_hz)):
                pub.publish(JointState(name=['slew'], position=[
                    math.radians(WARM_UP_SLEWS_DEG[k % len(WARM_UP_SLEWS_DEG)])]))
                time.sleep(1.0 / rate_hz)
            time.sleep(0.5)
            cpu0, _ = _proc_stats(server.pid)
            view_pid = _view_process(server.pid) if kind in VIEW_KINDS else None
            view0 = _proc_stats(view_pid)[0] if view_pid is not None else 0.0
            sent: List[tuple] = []
            start = time.time()
            n = int(duration_s * rate_hz)
            for k in range(n):
                wait = start + k / rate_hz - time.time()
                if wait > 0:
                    time.sleep(wait)
                i = k % len(slews_deg)
                t = time.time()
                pub.publish(JointState(name=['slew'], position=[math.radians(slews_deg[i])]))
                sent.append((t, i))
            elapsed = time.time() - start
            time.sleep(1.0)
            cpu1, rss = _proc_stats(server.pid)
            view1 = _proc_stats(view_pid)[0] if view_pid is not None else 0.0
        finally:
            peer.close()
            counts = {}
            if client is not None:
                said = client.of('counts')
                counts = said[-1]['counts'] if said else {}
                client.close()
        out, _ = receiver.communicate(timeout=duration_s + 30.0)
        server.stop(timeout_s=20.0)
    keys = _keys(kind, slews_deg)
    received = [(float(t), keys.get(float(v))) for t, v in
                (line.split() for line in out.splitlines() if line.strip() not in ('', READY))]
    received = [(t, i) for t, i in received if i is not None]     # not the warm-up's
    latencies = []
    pairs = []                        # (sent, received, slew index) of each matched output
    pending = list(sent)
    j = 0
    for t_recv, i in received:
        while j < len(pending) and pending[j][1] != i:
            j += 1
        if j < len(pending):
            latencies.append(t_recv - pending[j][0])
            pairs.append((pending[j][0], t_recv, i))
            j += 1
    lat = np.array(latencies) if latencies else np.array([float('nan')])
    half = len(lat) // 2
    return {
        'kind': kind, 'domain_id': domain_id, 'rate_hz': rate_hz, 'step_deg': step_deg,
        'sent': len(sent),
        'outputs': len(received), 'matched': len(latencies),
        'p50_ms': float(np.percentile(lat, 50) * 1e3),
        'p99_ms': float(np.percentile(lat, 99) * 1e3),
        'p99_first_half_ms': float(np.percentile(lat[:max(half, 1)], 99) * 1e3),
        'p99_second_half_ms': float(np.percentile(lat[half:], 99) * 1e3),
        'cpu_share': (cpu1 - cpu0) / max(elapsed, 1e-9),
        'rss_mib': rss,
        # the view process's CPU (it serves the view beside the node), 0 without one
        'view_cpu_share': (view1 - view0) / max(elapsed, 1e-9),
        'view_messages_received': counts,
        'latencies_s': latencies,
        'pairs': pairs,
    }


def run_interleaved(kinds: Sequence[str], repeats: int, seconds: float, rate_hz: float,
                    domain_id: int) -> dict:
    """
    Run ``kinds`` in turn, ``repeats`` times, and pool each kind's latencies.

    The machine's load changes from minute to minute: kinds measured one after the other,
    for a few seconds each and again, see the same load; one long run each does not.
    """
    pooled: Dict[str, List[float]] = {kind: [] for kind in kinds}
    runs: Dict[str, List[dict]] = {kind: [] for kind in kinds}
    for rep in range(repeats):
        for k, kind in enumerate(kinds):
            r = run_one(kind, rate_hz, seconds, (domain_id + k) % 101)
            pooled[kind] += r.pop('latencies_s')
            r.pop('pairs')
            runs[kind].append(r)
    out = {}
    for kind in kinds:
        lat = np.array(pooled[kind]) if pooled[kind] else np.array([float('nan')])
        out[kind] = {
            'repeats': repeats, 'seconds_each': seconds, 'matched': len(pooled[kind]),
            'sent': sum(r['sent'] for r in runs[kind]),
            'p50_ms': float(np.percentile(lat, 50) * 1e3),
            'p99_ms': float(np.percentile(lat, 99) * 1e3),
            'p99_per_repeat_ms': [r['p99_ms'] for r in runs[kind]],
            'cpu_share': float(np.mean([r['cpu_share'] for r in runs[kind]])),
            'view_cpu_share': float(np.mean([r['view_cpu_share'] for r in runs[kind]])),
            'rss_mib': max(r['rss_mib'] for r in runs[kind]),
            'view_messages_received': [sum(r['view_messages_received'].values())
                                       for r in runs[kind]],
        }
    return out


def caller_domain(default: Optional[int] = None) -> int:
    """Return the caller's ``ROS_DOMAIN_ID`` (else ``default``, else one from the pid)."""
    env = os.environ.get('ROS_DOMAIN_ID', '').strip()
    if env.isdigit():
        return int(env)
    return default if default is not None else 60 + os.getpid() % 30


def run(quick: bool = False, domain_id: Optional[int] = None) -> dict:
    """
    Run the latency (50 Hz) and keep-up (1 kHz) benchmarks, node and echo.

    Then, at 50 Hz, the node without its operator's view, with it and a client reading
    it, and with a client that stopped reading, in turn (:func:`run_interleaved`), when
    the extra view and the Node client are installed. The runs use domains
    ``domain_id`` to ``domain_id + 7`` (default: the caller's ``ROS_DOMAIN_ID``, else one
    picked from the process id).
    """
    base = caller_domain() if domain_id is None else domain_id
    seconds = 2.0 if quick else 20.0
    view_missing = ''
    try:
        from fc_monitor.view.client import check_client
        import foxglove  # noqa: F401 - the optional extra view
        check_client()
    except (ImportError, FcMonitorError) as err:
        view_missing = f'the view is not measured: {err}'
    results = {
        'latency_50hz': {kind: run_one(kind, 50.0, seconds, (base + k) % 101)
                         for k, kind in enumerate(('echo', 'node', 'node_no_fsync'))},
        'keep_up_1khz': {kind: run_one(kind, 1000.0, seconds / 2, (base + 3 + k) % 101, 0.1)
                         for k, kind in enumerate(('echo', 'node'))},
    }
    for group in results.values():
        for r in group.values():
            r.pop('latencies_s')
            r.pop('pairs')
    if not view_missing:
        # the node without and with its view (a client reading it, one stalled), in turn
        results['view_50hz'] = run_interleaved(('node',) + VIEW_KINDS, 1 if quick else 4,
                                               2.0 if quick else 8.0, 50.0, (base + 5) % 101)
    lat = results['latency_50hz']
    view = results.get('view_50hz', {})
    results['p99_overhead_ms'] = lat['node']['p99_ms'] - lat['echo']['p99_ms']
    results['p50_overhead_ms'] = lat['node']['p50_ms'] - lat['echo']['p50_ms']
    # what the fsync every second (log_sync_period_s 1 s, the default) costs
    results['fsync_p99_cost_ms'] = lat['node']['p99_ms'] - lat['node_no_fsync']['p99_ms']
    # what the operator's view costs with a client reading it, and with one that hung
    results['view_missing'] = view_missing
    for kind in VIEW_KINDS:
        if kind in view:
            results[f'{kind}_p99_cost_ms'] = view[kind]['p99_ms'] - view['node']['p99_ms']
            results[f'{kind}_p50_cost_ms'] = view[kind]['p50_ms'] - view['node']['p50_ms']
            # turn by turn (each turn's kinds run one after the other, under the same load)
            results[f'{kind}_p99_cost_per_turn_ms'] = [
                a - b for a, b in zip(view[kind]['p99_per_repeat_ms'],
                                      view['node']['p99_per_repeat_ms'])]
    results['quick'] = quick
    return results


def format_report(r: dict) -> str:
    """Format the node benchmark for people."""
    lines = ['live node, end to end: JointState (process 1) -> node (2) -> '
             'natural_frequencies (3)']
    for name, label in (('latency_50hz', '50 Hz'), ('keep_up_1khz', '1 kHz')):
        for kind in r[name]:
            x = r[name][kind]
            lines.append(
                f'  {label:>5} {kind:<13}: {x["sent"]} joint states, {x["outputs"]} outputs, '
                f'latency p50 {x["p50_ms"]:.2f} ms, p99 {x["p99_ms"]:.2f} ms (first half '
                f'{x["p99_first_half_ms"]:.2f}, second half {x["p99_second_half_ms"]:.2f}), '
                f'cpu {x["cpu_share"] * 100:.0f} %, rss {x["rss_mib"]:.0f} MiB')
    lines.append(f'  p99 overhead of the node over a bare echo at 50 Hz: '
                 f'{r["p99_overhead_ms"]:.2f} ms (goal <= 1 ms); p50 '
                 f'{r["p50_overhead_ms"]:.2f} ms')
    lines.append(f'  p99 cost of the fsync every second (node minus node_no_fsync): '
                 f'{r["fsync_p99_cost_ms"]:.2f} ms')
    if r.get('view_missing'):
        lines.append(f'  {r["view_missing"]}')
    view = r.get('view_50hz', {})
    for kind, x in view.items():
        lines.append(f'  50 Hz {kind:<17}: {x["repeats"]} x {x["seconds_each"]:g} s in turn, '
                     f'{x["matched"]} of {x["sent"]} matched, latency p50 {x["p50_ms"]:.2f} ms, '
                     f'p99 {x["p99_ms"]:.2f} ms (per turn: '
                     f'{", ".join(f"{v:.1f}" for v in x["p99_per_repeat_ms"])}), '
                     f'cpu {x["cpu_share"] * 100:.0f} %, rss {x["rss_mib"]:.0f} MiB'
                     + (f', the view process cpu {x["view_cpu_share"] * 100:.1f} %'
                        if kind in VIEW_KINDS and 'view_cpu_share' in x else ''))
    for kind, what in (('node_view', 'a client reading the view'),
                       ('node_view_stalled', 'a client that stopped reading')):
        if f'{kind}_p99_cost_ms' in r:
            got = sum(view[kind]['view_messages_received'])
            lines.append(f"  p99 cost of the operator's view with {what} ({kind} minus "
                         f'node): {r[f"{kind}_p99_cost_ms"]:.2f} ms (goal <= '
                         f'{VIEW_GOAL_MS:g} ms); p50 {r[f"{kind}_p50_cost_ms"]:.2f} ms; the '
                         f'client decoded {got} messages')
            turns = r.get(f'{kind}_p99_cost_per_turn_ms')
            if turns:
                lines.append(f'    per turn: {", ".join(f"{v:+.2f}" for v in turns)} ms, '
                             f'median {float(np.median(turns)):+.2f} ms')
    return '\n'.join(lines)


if __name__ == '__main__':
    print(format_report(run(quick='--quick' in sys.argv)))
    sys.exit(0)
