"""
The advice in a process of its own, beside the live node.

The advice that completes a WARN or ERROR sentence
(:func:`fc_monitor.monitor.advice_cache.work_out`: the advice on limits,
:func:`fc_monitor.response.limit_advice.advise_limits`, or the resonance advice of a model
without excitation data) costs 0.1-0.9 s of numpy on small matrices, which is mostly
Python: on a thread of the node it holds the GIL, and the decisions wait for it. Here it
runs in one worker process, a
``concurrent.futures.ProcessPoolExecutor`` with the ``spawn`` start method (a fresh
interpreter: no ROS context, DDS threads or locks inherited from the node), to whose
initializer the node's model is sent once. The worker runs at a lower priority
(niceness :data:`NICENESS`: on a busy computer the executor goes first), ignores SIGINT
(the node stops it: a Ctrl-C reaches the whole process group) and ends itself when the
node is gone (killed), so that it never outlives the node.

One computation runs at a time and only the latest request waits behind it (a crane
slewing through sectors asks faster than advice is worked out, and advice for a
configuration that has moved on is not said anyway). Results, failures and the death
of the worker come back through :meth:`AdviceProcess.take`, which the node calls on its
executor when :meth:`AdviceProcess` has called ``notify`` (from a thread of the pool).
A worker that dies (killed, out of memory) is replaced by a new one and counted, and the
request it held is submitted once more. A worker whose computation has used more than
:data:`TIMEOUT_S` of its own CPU time is taken for hung: it is replaced, counted, and the
request comes back from :meth:`AdviceProcess.take` as a failure, so that the caller may
ask again (a request dropped without a word left the measured motions' windows waiting
for it for ever: issue 24). CPU time, not wall time: the worker is niced, and beside two
busy processes on two cores it gets a tenth of a core or less, so a window of half a
CPU second took more than 30 s of wall time and was taken for hung. A worker that uses
no CPU at all (stopped, deadlocked) is taken for hung after :data:`WALL_FACTOR` times
the timeout of wall time; where the worker's CPU time cannot be read (no ``/proc``), the
timeout is wall time, as before.
Nothing here raises into the node's callbacks: the advice is extra, the alert goes on.
"""

from collections import deque
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
import contextlib
from dataclasses import dataclass
import multiprocessing
import os
import signal
import threading
import time
from typing import Any, Callable, Iterator, List, Mapping, Optional, Tuple

from fc_monitor.assessment import Level
from fc_monitor.monitor.core import bounded, Status

STATUS_ADVICE = 'fc_monitor: advice'
#: a computation that has used more of the worker's CPU time is taken for hung: the worker
#: is replaced, s
TIMEOUT_S = 30.0
#: a computation running this many times its timeout of wall time is taken for hung
#: whatever CPU it used (a stopped or deadlocked worker uses none)
WALL_FACTOR = 10.0
#: a request is submitted at most this many times (once more after its worker died)
MAX_ATTEMPTS = 2
#: a restart keeps the status at WARN for this long, s
RESTART_WARN_S = 60.0
#: how often the worker looks whether the node is still there, s
PARENT_CHECK_S = 0.5
#: the worker's niceness: on a busy computer the node's executor goes first
NICENESS = 10
#: the advice on limits' worker is niced further: the full product of configurations
#: is seconds of numpy, and the weather window's and the measured motions' workers (at
#: :data:`NICENESS`) must not wait behind it on a busy computer (docs/planning.md)
ADVICE_NICENESS = 15
#: glibc's malloc in the advice's worker keeps freed arrays of up to 64 MiB on its heap
#: (and up to 256 MiB free there before it gives memory back): the full product's
#: arrays of a few MB a block are then not mapped and faulted in anew at each block and
#: each advice (0.05-0.08 s of a call's 0.85-1.05 s; BENCHMARKS.md); the worker keeps
#: the product's peak (about 180 MB) between advices. Other C libraries ignore them.
ADVICE_MALLOC = {'MALLOC_MMAP_THRESHOLD_': '67108864', 'MALLOC_TRIM_THRESHOLD_': '268435456'}

_MODEL: Any = None                      # the worker's copy of the node's model
#: held while a worker is spawned with its task's variables in ``os.environ``: the spawn
#: start method gives a child the parent's environment of that moment and takes no env
#: of its own (multiprocessing.util.spawnv_passfds), so the variables are set for the
#: spawn only; the lock keeps two workers (the advice's and the windows') from being
#: spawned at once, each with the other's environment
SPAWN_LOCK = threading.Lock()


@contextlib.contextmanager
def spawn_environment(environment: Mapping[str, str]) -> Iterator[None]:
    """Hold :data:`SPAWN_LOCK` with ``environment`` in ``os.environ``; restore it after."""
    with SPAWN_LOCK:
        saved = {k: os.environ.get(k) for k in environment}
        os.environ.update(environment)
        try:
            yield
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v


def process_cpu_s(pid: Optional[int]) -> Optional[float]:
    """Return the CPU seconds (user and system) process ``pid`` has used, or None."""
    if pid is None:
        return None
    try:
        with open(f'/proc/{pid}/stat', 'rb') as f:
            stat = f.read()
    except OSError:
        return None
    # the command (field 2) is in parentheses and may hold spaces: count after it
    fields = stat[stat.rindex(b')') + 2:].split()
    try:
        return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')
    except (IndexError, ValueError):
        return None


def _start_worker(model: Any, parent_pid: int, niceness: int = NICENESS) -> None:
    """Run in the worker when it starts: keep the model, leave SIGINT to the node."""
    global _MODEL
    _MODEL = model
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.nice(niceness)

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(PARENT_CHECK_S)
        os._exit(0)                     # the node is gone (killed): so is its worker

    threading.Thread(target=watch, name='fc_monitor_advice_watch', daemon=True).start()


def _advise(request: Any) -> str:
    """Run in the worker: the advice sentence of one request."""
    from fc_monitor.monitor.advice_cache import work_out
    return work_out(request, _MODEL)


def work_window(request: Any) -> Any:
    """Run in the worker: one window of measured motions (issue 24, a WindowResult)."""
    from fc_monitor.measured.window import work_out_window
    return work_out_window(request, _MODEL)


def work_weather(request: Any) -> Any:
    """Run in the worker: the weather window of a forecast (issue 23, a WeatherWindow)."""
    from fc_monitor.monitor.weather import work_out_weather
    return work_out_weather(request, _MODEL)


@dataclass
class _Job:
    key: Any
    args: tuple
    future: Optional[Future] = None
    started_s: float = 0.0
    attempt: int = 1
    started_cpu_s: Optional[float] = None      # the worker's CPU time when it started


class AdviceProcess:
    """
    Work the advice out in a worker process; the node's side of it.

    Parameters
    ----------
    model : CraneModel
        The node's model, sent once to the worker.
    notify : callable
        Called (from a thread of the pool) when :meth:`take` has something.
    warn : callable, optional
        ``warn(sentence)``: a restart or a failure (the node logs it), on the caller's
        thread of :meth:`take` or :meth:`submit`.
    task : callable, optional
        What the worker runs on a request (a module-level function of this module); the
        default, the advice. :func:`work_window` for the measured motions' windows.
    environment : dict, optional
        Variables the worker starts with (``OPENBLAS_NUM_THREADS``: numpy reads it as
        it loads, before any initializer could set it).
    timeout_s : float, optional
        A computation that has used more of the worker's CPU time is taken for hung
        (default :data:`TIMEOUT_S`; the weather window of 10 days takes 2.6-5 s).
    niceness : int, optional
        Added to the worker's niceness as it starts (default :data:`NICENESS`; the
        advice on limits :data:`ADVICE_NICENESS`).
    start_now : bool, optional
        Start the worker now (default), or at :meth:`start` or the first request: the
        measured motions' worker waits for the first IMU sample (a node without IMUs
        keeps no idle interpreter of half a second's CPU and tens of MiB).
    name, what : str, optional
        The status's name (default :data:`STATUS_ADVICE`) and what it says is worked out
        (default 'Advice').

    """

    def __init__(self, model: Any, notify: Callable[[], None],
                 warn: Callable[[str], None] = lambda text: None,
                 task: Callable[[Any], Any] = _advise,
                 environment: Optional[dict] = None,
                 timeout_s: float = TIMEOUT_S, niceness: int = NICENESS,
                 start_now: bool = True, name: str = STATUS_ADVICE,
                 what: str = 'Advice') -> None:
        self._task = task
        self._name = name
        self._what = what
        self._niceness = int(niceness)
        self._timeout_s = timeout_s
        self._environment = dict(environment or {})
        self._model = model
        self._notify = notify
        self._warn = warn
        self._context = multiprocessing.get_context('spawn')
        self._done: deque = deque()
        self._hung: List[Tuple[Any, Any, str]] = []     # hung requests, for take()
        self._running: Optional[_Job] = None
        self._next: Optional[_Job] = None
        self._closed = False
        self.pid: Optional[int] = None
        self.asked = 0
        self.computed = 0
        self.failed = 0
        self.restarts = 0
        self.last_duration_s: Optional[float] = None
        self.last_error = ''
        self.last_restart = ''
        self._last_restart_s: Optional[float] = None
        self._pool: Optional[ProcessPoolExecutor] = None
        if start_now:
            self._new_pool()

    # -- the node's calls (on its executor) ----------------------------------------

    def start(self) -> None:
        """Start the worker if it is not started (``start_now`` False), else nothing."""
        if self._pool is None and not self._closed:
            self._new_pool()

    def submit(self, request: Any) -> None:
        """Ask for the advice of a request (it runs now, or after the current one)."""
        if self._closed:
            return
        self.asked += 1
        job = _Job(request.key, (request,))
        if self._running is None:
            self._start(job)
        else:
            self._next = job                  # the latest request only

    def take(self) -> List[Tuple[tuple, Any, str]]:
        """
        Return what has finished: (key, sentence or None, why it failed) per request.

        A worker that died is replaced here, and its request submitted once more.
        """
        out, self._hung = self._hung, []
        while self._done:
            job = self._done.popleft()
            if job is not self._running:
                continue                      # superseded (its worker was replaced)
            self._running = None
            future = job.future
            if future.cancelled():
                continue
            err = future.exception()
            if err is None:
                self.computed += 1
                self.last_duration_s = time.monotonic() - job.started_s
                out.append((job.key, future.result(), ''))
            elif isinstance(err, BrokenProcessPool):
                self._restart(f'the advice process {self.pid} ended during a computation '
                              f'(killed or crashed)')
                if job.attempt < MAX_ATTEMPTS:
                    self._start(_Job(job.key, job.args, attempt=job.attempt + 1))
                else:
                    out.append((job.key, None, self._failure(
                        f'the advice process ended {MAX_ATTEMPTS} times on one request')))
            else:
                out.append((job.key, None, self._failure(f'{type(err).__name__}: {err}')))
        if self._running is None and self._next is not None and not self._closed:
            job, self._next = self._next, None
            self._start(job)
        return out

    def check(self) -> None:
        """
        Replace a worker whose computation is hung; :meth:`take` returns it as a failure.

        Hung: it has used more than the timeout of the worker's CPU time, or run
        :data:`WALL_FACTOR` times the timeout of wall time (the timeout where the
        worker's CPU time cannot be read).
        """
        job = self._running
        if job is None or self._closed:
            return
        wall = time.monotonic() - job.started_s
        cpu = process_cpu_s(self.pid)
        if job.started_cpu_s is None:
            job.started_cpu_s = cpu           # the worker's pid was not known at the start
        if cpu is not None and job.started_cpu_s is not None:
            used = cpu - job.started_cpu_s
            if used <= self._timeout_s and wall <= WALL_FACTOR * self._timeout_s:
                return
            how = (f'used {used:.3g} s of CPU (more than {self._timeout_s:g} s)'
                   if used > self._timeout_s else
                   f'ran {wall:.3g} s using {used:.3g} s of CPU (stopped?)')
        elif wall <= self._timeout_s:
            return
        else:
            how = f'computed longer than {self._timeout_s:g} s'
        self._running = None
        reason = f'the advice process {self.pid} {how} on one request'
        self._restart(reason)
        self._hung.append((job.key, None, self._failure(f'{reason}: taken for hung')))
        if self._next is not None:
            job, self._next = self._next, None
            self._start(job)
        self._notify()                        # the failure is for take()

    def status(self, hardware_id: str) -> Status:
        """Say what the worker did, as ``fc_monitor: advice`` or the name it was given."""
        running = self._running
        cpu = process_cpu_s(self.pid) if running is not None else None
        running_cpu = ('' if cpu is None or running.started_cpu_s is None
                       else f'{cpu - running.started_cpu_s:.3g}')
        values = (('pid', '' if self.pid is None else str(self.pid)),
                  ('asked', str(self.asked)),
                  ('computed', str(self.computed)), ('failed', str(self.failed)),
                  ('restarts', str(self.restarts)),
                  ('running', 'true' if running is not None else 'false'),
                  ('running_for_s', '' if running is None
                   else f'{time.monotonic() - running.started_s:.3g}'),
                  ('running_cpu_s', running_cpu),
                  ('last_duration_s', '' if self.last_duration_s is None
                   else f'{self.last_duration_s:.3g}'),
                  ('last_error', self.last_error), ('last_restart', self.last_restart))
        recent = (self._last_restart_s is not None
                  and time.monotonic() - self._last_restart_s <= RESTART_WARN_S)
        if recent:
            return Status(Level.WARN, self._name,
                          f'{self._what}: worker restarted {self.restarts} time(s), '
                          f'latest: {self.last_restart}; alerts go on.', hardware_id, values)
        took = '' if self.last_duration_s is None else \
            f', the latest in {self.last_duration_s:.2f} s'
        where = ('not started: nothing asked yet' if self._pool is None
                 else 'starting' if self.pid is None else f'process {self.pid}')
        return Status(Level.OK, self._name, f'{self._what} worked out in a process of its own '
                      f'({where}): {self.computed} so far{took}.', hardware_id, values)

    def close(self) -> None:
        """Stop the worker now (a computation under way is not waited for)."""
        self._closed = True
        self._next = None
        self._stop(self._pool)

    # -- internals ---------------------------------------------------------------

    def _new_pool(self) -> None:
        pool = ProcessPoolExecutor(max_workers=1, mp_context=self._context,
                                   initializer=_start_worker,
                                   initargs=(self._model, os.getpid(), self._niceness))
        self.pid = None
        self._pool = pool
        # the worker starts now (not at the first alert) and says who it is; it is
        # spawned with the environment of this moment, the task's variables added
        with spawn_environment(self._environment):
            # ProcessPoolExecutor spawns its worker within submit, on this thread
            pool.submit(os.getpid).add_done_callback(lambda f, p=pool: self._started(p, f))

    def _started(self, pool: ProcessPoolExecutor, future: Future) -> None:
        if pool is self._pool and not future.cancelled() and future.exception() is None:
            self.pid = future.result()

    def _start(self, job: _Job) -> None:
        self.start()                           # at the first request (start_now False)
        for _ in range(MAX_ATTEMPTS):
            try:
                job.future = self._pool.submit(self._task, *job.args)
                break
            except (BrokenProcessPool, RuntimeError):     # the worker died while idle
                self._restart(f'the advice process {self.pid} ended while idle')
        else:                                   # pragma: no cover - spawn itself fails
            self._failure('the advice process does not start')
            return
        job.started_s = time.monotonic()
        job.started_cpu_s = process_cpu_s(self.pid)
        self._running = job
        job.future.add_done_callback(lambda f, j=job: self._finished(j))

    def _finished(self, job: _Job) -> None:
        """Run on a thread of the pool: queue the job for :meth:`take`."""
        if self._closed:
            return
        self._done.append(job)
        self._notify()

    def _restart(self, reason: str) -> None:
        self.restarts += 1
        self.last_restart = bounded(reason)
        self._last_restart_s = time.monotonic()
        self._warn(f'advice: {reason}; starting a new one (restart {self.restarts})')
        old, self._pool = self._pool, None
        self._stop(old)
        self._new_pool()

    def _failure(self, reason: str) -> str:
        self.failed += 1
        self.last_error = bounded(reason)
        self._warn(f'advice failed: {reason}')
        return self.last_error

    @staticmethod
    def _stop(pool: Optional[ProcessPoolExecutor]) -> None:
        """Kill the pool's worker and let its threads end, without waiting for a result."""
        if pool is None:
            return
        # CPython keeps the workers in _processes (Python 3.14 adds kill_workers())
        processes = list((getattr(pool, '_processes', None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            if process.is_alive():
                process.kill()
        for process in processes:
            process.join(5.0)
        pool.shutdown(wait=True)
