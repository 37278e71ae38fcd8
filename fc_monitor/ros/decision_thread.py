"""
The node's decisions, made in arrival order on a thread of their own.

The executor takes each input, stamps it with the time it was received and puts it on
this thread's queue; the thread hands the inputs, one after the other, to the same pure
:class:`~fc_monitor.monitor.core.Monitor` bag replay runs, and publishes what it says. The
monitor decides on the newest state (:mod:`fc_monitor.monitor.schedule`), so an input
costs the thread a few tens of microseconds unless it is due for a decision, and the
thread keeps up with joint states at kilohertz rates; a heavy decision (the worst-heading
scan of a new sea, 45-70 ms) holds up only the inputs behind it, which are then taken in
a burst.

An input handed to a thread that is idle may be waited for by the executor
(``put(..., wait_s=...)``, at most :data:`HANDOVER_S` in the node): the executor then sleeps
on a condition instead of running its own loop (rclpy's executor is Python and holds the
interpreter lock for a few hundred microseconds each time round), so the decision has the
interpreter to itself on its way to the outputs; a decision that takes longer gets the
executor back beside it, and a thread that is busy is never waited for (issue 20: the
node's latency, BENCHMARKS.md).

The queue is bounded (:data:`MAX_PENDING`, about 0.8 s of joint states at 5 kHz, and
:data:`MAX_PENDING_COSTLY` spectra). When it is full an input is dropped at once and
counted (the executor never waits); a dropped input is never logged as taken. A decision
that raises is logged and counted, and the thread goes on with the next input (the
monitor keeps its last good state). :meth:`DecisionThread.lag_s` says how long the oldest
input has waited, for the node's watchdog; :meth:`DecisionThread.stop` decides what is
queued within a stated time and returns what it could not decide.
"""

import collections
import threading
import time
import traceback
from typing import Any, Callable, Deque, List, Optional, Tuple

from fc_monitor.monitor.ledger import bounded

#: inputs that may wait for a decision; more are dropped at once and counted
MAX_PENDING = 4096
#: ... of which at most this many of one costly kind (a spectrum: up to 64 KiB, and a
#: new sea's heading scan), beyond which one is dropped at once: 2 MiB of spectra at most
MAX_PENDING_COSTLY = 32
#: on SIGINT or SIGTERM, what is queued is decided for at most this long, s; the rest is
#: returned undecided (the node logs it as such)
STOP_TIMEOUT_S = 5.0
_STOP = object()

__all__ = ['DecisionThread', 'MAX_PENDING', 'MAX_PENDING_COSTLY', 'STOP_TIMEOUT_S']


class DecisionThread:
    """
    Hand events to ``decide`` one after the other, in the order they were put.

    Parameters
    ----------
    decide : callable
        ``decide(event)``; runs on the thread.
    on_error : callable
        ``on_error(sentence)`` when ``decide`` raised (with its traceback) or an event
        was dropped; called on the thread that saw it.

    """

    def __init__(self, decide: Callable[[Any], None], on_error: Callable[[str], None]) -> None:
        self._decide = decide
        self._on_error = on_error
        # (put time, costly, event) in arrival order; a deque under the condition's lock
        # (not a queue.Queue): whether the thread is idle, and when an event is done, are
        # known under the same lock
        self._queue: Deque[Tuple[float, bool, Any]] = collections.deque()
        self._lock = threading.Lock()
        self._cond = threading.Condition(self._lock)
        self._busy = False              # the thread is deciding an event
        self._queued = 0                # events queued so far (their sequence numbers)
        self._done = 0                  # ... of which the thread has finished this many
        self._costly = 0                # costly events queued
        self.dropped = 0
        #: events replaced by a newer one of the same kind before they were taken
        self.conflated = 0
        self._slot: Optional[_Slot] = None       # the open slot of conflatable events
        self.errors = 0
        self.last_error = ''
        self._lag_max_s = 0.0           # since the last :meth:`take_lag`
        self._thread = threading.Thread(target=self._run, name='fc_monitor_decisions',
                                        daemon=True)
        self._stopped = False
        self._busy_since: Optional[float] = None   # put time of the event being decided
        self._busy_event: Any = None
        self._deadline: Optional[float] = None     # stopping: decide until then
        self._abandoned: List[Any] = []

    def start(self) -> None:
        """Start the thread (events put before are decided first)."""
        self._thread.start()

    @property
    def pending(self) -> int:
        """Events waiting for a decision."""
        return len(self._queue)

    def put(self, event: Any, costly: bool = False, conflate: bool = False,
            wait_s: float = 0.0) -> bool:
        """
        Queue ``event``; drop and count it at once when the queue is full.

        ``costly``: one of the events of which at most :data:`MAX_PENDING_COSTLY` wait
        (more are dropped at once). ``conflate``: an event that a newer one of its kind
        may replace while it waits, as long as no other event came between them (the
        order of the events is kept: a joint state replaces the joint state before it,
        never one before a spectrum); the replaced ones are counted in :attr:`conflated`.
        ``wait_s``: when the thread is idle (nothing queued, nothing being decided), wait
        until it has decided this event, at most that long (the caller gives the thread
        the interpreter; a busy thread is never waited for). Returns whether it was
        queued (never after :meth:`stop`).
        """
        if self._stopped:
            return False
        if conflate:
            with self._lock:
                slot = self._slot
                if slot is not None and not slot.taken:
                    slot.event = event          # the newest replaces the one that waits
                    self.conflated += 1
                    return True
                slot = self._slot = _Slot(event)
            event = slot
        else:
            with self._lock:
                self._slot = None               # what comes next is after this event
        with self._cond:
            costly_full = costly and self._costly >= MAX_PENDING_COSTLY
            if not costly_full and len(self._queue) < MAX_PENDING:
                if costly:
                    self._costly += 1
                idle = not self._queue and not self._busy
                self._queue.append((time.monotonic(), costly, event))
                self._queued += 1
                self._cond.notify_all()
                if wait_s > 0.0 and idle:
                    number = self._queued
                    self._cond.wait_for(lambda: self._done >= number, wait_s)
                return True
        with self._lock:
            self.dropped += 1
            dropped = self.dropped
        if dropped & (dropped - 1) == 0:       # the 1st, 2nd, 4th, 8th, ...: not a flood
            what = f'{MAX_PENDING_COSTLY} spectra' if costly_full else f'{MAX_PENDING} inputs'
            self._on_error(f'the decisions fell {what} behind: an input was dropped '
                           f'({dropped} so far; not logged as taken)')
        return False

    def lag_s(self) -> float:
        """Return how long the oldest input not yet decided has waited, s (0: none waits)."""
        now = time.monotonic()
        with self._lock:
            head = self._queue[0][0] if self._queue else None
        busy = self._busy_since
        oldest = min(t for t in (head, busy) if t is not None) if (
            head is not None or busy is not None) else None
        return 0.0 if oldest is None else max(now - oldest, 0.0)

    def take_lag(self) -> float:
        """Return the longest an event waited and was decided in since the last call, s."""
        with self._lock:
            lag, self._lag_max_s = self._lag_max_s, 0.0
        return lag

    def stop(self, timeout_s: float = STOP_TIMEOUT_S) -> List[Any]:
        """
        Decide what is queued for at most ``timeout_s``, then stop; return what is left.

        Returns the events not decided (empty when everything was), in arrival order,
        the one still being decided first (the thread will not finish it before the
        process ends).
        """
        if self._stopped or self._thread.ident is None:      # stopped, or never started
            self._stopped = True
            return []
        self._stopped = True
        self._deadline = time.monotonic() + timeout_s
        with self._cond:  # the thread drains the queue (past the deadline without deciding)
            self._queue.append((time.monotonic(), False, _STOP))
            self._cond.notify_all()
        self._thread.join(max(self._deadline - time.monotonic(), 0.0) + 0.5)
        left = []
        with self._lock:                  # what the deadline left (the thread has given up)
            while self._queue:
                _, _, event = self._queue.popleft()
                if event is not _STOP:
                    left.append(event.event if isinstance(event, _Slot) else event)
        busy = [self._busy_event] if self._thread.is_alive() and self._busy_since else []
        return busy + self._abandoned + left

    def _run(self) -> None:
        _name_os_thread(self._thread.name)
        while True:
            with self._cond:
                while not self._queue:
                    self._cond.wait()
                put_time, costly, event = self._queue.popleft()
                if event is _STOP:
                    return
                self._busy = True
                if costly:
                    self._costly -= 1
                if isinstance(event, _Slot):
                    event.taken = True          # from here on the executor opens another
                    event = event.event
            try:
                if self._deadline is not None and time.monotonic() > self._deadline:
                    self._abandoned.append(event)    # stopping, and out of time: undecided
                    continue
                self._decide_one(put_time, event)
            finally:
                with self._cond:
                    self._busy = False
                    self._done += 1
                    self._cond.notify_all()     # an executor that waits for this event

    def _decide_one(self, put_time: float, event: Any) -> None:
        self._busy_since, self._busy_event = put_time, event
        try:
            self._decide(event)
        except Exception as err:  # noqa: B902 - a decision's failure must not stop them
            with self._lock:
                self.errors += 1
                self.last_error = bounded(f'{type(err).__name__}: {err}')
            self._on_error(f'a decision failed ({self.last_error}); the monitor keeps '
                           f'its last good state: {_last_lines(traceback.format_exc())}')
        finally:
            self._busy_since = None
        lag = time.monotonic() - put_time
        with self._lock:
            self._lag_max_s = max(self._lag_max_s, lag)

    def counts(self) -> Tuple[int, int, int]:
        """Return (pending, dropped, errors)."""
        with self._lock:
            return self.pending, self.dropped, self.errors


class _Slot:
    """A conflatable event in the queue: replaced by a newer one until it is taken."""

    __slots__ = ('event', 'taken')

    def __init__(self, event: Any) -> None:
        self.event = event
        self.taken = False


def _last_lines(text: str, n: int = 6) -> str:
    return ' | '.join(line.strip() for line in text.strip().splitlines()[-n:])


def _name_os_thread(name: str) -> None:
    """Name the calling thread for the OS (``top -H``, /proc/PID/task/TID/comm; 15 bytes)."""
    try:
        import ctypes
        libc = ctypes.CDLL(None)
        libc.prctl(15, name.encode()[:15] + b'\0', 0, 0, 0)      # PR_SET_NAME
    except (OSError, AttributeError):
        pass                        # not Linux: only the name in ps is lost
