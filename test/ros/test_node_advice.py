"""The advice on limits in a process of its own beside the node: applied, restarted, stopped."""

import os
from pathlib import Path
import signal
import time

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment import jonswap
from fc_monitor.model import Configuration, load_model
from fc_monitor.response import predict
from fc_monitor.response.limit_advice import advise_limits
from fc_monitor.ros.advice_process import ADVICE_NICENESS, NICENESS
import pytest

CONSISTENT_FILE = Path(__file__).resolve().parents[2] / 'config' / 'omae2011_consistent.yaml'
SWELL = jonswap(1.0, 26.0, 3.3)
#: another sea (the same spectrum again is the same sea, and asks for no advice; one within
#: 5 % of its Hs is a similar one, for which the advice stands: advice_cache.SEA_HS_RTOL)
HIGHER_SWELL = jonswap(1.1, 26.0, 3.3)
SLEW_DEG, WIRE_M = 0.0, 30.0

pytestmark = pytest.mark.timeout(120)


def _advice_in(sea):
    """Return the advice sentence the node should say in ``sea`` (worked out here)."""
    model = load_model(CONSISTENT_FILE)
    ref = predict(model, Configuration(SLEW_DEG, WIRE_M), sea, 0.0)
    return advise_limits(model, ref, sea).sentence


@pytest.fixture(scope='module')
def advice():
    """Return the advice sentence the node should say in SWELL."""
    return _advice_in(SWELL)


def _start(graph):
    node, peer = graph(model_file=str(CONSISTENT_FILE), wave_heading_deg=0.0)

    def publish():
        peer.joint_state(SLEW_DEG, WIRE_M)
        peer.spectrum(SWELL)

    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR, 30.0,
                           publish=publish), node.output()
    return node, peer


def _advised(peer, advice):
    return f'; {advice}; allowable Hs' in peer.alerts[-1].message


def _stat(pid):
    """Return (state, parent pid, CPU seconds) of a process from /proc, or None if gone."""
    try:
        text = Path(f'/proc/{pid}/stat').read_text()
    except FileNotFoundError:
        return None
    fields = text[text.rindex(')') + 2:].split()       # after "pid (name) "
    ticks = os.sysconf('SC_CLK_TCK')
    return fields[0], int(fields[1]), (int(fields[11]) + int(fields[12])) / ticks


def _worker(peer, node, computed=1, publish=None):
    """Wait until the advice status names a worker that has computed; return its pid."""
    assert peer.spin_until(lambda: int(peer.values('fc_monitor: advice').get(
        'computed', '0')) >= computed and peer.values('fc_monitor: advice')['pid'], 20.0,
        publish), node.output()
    pid = int(peer.values('fc_monitor: advice')['pid'])
    assert pid != node.pid and _stat(pid)[1] == node.pid       # the node's child
    return pid


def _children(pid):
    """Return the pids of the processes whose parent is ``pid``."""
    out = []
    for entry in Path('/proc').iterdir():
        if entry.name.isdigit():
            stat = _stat(int(entry.name))
            if stat is not None and stat[1] == pid and stat[0] != 'Z':
                out.append(int(entry.name))
    return out


def _gone(pid, timeout_s=10.0):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        stat = _stat(pid)
        if stat is None or stat[0] == 'Z':
            return True
        time.sleep(0.05)
    return False


def test_the_advice_is_worked_out_in_a_process_of_its_own_and_said(graph, advice):
    node, peer = _start(graph)
    # the crane goes on publishing (its joint states would be stale in 2 s otherwise)
    assert peer.spin_until(lambda: _advised(peer, advice), 30.0,
                           publish=lambda: peer.joint_state(SLEW_DEG, WIRE_M)), \
        peer.alerts[-1].message
    worker = _worker(peer, node)
    # niced below the node and 5 below the weather window's worker (issue 23), to 19 at most
    expected = min(19, os.getpriority(os.PRIO_PROCESS, node.pid) + ADVICE_NICENESS)
    assert os.getpriority(os.PRIO_PROCESS, worker) == expected
    assert ADVICE_NICENESS == NICENESS + 5
    status = peer.status('fc_monitor: advice')
    assert status.level == DiagnosticStatus.OK
    assert f'process {worker}' in status.message
    values = peer.values('fc_monitor: advice')
    assert values['restarts'] == '0' and values['failed'] == '0'
    assert 0.0 < float(values['last_duration_s']) < 30.0


def test_a_killed_advice_process_is_restarted_and_the_node_keeps_alerting(graph):
    node, peer = _start(graph)

    def crane():           # the crane keeps publishing: no STALE from the test's silence
        peer.joint_state(SLEW_DEG, WIRE_M)

    worker = _worker(peer, node, publish=crane)
    cpu = _stat(worker)[2]
    peer.spectrum(HIGHER_SWELL)               # a new sea: its advice is worked out anew
    # kill it once it is computing (its CPU time runs), not while it waits
    assert peer.spin_until(lambda: _stat(worker)[2] - cpu > 0.05, 20.0, publish=crane)
    alerts = len(peer.alerts)
    os.kill(worker, signal.SIGKILL)
    assert peer.spin_until(lambda: peer.values('fc_monitor: advice').get('restarts') == '1',
                           20.0, publish=crane), node.output()
    status = peer.status('fc_monitor: advice')
    assert status.level == DiagnosticStatus.WARN
    assert f'the advice process {worker} ended during a computation' in status.message
    # the node goes on: frequencies for a joint state, the alert ERROR (the executor
    # publishes the frequencies, the decisions thread the alert after them; STALE while
    # the test waited above without joint states, ERROR again once they come)
    count = len(peer.frequencies)
    assert peer.spin_until(lambda: len(peer.frequencies) > count
                           and peer.alerts[-1].level == DiagnosticStatus.ERROR, 10.0,
                           publish=lambda: peer.joint_state(SLEW_DEG + 3.0, WIRE_M)), \
        peer.alerts[-1].message
    # the request the dead worker held is worked out by the new one, and said
    new_advice = _advice_in(HIGHER_SWELL)
    assert peer.spin_until(lambda: len(peer.alerts) > alerts and _advised(peer, new_advice),
                           30.0,
                           publish=lambda: peer.joint_state(SLEW_DEG, WIRE_M)), \
        peer.alerts[-1].message
    again = _worker(peer, node, computed=2)
    assert again != worker and _gone(worker)
    assert peer.values('fc_monitor: advice')['failed'] == '0'
    assert node.stop() == 0, node.output()
    assert _gone(again)


@pytest.mark.parametrize('how', ['SIGTERM', 'SIGKILL'])
def test_the_advice_process_ends_with_the_node(graph, how):
    node, peer = _start(graph)
    worker = _worker(peer, node)
    children = _children(node.pid)        # the worker and multiprocessing's tracker
    assert worker in children
    if how == 'SIGKILL':
        node.kill()                           # no clean-up: the worker sees its node gone
    else:
        assert node.stop(getattr(signal, how)) == 0, node.output()
    for pid in children:
        assert _gone(pid), f'process {pid} of the node outlived it ({how})'
    assert 'Traceback' not in node.output()
