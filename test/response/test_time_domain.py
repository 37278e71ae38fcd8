"""
A time-domain simulation of the same linear system reproduces the predicted statistics.

The sea is a sum of wave components with random phases on a uniform grid of spacing
2 pi / T (T the record length, so the record holds whole periods of every
component). The frequency range is cut into bands; in each band the system
M x'' + B x' + C x = F(t) has the constant coefficients of the band's centre (M own
+ A(omega_c), B(omega_c) + the converged linearized drag, C), is driven by the band's
components of the wave force and stepped exactly for a force linear between samples
(first-order hold, matrix exponential). The bands' motions add up (the system is
linear). The responses are formed from x, x' and x'' in the time domain with the
kinematics of model.md, not with the prediction's response operators; their standard
deviations must match the prediction's within 5 % on average over the seeds.
"""

from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.model import Configuration, geometry
from fc_monitor.model.matrices import ACTIVE_DOFS, load_transform, skew
from fc_monitor.response import predict, RESPONSE_NAMES
from fc_monitor.response import system
import numpy as np
import pytest
import scipy.linalg
import scipy.signal

RECORD_S = 2048.0
DT_S = 0.2
BANDS = 40
SEEDS = (1, 2)


def _band_systems(sol, omega_grid, edges):
    """Per band: FOH discretization matrices and the pieces of x''."""
    n = 11
    phis, g1s, g2s, lows, minvs, masses = [], [], [], [], [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        centre = np.sqrt(lo * hi)
        j = int(np.argmin(np.abs(omega_grid - centre)))
        m = sol.mass[0] + sol.added_mass[0, j]
        b = sol.damping[0, j]
        c = sol.stiffness[0]
        minv = np.linalg.inv(m)
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -minv @ c
        a[n:, n:] = -minv @ b
        bu = np.zeros((2 * n, n))
        bu[n:] = minv
        big = np.zeros((4 * n, 4 * n))
        big[:2 * n, :2 * n] = a * DT_S
        big[:2 * n, 2 * n:3 * n] = bu * DT_S
        big[2 * n:3 * n, 3 * n:] = np.eye(n)
        e = scipy.linalg.expm(big)
        phis.append(e[:2 * n, :2 * n])
        g1s.append(e[:2 * n, 2 * n:3 * n])
        g2s.append(e[:2 * n, 3 * n:])
        lows.append(a[n:])
        minvs.append(minv)
        masses.append(m)
    return (np.array(phis), np.array(g1s), np.array(g2s), np.array(lows), np.array(minvs))


def _synthesize(coefficients, k_lines, n_samples):
    """Re{sum_k c_k exp(-i omega_k t)} on t = 0, dt, ... for one period: (n_samples, ...)."""
    spec = np.zeros((n_samples,) + coefficients.shape[1:], dtype=complex)
    spec[k_lines] = np.conj(coefficients)
    return (np.fft.ifft(spec, axis=0) * n_samples).real


def _simulate(pred, model, heading, seed):
    sol = pred.solution
    omega = sol.omega_rad_s
    geo = geometry(model, pred.slew_deg, pred.wire_length_m)
    asm = system.assemble(model, geo, omega, heading)
    d_omega = 2.0 * np.pi / RECORD_S
    n_samples = int(round(RECORD_S / DT_S))
    k_lines = np.arange(int(np.ceil(omega[0] / d_omega)), int(omega[-1] / d_omega) + 1)
    w = k_lines * d_omega
    sea = jonswap(pred.hs_m, pred.tp_s)
    s = np.interp(w, sea.omega_rad_s, sea.s_m2s_rad, left=0.0, right=0.0)
    amp = np.sqrt(2.0 * s * d_omega) * np.exp(
        1j * np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, len(w)))
    force = np.array([np.interp(w, omega, sol.force[0, :, i].real)
                      + 1j * np.interp(w, omega, sol.force[0, :, i].imag) for i in range(11)]).T
    f_lz = (np.interp(w, omega, asm.load_force[0, :, 2].real)
            + 1j * np.interp(w, omega, asm.load_force[0, :, 2].imag))
    edges = np.geomspace(omega[0] * 0.999, omega[-1] * 1.001, BANDS + 1)
    band_of = np.clip(np.searchsorted(edges, w) - 1, 0, BANDS - 1)
    phi, g1, g2, low, minv = _band_systems(sol, omega, edges)
    # the force of each band on the time grid: (n_samples, BANDS, 11)
    coef = np.zeros((len(w), BANDS, 11), dtype=complex)
    coef[np.arange(len(w)), band_of] = force * amp[:, None]
    u = _synthesize(coef, k_lines, n_samples)
    f_lz_t = _synthesize((f_lz * amp)[:, None], k_lines, n_samples)[:, 0]
    step = np.concatenate((phi, g1 - g2, g2), axis=2)           # on [z, u_k, u_k+1]
    accel = np.concatenate((low, minv), axis=2)                   # x'' from [z, u_k]
    u_next = np.roll(u, -1, axis=0)
    z = np.zeros((BANDS, 22))
    states = np.zeros((n_samples, BANDS, 22))
    for period in range(2):
        for k in range(n_samples):
            states[k] = z
            z = np.einsum('bij,bj->bi', step, np.concatenate((z, u[k], u_next[k]), axis=1))
    x_sum = states[:, :, :11].sum(axis=1)
    a_sum = np.einsum('bij,kbj->ki', accel, np.concatenate((states, u), axis=2))
    return _responses(model, geo, asm, x_sum, a_sum, f_lz_t)


def _responses(model, geo, asm, x11, a11, f_lz):
    """Return the eleven responses from the time series, by the kinematics of model.md."""
    deg = 180.0 / np.pi
    x = np.zeros((len(x11), 12))
    a = np.zeros((len(x11), 12))
    x[:, ACTIVE_DOFS] = x11
    a[:, ACTIVE_DOFS] = a11
    p_c, p_w = geo.p_C[0], geo.p_W[0]
    tip_a = a[:, 0:3] - a[:, 3:6] @ skew(p_c).T
    hook = -x[:, 6:9] @ skew(p_w).T            # the hook's swing under the boom tip
    t_l = load_transform(geo)[0]
    q_l, qdd_l = x @ t_l.T, a @ t_l.T
    m_l = asm.load_own_mass[0] + asm.load_added_mass[0]
    tension = (qdd_l @ m_l[2] + geo.load_heave_stiffness_n_m[0] * q_l[:, 2] - f_lz) / 1000.0
    series = [x[:, 2], x[:, 3] * deg, x[:, 4] * deg, tip_a[:, 0], tip_a[:, 1], tip_a[:, 2],
              hook[:, 0], hook[:, 1], x[:, 9] * deg, x[:, 10] * deg, tension]
    # free drift of the unmoored barge (a transient of zero stiffness) is a slow trend
    return np.array([np.std(scipy.signal.detrend(s)) for s in series])


def _check(model, slew, heading, hs, tp):
    pred = predict(model, Configuration(slew), jonswap(hs, tp), heading)
    td = np.mean([_simulate(pred, model, heading, seed) for seed in SEEDS], axis=0)
    fd = np.array([r.std for r in pred.responses])
    scale = fd.max()
    ratios = {}
    for name, f, t in zip(RESPONSE_NAMES, fd, td):
        if f > 1e-6 * scale:                  # responses the sea moves at all
            ratios[name] = t / f
    bad = {k: round(v, 4) for k, v in ratios.items() if abs(v - 1.0) > 0.05}
    assert not bad, f'time-domain std / frequency-domain std off by more than 5 %: {bad}'
    return ratios


@pytest.mark.timeout(120)
def test_time_domain_reproduces_every_std_synthetic(synthetic_model):
    _check(synthetic_model, 150.0, 30.0, 1.5, 11.0)


@pytest.mark.timeout(120)
def test_time_domain_reproduces_every_std_consistent(consistent_model):
    _check(consistent_model, 150.0, 30.0, 1.5, 11.0)
