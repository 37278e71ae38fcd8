"""
Fixtures shared by the tests: the shipped model and ``fc-monitor`` as a person runs it.

Also variants of the model file, and the check of a refused command (exit 2, one line).
"""

import copy
import os
from pathlib import Path
import subprocess
import sys

from fc_monitor.model import load_model
import pytest
import yaml

# DDS traffic of every test, and of every process a test starts, stays on this machine
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_STATIC_PEERS', None)
os.environ.setdefault('ROS_DOMAIN_ID', str(20 + os.getpid() % 70))

REPO = Path(__file__).resolve().parent.parent
DEFAULT_MODEL_FILE = REPO / 'config' / 'omae2011_barge.yaml'
BIN = Path(sys.executable).parent
#: our warnings are errors; rosidl's parser (lark) imports modules Python 3.11 deprecates
_WARNINGS = 'error,ignore:module:DeprecationWarning'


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
