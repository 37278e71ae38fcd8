"""Fixtures of the MuJoCo verification tests: the paper's model file named explicitly."""

import os
from pathlib import Path
import subprocess
import sys

from fc_monitor.model import load_model
import pytest

REPO = Path(__file__).resolve().parent.parent.parent
#: every number these tests check is for the paper's file, whatever the default model is
PAPER_FILE = REPO / 'config' / 'omae2011_barge.yaml'
BIN = Path(sys.executable).parent
_WARNINGS = 'error,ignore:module:DeprecationWarning'


@pytest.fixture(scope='session')
def paper_file():
    """Return the path of the paper's model file (config/omae2011_barge.yaml)."""
    return PAPER_FILE


@pytest.fixture(scope='session')
def paper():
    """Return the paper's model, loaded from config/omae2011_barge.yaml."""
    return load_model(PAPER_FILE)


@pytest.fixture()
def fc_monitor():
    """Call ``fc-monitor ARGS...`` as a separate process; return it (text output)."""
    def run(*args, timeout=120, python_prefix=None):
        exe = BIN / 'fc-monitor'
        if python_prefix is not None:       # a python -c line that runs the entry point
            cmd = [sys.executable, '-c', python_prefix]
        else:
            cmd = [str(exe)] if exe.exists() else [sys.executable, '-m', 'fc_monitor.cli.main']
        return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True,
                              timeout=timeout, cwd=REPO,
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
