"""The node's decisions thread: arrival order, failures counted, bounds, a clean stop."""

import threading

from fc_monitor.ros.decision_thread import DecisionThread, MAX_PENDING_COSTLY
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
    assert thread.stop(10.0) == []             # what was queued is decided first
    assert decided == [k for k in range(200) if k != 3]
    assert thread.counts() == (0, 0, 1)
    assert 'ValueError: a decision that fails' in thread.last_error
    assert len(problems) == 1 and 'the monitor keeps its last good state' in problems[0]
    assert 'a decision that fails' in problems[0]
    assert not thread.put(200)                 # stopped: nothing more is taken
    assert thread.stop(1.0) == []              # and stopping again is harmless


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
    # said for the 1st, 2nd, 4th, ... drop (a flood is not a flood of log lines)
    assert thread.counts()[1] == 3 and len(problems) == 2
    assert f'the decisions fell {MAX_PENDING_COSTLY} spectra behind' in problems[0]
    assert thread.lag_s() > 0.0                # 'first' is being decided
    release.set()
    assert thread.stop(10.0) == []
    assert decided == ['first'] + list(range(MAX_PENDING_COSTLY)) + ['cheap']
    assert thread.take_lag() > 0.0 and thread.take_lag() == 0.0


def test_a_full_queue_drops_at_once_and_the_lag_says_how_long_the_oldest_waited():
    release = threading.Event()
    thread = DecisionThread(lambda event: release.wait(10.0), [].append)
    thread.start()
    assert thread.lag_s() == 0.0
    thread.put('busy')
    while thread.pending:
        pass
    from fc_monitor.ros.decision_thread import MAX_PENDING
    assert all(thread.put(k) for k in range(MAX_PENDING))
    assert not thread.put('one too many')          # at once: the executor never waits
    assert thread.counts()[1] == 1
    lag = thread.lag_s()
    assert lag > 0.0
    release.set()
    assert thread.stop(10.0) == []
    assert thread.lag_s() == 0.0


def test_what_cannot_be_decided_before_the_stop_deadline_is_returned_undecided():
    release = threading.Event()
    decided = []

    def decide(event):
        release.wait(3.0)                     # slow decisions: 3 s each
        decided.append(event)

    thread = DecisionThread(decide, [].append)
    thread.start()
    for k in range(5):
        thread.put(k)
    left = thread.stop(1.0)                   # 1 s: the first is still being decided
    assert left == [0, 1, 2, 3, 4] and decided == []
    release.set()


def test_a_put_to_an_idle_thread_waits_for_its_decision_and_a_busy_thread_is_never_waited():
    busy, release = threading.Event(), threading.Event()
    decided = []

    def decide(event):
        if event == 'slow':
            busy.set()
            release.wait(10.0)
        decided.append(event)

    thread = DecisionThread(decide, [].append)
    thread.start()
    # idle: the put returns once the event is decided (well within the 10 s allowed)
    assert thread.put('first', wait_s=10.0)
    assert decided == ['first']
    thread.put('slow')
    assert busy.wait(10.0)
    # busy: the put returns at once, however long it may wait (the decision blocks on
    # `release` until after it: had the put waited, it would have waited 10 s and the
    # event would be decided by now)
    assert thread.put('second', wait_s=10.0, conflate=True)
    assert thread.put('third', wait_s=10.0, conflate=True)     # replaces 'second'
    assert decided == ['first'] and thread.pending == 1
    release.set()
    assert thread.stop(10.0) == []
    assert decided == ['first', 'slow', 'third'] and thread.conflated == 1


def test_an_idle_thread_waited_for_no_longer_than_asked():
    release = threading.Event()
    thread = DecisionThread(lambda event: release.wait(10.0), [].append)
    thread.start()
    assert thread.put('long', wait_s=0.05)   # it returns while the decision goes on
    assert thread.lag_s() > 0.0 and not release.is_set()
    release.set()
    assert thread.stop(10.0) == []
