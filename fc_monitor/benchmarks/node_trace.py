"""
Where the node's time goes between a joint state and its frequencies (issue 20).

``fc-monitor bench --node --trace`` runs the node benchmark's 50 Hz case
(:func:`fc_monitor.benchmarks.node.run_one`: every joint state a decision of its own) on a
node, and on the bare echo node, whose path is stamped with ``time.time()`` at each step
(the publisher and the receiver stamp with the same clock of this machine), then says per
step the median and the 99th percentile, ms:

- ``dds_in``: published to received by the node's middleware (the message info's
  ``received_timestamp``);
- ``executor``: ... to the executor's callback (rclpy's executor taking it);
- ``hop``: the callback to the decisions thread taking it (the queue and the lock);
- ``read``: the joint state read from its CDR;
- ``log``: handed to the decision log's queue;
- ``decide``: the monitor's decision (:meth:`Monitor.on_joint_state`);
- ``build``: the frequencies' message made;
- ``publish``: rclpy's ``publish`` of it (returned);
- ``dds_out``: ... to the receiver's callback (negative when the receiver had it before
  ``publish`` returned: on a busy machine the receiver's wake-up takes the core);
- ``out``: the message made to the receiver's callback (``publish`` and ``dds_out``).

The echo's steps: ``dds_in``, ``executor``, ``callback`` (its CDR read and ``publish``)
and ``dds_out``.

The stamps are taken by wrappers this module puts around the node's methods in the node's
process (``--node``), never by the node itself; each costs about a microsecond.
"""

import json
import math
import os
from pathlib import Path
import sys
import tempfile
import time
from typing import Dict, List, Optional, Sequence

import numpy as np

#: with this environment variable set (a file's path), py-spy (installed apart:
#: ``pip install py-spy``) samples the traced node, only the thread that holds the
#: interpreter lock, 1000 times a second, into that file (collapsed stacks)
PY_SPY_ENV = 'FC_MONITOR_TRACE_PY_SPY'
#: with this environment variable set (seconds), the traced node's ``HANDOVER_S`` is
#: that (0: the executor never waits for a decision, as before issue 20's change)
HANDOVER_ENV = 'FC_MONITOR_TRACE_HANDOVER_S'
#: the steps of the node's path, in order (see the module's docstring)
STEPS = ('dds_in', 'executor', 'hop', 'read', 'log', 'decide', 'build', 'publish',
         'dds_out')
#: the echo node's steps
ECHO_STEPS = ('dds_in', 'executor', 'callback', 'dds_out')
#: steps that span others: (name, first, last) of the steps above
SPANS = {'node': (('out', 'publish', 'dds_out'),), 'echo': ()}
#: the stamps of the node's process, in the order of STEPS (after 'sent' and 'received')
_NODE_STAMPS = ('callback', 'taken', 'read', 'logged', 'decided', 'built', 'published')

TRACED_ECHO = """
import json, sys, time, rclpy
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from fc_monitor.ros.outputs import INPUTS, LATCHED
out = []
rclpy.init()
n = Node('fc_monitor')
pub = n.create_publisher(Float64MultiArray, '~/natural_frequencies', LATCHED)
def echo(data, info):
    t = time.time()
    msg = deserialize_message(data, JointState)
    pub.publish(Float64MultiArray(data=[msg.position[0]]))
    out.append({'position': msg.position[0], 'received': info['received_timestamp'] * 1e-9,
                'callback': t, 'published': time.time()})
n.create_subscription(JointState, INPUTS['joint_states'].name, echo,
                      INPUTS['joint_states'].qos, raw=True)
try:
    rclpy.spin(n)
except BaseException:
    pass
with open(sys.argv[1], 'w', encoding='utf-8') as f:
    json.dump(out, f)
"""


def traced_node(out_path: str, argv: List[str]) -> int:
    """Run the node (``argv``: its command line) with its path stamped; write the stamps."""
    from fc_monitor.monitor.core import Monitor
    from fc_monitor.ros import node as node_module
    from fc_monitor.ros.cdr import joint_state_fields
    cls = node_module.MonitorNode
    records: List[dict] = []
    current: Dict[str, dict] = {}
    received: Dict[int, float] = {}         # id(raw bytes) -> the middleware's receipt, s
    on_input, decide, joint_state = cls._on_input, cls._decide, cls._joint_state
    record, publish, on_joint_state = cls._record, cls._publish, Monitor.on_joint_state

    def traced_on_input(self, key, data, info=None):
        if key == 'joint_states' and info is not None:
            received[id(data)] = info['received_timestamp'] * 1e-9
        return on_input(self, key, data, info)

    def traced_decide(self, event):
        kind, t, _, raw = event
        if kind != 'joint_states':
            return decide(self, event)
        fields = joint_state_fields(raw)
        rec = {'position': fields[1][0] if fields and fields[1] else None,
               'received': received.pop(id(raw), None), 'callback': t[1] * 1e-9,
               'taken': time.time()}
        current['rec'] = rec
        try:
            return decide(self, event)
        finally:
            current.pop('rec', None)
            records.append(rec)
            if len(received) > 10000:        # conflated ones never reach a decision
                received.clear()

    def traced_joint_state(self, data, t):
        result = joint_state(self, data, t)
        if 'rec' in current:
            current['rec']['read'] = time.time()
        return result

    def traced_record(self, key, msg, time_ns):
        record(self, key, msg, time_ns)
        rec = current.get('rec')
        if rec is not None:
            if key == 'joint_states':
                rec['logged'] = time.time()
            elif key == 'natural_frequencies':
                rec['published'] = time.time()

    def traced_publish(self, key, msg, t):
        rec = current.get('rec')
        if rec is not None and key == 'natural_frequencies':
            rec['built'] = time.time()
        t0 = time.perf_counter()
        try:
            return publish(self, key, msg, t)
        finally:
            if rec is not None:
                rec['publish_' + key] = time.perf_counter() - t0

    def traced_on_joint_state(self, *args, **kwargs):
        update = on_joint_state(self, *args, **kwargs)
        rec = current.get('rec')
        if rec is not None:
            rec['decided'] = time.time()
        return update

    profile = os.environ.get(PY_SPY_ENV)
    if profile:          # py-spy samples this process: who holds the interpreter lock
        import subprocess
        subprocess.Popen(['py-spy', 'record', '--pid', str(os.getpid()), '--rate', '1000',
                          '--threads', '--gil', '--format', 'raw', '--output', profile,
                          '--nonblocking'], stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    if os.environ.get(HANDOVER_ENV):      # the node's handover changed: a comparison
        node_module.HANDOVER_S = float(os.environ[HANDOVER_ENV])
    cls._on_input, cls._decide, cls._joint_state = traced_on_input, traced_decide, \
        traced_joint_state
    cls._record, cls._publish = traced_record, traced_publish
    Monitor.on_joint_state = traced_on_joint_state
    try:
        return node_module.main(argv)
    finally:
        with open(out_path, 'w', encoding='utf-8') as f:
            json.dump(records, f)


def breakdown(kind: str, pairs: Sequence[tuple], records: Sequence[dict],
              slews_rad: Sequence[float]) -> dict:
    """
    Join the bench's (sent, received, slew index) with the traced process's stamps.

    Returns per step (:data:`STEPS`, or :data:`ECHO_STEPS` for the echo) the p50 and
    p99 in ms, ``total`` (sent to received) likewise, how many messages were joined, and
    each step's mean share of the slowest 5 % of the messages (``tail_share_ms``).
    """
    index = {round(s, 9): i for i, s in enumerate(slews_rad)}
    by_slew: Dict[int, List[dict]] = {}
    for rec in records:
        if rec.get('position') is None:
            continue
        i = index.get(round(rec['position'], 9))
        if i is not None:
            by_slew.setdefault(i, []).append(rec)
    steps = ECHO_STEPS if kind == 'echo' else STEPS
    stamps = ('sent', 'received', 'callback') + (
        ('published',) if kind == 'echo' else _NODE_STAMPS[1:]) + ('arrived',)
    rows = []
    for sent, arrived, i in pairs:
        for rec in by_slew.get(i, ()):
            if sent <= rec['callback'] <= arrived:
                t = dict(rec, sent=sent, arrived=arrived)
                if all(t.get(s) is not None for s in stamps):
                    rows.append([t[b] - t[a] for a, b in zip(stamps, stamps[1:])])
                break
    if not rows:
        return {'kind': kind, 'joined': 0}
    ms = np.array(rows) * 1e3
    total = ms.sum(axis=1)
    for _, first, last in SPANS['echo' if kind == 'echo' else 'node']:
        ms = np.column_stack([ms, ms[:, steps.index(first):steps.index(last) + 1].sum(axis=1)])
    steps = steps + tuple(name for name, _, _ in SPANS['echo' if kind == 'echo' else 'node'])
    tail = ms[total >= np.percentile(total, 95)]
    publishes = {}                     # the node's publish of each output, whole decisions
    for key in sorted({k for rec in records for k in rec if k.startswith('publish_')}):
        d = np.array([rec[key] for rec in records if key in rec]) * 1e3
        publishes[key[len('publish_'):]] = {'n': len(d), 'p50_ms': float(np.percentile(d, 50)),
                                            'p99_ms': float(np.percentile(d, 99))}
    return {
        'kind': kind, 'joined': len(rows), 'publish_ms': publishes,
        'total_p50_ms': float(np.percentile(total, 50)),
        'total_p99_ms': float(np.percentile(total, 99)),
        'steps': {step: {'p50_ms': float(np.percentile(ms[:, k], 50)),
                         'p99_ms': float(np.percentile(ms[:, k], 99)),
                         'tail_share_ms': float(tail[:, k].mean())}
                  for k, step in enumerate(steps)},
    }


def run(seconds: float = 20.0, domain_id: Optional[int] = None,
        kinds: Sequence[str] = ('echo', 'node')) -> dict:
    """Run the traced 50 Hz case for ``kinds`` one after the other; return their breakdowns."""
    from fc_monitor.benchmarks import node as node_bench
    base = node_bench.caller_domain() if domain_id is None else domain_id
    slews_rad = [math.radians(s) for s in np.arange(0.0, node_bench.SLEW_RANGE_DEG, 1.0)]
    out = {'load_average': os.getloadavg(), 'seconds': seconds}
    for k, kind in enumerate(kinds):
        with tempfile.TemporaryDirectory() as tmp:
            trace = str(Path(tmp) / 'trace.json')
            if kind == 'echo':
                command = [sys.executable, '-c', TRACED_ECHO, trace]
            else:
                command = [sys.executable, '-m', 'fc_monitor.benchmarks.node_trace', '--node',
                           trace, '--']
            r = node_bench.run_one(kind, 50.0, seconds, (base + k) % 101, command=command)
            records = json.loads(Path(trace).read_text(encoding='utf-8'))
            r.pop('latencies_s')
            pairs = r.pop('pairs')
            out[kind] = {'p50_ms': r['p50_ms'], 'p99_ms': r['p99_ms'], 'matched': r['matched'],
                         **breakdown(kind, pairs, records, slews_rad)}
    out['load_average_end'] = os.getloadavg()
    return out


def format_report(r: dict) -> str:
    """Format the breakdown for people."""
    lines = [f'the node\'s path, stamped, 50 Hz for {r["seconds"]:g} s (load average '
             f'{r["load_average"][0]:.2f} at the start, {r["load_average_end"][0]:.2f} at '
             f'the end)']
    for kind in ('echo', 'node'):
        if kind not in r:
            continue
        x = r[kind]
        lines.append(f'  {kind}: {x["joined"]} of {x["matched"]} joined; sent to received '
                     f'p50 {x.get("total_p50_ms", math.nan):.3f} ms, p99 '
                     f'{x.get("total_p99_ms", math.nan):.3f} ms')
        for step, s in x.get('steps', {}).items():
            lines.append(f'    {step:<9} p50 {s["p50_ms"]:7.3f}  p99 {s["p99_ms"]:7.3f}  '
                         f'in the slowest 5 %: {s["tail_share_ms"]:7.3f} ms')
        for key, s in x.get('publish_ms', {}).items():
            lines.append(f'    _publish of {key} ({s["n"]}): p50 {s["p50_ms"]:.3f}, p99 '
                         f'{s["p99_ms"]:.3f} ms')
    return '\n'.join(lines)


def main(argv: Sequence[str]) -> int:
    """``--node OUT -- ARGS``: the traced node (the bench starts it so)."""
    argv = list(argv)
    if argv[:1] != ['--node'] or len(argv) < 3 or argv[2] != '--':
        print('usage: python -m fc_monitor.benchmarks.node_trace --node OUT -- ARGS '
              '(started by fc-monitor bench --node --trace)', file=sys.stderr)
        return 2
    return traced_node(argv[1], [sys.argv[0]] + argv[3:])


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
