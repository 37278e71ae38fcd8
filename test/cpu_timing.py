"""
Where the test suite's CPU goes: a pytest plugin, and the table of what it measured.

``make test-cpu`` runs every test with this plugin (``-p cpu_timing``): each worker
writes, per test, the CPU seconds of its own process and of the child processes it has
reaped (the commands and nodes a test starts and ends), and the wall time, to
``build/test_cpu/<pid>.json``. Run as a script, it prints the tests and files that cost
the most. CPU time, unlike wall time, hardly changes with the machine's load: it says
what to make cheaper to bring ``make test`` within its budget (docs/development.md).
"""

import json
import os
from pathlib import Path
import resource
import sys
import time

import pytest

OUT = Path(__file__).resolve().parents[1] / 'build' / 'test_cpu'
_rows = []


def _cpu():
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, children.ru_utime + children.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    own, children = _cpu()
    wall = time.perf_counter()
    yield
    own2, children2 = _cpu()
    _rows.append((item.nodeid, own2 - own, children2 - children, time.perf_counter() - wall))


def pytest_unconfigure(config):
    if _rows:
        OUT.mkdir(parents=True, exist_ok=True)
        (OUT / f'{os.getpid()}.json').write_text(json.dumps(_rows), encoding='utf-8')


def report(folder: Path, top: int = 40) -> str:
    """Return the table of the most costly tests and files measured into ``folder``."""
    rows = []
    for path in sorted(folder.glob('*.json')):
        rows += json.loads(path.read_text(encoding='utf-8'))
    if not rows:
        return f'{folder}: no measurements (run make test-cpu)'
    own = sum(r[1] for r in rows) / 60.0
    children = sum(r[2] for r in rows) / 60.0
    lines = [f'{len(rows)} tests: CPU {own + children:.1f} min ({own:.1f} in the test '
             f'processes, {children:.1f} in the processes they started), wall '
             f'{sum(r[3] for r in rows) / 60.0:.1f} min summed over the workers', '',
             f'the {top} most costly tests (CPU s, wall s):']
    for nodeid, a, b, wall in sorted(rows, key=lambda r: -(r[1] + r[2]))[:top]:
        lines.append(f'{a + b:7.1f} {wall:7.1f}  {nodeid}')
    files = {}
    for nodeid, a, b, _ in rows:
        name = nodeid.split('::')[0]
        files[name] = files.get(name, 0.0) + a + b
    lines += ['', f'the {top} most costly files (CPU s):']
    lines += [f'{cpu:7.1f}  {name}' for name, cpu in sorted(
        files.items(), key=lambda kv: -kv[1])[:top]]
    return '\n'.join(lines)


if __name__ == '__main__':
    print(report(Path(sys.argv[1]) if len(sys.argv) > 1 else OUT))
