"""
Natural periods and damping ratios from measured motions: output-only identification.

Covariance-driven stochastic subspace identification (SSI-cov; Peeters & De Roeck,
"Reference-based stochastic subspace identification for output-only modal analysis",
Mech. Syst. Signal Process. 13(6), 1999; the method pyOMA2's ``SSIcov`` implements):
the output correlations R_k of the window's channels fill a block Toeplitz matrix
T = O Gamma, whose SVD gives the observability matrix O of a state-space model of
order n; the shift structure of O gives the state matrix A, whose eigenvalues
lambda = exp(s dt) are the poles s = -zeta omega + i omega sqrt(1 - zeta^2), and C times
its eigenvectors the mode shapes on the channels. Poles are computed for several model
orders; a physical mode is one that stays (a stabilization diagram).

Each mode of the model that the channels see is matched with the poles near its
period with A(omega_n) (``reference``) whose shape on the channels looks like the
model's (MAC), one per order, and its period and damping are their medians. The
uncertainty is that of the sample: the window is cut into :data:`BLOCKS` parts,
each identified alone, and the standard deviation of their estimates over
sqrt(:data:`BLOCKS`) is that of the whole window's (Reynders, Pintelon & De Roeck,
"Uncertainty bounds on modal parameters obtained from stochastic subspace
identification", Mech. Syst. Signal Process. 22(4), 2008, compare it with their
first-order perturbation).

What it cannot do: the sea is not white noise. A mode that the waves' peak covers is
identified with the peak's bias (a damping ratio too low when the sea is narrower than
the mode), and a mode that nothing excites (the load's pendulum at 25-30 s in a wind
sea without wind) is not identified at all; both are said (``identified`` False, or
a large uncertainty), never guessed.
"""

from dataclasses import dataclass
import math
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

#: block rows of the Toeplitz matrix: lags up to BLOCK_ROWS / rate (30 s at 2 Hz)
BLOCK_ROWS = 60
#: the model orders of the stabilization diagram
ORDERS = tuple(range(12, 53, 4))
#: poles are kept within these frequencies, rad/s, and damping ratios
OMEGA_RANGE_RAD_S = (0.12, 2.6)
MAX_ZETA = 0.6
#: a pole is the model's mode when within this fraction of its frequency ...
MATCH_SPAN = 0.25
#: ... and its shape on the channels has at least this MAC with the model's
MIN_MAC = 0.5
#: a mode is identified when found at this share of the orders
MIN_ORDER_SHARE = 0.5
#: the window is cut into this many parts for the uncertainty
BLOCKS = 4


@dataclass(frozen=True)
class IdentifiedMode:
    """One mode of the model as the window shows it."""

    label: str
    model_period_s: float           # the model's, with A(omega_n)
    identified: bool
    period_s: float = math.nan
    period_std_s: float = math.nan
    zeta: float = math.nan
    zeta_std: float = math.nan
    mac: float = math.nan           # the shape's MAC with the model's on the channels
    orders: int = 0                 # orders of the diagram it was found at


@dataclass(frozen=True)
class Poles:
    """The poles of one model order: frequencies rad/s, damping ratios, shapes (p, m)."""

    order: int
    omega_rad_s: np.ndarray
    zeta: np.ndarray
    shapes: np.ndarray


def correlations(y: np.ndarray, max_lag: int) -> np.ndarray:
    """Return R_k = E[y_{t+k} y_t^T] for k = 0..max_lag: (max_lag + 1, m, m)."""
    n, m = y.shape
    f = np.fft.rfft(y, 2 * n, axis=0)
    cross = np.fft.irfft(f[:, :, None] * np.conj(f[:, None, :]), 2 * n, axis=0)
    return cross[:max_lag + 1] / (n - np.arange(max_lag + 1))[:, None, None]


def ssi_cov(y: np.ndarray, rate_hz: float, block_rows: int = BLOCK_ROWS,
            orders: Sequence[int] = ORDERS) -> Tuple[Poles, ...]:
    """
    Return the poles of each model order of a multichannel record (SSI-cov).

    Parameters
    ----------
    y : ndarray, shape (n, m)
        The record, one column per channel (any units: each is scaled to unit variance).
    rate_hz : float
        Its sample rate, Hz.
    block_rows : int
        Block rows i of the Toeplitz matrix (lags 1 to 2 i - 1).
    orders : sequence of int
        Model orders (even; at most ``block_rows * m``).

    Returns
    -------
    tuple of Poles
        Per order, the poles with omega in :data:`OMEGA_RANGE_RAD_S` and 0 < zeta <
        :data:`MAX_ZETA` (one of each complex-conjugate pair); shapes in the scaled
        channels' units times their standard deviations (the channels' own units).

    """
    y = np.asarray(y, dtype=float)
    scale = y.std(axis=0)
    scale[scale == 0.0] = 1.0
    z = (y - y.mean(axis=0)) / scale
    n, m = z.shape
    i = block_rows
    r = correlations(z, 2 * i)
    # block (row, col) of the Toeplitz matrix is R_{i + row - col}
    lag = i + np.arange(i)[:, None] - np.arange(i)[None, :]
    t = r[lag].transpose(0, 2, 1, 3).reshape(i * m, i * m)
    u, s = _left_singular(t, min(max(orders), len(t)))
    out = []
    dt = 1.0 / rate_hz
    for order in orders:
        if order > len(s):
            break
        obs = u[:, :order] * np.sqrt(s[:order])
        a = np.linalg.lstsq(obs[:-m], obs[m:], rcond=None)[0]
        lam, psi = np.linalg.eig(a)
        c = obs[:m] @ psi
        with np.errstate(divide='ignore', invalid='ignore'):
            pole = np.log(lam) / dt
        omega = np.abs(pole)
        zeta = -pole.real / np.where(omega > 0.0, omega, 1.0)
        keep = ((pole.imag > 0.0) & (omega >= OMEGA_RANGE_RAD_S[0])
                & (omega <= OMEGA_RANGE_RAD_S[1]) & (zeta > 0.0) & (zeta < MAX_ZETA))
        out.append(Poles(order, omega[keep], zeta[keep], (c[:, keep] * scale[:, None]).T))
    return tuple(out)


def _left_singular(t: np.ndarray, k: int) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the ``k`` largest singular values of ``t`` and their left singular vectors.

    As the eigenpairs of t t^T (symmetric), only the ``k`` largest worked out: for the
    300 x 300 Toeplitz matrix of five channels and orders up to 52, a fifth of the cost
    of the full SVD, which was most of SSI-cov's. A vector's sign is arbitrary either
    way; the poles and their shapes do not depend on it.
    """
    from scipy.linalg import eigh
    n = len(t)
    lam, u = eigh(t @ t.T, subset_by_index=(n - k, n - 1))
    order = np.argsort(lam)[::-1]
    return u[:, order], np.sqrt(np.maximum(lam[order], 0.0))


def mac(a: np.ndarray, b: np.ndarray) -> float:
    """Return the modal assurance criterion of two complex shapes (0 to 1)."""
    num = abs(np.vdot(a, b)) ** 2
    den = float(np.vdot(a, a).real * np.vdot(b, b).real)
    return float(num / den) if den > 0.0 else 0.0


def match(poles: Sequence[Poles], omega_ref: float, shape_ref: np.ndarray) -> tuple:
    """
    Return the matched (omega, zeta, mac) per order (NaN where none matched): (K, 3).

    Per order, the pole within :data:`MATCH_SPAN` of ``omega_ref`` whose shape has a MAC
    of at least :data:`MIN_MAC` with ``shape_ref``, the best of MAC x closeness.
    """
    out = np.full((len(poles), 3), np.nan)
    for k, p in enumerate(poles):
        best = -1.0
        for w, zeta, shape in zip(p.omega_rad_s, p.zeta, p.shapes):
            off = abs(w / omega_ref - 1.0)
            if off > MATCH_SPAN:
                continue
            value = mac(shape, shape_ref)
            if value < MIN_MAC:
                continue
            score = value * (1.0 - off / MATCH_SPAN)
            if score > best:
                best = score
                out[k] = (w, zeta, value)
    return out


def _estimate(poles: Sequence[Poles], omega_ref: float,
              shape_ref: np.ndarray) -> Optional[tuple]:
    """Return (omega, zeta, mac, orders found) of one record, or None when not stable."""
    found = match(poles, omega_ref, shape_ref)
    ok = np.isfinite(found[:, 0])
    if not poles or ok.sum() < MIN_ORDER_SHARE * len(poles):
        return None
    f = found[ok]
    return float(np.median(f[:, 0])), float(np.median(f[:, 1])), float(np.median(f[:, 2])), \
        int(ok.sum())


def identify(y: np.ndarray, rate_hz: float, references: Sequence[tuple],
             block_rows: int = BLOCK_ROWS, orders: Sequence[int] = ORDERS,
             blocks: int = BLOCKS) -> Tuple[IdentifiedMode, ...]:
    """
    Identify the model's modes in a window of channels.

    Parameters
    ----------
    y : ndarray, shape (n, m)
        The channels (in the units of ``references``' shapes).
    rate_hz : float
        Sample rate, Hz.
    references : sequence of (label, omega rad/s, shape (m,))
        The model's modes the channels see: label, frequency with A(omega_n), shape on
        the channels (same units as ``y``).
    block_rows, orders, blocks
        SSI-cov's block rows and orders; the parts of the uncertainty.

    Returns
    -------
    tuple of IdentifiedMode
        In the order of ``references``.

    """
    whole = ssi_cov(y, rate_hz, block_rows, orders)
    n = len(y)
    size = n // blocks
    parts = [ssi_cov(y[b * size:(b + 1) * size], rate_hz, block_rows, orders)
             for b in range(blocks)] if size > 4 * block_rows else []
    out = []
    for label, omega_ref, shape in references:
        period_model = 2.0 * math.pi / omega_ref
        est = _estimate(whole, omega_ref, np.asarray(shape))
        if est is None:
            out.append(IdentifiedMode(label, period_model, False))
            continue
        omega, zeta, value, count = est
        sub = [e for e in (_estimate(p, omega_ref, np.asarray(shape)) for p in parts)
               if e is not None]
        if len(sub) >= 2:
            periods = np.array([2.0 * math.pi / e[0] for e in sub])
            zetas = np.array([e[1] for e in sub])
            # the spread of a part's estimate over sqrt(parts): the whole window's
            period_std = float(periods.std(ddof=1) / math.sqrt(blocks))
            zeta_std = float(zetas.std(ddof=1) / math.sqrt(blocks))
        else:                       # the parts are too short to see it: say so
            period_std, zeta_std = math.inf, math.inf
        out.append(IdentifiedMode(label, period_model, True, 2.0 * math.pi / omega,
                                  period_std, zeta, zeta_std, value, count))
    return tuple(out)


def by_label(modes: Sequence[IdentifiedMode]) -> Dict[str, IdentifiedMode]:
    """Return the identified modes by label."""
    return {m.label: m for m in modes}


# -- modes the waves excite: the modal factor fitted against the sea ----------------------

#: the band of a mode's fit: its frequency divided and multiplied by this
FIT_SPAN = 1.35
#: a fit this near the band's edge (a factor) found no resonance within it
EDGE = 1.06
#: a fit at the damping's floor (0.01) below this share of the model's damping is a
#: spurious narrow line of the periodogram, not the mode (roll in a head sea)
SPURIOUS_ZETA_SHARE = 0.3
#: the starts of a fit: frequencies across the band, damping ratios
GRID_POINTS = 31
GRID_ZETAS = (0.01, 0.04, 0.15)
#: the periodogram's taper: a Tukey window of this share (leakage off the sea's peak)
TAPER = 0.1


def periodogram(values: np.ndarray, rate_hz: float) -> Tuple[np.ndarray, np.ndarray]:
    """Return the tapered periodogram of a record: omega rad/s (k,), I per rad/s (k,)."""
    import scipy.signal
    n = len(values)
    taper = scipy.signal.windows.tukey(n, TAPER)
    y = (values - values.mean()) * taper
    f = np.fft.rfft(y)
    power = np.abs(f) ** 2 / (rate_hz * (taper ** 2).sum()) / math.pi   # one-sided, /rad/s
    omega = 2.0 * math.pi * np.fft.rfftfreq(n, 1.0 / rate_hz)
    return omega[1:], power[1:]


def modal_factor(omega: np.ndarray, omega_model: float, zeta_model: float, omega_n: float,
                 zeta: float) -> np.ndarray:
    """Return D_model / D of one mode: its resonance moved to (omega_n, zeta), (k,) complex."""
    d_model = omega_model ** 2 - omega ** 2 - 2j * zeta_model * omega_model * omega
    d = omega_n ** 2 - omega ** 2 - 2j * zeta * omega_n * omega
    return d_model / d


def fit_mode(omega: np.ndarray, power: np.ndarray, model_power: np.ndarray,
             omega_model: float, zeta_model: float) -> Optional[tuple]:
    """
    Fit a mode's frequency and damping to a periodogram near it (Whittle's likelihood).

    The expected periodogram is M(omega) = c |D_model / D(omega_n, zeta)|^2 P(omega),
    P the model's response spectrum in the estimated sea (``model_power``: its RAO
    squared times the sea), c a free scale (the sea's Hs and the RAO's level away from
    the mode). The periodogram's ordinates are independent exponential variables of mean
    M (Whittle, "The analysis of multiple stationary time series", J. R. Stat. Soc. B 15,
    1953), so the estimate minimizes sum(log M + I / M) over the band omega_model / 1.35
    to 1.35 omega_model, and its covariance is the inverse of the Fisher information
    sum(grad log M grad log M^T).

    Returns
    -------
    (omega_n, zeta, std of omega_n, std of zeta) or None
        None when the band holds too little of the response to fit, or the best
        frequency is at the band's edge (within :data:`EDGE`), or its damping at the
        floor of 0.01 far below the model's (:data:`SPURIOUS_ZETA_SHARE`): nothing of
        the mode resonates in the band (roll in a head sea).

    """
    from scipy.optimize import minimize
    band = (omega >= omega_model / FIT_SPAN) & (omega <= omega_model * FIT_SPAN)
    band &= model_power > 1e-6 * model_power[band].max() if band.any() else band
    if band.sum() < 8:
        return None
    w, data, p = omega[band], power[band], model_power[band]

    def log_m(x: np.ndarray) -> np.ndarray:
        wn, zeta = math.exp(x[0]), math.exp(x[1])
        return x[2] + np.log(p) + 2.0 * np.log(np.abs(modal_factor(w, omega_model,
                                                                   zeta_model, wn, zeta)))

    def cost(x: np.ndarray) -> float:
        if not (-4.6 < x[1] < math.log(MAX_ZETA)):
            return 1e30
        lm = log_m(x)
        return float(np.sum(lm + data * np.exp(-lm)))

    # a coarse grid first (a narrow resonance away from the start leaves Nelder-Mead on a
    # flat cost), the scale c in closed form (Whittle's: the mean of I / shape)
    starts = []
    for wn in omega_model * np.geomspace(1.0 / FIT_SPAN, FIT_SPAN, GRID_POINTS):
        for zeta in GRID_ZETAS:
            shape = np.exp(log_m(np.array([math.log(wn), math.log(zeta), 0.0])))
            c = math.log(max(float(np.mean(data / shape)), 1e-300))
            x = np.array([math.log(wn), math.log(zeta), c])
            starts.append((cost(x), tuple(x)))
    starts.sort()
    best = None
    for _, start in starts[:2]:
        res = minimize(cost, np.array(start), method='Nelder-Mead',
                       options={'xatol': 1e-5, 'fatol': 1e-6, 'maxiter': 2000})
        if best is None or res.fun < best.fun:
            best = res
    x = best.x
    grads = np.empty((len(w), 3))
    for k in range(3):
        step = np.zeros(3)
        step[k] = 1e-5
        grads[:, k] = (log_m(x + step) - log_m(x - step)) / 2e-5
    try:
        cov = np.linalg.inv(grads.T @ grads)
    except np.linalg.LinAlgError:
        return None
    wn, zeta = math.exp(x[0]), math.exp(x[1])
    if not (omega_model / FIT_SPAN * EDGE < wn < omega_model * FIT_SPAN / EDGE):
        return None                  # at the band's edge: no resonance of its own in it
    if zeta < SPURIOUS_ZETA_SHARE * zeta_model and x[1] < -4.5:
        return None                  # a line at the damping's floor: a spurious peak
    return wn, zeta, wn * math.sqrt(max(cov[0, 0], 0.0)), zeta * math.sqrt(max(cov[1, 1], 0.0))


# -- random decrement: the roll's free decay from its own record --------------------------

#: the random decrement's band: the model's frequency divided and multiplied by this
RD_SPAN = 1.35
#: the trigger level, times the record's standard deviation (Asmussen's optimum for
#: level crossing: the signature's variance least at sqrt(2) sigma)
RD_LEVEL = math.sqrt(2.0)
#: the signature's length, in periods of the model's mode
RD_PERIODS = 3.0
#: the parts of the window the uncertainty is taken over (as :data:`BLOCKS`)
RD_BLOCKS = 4


def _rd_band(omega: np.ndarray, omega_model: float) -> np.ndarray:
    """Return the band's weights on ``omega``: 1 inside, cosine tapers of 10 % outside."""
    lo, hi = omega_model / RD_SPAN, omega_model * RD_SPAN
    out = ((omega >= lo) & (omega <= hi)).astype(float)
    for edge, outward in ((lo, -1.0), (hi, 1.0)):
        x = (omega - edge) / (0.1 * edge) * outward
        ramp = (x > 0.0) & (x < 1.0)
        out[ramp] = 0.5 * (1.0 + np.cos(math.pi * x[ramp]))
    return out


def random_decrement(values: np.ndarray, rate_hz: float, omega_model: float,
                     forcing: Optional[np.ndarray] = None) -> Optional[tuple]:
    """
    Return a record's random decrement signature near a mode: (tau s, D(tau), triggers).

    The record is band-passed to :data:`RD_SPAN` around ``omega_model`` (in the frequency
    domain, with the band's cosine tapers) and, when ``forcing`` gives the forcing's
    spectrum on the record's lines (rfft lines 1 on: the model's response less the mode,
    |H D_model|^2 S), divided by its square root: the waves are not white, and a mode
    seen through a sea's peak decays as the peak does (whitened, its signature is the
    mode's own). The signature is the mean of the segments that start where the record
    crosses +a or -a (a = :data:`RD_LEVEL` sigma, both slopes; those at -a with their
    sign turned): for a Gaussian record it is a R(tau) / R(0), the correlation function
    (Vandiver, Dunwoody, Campbell and Cook, J. Mech. Des. 104, 1982), which for a mode
    excited by white noise is its free decay (Cole, NASA CR-2205, 1973).
    """
    n = len(values)
    length = int(round(RD_PERIODS * 2.0 * math.pi / omega_model * rate_hz)) + 1
    if n < 4 * length:
        return None
    f = np.fft.rfft(values - values.mean())
    omega = 2.0 * math.pi * np.fft.rfftfreq(n, 1.0 / rate_hz)
    weight = _rd_band(omega, omega_model)
    if forcing is not None:
        level = np.sqrt(np.maximum(forcing, 1e-30))
        weight[1:] = weight[1:] / level
        weight[0] = 0.0
    y = np.fft.irfft(f * weight, n)
    a = RD_LEVEL * y.std()
    up = np.nonzero((y[:-1] < a) & (y[1:] >= a) | (y[:-1] > a) & (y[1:] <= a))[0]
    down = np.nonzero((y[:-1] < -a) & (y[1:] >= -a) | (y[:-1] > -a) & (y[1:] <= -a))[0]
    up, down = up[up < n - length], down[down < n - length]
    if len(up) + len(down) < 10:
        return None
    idx = np.arange(length)
    segments = np.concatenate([y[up[:, None] + idx], -y[down[:, None] + idx]])
    return idx / rate_hz, segments.mean(axis=0) / a, len(segments)


def _rd_model(cos_tau_omega: np.ndarray, omega: np.ndarray, weight2: np.ndarray,
              omega_n: float, zeta: float) -> np.ndarray:
    """
    Return the normalized correlation of a mode seen through the band: R(tau)/R(0).

    ``cos_tau_omega``: cos(outer(tau, omega)), the same for every (omega_n, zeta) of a
    fit (worked out once: it was most of the random decrement's cost).
    """
    d = omega_n ** 2 - omega ** 2 - 2j * zeta * omega_n * omega
    s = weight2 / np.abs(d) ** 2
    r = cos_tau_omega @ s
    return r / r[0]


def fit_decay(tau: np.ndarray, signature: np.ndarray, omega_model: float,
              n_record: int, rate_hz: float) -> Optional[tuple]:
    """
    Fit a mode's (omega_n, zeta) to a random decrement signature; None at a bound.

    The signature is compared with the mode's correlation function seen through the same
    band (:func:`_rd_band` squared on the record's lines): a band-pass alone shortens
    the decay, and a fit of exp(-zeta omega t) cos(omega_d t) to it would read the band
    as damping. Least squares over the signature.
    """
    from scipy.optimize import least_squares
    omega = 2.0 * math.pi * np.fft.rfftfreq(n_record, 1.0 / rate_hz)
    weight2 = _rd_band(omega, omega_model) ** 2
    keep = weight2 > 0.0
    omega, weight2 = omega[keep], weight2[keep]
    cos_tau_omega = np.cos(np.outer(tau, omega))

    def residual(x: np.ndarray) -> np.ndarray:
        return _rd_model(cos_tau_omega, omega, weight2, math.exp(x[0]),
                         math.exp(x[1])) - signature

    best = None
    for start in (0.02, 0.06, 0.15):
        res = least_squares(residual, np.array([math.log(omega_model), math.log(start)]),
                            bounds=([math.log(omega_model / RD_SPAN), math.log(0.005)],
                                    [math.log(omega_model * RD_SPAN), math.log(MAX_ZETA)]))
        if best is None or res.cost < best.cost:
            best = res
    wn, zeta = math.exp(best.x[0]), math.exp(best.x[1])
    if not (omega_model / RD_SPAN * EDGE < wn < omega_model * RD_SPAN / EDGE) or \
            zeta <= 0.0051 or zeta >= 0.99 * MAX_ZETA:
        return None
    return wn, zeta


def random_decrement_mode(values: np.ndarray, rate_hz: float, omega_model: float,
                          forcing: Optional[np.ndarray] = None,
                          blocks: int = RD_BLOCKS) -> Optional[tuple]:
    """
    Return a mode's (omega_n, zeta, std of omega_n, std of zeta) by random decrement.

    ``forcing`` as :func:`random_decrement` (on the whole record's lines; each part
    interpolates it to its own). The standard deviations are those of the estimates of
    ``blocks`` parts of the record over sqrt(blocks), as :func:`identify`'s; infinite
    when fewer than two parts give one. None when the whole record gives none.
    """
    n = len(values)
    whole = random_decrement(values, rate_hz, omega_model, forcing)
    if whole is None:
        return None
    fit = fit_decay(whole[0], whole[1], omega_model, n, rate_hz)
    if fit is None:
        return None
    size = n // blocks
    omega = 2.0 * math.pi * np.fft.rfftfreq(n, 1.0 / rate_hz)[1:]
    parts = []
    for b in range(blocks):
        part = values[b * size:(b + 1) * size]
        sub_forcing = None
        if forcing is not None:
            w_part = 2.0 * math.pi * np.fft.rfftfreq(size, 1.0 / rate_hz)[1:]
            sub_forcing = np.interp(w_part, omega, forcing)
        sig = random_decrement(part, rate_hz, omega_model, sub_forcing)
        est = None if sig is None else fit_decay(sig[0], sig[1], omega_model, size, rate_hz)
        if est is not None:
            parts.append(est)
    if len(parts) < 2:
        return fit[0], fit[1], math.inf, math.inf
    arr = np.array(parts)
    return (fit[0], fit[1], float(arr[:, 0].std(ddof=1) / math.sqrt(blocks)),
            float(arr[:, 1].std(ddof=1) / math.sqrt(blocks)))
