"""
The node's decision log, written by a thread of its own, that comes back after a fault.

The node's callbacks only put (topic, message, time) on a bounded queue and
return: serializing and writing happen here. A full queue drops the message and
counts it, never blocks. While a decision is made (:meth:`LogWriter.deferred`) what it
puts waits in the queue, in order, and the thread is woken once the decision has
published: the writer's serializing and MCAP writes then never take the interpreter from
the decision on its way to the outputs (issue 20: the node's latency). When a write
fails (disk full, folder made read-only) the log keeps counting what it loses,
retries every :data:`RETRY_PERIOD_S`, and once writing works again continues in a new
file of the same bag: the failed file is recovered so that it reads, and
``metadata.yaml`` lists every file and states the gap. :meth:`LogWriter.status` is the
``fc_monitor: log`` diagnostic status.
"""

import collections
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
import threading
import time
from typing import Any, Callable, Deque, Dict, Iterator, List, Optional, Tuple

from fc_monitor.assessment import Level
from fc_monitor.errors import LogError
from fc_monitor.log import DecisionLog
from fc_monitor.monitor.core import bounded, Status

STATUS_LOG = 'fc_monitor: log'
#: how often a failed log tries again, s
RETRY_PERIOD_S = 2.0
_STOP = object()


@dataclass
class _Counts:
    written: int = 0
    dropped_queue_full: int = 0       # the writer could not keep up
    lost_while_failed: int = 0        # arrived while the log could not be written
    lost_in_failed_files: int = 0     # written to a file but not in it after recovery
    failures: int = 0
    lost_to_errors: int = 0           # not written: an unexpected error (not the disk's)
    resumed: int = 0


class LogWriter:
    """
    Write the decision log from a thread; report it as ``fc_monitor: log``.

    Parameters
    ----------
    open_log : callable
        Returns a new :class:`DecisionLog` (raises :class:`LogError`); called once.
        None: no log (``log_enabled`` false).
    topic_info : callable
        ``topic_info(key, topic) -> (type name, QoS)`` for :meth:`DecisionLog.add_topic`,
        called in the writer thread the first time a topic is written.
    queue_size : int
        Messages that may wait; more are dropped and counted.
    on_event : callable
        ``on_event(kind, sentence)``, kind ``'error'`` or ``'info'``: the log failed,
        or it resumed (the node logs it).

    """

    def __init__(self, open_log: Optional[Callable[[], DecisionLog]],
                 topic_info: Callable[[str, str], Tuple[str, Any]], queue_size: int,
                 on_event: Callable[[str, str], None]) -> None:
        self._topic_info = topic_info
        self._on_event = on_event
        # a deque and an event, not a queue.Queue: a put does not wake the thread while
        # a decision defers it (deque appends and pops are atomic)
        self._queue: Deque[Any] = collections.deque()
        self._queue_size = int(queue_size)
        self._wake = threading.Event()
        self._held = 0                    # decisions in progress (:meth:`deferred`)
        self._counts = _Counts()
        self._lock = threading.Lock()
        self._topics: Dict[str, str] = {}
        self._error = ''
        self._failed_since: Optional[float] = None
        self._gaps: List[str] = []
        self._failed_at_ns = 0
        self._last_ns = 0                 # the log time of the latest message handled
        self._gap_lost = 0                # messages not written since the failure
        self._last_failure = ''
        self.log: Optional[DecisionLog] = None
        try:
            self.log = open_log() if open_log is not None else None
        except LogError as err:
            self._error = bounded(str(err))
            on_event('error', f'decision log: {err}; alerts go on without it')
        self._thread = threading.Thread(target=self._run, daemon=True,
                                        name='fc_monitor log writer')
        self._thread.start()

    @property
    def folder(self) -> Optional[Path]:
        """Return the bag directory (None without a log)."""
        return self.log.folder if self.log is not None else None

    def put(self, key: str, topic: str, message: Any, time_ns: int) -> None:
        """Queue one message for the log; never blocks (a full queue drops and counts)."""
        if self.log is None:
            return
        if len(self._queue) >= self._queue_size:
            with self._lock:
                self._counts.dropped_queue_full += 1
            return
        self._queue.append((key, topic, message, time_ns))
        if not self._held:
            self._wake.set()

    @contextmanager
    def deferred(self) -> Iterator[None]:
        """
        Hold the thread's wake-up for the block (a decision); wake it at the block's end.

        What is put meanwhile is queued in order and written after the block; the
        messages another thread puts meanwhile wait for it too (at most one decision).
        """
        self._held += 1                   # one decisions thread: no other holder
        try:
            yield
        finally:
            self._held -= 1
            if self._queue and not self._held:
                self._wake.set()

    def close(self, timeout_s: float = 10.0) -> None:
        """Write what is queued, then finish the log (summary, footer, metadata.yaml)."""
        self._queue.append(_STOP)         # after everything queued; never refused
        self._wake.set()
        self._thread.join(timeout_s)
        if self.log is not None:
            try:
                self.log.close()
            except LogError as err:
                self._on_event('error', f'decision log: {err}')

    def status(self, hardware_id: str) -> Status:
        """Return the ``fc_monitor: log`` status."""
        with self._lock:
            c = self._counts
            values = (('folder', str(self.folder or '')), ('written', str(c.written)),
                      ('queued', str(len(self._queue))),
                      ('dropped_queue_full', str(c.dropped_queue_full)),
                      ('lost_while_failed', str(c.lost_while_failed)),
                      ('lost_in_failed_files', str(c.lost_in_failed_files)),
                      ('failures', str(c.failures)), ('resumed', str(c.resumed)),
                      ('lost_to_errors', str(c.lost_to_errors)),
                      ('files', str(len(self.log.paths) if self.log else 0)),
                      ('error', self._error), ('last_failure', self._last_failure))
            if self.log is None:
                if not self._error:
                    return Status(Level.OK, STATUS_LOG, 'Decision log disabled.', hardware_id,
                                  values)
                return Status(Level.ERROR, STATUS_LOG, f'{self._error}; alerts go on without '
                              'the decision log.', hardware_id, values)
            if self._failed_since is not None:
                return Status(Level.ERROR, STATUS_LOG,
                              f'{self._error}; retrying every {RETRY_PERIOD_S:g} s, '
                              f'{c.lost_while_failed} message(s) lost so far; alerts go on.',
                              hardware_id, values)
            problems = []
            deleted = self.log.deleted
            if deleted:
                values += (('deleted_files', str(len(deleted))),)
            if c.lost_to_errors:
                problems.append(f'{c.lost_to_errors} message(s) not written '
                                f'(latest: {self._last_failure})')
            if c.dropped_queue_full:
                problems.append(f'{c.dropped_queue_full} message(s) dropped: the writer '
                                f'could not keep up')
            if c.resumed:
                problems.append(f'resumed {c.resumed} time(s) after a failure '
                                f'(latest: {self._last_failure}); '
                                f'{c.lost_while_failed + c.lost_in_failed_files} message(s) '
                                f'lost ({self._gaps[-1] if self._gaps else ""})')
            if problems:
                return Status(Level.WARN, STATUS_LOG, '; '.join(problems) + '.', hardware_id,
                              values)
            kept = ('' if not deleted else
                    f'; the {len(deleted)} oldest file(s) deleted to keep it within '
                    f'log_max_total_mb (it keeps the newest)')
            return Status(Level.OK, STATUS_LOG,
                          f'Writing the decision log in {self.folder}{kept}.', hardware_id,
                          values)

    # -- the thread --------------------------------------------------------------------

    def _take(self) -> Any:
        """Return the next item; None when a failed log should retry first (it waited)."""
        while True:
            try:
                return self._queue.popleft()
            except IndexError:
                pass
            self._wake.clear()
            if self._queue:               # put between the pop and the clear
                continue
            if not self._wake.wait(RETRY_PERIOD_S if self._failed_since else None):
                return None

    def _run(self) -> None:
        while True:
            item = self._take()
            if item is None:
                self._retry()
                continue
            if item is _STOP:
                return
            if self.log is None:
                continue
            if self._failed_since is not None:
                if time.monotonic() - self._failed_since < RETRY_PERIOD_S or not self._retry():
                    with self._lock:
                        self._counts.lost_while_failed += 1
                        self._gap_lost += 1
                        self._last_ns = item[3]
                    continue
            try:
                self._write(*item)
            except Exception as err:  # noqa: B902 - the thread must outlive any one message
                self._lost_to(err, item)

    def _lost_to(self, err: Exception, item: Tuple[str, str, Any, int]) -> None:
        """Count ``item`` lost to an unexpected error and say so; the writer goes on."""
        text = bounded(f'{type(err).__name__}: {err}')
        with self._lock:
            self._counts.lost_to_errors += 1
            self._last_failure = text
        self._on_event('error', f'decision log: a message on {item[1]} was not written '
                                f'({text}); the log goes on')

    def _write(self, key: str, topic: str, message: Any, time_ns: int) -> None:
        log = self.log
        assert log is not None
        try:
            if topic not in self._topics:
                type_name, qos = self._topic_info(key, topic)
                log.add_topic(topic, type_name, qos)
                self._topics[topic] = type_name
            log.write(topic, message, time_ns)
            with self._lock:
                self._counts.written += 1
                self._last_ns = time_ns
        except LogError as err:
            with self._lock:
                self._counts.failures += 1
                self._counts.lost_while_failed += 1
                self._error = bounded(str(err))
                self._last_failure = self._error
                self._failed_since = time.monotonic()
                self._failed_at_ns = time_ns
                self._gap_lost = 1
            self._on_event('error', f'decision log: {err}; alerts go on, retrying every '
                                    f'{RETRY_PERIOD_S:g} s')

    def _retry(self) -> bool:
        log = self.log
        if log is None or self._failed_since is None:
            return True
        gap = (f'gap from log time {self._failed_at_ns} ns to {self._last_ns} ns: '
               f'{self._gap_lost} message(s) arrived while the log could not be written '
               f'({self._error})')
        try:
            lost_in_file = log.resume(gap=gap)
        except LogError as err:
            with self._lock:
                self._error = bounded(str(err))
                self._failed_since = time.monotonic()
            return False
        with self._lock:
            c = self._counts
            c.lost_in_failed_files += lost_in_file
            c.resumed += 1
            self._gaps.append(f'gap from log time {self._failed_at_ns} ns to {self._last_ns} '
                              f'ns: {self._gap_lost} message(s) not written, '
                              f'{lost_in_file} lost from the failed file')
            self._gap_lost = 0
            self._failed_since = None
            self._error = ''
        self._on_event('info', f'decision log resumed in {log.paths[-1].name} '
                               f'({self._gaps[-1]})')
        return True
