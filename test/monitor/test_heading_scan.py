"""The live worst-heading scan in one solve: what solving each heading on its own gives."""

from dataclasses import replace
import importlib
from pathlib import Path

from fc_monitor.assessment import jonswap
from fc_monitor.model import Configuration, geometry, load_model, solve_batch
from fc_monitor.monitor.live_response import (held_utilisations, live_prediction,
                                              LiveState, SCAN_HEADINGS_DEG, worst_index)
from fc_monitor.response import ResponseSettings, system
import numpy as np
import pytest

predict_module = importlib.import_module('fc_monitor.response.predict')
CONSISTENT_FILE = Path(__file__).resolve().parents[2] / 'config' / 'omae2011_consistent.yaml'


@pytest.fixture(scope='module')
def consistent():
    """Load the consistent model (barge excitation over headings)."""
    return load_model(CONSISTENT_FILE)


def one_by_one(model, geo, modes, omega, headings, sea, settings, sigma0):
    """Return the utilisations of the scan as it was: one solve_core per heading."""
    held = replace(settings, max_drag_iterations=1)
    return np.array([predict_module.max_utilisation(predict_module.solve_core(
        model, geo, modes, omega, h, sea, held, True, sigma0=sigma0).utilisation)
        for h in headings])


@pytest.mark.parametrize('slew_deg, wire_m, sea, settings, converged_drag', [
    (90.0, 12.837, jonswap(2.0, 27.06, 3.3), ResponseSettings(), True),     # swell, wet
    (30.0, 25.0, jonswap(1.0, 8.0, 3.3), ResponseSettings(extra_zeta=0.02), True),
    (180.0, 12.0, jonswap(1.0, 8.0, 3.3), ResponseSettings(drag=False), False),
    (135.0, 20.0, jonswap(1.5, 12.0, 2.0), ResponseSettings(), False),      # sigma0 None
])
def test_held_utilisations_are_those_of_one_solve_per_heading(
        consistent, slew_deg, wire_m, sea, settings, converged_drag):
    geo = geometry(consistent, slew_deg, wire_m)
    modes = solve_batch(consistent, geo, settings.formulation)
    omega = system.frequency_grid(consistent, modes.omega_rad_s[0])
    sigma0 = None
    if converged_drag:
        sigma0 = predict_module.solve_core(consistent, geo, modes, omega, 0.0, sea, settings,
                                           True).sol.sigma_u
    expected = one_by_one(consistent, geo, modes, omega, SCAN_HEADINGS_DEG, sea, settings,
                          sigma0)
    got = held_utilisations(consistent, geo, modes, omega, SCAN_HEADINGS_DEG, sea, settings,
                            sigma0)
    assert got.shape == (24,) and np.all(expected > 0.0)
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=0.0)
    # the same worst heading: mirror headings of a symmetric configuration tie but for
    # their last bits (which BLAS threads or a SIMD path change), the first of a tie
    assert worst_index(got) == worst_index(expected)
    pair = (SCAN_HEADINGS_DEG[5], SCAN_HEADINGS_DEG[6])            # a recompute's two
    np.testing.assert_allclose(
        held_utilisations(consistent, geo, modes, omega, pair, sea, settings, sigma0),
        expected[5:7], rtol=1e-12, atol=0.0)


def test_the_live_worst_heading_is_the_one_of_the_scan_one_by_one(consistent):
    sea, settings = jonswap(1.5, 9.0, 3.3), ResponseSettings()
    cfg = Configuration(slew_deg=60.0, wire_length_m=15.0)
    _, state = live_prediction(consistent, cfg, sea, None, settings, LiveState(),
                               full_scan=True)
    geo = geometry(consistent, cfg.slew_deg, cfg.wire_length_m)
    modes = solve_batch(consistent, geo, settings.formulation)
    omega = system.frequency_grid(consistent, modes.omega_rad_s[0])
    pred, _ = live_prediction(consistent, cfg, sea, None, settings, state, full_scan=True)
    expected = one_by_one(consistent, geo, modes, omega, SCAN_HEADINGS_DEG, sea, settings,
                          state.sigma_u)
    assert pred.worst_heading
    assert pred.heading_deg == SCAN_HEADINGS_DEG[worst_index(expected)]


def test_a_tie_of_mirror_headings_is_the_first_whatever_the_last_bits():
    u = np.array([1.0, 2.85697645, 1.5, 2.85697645 * (1 + 3e-16), 0.2])
    assert worst_index(u) == 1
    assert worst_index(u[::-1]) == 1            # reversed: the first of the tie again
    assert worst_index([1.0, 2.0, 2.0 * (1 - 1e-6)]) == 1
    assert worst_index([1.0, 2.0 * (1 - 1e-6), 2.0]) == 2       # not a tie: the largest
