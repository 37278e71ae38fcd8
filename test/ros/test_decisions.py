"""The node's decisions thread: arrival order, failures counted, bounds, a clean stop."""

import threading

from fc_monitor.ros.decisions import DecisionThread, MAX_PENDING_COSTLY
import pytest

pytestmark = pytest.mark.timeout(30)


def test_events_are_decided_in_the_order_they_were_put_and_a_failure_does_not_stop_them():
    decided, problems = [], []

    def decide(event):
        if event == 3:
            raise ValueError('a decision that fails')
        decided.append(event)

    thread = DecisionThread(decide, problems.append)
    thread.start()
    for k in range(200):
        assert thread.put(k, costly=k % 7 == 0)
    assert thread.stop(10.0)                   # what was queued is decided first
    assert decided == [k for k in range(200) if k != 3]
    assert thread.counts() == (0, 0, 1)
    assert 'ValueError: a decision that fails' in thread.last_error
    assert len(problems) == 1 and 'the monitor keeps its last good state' in problems[0]
    assert 'a decision that fails' in problems[0]
    assert not thread.put(200)                 # stopped: nothing more is taken
    assert thread.stop(1.0)                    # and stopping again is harmless


def test_costly_events_beyond_their_share_are_dropped_at_once_and_counted():
    release = threading.Event()
    decided, problems = [], []

    def decide(event):
        release.wait(10.0)                     # the decisions are busy
        decided.append(event)

    thread = DecisionThread(decide, problems.append)
    thread.start()
    assert thread.put('first', costly=True)   # being decided: no longer pending
    while thread.pending:
        pass
    taken = [thread.put(k, costly=True) for k in range(MAX_PENDING_COSTLY + 3)]
    assert taken == [True] * MAX_PENDING_COSTLY + [False] * 3
    assert thread.put('cheap')                 # other inputs still have room
    assert thread.counts()[1] == 3 and len(problems) == 3
    assert f'the decisions fell {MAX_PENDING_COSTLY} spectra behind' in problems[0]
    release.set()
    assert thread.stop(10.0)
    assert decided == ['first'] + list(range(MAX_PENDING_COSTLY)) + ['cheap']
    assert thread.take_lag() > 0.0 and thread.take_lag() == 0.0
