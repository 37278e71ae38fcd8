"""
The node's decisions, made in arrival order on a thread of their own.

The executor takes each input, publishes what it must publish at once (a recompute's
natural frequencies, from a :class:`~fc_monitor.monitor.core.ModeTracker` of its own)
and puts the input, with the time it was received, on this thread's queue; the thread
hands the inputs, one after the other, to the same pure
:class:`~fc_monitor.monitor.core.Monitor` bag replay runs, and publishes what it says.
So the decisions are the replay's (the same inputs, in the same order, at the same
times), and a heavy one (the worst-heading scan of a new sea, 45-70 ms) no longer
holds up a joint state behind it: numpy releases the interpreter lock often enough for
the executor to run meanwhile (a 2 ms modal solve beside a thread scanning headings
without pause: p99 5 ms instead of 3 ms).

The queue is bounded (:data:`MAX_PENDING`, about 20 s of joint states at 200 Hz, and
:data:`MAX_PENDING_COSTLY` spectra). When it is full the executor waits up to
:data:`PUT_TIMEOUT_S` for room, then drops the input and counts it (a spectrum beyond
its share is dropped at once); a decision that raises is logged and counted, and the thread goes on
with the next input (the monitor keeps its last good state).
"""

import queue
import threading
import time
import traceback
from typing import Any, Callable, Tuple

from fc_monitor.monitor.core import bounded

#: inputs that may wait for a decision; more wait PUT_TIMEOUT_S, then are dropped
MAX_PENDING = 4096
#: ... of which at most this many of one costly kind (a spectrum: up to 64 KiB, and a
#: new sea's heading scan), beyond which one is dropped at once: 2 MiB of spectra at most
MAX_PENDING_COSTLY = 32
#: how long the executor waits for room in a full queue before it drops an input, s
PUT_TIMEOUT_S = 0.5
_STOP = object()

__all__ = ['DecisionThread', 'MAX_PENDING', 'PUT_TIMEOUT_S']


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
        self._queue: 'queue.Queue[Any]' = queue.Queue(maxsize=MAX_PENDING)
        self._lock = threading.Lock()
        self._costly = 0                # costly events queued
        self.dropped = 0
        self.errors = 0
        self.last_error = ''
        self._lag_max_s = 0.0           # since the last :meth:`take_lag`
        self._thread = threading.Thread(target=self._run, name='fc_monitor_decisions',
                                        daemon=True)
        self._stopped = False

    def start(self) -> None:
        """Start the thread (events put before are decided first)."""
        self._thread.start()

    @property
    def pending(self) -> int:
        """Events waiting for a decision."""
        return self._queue.qsize()

    def put(self, event: Any, costly: bool = False) -> bool:
        """
        Queue ``event``; wait up to :data:`PUT_TIMEOUT_S` for room, else drop and count it.

        ``costly``: one of the events of which at most :data:`MAX_PENDING_COSTLY` wait
        (more are dropped at once). Returns whether it was queued (never after
        :meth:`stop`).
        """
        if self._stopped:
            return False
        with self._lock:
            full = costly and self._costly >= MAX_PENDING_COSTLY
            if costly and not full:
                self._costly += 1
        if not full:
            try:
                self._queue.put((time.monotonic(), costly, event), timeout=PUT_TIMEOUT_S)
                return True
            except queue.Full:
                if costly:
                    with self._lock:
                        self._costly -= 1
        with self._lock:
            self.dropped += 1
        what = f'{MAX_PENDING_COSTLY} spectra' if full else f'{MAX_PENDING} inputs'
        self._on_error(f'the decisions fell {what} behind: an input was dropped '
                       f'({self.dropped} so far)')
        return False

    def take_lag(self) -> float:
        """Return the longest an event waited and was decided in since the last call, s."""
        with self._lock:
            lag, self._lag_max_s = self._lag_max_s, 0.0
        return lag

    def stop(self, timeout_s: float = 10.0) -> bool:
        """Decide what is queued, then stop; return whether the thread ended in time."""
        if self._stopped or self._thread.ident is None:      # stopped, or never started
            self._stopped = True
            return not self._thread.is_alive()
        self._stopped = True
        end = time.monotonic() + timeout_s
        try:
            self._queue.put((time.monotonic(), False, _STOP), timeout=timeout_s)
        except queue.Full:
            return False
        self._thread.join(max(end - time.monotonic(), 0.0))
        return not self._thread.is_alive()

    def _run(self) -> None:
        _name_os_thread(self._thread.name)
        while True:
            put_time, costly, event = self._queue.get()
            if event is _STOP:
                return
            if costly:
                with self._lock:
                    self._costly -= 1
            try:
                self._decide(event)
            except Exception as err:  # noqa: B902 - a decision's failure must not stop them
                with self._lock:
                    self.errors += 1
                    self.last_error = bounded(f'{type(err).__name__}: {err}')
                self._on_error(f'a decision failed ({self.last_error}); the monitor keeps '
                               f'its last good state: {_last_lines(traceback.format_exc())}')
            lag = time.monotonic() - put_time
            with self._lock:
                self._lag_max_s = max(self._lag_max_s, lag)

    def counts(self) -> Tuple[int, int, int]:
        """Return (pending, dropped, errors)."""
        with self._lock:
            return self.pending, self.dropped, self.errors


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
