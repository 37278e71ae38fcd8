"""Fixtures of the MuJoCo verification tests: the paper's model file named explicitly."""

from pathlib import Path

from fc_monitor.model import load_model
import pytest

REPO = Path(__file__).resolve().parent.parent.parent
#: every number these tests check is for the paper's file, whatever the default model is
PAPER_FILE = REPO / 'config' / 'omae2011_barge.yaml'


@pytest.fixture(scope='session')
def paper_file():
    """Return the path of the paper's model file (config/omae2011_barge.yaml)."""
    return PAPER_FILE


@pytest.fixture(scope='session')
def paper():
    """Return the paper's model, loaded from config/omae2011_barge.yaml."""
    return load_model(PAPER_FILE)
