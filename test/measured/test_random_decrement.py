"""
Random decrement of one mode (fc_monitor.measured.identify.random_decrement_mode).

Records of a single mode (omega_n 0.62 rad/s, zeta 0.05: the barge's roll) driven by
white noise, or by a JONSWAP sea of Tp 8 s, synthesized exactly on the lines of a 20 min
record at the window's 2 Hz (seeds 1 to 12). Figures, and the tolerances on them:
white-noise damping ratios within 32 % each (the mean -10 %, rms 20 %), periods within
2.7 %; the same sea-driven record whitened by its forcing gives the white-noise
estimate, unwhitened its damping scatters more (rms 31 %, up to 71 % off).
"""

import math

from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.measured.identify import random_decrement, random_decrement_mode
import numpy as np
import pytest

WN, ZETA, RATE_HZ, DURATION_S = 0.62, 0.05, 2.0, 1200.0


def _record(seed, tp_s=None):
    n = int(DURATION_S * RATE_HZ)
    w = 2.0 * math.pi * np.fft.rfftfreq(n, 1.0 / RATE_HZ)
    rng = np.random.default_rng(seed)
    force = rng.standard_normal(len(w)) + 1j * rng.standard_normal(len(w))
    s = np.ones_like(w)
    if tp_s is not None:
        s[1:] = jonswap(1.0, tp_s, 3.3, w[1:]).s_m2s_rad
        s[0] = 0.0
    x = np.fft.irfft(force * np.sqrt(s) / (WN ** 2 - w ** 2 - 2j * ZETA * WN * w), n)
    return x, s[1:]


def test_white_noise_damping_and_period():
    """Twelve records: each damping ratio within 35 %, their mean within 15 %."""
    est = [random_decrement_mode(_record(seed)[0], RATE_HZ, WN) for seed in range(1, 13)]
    assert all(e is not None for e in est)
    z_err = np.array([e[1] / ZETA - 1.0 for e in est])
    t_err = np.array([WN / e[0] - 1.0 for e in est])
    assert np.all(np.abs(z_err) < 0.35), z_err
    assert abs(z_err.mean()) < 0.15, z_err
    assert math.sqrt(float(np.mean(z_err ** 2))) < 0.25, z_err
    assert np.all(np.abs(t_err) < 0.03), t_err
    # a stated uncertainty, finite in most records, of the order of the scatter
    stds = np.array([e[3] for e in est])
    assert np.sum(np.isfinite(stds)) >= 9, stds
    assert 0.03 < np.nanmedian(np.where(np.isfinite(stds), stds, np.nan)) / ZETA < 0.5, stds


def test_a_sea_driven_mode_whitened_by_its_forcing_is_the_white_noise_one():
    """Whitened by the JONSWAP it was driven by: the white-noise estimate (1e-6)."""
    for seed in (1, 2, 3):
        white = random_decrement_mode(_record(seed)[0], RATE_HZ, WN)
        x, forcing = _record(seed, 8.0)
        whitened = random_decrement_mode(x, RATE_HZ, WN, forcing)
        assert whitened is not None
        assert whitened[0] == pytest.approx(white[0], rel=1e-6)
        assert whitened[1] == pytest.approx(white[1], rel=1e-6)


def test_unwhitened_the_sea_biases_the_decay():
    """The sea's peak (8 s) beside the mode (10 s): the damping scatters more unwhitened."""
    raw = [random_decrement_mode(_record(seed, 8.0)[0], RATE_HZ, WN) for seed in range(1, 13)]
    white = [random_decrement_mode(_record(seed)[0], RATE_HZ, WN) for seed in range(1, 13)]
    rms = [math.sqrt(float(np.mean([(e[1] / ZETA - 1.0) ** 2 for e in es if e])))
           for es in (raw, white)]
    assert rms[0] > 1.3 * rms[1], rms


def test_a_record_too_short_for_the_signature_gives_none():
    """Fewer than four signatures' length of samples: no estimate, not a guess."""
    x, _ = _record(1)
    assert random_decrement(x[:100], RATE_HZ, WN) is None
    assert random_decrement_mode(x[:100], RATE_HZ, WN) is None
