"""
The golden and live == replay tests once more on numpy's next lower SIMD path of this CPU.

Their numbers were computed on another machine, and CI's next machine may have another
CPU: numpy's SIMD code paths differ between CPUs by up to about 1e-13 relative, so the
tests that compare with stored numbers run here a second time with
``NPY_DISABLE_CPU_FEATURES`` naming the highest group numpy dispatches to
(:mod:`simd_path`: AVX-512 -> AVX2 -> baseline), in a pytest of their own (numpy reads
the variable as it loads). It is one test of ``make test``, so that it runs beside the
others on the other worker, not after them all. ``make portable`` runs the same pass
alone.
"""

import os
from pathlib import Path
import subprocess
import sys

import pytest

REPO = Path(__file__).resolve().parent.parent
#: the tests that compare with numbers computed on another machine (Makefile: PORTABLE_TESTS)
PORTABLE_TESTS = ('test/replay/test_golden.py', 'test/replay/test_live_vs_replay.py')


@pytest.mark.dds
@pytest.mark.slow
@pytest.mark.timeout(900)
def test_the_golden_and_live_equals_replay_tests_pass_on_the_lower_simd_path():
    sys.path.insert(0, str(REPO / 'test'))
    try:
        from simd_path import disabled_groups
    finally:
        sys.path.pop(0)
    groups = ' '.join(disabled_groups())
    if not groups:
        pytest.skip('numpy runs its baseline SIMD path only here: no lower path to check')
    # this worker's share of the DDS domains (ROS_DOMAIN_ID, its span) is the nested run's
    # while this test runs: the worker runs nothing else meanwhile
    env = {k: v for k, v in os.environ.items()
           if not k.startswith('PYTEST_') and k != 'NPY_DISABLE_CPU_FEATURES'}
    env['NPY_DISABLE_CPU_FEATURES'] = groups
    done = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider',
                           *PORTABLE_TESTS], cwd=REPO, env=env, capture_output=True,
                          text=True, timeout=880)
    assert done.returncode == 0, (f'NPY_DISABLE_CPU_FEATURES={groups!r}:\n'
                                  + done.stdout[-6000:] + done.stderr[-2000:])
    assert ' passed' in done.stdout and ' failed' not in done.stdout, done.stdout[-2000:]


def test_make_portable_runs_the_same_tests():
    makefile = (REPO / 'Makefile').read_text(encoding='utf-8')
    (line,) = [x for x in makefile.splitlines() if x.startswith('PORTABLE_TESTS :=')]
    assert tuple(line.split(':=', 1)[1].split()) == PORTABLE_TESTS
