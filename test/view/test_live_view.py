"""The node's side of the view with a real view process: a full socket drops and counts."""

import os
import signal
import time

from fc_monitor.assessment import Level
from fc_monitor.model import load_model
from fc_monitor.monitor.core import Status
from fc_monitor.ros import messages
from fc_monitor.view.client import free_port
from fc_monitor.view.server import LiveView
import pytest

pytestmark = pytest.mark.timeout(120)


def _wait(predicate, timeout_s):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return bool(predicate())


def test_a_view_process_that_does_not_read_costs_dropped_messages_not_a_wait():
    view = LiveView(load_model(), free_port())
    try:
        assert _wait(lambda: dict(view.status('hw').values)['port'], 60.0), \
            view.status('hw').message
        os.kill(view.pid, signal.SIGSTOP)            # as if it hung: it reads nothing
        alert = messages.status_message(Status(Level.WARN, 'fc_monitor: resonance', 'x' * 2000,
                                               'hw', (('advice', 'y' * 1000),)))
        offered = 0

        def full():
            nonlocal offered
            for _ in range(50):                       # within the queue's 256
                view.offer('resonance_alert', alert, time.time_ns())
                offered += 1
            return 'its socket is full' in view.last_error
        # the socket takes some hundreds of these; then each batch is dropped and counted
        assert _wait(full, 60.0), (view.handed, view.dropped, view.last_error)
        assert view.dropped > 0 and view.handed + view.dropped <= offered
        assert view.status('hw').level in (Level.WARN, Level.ERROR)
        values = dict(view.status('hw').values)
        assert values['dropped'] == str(view.dropped)
        assert values['last_error'] == 'the view process does not read (its socket is full)'
        os.kill(view.pid, signal.SIGCONT)
        # it reads again: what the socket held is taken, the view serves on (WARN for a
        # minute after the drops, not ERROR: it answers)
        assert _wait(lambda: view.status('hw').message.startswith('Operator view on'), 30.0)
        assert view.status('hw').level == Level.WARN
    finally:
        try:
            os.kill(view.pid, signal.SIGCONT)
        except ProcessLookupError:
            pass
        view.close()
    with pytest.raises(ProcessLookupError):          # ended and waited for by close()
        os.kill(view.pid, 0)


def test_the_view_process_runs_niced_and_at_idle_priority_where_linux_has_it():
    from fc_monitor.view.process import NICENESS, POLICY
    view = LiveView(load_model(), free_port())
    try:
        assert _wait(lambda: dict(view.status('hw').values)['port'], 60.0), \
            view.status('hw').message
        # its threads (the SDK's server's too) started after: each one is niced and idle
        for task in os.listdir(f'/proc/{view.pid}/task'):
            tid = int(task)
            assert os.getpriority(os.PRIO_PROCESS, tid) >= NICENESS
            if POLICY is not None:
                assert os.sched_getscheduler(tid) == POLICY
    finally:
        view.close()
