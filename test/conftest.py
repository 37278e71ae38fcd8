"""
Fixtures shared by the tests: the shipped model and ``fc-monitor`` as a person runs it.

Also variants of the model file, the check of a refused command (exit 2, one line), and
:class:`Processes`: every long-running process a test starts (``play --loop``, an
interrupted ``replay``, the live node and its peer), ended when the test ends, passed or
failed.
"""

import copy
import os
from pathlib import Path
import select
import signal
import subprocess
import sys
import time

from fc_monitor.model import load_model
from fc_monitor.ros.harness import (DOMAIN_SPAN_ENV, next_graph, NodeProcess, Peer,
                                    worker_domains)
import pytest
import yaml

# DDS traffic of every test, and of every process a test starts, stays on this machine
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_STATIC_PEERS', None)
os.environ.setdefault('ROS_DOMAIN_ID', str(20 + os.getpid() % 70))
# pytest -n (make test): each worker has its own share of the DDS domains, so that two
# tests running at once never share one (a node of one would answer the other's peer on
# /diagnostics); the graphs of a worker step through its share (harness.next_graph)
_WORKER = os.environ.get('PYTEST_XDIST_WORKER', '')
if _WORKER.startswith('gw'):
    _first, _span = worker_domains(_WORKER,
                                   int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1')))
    os.environ['ROS_DOMAIN_ID'] = str(_first)
    os.environ[DOMAIN_SPAN_ENV] = str(_span)

# the tests that stop a command with Ctrl-C (SIGINT) need it to reach the command: a
# shell that starts the tests in the background (`make test &`, nohup) ignores SIGINT in
# them, and every process they start would inherit that (exec keeps an ignored signal
# ignored, a handled one is reset to its default)
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

REPO = Path(__file__).resolve().parent.parent
DEFAULT_MODEL_FILE = REPO / 'config' / 'omae2011_barge.yaml'
BIN = Path(sys.executable).parent
#: our warnings are errors; rosidl's parser (lark) imports modules Python 3.11 deprecates
_WARNINGS = 'error,ignore:module:DeprecationWarning'

#: the fixtures that start the live node and its peer: a test that uses one is ``dds``
#: (no folder is all DDS: test/ros also holds the decisions thread's and the refusals
#: of fc-monitor run; the other tests that start rclpy are marked where they are)
NODE_FIXTURES = ('graph', 'node_graph', 'started')


def pytest_collection_modifyitems(config, items):
    """
    Mark ``dds`` every test that uses a fixture starting the node; run slow files first.

    The files that hold a ``slow`` test run before the others, each whole and in its
    order (its module fixtures made once): pytest -n hands each worker a run of tests in
    this order, and a long test left for the end keeps one worker busy while the other
    has nothing more to do (``make test``'s last minute, before).
    """
    for item in items:
        if any(name in item.fixturenames for name in NODE_FIXTURES):
            item.add_marker(pytest.mark.dds)
    slow = {item.path for item in items if item.get_closest_marker('slow') is not None}
    items[:] = sorted(items, key=lambda item: item.path not in slow)      # stable


@pytest.fixture(scope='session')
def paper_model():
    """Load the paper's example as shipped in config/."""
    return load_model(DEFAULT_MODEL_FILE)


@pytest.fixture()
def model_dict():
    """Return a fresh, editable copy of the shipped model file as nested dicts."""
    return copy.deepcopy(_MODEL_DICT)


_MODEL_DICT = yaml.safe_load(DEFAULT_MODEL_FILE.read_text(encoding='utf-8'))


@pytest.fixture()
def fc_monitor():
    """
    Call ``fc-monitor ARGS...`` as a separate process; return it (text output).

    From the repository's root unless ``cwd`` is given; ``python_prefix``: a ``python -c``
    line that runs the entry point instead of the installed script.
    """
    def run(*args, timeout=120, cwd=REPO, python_prefix=None):
        exe = BIN / 'fc-monitor'
        if python_prefix is not None:
            cmd = [sys.executable, '-c', python_prefix]
        else:
            cmd = [str(exe)] if exe.exists() else [sys.executable, '-m', 'fc_monitor.cli.main']
        return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True,
                              timeout=timeout, cwd=cwd,
                              env={**os.environ, 'PYTHONWARNINGS': _WARNINGS})
    return run


@pytest.fixture()
def refused():
    """Check a refused command: exit 2, nothing on stdout, one sentence naming ``words``."""
    def check(out, *words):
        assert out.returncode == 2, out.stdout + out.stderr
        assert out.stdout == ''
        for word in words:
            assert word in out.stderr, out.stderr
        assert 'Traceback' not in out.stderr
        assert len(out.stderr.strip().splitlines()) == 1, out.stderr
    return check


class Processes:
    """
    The long-running processes of one test; whatever still runs at the end is ended.

    :meth:`popen` starts a command in a session of its own, so that ending it at the
    end also ends what it started (a Dask worker, the node's advice process);
    :meth:`graph` starts the live node (:class:`fc_monitor.ros.harness.NodeProcess`)
    and its :class:`~fc_monitor.ros.harness.Peer`. :meth:`end` (the fixture's teardown)
    closes every peer, stops every node (SIGINT, then SIGKILL after 15 s) and kills
    every other process group still running.
    """

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self._popened = []
        self._graphs = []
        self._read = {}
        self._seen = {}

    def popen(self, args, **options) -> subprocess.Popen:
        """Start ``args`` (``subprocess.Popen`` options) in a new session; return it."""
        options.setdefault('start_new_session', True)
        proc = subprocess.Popen([str(a) for a in args], **options)
        self._popened.append((proc, options['start_new_session']))
        return proc

    def graph(self, parameters=None, *, wait=True, folder=None, **node_options):
        """
        Start the node (``-p`` ``parameters``) and its peer on a graph of their own.

        ``node_options`` go to :class:`~fc_monitor.ros.harness.NodeProcess`; its
        ``command`` (another command line) may be a function of the graph's namespace.
        With ``wait``, return once the node's first alert has arrived.
        """
        domain, namespace = next_graph()
        if callable(node_options.get('command')):
            node_options['command'] = node_options['command'](namespace)
        node = NodeProcess(domain, namespace, parameters or {}, folder or self.folder,
                           **node_options)
        try:
            peer = Peer(domain, namespace)
        except BaseException:
            node.stop()
            raise
        self._graphs.append((node, peer))
        if wait:
            assert peer.spin_until(lambda: peer.alerts, 30.0), (
                'the node did not come up:\n' + node.output())
        return node, peer

    def wait_for_line(self, proc: subprocess.Popen, text: str, timeout_s: float = 60.0) -> str:
        """
        Read ``proc``'s standard output until a line holds ``text``; return that line.

        The lines after the one returned are searched by the next call. Fails after
        ``timeout_s`` or when the output ends first. What was read is given back by
        :meth:`communicate`.
        """
        fd = proc.stdout.fileno()
        buffer = self._read.setdefault(proc.pid, bytearray())
        end = time.monotonic() + timeout_s
        while True:
            lines = bytes(buffer).split(b'\n')
            seen = self._seen.get(proc.pid, 0)
            for i, line in enumerate(lines[seen:-1], start=seen):
                if text.encode() in line:
                    self._seen[proc.pid] = i + 1
                    return line.decode(errors='replace')
            self._seen[proc.pid] = len(lines) - 1
            left = end - time.monotonic()
            assert left > 0, f'no line with {text!r} within {timeout_s:g} s: {bytes(buffer)!r}'
            ready, _, _ = select.select([fd], [], [], min(left, 0.5))
            if ready:
                chunk = os.read(fd, 65536)
                assert chunk, (f'the output ended without a line with {text!r} '
                               f'(exit code {proc.wait(10)}): {bytes(buffer)!r}')
                buffer += chunk

    def communicate(self, proc: subprocess.Popen, timeout_s: float = 60.0):
        """Return ``proc``'s (stdout, stderr) once it has ended, with what was read before."""
        stdout, stderr = proc.communicate(timeout=timeout_s)
        before = bytes(self._read.pop(proc.pid, b''))
        self._seen.pop(proc.pid, None)
        if before:
            stdout = (before.decode(errors='replace') if isinstance(stdout, str)
                      else before) + stdout
        return stdout, stderr

    def end(self) -> list:
        """End what still runs; return the command lines that were still running."""
        running = []
        for node, peer in self._graphs:
            try:
                if peer.context.ok():           # not closed by the test already
                    peer.close()
            finally:
                if node.process.poll() is None:
                    running.append(node.command)
                node.stop()
        for proc, own_session in self._popened:
            if proc.poll() is None:
                running.append(proc.args)
            if own_session:
                try:                        # it, and what it started, if still there
                    os.killpg(proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            elif proc.poll() is None:
                proc.kill()
            proc.wait()
            for stream in (proc.stdin, proc.stdout, proc.stderr):
                if stream is not None:
                    stream.close()
        self._graphs.clear()
        self._popened.clear()
        return running


@pytest.fixture()
def processes(tmp_path):
    """Return the :class:`Processes` of this test: all ended when it ends, passed or failed."""
    started = Processes(tmp_path)
    yield started
    started.end()


@pytest.fixture(scope='module')
def module_processes(tmp_path_factory):
    """Return :class:`Processes` for a module's fixtures: all ended after its last test."""
    started = Processes(tmp_path_factory.mktemp('processes'))
    yield started
    started.end()


def _children(pid: int) -> list:
    """Return (pid, command line) of the live processes whose parent is ``pid``."""
    found = []
    for entry in Path('/proc').iterdir():
        try:
            stat = (entry / 'stat').read_text()
            fields = stat[stat.rindex(')') + 2:].split()
            if entry.name.isdigit() and int(fields[1]) == pid and fields[0] != 'Z':
                found.append((int(entry.name), (entry / 'cmdline').read_bytes().replace(
                    b'\0', b' ').decode(errors='replace').strip()))
        except (OSError, ValueError, IndexError):
            continue
    return found


@pytest.fixture(scope='session', autouse=True)
def no_process_outlives_the_tests():
    """At the end of the run, end (and name) any process a test left running."""
    yield
    # multiprocessing's resource tracker, started in this process by the first spawn or
    # semaphore of whichever test ran here first, lives until this process ends (its pipe
    # closes): it is multiprocessing's own helper, not a process a test left behind
    from multiprocessing import resource_tracker
    resource_tracker._resource_tracker._stop()
    left = _children(os.getpid())
    for pid, _ in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    if left:
        lines = '\n'.join(f'  {pid}: {cmd}' for pid, cmd in left)
        raise AssertionError(f'{len(left)} processes the tests started were still running '
                             f'(now killed; start them with the processes fixture):\n{lines}')
