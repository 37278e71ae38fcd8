"""
The faster paths of the response equal the direct formulas they replaced (round-off only).

Each check computes the old way with the public building blocks of
:mod:`fc_monitor.response.waves` (the 6x6 strip matrices about CG^L mapped with T_L)
and compares at 1e-12 of the largest entry.
"""

from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.model import geometry, solve_batch
from fc_monitor.model.matrices import ACTIVE_DOFS
from fc_monitor.response import system, waves
import numpy as np
import pytest

RTOL = 1e-12


def close(new, old):
    """Assert ``new`` equals ``old`` to RTOL of the largest magnitude of ``old``."""
    new, old = np.asarray(new), np.asarray(old)
    assert new.shape == old.shape
    scale = np.abs(old).max()
    assert scale > 0.0
    assert np.abs(new - old).max() <= RTOL * scale, np.abs(new - old).max() / scale


def old_solve(asm, prep, drag):
    """Solve as before the strip map: 6x6 strip matrices mapped by T_L, per call."""
    t_l = asm.load_transform[:, :, ACTIVE_DOFS]
    t_lt = np.swapaxes(t_l, 1, 2)
    b11 = t_lt @ waves.strip_drag_matrices(asm.strips, drag) @ t_l
    force = asm.wave_force[:, :, ACTIVE_DOFS] + \
        waves.strip_drag_excitation(asm.strips, drag) @ t_l
    z = prep.base - 1j * asm.omega_rad_s[None, :, None, None] * b11[:, None]
    return np.linalg.solve(z, force[..., None])[..., 0], b11, force


def old_sigma(asm, x, weights):
    """Std of the strips' relative velocity the way it was computed before."""
    q_load = x @ np.swapaxes(asm.load_transform[:, :, ACTIVE_DOFS], 1, 2)
    rel = asm.strips.velocity - waves.strip_body_velocity(asm.strips, q_load,
                                                          asm.omega_rad_s)
    w = np.asarray(weights)
    w = w[None, :, None, None] if w.ndim == 1 else w[:, :, None, None]
    return np.sqrt((np.abs(rel) ** 2 * w).sum(axis=1))


@pytest.fixture(scope='module')
def systems(synthetic_model):
    """Three configurations of the synthetic model (wire 8 to 20 m) in a quartering sea."""
    model = synthetic_model
    geo = geometry(model, np.array([0.0, 75.0, 200.0]), np.array([8.0, 12.837, 20.0]))
    modes = solve_batch(model, geo)
    omega = system.frequency_grid(model, modes.omega_rad_s[0])
    asm = system.assemble(model, geo, omega, 30.0)
    return model, asm, system.spectrum_weights(omega, jonswap(2.0, 9.0))


def test_solve_with_the_strip_map_equals_the_6x6_strip_matrices(systems):
    _, asm, weights = systems
    prep = system.prepare(asm)
    rng = np.random.default_rng(3)
    drag = rng.uniform(100.0, 5000.0, asm.strips.length_m.shape + (2,))
    for new, old in zip(prep.solve(drag), old_solve(asm, prep, drag)):
        close(new, old)
    close(prep.drag_damping(drag), old_solve(asm, prep, drag)[1])


def test_sigma_with_the_strip_map_equals_the_strip_kinematics(systems):
    _, asm, weights = systems
    prep = system.prepare(asm)
    drag = np.full(asm.strips.length_m.shape + (2,), 800.0)
    x = prep.solve(drag)[0]
    close(prep.sigma(x, weights), old_sigma(asm, x, weights))
    many = np.stack((weights, 0.5 * weights, 3.0 * weights))
    close(prep.sigma(x, many), old_sigma(asm, x, many))


def test_one_configuration_broadcast_to_many_seas(systems):
    # allowable_batch: one configuration (N = 1), M drag states
    model, asm, weights = systems
    geo = geometry(model, 75.0, 12.837)
    one = system.assemble(model, geo, asm.omega_rad_s, 30.0)
    prep = system.prepare(one)
    drag = np.random.default_rng(5).uniform(100.0, 5000.0, (4,) + one.strips.length_m.shape[1:]
                                            + (2,))
    for new, old in zip(prep.solve(drag), old_solve(one, prep, drag)):
        close(new, old)


@pytest.mark.parametrize('scale', [0.0, 0.1, 0.7, 1.0, 3.0, 10.0])
def test_low_rank_re_solve_equals_the_full_solve(systems, scale):
    # the drag iteration re-solves by Woodbury on its first solve (system.LowRank)
    _, asm, weights = systems
    prep = system.prepare(asm)
    first = np.full(asm.strips.length_m.shape + (2,), 900.0)
    low_rank = prep.factor(first)
    for new, old in zip(low_rank.first, prep.solve(first)):
        close(new, old)
    rng = np.random.default_rng(7)
    drag = scale * first * rng.uniform(0.5, 1.5, first.shape)
    if scale == 0.0:
        drag = np.zeros_like(first)
    new_x, new_b, new_f = low_rank.solve(drag)
    old_x, old_b, old_f = prep.solve(drag)
    close(new_x, old_x)
    close(new_f, old_f)
    if scale > 0.0:
        close(new_b, old_b)
    else:
        assert not new_b.any()


def test_low_rank_for_many_seas_of_one_configuration(systems):
    model, asm, _ = systems
    geo = geometry(model, 120.0, 10.0)
    prep = system.prepare(system.assemble(model, geo, asm.omega_rad_s, 60.0))
    rng = np.random.default_rng(11)
    shape = (5,) + prep.asm.strips.length_m.shape[1:] + (2,)
    low_rank = prep.factor(rng.uniform(200.0, 2000.0, shape))
    drag = rng.uniform(50.0, 6000.0, shape)
    for new, old in zip(low_rank.solve(drag), prep.solve(drag)):
        close(new, old)


def test_advice_in_chunks_equals_one_batch(synthetic_model, monkeypatch):
    # the lines of the advice are solved in chunks of ADVICE_CHUNK configurations
    from fc_monitor.model import Configuration
    from fc_monitor.response import limit_advice, predict
    sea = jonswap(1.5, 11.0)
    pred = predict(synthetic_model, Configuration(150.0, 12.837), sea, 30.0, allowable=False)
    chunked = limit_advice.advise_limits(synthetic_model, pred, sea)
    assert chunked.sector_slew_deg.size > 4 * limit_advice.ADVICE_CHUNK
    monkeypatch.setattr(limit_advice, 'ADVICE_CHUNK', 10 ** 6)
    whole = limit_advice.advise_limits(synthetic_model, pred, sea)
    for name in ('sector_utilisation', 'wire_utilisation', 'heading_utilisation'):
        a, b = getattr(chunked, name), getattr(whole, name)
        assert np.array_equal(np.isnan(a), np.isnan(b))
        assert np.isfinite(b).sum() > 10
        close(a[np.isfinite(a)], b[np.isfinite(b)])
    assert chunked.sentence == whole.sentence
