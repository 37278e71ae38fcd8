"""Fixtures shared by the tests: the shipped model and helpers to make variants of it."""

import copy
import os
from pathlib import Path

from fc_monitor.model import load_model
import pytest
import yaml

# DDS traffic of every test, and of every process a test starts, stays on this machine
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_STATIC_PEERS', None)
os.environ.setdefault('ROS_DOMAIN_ID', str(20 + os.getpid() % 70))

REPO = Path(__file__).resolve().parent.parent
DEFAULT_MODEL_FILE = REPO / 'config' / 'omae2011_barge.yaml'


@pytest.fixture(scope='session')
def paper_model():
    """Load the paper's example as shipped in config/."""
    return load_model(DEFAULT_MODEL_FILE)


@pytest.fixture()
def model_dict():
    """Return a fresh, editable copy of the shipped model file as nested dicts."""
    return copy.deepcopy(_MODEL_DICT)


_MODEL_DICT = yaml.safe_load(DEFAULT_MODEL_FILE.read_text(encoding='utf-8'))
