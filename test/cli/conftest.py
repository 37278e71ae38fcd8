"""Run ``fc-monitor`` as a person would: a separate process, its output and exit code."""

import os
from pathlib import Path
import subprocess
import sys

import pytest

BIN = Path(sys.executable).parent
#: our warnings are errors; rosidl's parser (lark) imports modules Python 3.11 deprecates
_WARNINGS = 'error,ignore:module:DeprecationWarning'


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


@pytest.fixture()
def fc_monitor():
    """Call ``fc-monitor ARGS...``; return the completed process (text output)."""
    def run(*args, timeout=120):
        exe = BIN / 'fc-monitor'
        cmd = [str(exe)] if exe.exists() else [sys.executable, '-m', 'fc_monitor.cli.main']
        return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True,
                              timeout=timeout, env={**os.environ, 'PYTHONWARNINGS': _WARNINGS})
    return run
