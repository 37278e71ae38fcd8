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
def fc_monitor():
    """Call ``fc-monitor ARGS...``; return the completed process (text output)."""
    def run(*args, timeout=120):
        exe = BIN / 'fc-monitor'
        cmd = [str(exe)] if exe.exists() else [sys.executable, '-m', 'fc_monitor.cli.main']
        return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True,
                              timeout=timeout, env={**os.environ, 'PYTHONWARNINGS': _WARNINGS})
    return run
