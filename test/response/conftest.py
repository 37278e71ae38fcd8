"""
Fixtures of the response tests: models with barge hydrodynamic data.

``synthetic_model`` is the paper's crane with the pile as a uniform tube (its own mass,
strip-theory added mass by immersion) and a barge frequency table built here: own mass
0.6 of the paper's total, A = 0.4 of it at every frequency, a diagonal radiation
damping and the Froude-Krylov force of a 70 m x 32.7 m box (its waterplane is the
paper's heave stiffness) for headings 0 to 180 deg. It exercises the assembly and the
statistics independently of the Capytaine data; the physics checks on real barge data
use the consistent model of config/ (``consistent_model``).
"""

import copy
from dataclasses import replace
from pathlib import Path

from fc_monitor.model import load_model, model_from_dict
from fc_monitor.model.modelfile import FrequencyTable
from fc_monitor.response import has_excitation
import numpy as np
import pytest
import yaml

REPO = Path(__file__).resolve().parent.parent.parent
PAPER_FILE = REPO / 'config' / 'omae2011_barge.yaml'
CONSISTENT_FILE = REPO / 'config' / 'omae2011_consistent.yaml'

BOX_LENGTH_M = 70.0
BOX_BREADTH_M = 2.3e7 / (1025.0 * 9.81 * BOX_LENGTH_M)
BOX_DRAUGHT_M = 3.0
#: The waterplane centroid ahead of CG^C that the paper's heave-pitch stiffness
#: C35 = -rho g int x dA = -1.2e7 N implies, m.
BOX_CENTRE_X_M = 1.2e7 / (1025.0 * 9.81 * BOX_LENGTH_M * BOX_BREADTH_M)


def _box_froude_krylov(omega, headings_deg, rho=1025.0, g=9.81):
    """Froude-Krylov force (h, n, 6) on the bottom and ends of a box, about (0, 0, 0)."""
    k = omega ** 2 / g
    x, wx = np.polynomial.legendre.leggauss(24)
    y, wy = np.polynomial.legendre.leggauss(24)
    x = x * BOX_LENGTH_M / 2.0 + BOX_CENTRE_X_M
    y = y * BOX_BREADTH_M / 2.0
    wx = wx * BOX_LENGTH_M / 2.0
    wy = wy * BOX_BREADTH_M / 2.0
    out = np.zeros((len(headings_deg), len(omega), 6), dtype=complex)
    for i, h in enumerate(headings_deg):
        b = np.radians(h + 180.0)
        ex = np.exp(1j * k[:, None] * x[None, :] * np.cos(b))          # (n, 24)
        ey = np.exp(1j * k[:, None] * y[None, :] * np.sin(b))
        bottom = rho * g * np.exp(-k * BOX_DRAUGHT_M)                    # pressure / m amplitude
        ix, iy = ex @ wx, ey @ wy
        ixx, iyy = ex @ (wx * x), ey @ (wy * y)
        out[i, :, 2] = bottom * ix * iy
        out[i, :, 3] = bottom * ix * iyy
        out[i, :, 4] = -bottom * ixx * iy
        depth = rho * g * (1.0 - np.exp(-k * BOX_DRAUGHT_M)) / np.where(k > 0, k, 1.0)
        half_l = np.exp(1j * k * BOX_LENGTH_M / 2.0 * np.cos(b))
        centre = np.exp(1j * k * BOX_CENTRE_X_M * np.cos(b))
        half_b = np.exp(1j * k * BOX_BREADTH_M / 2.0 * np.sin(b))
        out[i, :, 0] = depth * iy * centre * (1.0 / half_l - half_l)
        out[i, :, 1] = depth * ix * (1.0 / half_b - half_b)
    return out


def synthetic_table(total):
    """Return a FrequencyTable for a barge of total mass matrix ``total``."""
    omega = np.linspace(0.05, 4.0, 80)
    own = 0.6 * total
    added = np.repeat((0.4 * total)[None], len(omega), axis=0)
    stiff = np.array([0.0, 0.0, 2.3e7, 1.6e9, 1.2e10, 0.0])
    diag = np.diag(total)
    b = np.where(stiff > 0, 2.0 * 0.08 * np.sqrt(stiff * diag), 0.1 * diag)
    damping = np.repeat(np.diag(b)[None], len(omega), axis=0)
    headings = np.arange(0.0, 181.0, 15.0)
    return FrequencyTable(own, omega, added, damping, headings,
                          _box_froude_krylov(omega, headings))


def tube_model_dict():
    """Return the paper's model with the pile as a tube of 1.98 m: own mass + strip theory."""
    data = yaml.safe_load(PAPER_FILE.read_text(encoding='utf-8'))
    load = data['load']
    del load['total_mass_matrix']
    load['diameter_m'] = 1.98
    load['added_mass'] = {'method': 'strip_theory'}
    return data


@pytest.fixture(scope='session')
def synthetic_model():
    """Return the paper's crane, a tube pile and the synthetic barge table."""
    model = model_from_dict(copy.deepcopy(tube_model_dict()), 'synthetic')
    return replace(model, barge_added_mass_by_frequency=synthetic_table(model.barge_mass_matrix))


@pytest.fixture(scope='session')
def consistent_model():
    """Return the consistent model of config/ with Capytaine data (the default model)."""
    assert CONSISTENT_FILE.is_file(), f'{CONSISTENT_FILE} is missing: `make model` writes it'
    model = load_model(CONSISTENT_FILE)
    assert has_excitation(model), 'the consistent model must carry the barge excitation'
    return model
