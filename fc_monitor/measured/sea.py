"""
The sea from the ship's motion: the wave-buoy analogy with the model's RAOs.

A ship in a long-crested sea S(omega) from theta responds with the cross-spectra
Phi_ij(omega) = H_i(omega, theta) conj(H_j(omega, theta)) S(omega) of its motions i, j
(heave, roll, pitch), H the model's transfer functions. Measured cross-spectra (Welch)
are fitted by a parametric sea: a JONSWAP of Hs, Tp (gamma 3.3) from theta, by least
squares over the upper triangle of the channels' normalized cross-spectral matrix
(Nielsen, "Estimations of on-site directional wave spectra from measured ship
responses", Marine Structures 19, 2006, its parametric method; NetSSE implements the
family). For each (Tp, theta) of a grid the best Hs^2 is linear (closed form); the best
pair is refined by a parabola through its neighbours. Hs is then the one that matches
the channels' variances in the fitted band (measured over model variance, summed over
the channels in m and deg, so that each counts by its size): the least squares weigh
the ordinates squared, so the narrow roll peak, whose few degrees of freedom in a 20 min
record scatter most, would decide it. The cross-spectra, not only the auto-spectra,
decide the direction: roll and heave in phase or not tells port from
starboard, pitch and heave bow from stern.

What it cannot do: a short-crested or bimodal sea is fitted by one long-crested
JONSWAP (its mean direction and the Hs of the whole); waves shorter than the barge
responds to (periods below about 3 s for this 78 m barge) are not seen, nor is their
energy; the RAOs are the model's, so a model that is wrong in roll biases the sea (the
window's work can correct them by the modes it fits, ``correction``; one pass without is
what it does now: the correction scattered Hs more on synthetic truth). Wind on the load
moves the barge too, and is taken for waves.
"""

from dataclasses import dataclass
import math
from typing import Callable, Dict, Optional, Sequence, Tuple

from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.measured.channels import WINDOW_RATE_HZ
from fc_monitor.measured.request import EstimatedSea
from fc_monitor.model.configuration import Configuration, geometry
from fc_monitor.model.matrices import ACTIVE_DOFS
from fc_monitor.model.modelfile import CraneModel
from fc_monitor.model.modes import solve_batch
from fc_monitor.response import system
from fc_monitor.response.waves import has_excitation
import numpy as np
import scipy.signal

#: the channels the sea is estimated from
SEA_CHANNELS = ('barge_heave', 'barge_roll', 'barge_pitch')
#: headings of the RAO table, deg (waves from): the fit refines between them
HEADING_STEP_DEG = 10.0
HEADINGS_DEG = tuple(float(h) for h in np.arange(0.0, 360.0, HEADING_STEP_DEG))
#: peak periods tried, s, and the JONSWAP peak enhancement assumed
TP_GRID_S = tuple(float(t) for t in np.arange(3.5, 22.01, 0.25))
GAMMA = 3.3
#: the frequencies fitted, rad/s (periods 3 to 25 s)
FIT_BAND_RAD_S = (0.25, 2.1)
#: Welch segments of the cross-spectra, s
SEGMENT_S = 256.0
#: Hs is taken from the frequencies where the channels' pooled RAO squared is at least
#: this share of its largest (periods above about 6.5 s for this barge in a 8 s sea)
SEEN_SHARE = 0.05


@dataclass(frozen=True)
class Transfer:
    """The model's transfer functions of the channels at every heading of a table."""

    omega_rad_s: np.ndarray          # (n,)
    headings_deg: np.ndarray         # (K,)
    h: np.ndarray                    # (K, n, m) complex, channel units per m of wave
    channels: Tuple[str, ...]


#: coordinate (of 12) and unit factor of each channel; heave is of the barge's CG
_DOFS = {'barge_heave': (2, 1.0), 'barge_roll': (3, 180.0 / math.pi),
         'barge_pitch': (4, 180.0 / math.pi), 'load_tilt_x': (9, 180.0 / math.pi),
         'load_tilt_y': (10, 180.0 / math.pi)}


def transfer(model: CraneModel, configuration: Configuration, omega_rad_s: np.ndarray,
             roll_damping_ratio: float, channels: Sequence[str] = SEA_CHANNELS,
             headings_deg: Sequence[float] = HEADINGS_DEG,
             formulation: Optional[str] = None) -> Transfer:
    """
    Return the channels' transfer functions at every heading (drag off), one solve.

    The barge's motions hardly depend on the load's drag; with it held off the system
    matrix is the same at every heading and only the wave force changes
    (:func:`fc_monitor.response.system.solve_held`).
    """
    if not has_excitation(model):
        raise ValueError(f"{model.source}: the sea from the motion needs the barge's wave "
                         f'excitation (barge.added_mass_by_frequency)')
    omega = np.asarray(omega_rad_s, dtype=float)
    geo = geometry(model, configuration.slew_deg, configuration.wire_length_m)
    modes = solve_batch(model, geo, formulation)
    asm = system.assemble(model, geo, omega, float(headings_deg[0]), formulation, True)
    extra = system.extra_damping(model, geo, modes, 0.0, roll_damping_ratio)
    prep = system.prepare(asm, extra)
    heads = np.asarray(headings_deg, dtype=float)
    force, strips, _ = system.wave_parts(model, geo, omega, heads,
                                         np.swapaxes(asm.load_transform, 1, 2),
                                         asm.load_added_mass)
    velocities = strips.velocity.reshape(len(heads), len(omega), -1)
    x = system.solve_held(prep, force[:, :, ACTIVE_DOFS], velocities,
                          np.zeros(len(omega)), None, drag=False)              # (K, n, 11)
    x12 = np.zeros(x.shape[:2] + (12,), dtype=complex)
    x12[:, :, ACTIVE_DOFS] = x
    h = np.stack([x12[:, :, _DOFS[c][0]] * _DOFS[c][1] for c in channels], axis=2)
    return Transfer(omega, heads, h, tuple(channels))


def cross_spectra(channels: Dict[str, np.ndarray], names: Sequence[str],
                  rate_hz: float = WINDOW_RATE_HZ,
                  segment_s: float = SEGMENT_S) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return Welch's cross-spectral matrix of the named channels: omega (k,), Phi (k, m, m).

    One-sided, per rad/s; Phi_ij = E[Y_i conj(Y_j)] in the convention of the transfer
    functions (a response Re{H e^{-i omega t}}).
    """
    n = min(len(channels[c]) for c in names)
    nper = int(min(n, round(segment_s * rate_hz)))
    m = len(names)
    omega = None
    phi = None
    for i, a in enumerate(names):
        for j, b in enumerate(names):
            if j < i:
                continue
            f, p = scipy.signal.csd(channels[a][:n], channels[b][:n], fs=rate_hz,
                                    nperseg=nper, detrend='linear')
            if phi is None:
                omega = 2.0 * math.pi * f
                phi = np.zeros((len(f), m, m), dtype=complex)
            # scipy's csd is E[conj(X_a) X_b]; with e^{-i w t} responses that is our Phi_ab
            phi[:, i, j] = p / (2.0 * math.pi)
            phi[:, j, i] = np.conj(phi[:, i, j])
    return omega, phi


def estimate_sea(omega_rad_s: np.ndarray, phi: np.ndarray, table: Transfer,
                 correction: Optional[Callable[[np.ndarray], np.ndarray]] = None,
                 tp_grid_s: Sequence[float] = TP_GRID_S,
                 gamma: float = GAMMA) -> EstimatedSea:
    """
    Fit a long-crested JONSWAP (Hs, Tp, direction) to measured cross-spectra.

    Parameters
    ----------
    omega_rad_s : ndarray, shape (k,)
        Frequencies of ``phi``, rad/s.
    phi : ndarray, shape (k, m, m)
        Measured cross-spectra of ``table.channels`` (:func:`cross_spectra`).
    table : Transfer
        The model's transfer functions (:func:`transfer`), on any grid (interpolated).
    correction : callable, optional
        ``correction(omega) -> (n, m)`` factors on the transfer functions (identified
        modes); None: the model's as they are.
    tp_grid_s : sequence of float
        The peak periods tried, s.
    gamma : float
        The JONSWAP peak enhancement assumed.

    """
    band = (omega_rad_s >= FIT_BAND_RAD_S[0]) & (omega_rad_s <= FIT_BAND_RAD_S[1])
    w = omega_rad_s[band]
    meas = phi[band]                                                     # (k, m, m)
    scale = np.sqrt(np.maximum(np.einsum('kii->i', meas.real), 1e-30))  # per channel
    norm = meas / (scale[None, :, None] * scale[None, None, :])
    h_raw = _on(table.omega_rad_s, table.h, w)                           # (K, k, m)
    h = h_raw
    if correction is not None:
        h = h * correction(w)[None]
    h = h / scale[None, None, :]
    g = h[:, :, :, None] * np.conj(h[:, :, None, :])                     # (K, k, m, m)
    iu = np.triu_indices(len(scale))
    meas_v = norm[:, iu[0], iu[1]]                                       # (k, p)
    g_v = g[:, :, iu[0], iu[1]]                                          # (K, k, p)
    weight = np.where(iu[0] == iu[1], 1.0, 2.0)                         # each pair twice
    total = float((weight * np.abs(meas_v) ** 2).sum())
    # unit-Hs JONSWAP per Tp on the fitted band
    shapes = np.array([jonswap(1.0, tp, gamma, w).s_m2s_rad for tp in tp_grid_s])  # (T, k)
    # <meas, G S> and <G S, G S> per (Tp, heading), real inner product
    cross = np.einsum('p,kp,hkp->hk', weight, np.conj(meas_v), g_v)      # (K, k)
    cross = np.real(cross) @ shapes.T                                    # (K, T)
    # <G S, G S> = sum_k S_k^2 sum_p w_p |G_kp|^2
    auto = np.einsum('p,hkp->hk', weight, np.abs(g_v) ** 2)              # (K, k)
    power = auto @ (shapes ** 2).T                                        # (K, T)
    with np.errstate(divide='ignore', invalid='ignore'):
        hs2 = np.where(power > 0.0, cross / power, 0.0)
    hs2 = np.maximum(hs2, 0.0)
    residual = total - hs2 * cross                                        # (K, T)
    ih, it = np.unravel_index(int(np.argmin(residual)), residual.shape)
    heading = _refine_circular(residual[:, it], table.headings_deg, ih)
    tp = _refine(residual[ih], np.asarray(tp_grid_s), it)
    hs = math.sqrt(hs2[ih, it])
    # Hs by the channels' spectra in the band (areas, not ordinates squared: the least
    # squares above weigh the narrow roll peak most, whose few degrees of freedom scatter)
    d_w = np.gradient(w)
    shape = jonswap(1.0, tp, gamma, w).s_m2s_rad
    h_at = _heading_rows(np.abs(h_raw) ** 2, table.headings_deg, heading)
    if correction is not None:
        h_at = h_at * np.abs(correction(w)) ** 2
    meas_auto = np.einsum('kii->ki', meas.real)                         # (k, m)
    # the sea's spectrum line by line where the barge sees it (the channels' auto-spectra
    # over their RAOs squared, pooled in their units, m and deg: each counts by its size,
    # so a channel the sea barely reaches, pitch in a beam sea, says little), the
    # JONSWAP's share of it outside: a sea whose shape is not the fitted one (a short
    # record's, or a Tp fitted long) keeps its Hs where the barge responds
    num = meas_auto.sum(axis=1)
    den = h_at.sum(axis=1)
    seen = den >= SEEN_SHARE * den.max() if den.size and den.max() > 0.0 else den > 0.0
    shape_seen = float((shape * d_w)[seen].sum())
    if hs > 0.0 and shape_seen > 0.0:
        hs = math.sqrt(float((num[seen] / den[seen] * d_w[seen]).sum()) / shape_seen)
    return EstimatedSea(hs, tp, heading % 360.0, gamma,
                        float(residual[ih, it] / total) if total > 0 else 1.0,
                        jonswap(hs, tp, gamma) if hs > 0.0 else None)


def _heading_rows(values: np.ndarray, headings: np.ndarray, heading: float) -> np.ndarray:
    """Return (k, m) of (K, k, m) ``values`` at ``heading``, linear between headings."""
    step = float(headings[1] - headings[0])
    x = (heading % 360.0) / step
    i = int(math.floor(x)) % len(headings)
    f = x - math.floor(x)
    return (1.0 - f) * values[i] + f * values[(i + 1) % len(headings)]


def _on(grid: np.ndarray, values: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Interpolate (K, n, m) complex values on ``grid`` to ``w``: (K, k, m)."""
    k, _, m = values.shape
    out = np.empty((k, len(w), m), dtype=complex)
    for a in range(k):
        for b in range(m):
            out[a, :, b] = (np.interp(w, grid, values[a, :, b].real)
                            + 1j * np.interp(w, grid, values[a, :, b].imag))
    return out


def _refine(values: np.ndarray, grid: np.ndarray, i: int) -> float:
    """Return the vertex of the parabola through the minimum and its neighbours."""
    if i == 0 or i == len(grid) - 1:
        return float(grid[i])
    y0, y1, y2 = values[i - 1], values[i], values[i + 1]
    den = y0 - 2.0 * y1 + y2
    if den <= 0.0:
        return float(grid[i])
    step = grid[i + 1] - grid[i]
    return float(grid[i] + 0.5 * step * (y0 - y2) / den)


def _refine_circular(values: np.ndarray, grid: np.ndarray, i: int) -> float:
    """:func:`_refine` on a circle of headings."""
    k = len(grid)
    y0, y1, y2 = values[(i - 1) % k], values[i], values[(i + 1) % k]
    den = y0 - 2.0 * y1 + y2
    step = float(grid[1] - grid[0]) if k > 1 else 0.0
    if den <= 0.0:
        return float(grid[i])
    return float(grid[i] + 0.5 * step * (y0 - y2) / den)
