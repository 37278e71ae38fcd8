"""
The node's side of the live operator's view: a hand-off to the view process.

The view is served by a process of its own (:mod:`fc_monitor.view.process`: the frames,
the scene, the encoding and the Foxglove SDK's server), so that none of its work holds
the node's interpreter lock. The node hands it what it publishes and receives with
:meth:`LiveView.offer` (a few microseconds, never blocking: the newest joint state,
recompute and prediction each in a slot of its own, taken 10 times a second; alerts and
spectra in a bounded queue). The thread ``fc_monitor_view`` copies what it takes (the
fields the view reads, no ROS types: :func:`fc_monitor.view.pipe.to_wire`), pickles it
and hands it to the view process through a socket pair without waiting: a full queue or
a full socket (a view process that does not read) drops the messages and counts them.

The view process says how it goes once a second on the same socket;
:meth:`LiveView.status` reads that (``fc_monitor: view``). A view process that cannot
listen, ended or stopped answering leaves the node without its view: the node says so in
the status and in its log, and the alerts go on. The view process ends with the node
(the node's end of the socket closes, even when the node is killed).

The server listens on one address only, ``view_address`` (default 127.0.0.1: this
machine).
"""

import json
import pickle
import queue
import socket
import subprocess
import threading
import time
from typing import Any, Callable, Dict, List, Optional

from fc_monitor.assessment import Level
from fc_monitor.model import CraneModel
from fc_monitor.monitor.core import Status
from fc_monitor.view.address import check_address, url
from fc_monitor.view.channels import KEYS, SCENE_PERIOD_NS
from fc_monitor.view.pipe import command, DRAW, MAX_PACKET_BYTES, to_wire

__all__ = ['LiveView', 'STATUS_VIEW', 'check_address', 'url']

STATUS_VIEW = 'fc_monitor: view'
#: messages waiting for the view's thread; more are dropped and counted
QUEUE_SIZE = 256
#: what the node offers at the rate of the joint states (up to 200 Hz): the newest of each
#: waits in a slot of its own, and the thread takes them every DRAW_PERIOD_S
SLOTS = ('joint_states', 'natural_frequencies', 'response')
#: how often the thread takes the slots and hands them over, s (10 Hz)
DRAW_PERIOD_S = SCENE_PERIOD_NS * 1e-9
#: a drop or a failure keeps the status at WARN this long, s
WARN_S = 60.0
#: the socket's send buffer asked for, bytes: batches wait there for the view process
SEND_BUFFER_BYTES = 2 << 20
#: a view process that has said nothing for this long has stopped answering, s
SILENT_S = 5.0
#: a view process that has not listened this long after its start has failed to, s
START_S = 60.0
#: the view process is given this long to end after the node's end of the socket closes, s
END_S = 3.0
#: statuses read per call of status() at most (the view process says one a second)
MAX_REPORTS = 64
#: one status of the view process is at most this large, bytes
MAX_REPORT_BYTES = 4096


class LiveView:
    """
    The node's operator view: its process started at once, served until :meth:`close`.

    Parameters
    ----------
    model : CraneModel
        The node's model (sent once to the view process).
    port : int
        TCP port, 1 to 65535 (0: a free one; the status says which).
    address : str
        The IP address to listen on.
    slew_joint, hoist_joint : str
        The node's joint names.
    on_problem : callable, optional
        Called with a sentence when the view is not served, or no longer (the node logs
        it); from the thread that calls :meth:`status`.
    queue_size : int
        Messages waiting for the thread at most.

    Raises
    ------
    ViewError
        ``address`` is not an IP address.

    """

    def __init__(self, model: CraneModel, port: int, address: str = '127.0.0.1', *,
                 slew_joint: str = 'slew', hoist_joint: str = 'hoist',
                 on_problem: Optional[Callable[[str], None]] = None,
                 queue_size: int = QUEUE_SIZE) -> None:
        self.address = check_address(address)
        self.port = int(port)
        self.offered = 0
        self.conflated = 0
        self.dropped = 0
        self.handed = 0
        self.errors = 0
        self.last_error = ''
        self.error = ''
        self.pid: Optional[int] = None
        self._on_problem = on_problem
        self._said = ''
        self._last_problem_s: Optional[float] = None
        self._report: Dict[str, Any] = {}
        self._listening: Optional[int] = None
        self._started_s = time.monotonic()
        self._heard_s = self._started_s
        self._queue: 'queue.Queue[tuple]' = queue.Queue(queue_size)
        self._slots: Dict[str, Optional[tuple]] = {}
        self._thread: Optional[threading.Thread] = None
        self._process: Optional[subprocess.Popen] = None
        self._sock, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        try:
            try:
                self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER_BYTES)
            except OSError:
                pass                       # the system's default buffer, then
            self._process = subprocess.Popen(
                command(theirs.fileno(), self.address, self.port, slew_joint, hoist_joint),
                stdin=subprocess.PIPE, pass_fds=(theirs.fileno(),))
        except OSError as err:
            self.error = f'the view process cannot start: {err}'
            self._sock.close()
        finally:
            theirs.close()
        if self._process is None:
            self._say(self.error)
            return
        self.pid = self._process.pid
        # the model (a pickle of some 100 KB) from a thread: a pipe holds less than that,
        # and a view process that hangs at its start must not hold up the node's
        threading.Thread(target=self._send_model, args=(pickle.dumps(model),),
                         name='fc_monitor_view_model', daemon=True).start()
        self._thread = threading.Thread(target=self._run, name='fc_monitor_view', daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        """Return the address a client connects to ('' until the view listens)."""
        return '' if self._listening is None else url(self.address, self._listening)

    # -- the node's side: never blocks -------------------------------------------------

    def offer(self, key: str, msg: Any, time_ns: int) -> None:
        """Hand the view one message the node published or received (any thread)."""
        if key not in KEYS or self._thread is None:
            return
        self.offered += 1
        if key in SLOTS:                   # only the newest waits, taken 10 times a second
            if self._slots.get(key) is not None:
                self.conflated += 1
            self._slots[key] = (msg, time_ns)     # one store: atomic under the GIL
            return
        try:
            self._queue.put_nowait((key, msg, time_ns))
        except queue.Full:
            self._dropped(1, 'the queue to the view process is full')

    def status(self, hardware_id: str) -> Status:
        """Return the ``fc_monitor: view`` status, having read what the view process said."""
        self._read_reports()
        now = time.monotonic()
        problem = self.error
        if not problem and self._process is not None:
            code = self._process.poll()
            if code is not None:
                self._read_reports()        # what it said before it ended (cannot listen)
                problem = self.error = self.error or (f'the view process {self.pid} ended '
                                                      f'(exit code {code})')
            elif self._listening is None and now - self._started_s > START_S:
                problem = f'the view process {self.pid} has not listened in {START_S:g} s'
            elif self._listening is not None and now - self._heard_s > SILENT_S:
                problem = (f'the view process {self.pid} has not answered for '
                           f'{now - self._heard_s:.0f} s (what the node offers is dropped '
                           'once its socket is full)')
        report = self._report
        errors = self.errors + int(report.get('errors', 0))
        last_error = self.last_error or str(report.get('last_error', ''))
        values = (('url', self.url), ('address', self.address),
                  ('port', '' if self._listening is None else str(self._listening)),
                  ('pid', str(self.pid or '')),
                  ('clients', str(report.get('clients', 0))), ('offered', str(self.offered)),
                  ('conflated', str(self.conflated)), ('handed', str(self.handed)),
                  ('sent', str(report.get('sent', 0))),
                  ('resent', str(report.get('resent', 0))), ('dropped', str(self.dropped)),
                  ('errors', str(errors)), ('last_error', last_error))
        if problem:
            self._say(problem)
            return Status(Level.ERROR, STATUS_VIEW, f'Operator view not served: {problem}; '
                          'alerts go on.', hardware_id, values)
        self._said = ''
        if self._listening is None:
            return Status(Level.OK, STATUS_VIEW, 'Operator view starting (its process '
                          f'{self.pid}).', hardware_id, values)
        if self._last_problem_s is not None and now - self._last_problem_s <= WARN_S:
            return Status(Level.WARN, STATUS_VIEW,
                          f'Operator view on {self.url}: {self.dropped} message(s) dropped '
                          f'(its process fell behind), {errors} failed (latest: '
                          f'{last_error or "none"}); alerts go on.', hardware_id, values)
        return Status(Level.OK, STATUS_VIEW, f'Operator view on {self.url}: '
                      f'{report.get("clients", 0)} client(s), {report.get("sent", 0)} '
                      'messages sent.', hardware_id, values)

    def close(self, timeout_s: float = 2.0) -> None:
        """Stop the thread, then the view process (its socket closed: it ends)."""
        if self._thread is not None:
            try:
                self._queue.put(('stop', None, 0), timeout=timeout_s)
            except queue.Full:
                pass
            self._thread.join(timeout_s)
            self._thread = None
        self._sock.close()
        process, self._process = self._process, None
        if process is not None:
            try:
                process.wait(END_S)
            except subprocess.TimeoutExpired:
                process.kill()             # a view process that hangs
                try:
                    process.wait(END_S)
                except subprocess.TimeoutExpired:
                    # killed, but not yet ended: it runs at SCHED_IDLE, and on cores kept
                    # busy it waits for a slice to die in; the node's stop does not wait
                    # for it (subprocess reaps it later), nor fail for it
                    pass

    # -- the view's thread: the hand-off -----------------------------------------------

    def _run(self) -> None:
        next_draw = time.monotonic()
        offered_since_draw = False
        while True:
            try:
                item: Optional[tuple] = self._queue.get(
                    timeout=max(0.0, next_draw - time.monotonic()))
            except queue.Empty:
                item = None
            batch: List[tuple] = []
            while item is not None:
                if item[0] == 'stop':
                    return
                batch.append((item[0], item[1], item[2], True))
                try:
                    item = self._queue.get_nowait()
                except queue.Empty:
                    item = None
            if time.monotonic() >= next_draw:
                next_draw = time.monotonic() + DRAW_PERIOD_S
                taken = []
                for slot in SLOTS:
                    found = self._slots.pop(slot, None)
                    if found is not None:
                        taken.append((slot, found[0], found[1], False))
                batch += sorted(taken, key=lambda x: x[2])
                if batch or offered_since_draw:
                    batch.append((DRAW, None, 0, False))
                offered_since_draw = False
            elif batch:
                offered_since_draw = True
            if batch:
                self._hand(batch)

    def _hand(self, batch: List[tuple]) -> None:
        """Send one batch to the view process without waiting; drop it if it cannot take it."""
        n = sum(1 for item in batch if item[0] != DRAW)
        try:
            data = pickle.dumps([(key, None if key == DRAW else to_wire(key, msg), t, draw)
                                 for key, msg, t, draw in batch],
                                protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as err:  # noqa: B902 - a message the view cannot copy
            self.errors += 1
            self.last_error = f'{type(err).__name__}: {str(err)[:200]}'
            self._last_problem_s = time.monotonic()
            return
        if len(data) > MAX_PACKET_BYTES:
            self._dropped(n, f'{n} message(s) of {len(data)} bytes, more than the '
                          f'{MAX_PACKET_BYTES} the view process reads at once')
            return
        try:
            self._sock.send(data, socket.MSG_DONTWAIT)
        except BlockingIOError:
            self._dropped(n, 'the view process does not read (its socket is full)')
        except OSError as err:
            self._dropped(n, f'the view process cannot be reached ({err})')
        else:
            self.handed += n

    def _dropped(self, n: int, why: str) -> None:
        if n == 0:
            return                        # a draw alone: the next batch ends with one
        self.dropped += n
        self.last_error = why
        self._last_problem_s = time.monotonic()

    def _send_model(self, data: bytes) -> None:
        process = self._process
        if process is None or process.stdin is None:
            return
        try:
            process.stdin.write(data)
            process.stdin.close()
        except (OSError, ValueError):
            pass                           # it ended: the status says so

    def _read_reports(self) -> None:
        """Take what the view process said since the last call (never waits)."""
        if self._sock.fileno() < 0:
            return
        for _ in range(MAX_REPORTS):
            try:
                data = self._sock.recv(MAX_REPORT_BYTES, socket.MSG_DONTWAIT)
            except OSError:
                return                     # nothing more (or the process ended)
            if not data:
                return
            try:
                report = json.loads(data)
            except ValueError:
                continue
            if not isinstance(report, dict):
                continue
            self._heard_s = time.monotonic()
            if 'error' in report:
                self.error = str(report['error'])[:500]
            elif 'listening' in report:
                self._listening = int(report['listening'])
                if int(report.get('errors', 0)) > int(self._report.get('errors', 0)):
                    self._last_problem_s = self._heard_s     # a frame failed there
                self._report = report

    def _say(self, problem: str) -> None:
        """Tell the node's log once per problem."""
        if problem and self._said != problem.split(' for ')[0]:
            self._said = problem.split(' for ')[0]
            if self._on_problem is not None:
                self._on_problem(f'{STATUS_VIEW}: {problem}; the node runs without its view')
