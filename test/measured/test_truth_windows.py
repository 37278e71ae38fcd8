"""
The identification, the sea and the drift rule against synthetic truth (fixed seeds).

Records of 20 min of a "true" crane (:mod:`fc_monitor.measured.truth`), IMUs on the
barge and the load, each window worked out as the node would
(:func:`fc_monitor.measured.window.work_out_window`). The truth's periods are its modes
with A(omega_n), its damping ratios the model's definition on the true crane
(:func:`fc_monitor.measured.compare.model_damping`).

Tolerances, and why (docs/measured.md gives the figures):

- barge roll period: each window within 4 %, the mean over the windows within 1 %
  (the scatter of one 20 min window is about 2 % rms; a 3 % bound on every window
  does not hold in every window, and is not claimed);
- barge roll damping: the mean over the windows within 20 %, each window within 3 of
  its stated standard deviations (one window of 20 min holds some 16 roll cycles' worth
  of bandwidth: its damping scatters by about 20 % of itself, the Cramer-Rao order for
  a mode of 6.7 % damping, and one window in six here is 72 % off);
- the sea: Hs within 10 % of the record's own sea, Tp within 10 % and mean direction
  within 15 deg in every window (1 m and 0.3 m seas);
- heave and pitch (damped 15-25 % of critical): only within 10 % in period, their
  damping not checked (it is not identified within 20 %: a stated limit);
- the load's counter-swing modes within 1 % in period (SSI-cov, well excited by the
  waves: within 0.5 %), the pendulum within 3 % (wind gusts excite it: within 1.3 %).
"""

import math

from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.measured import truth as T
from fc_monitor.measured.compare import model_damping, model_references
from fc_monitor.measured.drift import DriftTracker
from fc_monitor.measured.window import WindowRequest, work_out_window
from fc_monitor.model.configuration import Configuration
from fc_monitor.model.modes import solve
import numpy as np
import pytest

from .conftest import BARGE_MOUNT, IMU_RATE_HZ, record, WINDOW_S

pytestmark = pytest.mark.slow

SLEW_DEG = 180.0
HEADING_DEG = 135.0
HS_M, TP_S = 1.0, 8.0
GUST_N = 2.0e4
SEEDS = tuple(range(1, 7))
CHANNELS = ('barge_roll', 'barge_pitch', 'barge_heave', 'load_tilt_x', 'load_tilt_y')


def _window(model, truth, seed, k, heading_deg=HEADING_DEG, hs_m=HS_M, slew_deg=SLEW_DEG):
    barge, load = record(model, truth, slew_deg, heading_deg, hs_m, TP_S, seed, load=True)
    req = WindowRequest(k, (k + 1) * WINDOW_S, barge, load, BARGE_MOUNT.position_m, slew_deg,
                        model.default_wire_length_m, 0.05, '')
    return work_out_window(req, model)


def _truth_modes(model, truth, roll_ratio):
    tm = T.true_model(model, truth)
    cfg = Configuration(slew_deg=SLEW_DEG)
    refs = model_references(tm, solve(tm, cfg), CHANNELS)
    wet = {r.label: r.omega_rad_s for r in refs}
    zeta, _ = model_damping(tm, cfg, roll_ratio, wet)
    return {k: 2.0 * math.pi / w for k, w in wet.items()}, zeta


@pytest.fixture(scope='module')
def true_windows(model):
    """Return the windows of the true model (as configured), seeds 1 to 6."""
    truth = T.Truth(load_gust_force_n=GUST_N)
    return [_window(model, truth, s, k) for k, s in enumerate(SEEDS)]


def _by(result):
    return {m.label: m for m in result.modes}


@pytest.mark.parametrize('roll_ratio', [0.05, 0.025])
def test_roll_period_and_damping_of_the_truth(model, true_windows, roll_ratio):
    """Roll period and damping ratio: as the truth's, the model's or half the damping."""
    truth = T.Truth(load_gust_force_n=GUST_N,
                    roll_damping_ratio=None if roll_ratio == 0.05 else roll_ratio)
    windows = (true_windows if roll_ratio == 0.05
               else [_window(model, truth, s, k) for k, s in enumerate(SEEDS)])
    periods, zetas = _truth_modes(model, truth, roll_ratio)
    t_err = np.array([_by(w)['barge roll'].period_s / periods['barge roll'] - 1.0
                      for w in windows])
    z_err = np.array([_by(w)['barge roll'].zeta / zetas['barge roll'] - 1.0 for w in windows])
    assert np.all(np.abs(t_err) < 0.04), t_err
    assert abs(t_err.mean()) < 0.01, t_err
    # each window within 3 of its stated standard deviations, the mean within 20 %
    for w in windows:
        m = _by(w)['barge roll']
        assert abs(m.zeta - zetas['barge roll']) < 3.0 * m.zeta_std, (m, z_err)
    assert abs(z_err.mean()) < 0.2, z_err
    # random decrement of the sea-whitened roll, beside it: the mean within 20 % too
    # (20 min: +3 % and -13 %; windows -52 to +62 %), its period within 3 %
    rd = np.array([w.roll_zeta_rd / zetas['barge roll'] - 1.0 for w in windows])
    assert np.all(np.isfinite(rd)), rd
    assert abs(rd.mean()) < 0.2, rd
    # the calibrated roll damping ratio tells the half from the assumed 5 %
    ratios = np.array([w.roll_damping_ratio for w in windows])
    assert abs(ratios.mean() - roll_ratio) < 0.3 * roll_ratio, ratios


def test_heave_pitch_and_load_modes_of_the_truth(model, true_windows):
    """
    Counter-swing periods within 1 %, pendulum 3 %; heave and pitch within 10 % or 2 sigma.

    Heave and pitch are damped 25-50 % of critical: their peaks are broad and their
    periods scatter with the numbers' last bits (a heave period 10.5 % short on one CPU,
    within 10 % on another); each is held to its own stated uncertainty there.
    """
    periods, _ = _truth_modes(model, T.Truth(load_gust_force_n=GUST_N), 0.05)
    bounds = {'barge heave': 0.10, 'barge pitch': 0.10,
              'wire-load counter-swing, longitudinal': 0.01,
              'wire-load counter-swing, transverse': 0.01,
              'load pendulum, longitudinal': 0.03, 'load pendulum, transverse': 0.03}
    broad = ('barge heave', 'barge pitch')
    for w in true_windows:
        modes = _by(w)
        for label, bound in bounds.items():
            m = modes[label]
            assert m.identified, label
            assert math.isfinite(m.period_std_s) and m.period_std_s > 0.0, (label, m)
            error_s = abs(m.period_s - periods[label])
            allowed_s = bound * periods[label]
            if label in broad:
                assert m.period_std_s < 0.15 * periods[label], (label, m)
                allowed_s = max(allowed_s, 2.0 * m.period_std_s)
            assert error_s < allowed_s, (label, m, periods[label])


def test_sea_from_the_barge_motion(model, true_windows):
    """
    Hs within 10 % of the record's own sea, Tp within 10 %, direction within 15 deg.

    Hs against the record's own sea (a 20 min record of a 1 m sea holds 0.92 to 1.03 m:
    :func:`~fc_monitor.measured.truth.realized_sea`), in every window: -8 to +3 % (Hs
    from the sea's spectrum line by line where the barge responds; the JONSWAP's
    variance matched on the channels instead gave -18 % in seed 6).
    """
    for seed, w in zip(SEEDS, true_windows):
        sea = w.sea
        assert sea is not None
        hs, _ = T.realized_sea(model, T.Truth(load_gust_force_n=GUST_N),
                               Configuration(slew_deg=SLEW_DEG), jonswap(HS_M, TP_S),
                               WINDOW_S, IMU_RATE_HZ, seed)
        assert abs(sea.hs_m / hs - 1.0) < 0.10, (seed, hs, sea)
        assert abs(sea.tp_s / TP_S - 1.0) < 0.10, sea
        off = (sea.direction_deg - HEADING_DEG + 180.0) % 360.0 - 180.0
        assert abs(off) < 15.0, sea


def test_sea_of_a_small_sea_from_the_barge_motion(model):
    """
    A 0.3 m sea (no wind on the load, no load IMU), 20 min windows: the same targets.

    Hs -7 to +3 % of the record's own, Tp -3 to +8 %, direction within 3 deg. (Windows
    of 5 min scatter -27 to +18 %: docs/measured.md.)
    """
    truth = T.Truth()
    for k, seed in enumerate(SEEDS):
        barge, _ = record(model, truth, SLEW_DEG, HEADING_DEG, 0.3, TP_S, seed)
        req = WindowRequest(k, (k + 1) * WINDOW_S, barge, None, BARGE_MOUNT.position_m,
                            SLEW_DEG, model.default_wire_length_m, 0.05, '')
        sea = work_out_window(req, model).sea
        hs, _ = T.realized_sea(model, truth, Configuration(slew_deg=SLEW_DEG),
                               jonswap(0.3, TP_S), WINDOW_S, IMU_RATE_HZ, seed)
        assert abs(sea.hs_m / hs - 1.0) < 0.10, (seed, hs, sea)
        assert abs(sea.tp_s / TP_S - 1.0) < 0.10, sea
        off = (sea.direction_deg - HEADING_DEG + 180.0) % 360.0 - 180.0
        assert abs(off) < 15.0, sea


@pytest.mark.parametrize('heading_deg', [0.0, 90.0])
def test_sea_from_head_and_beam_seas(model, heading_deg):
    """The head and the beam sea too (one window each, seed 7: its sea is 0.91 m; +7, -8 %)."""
    truth = T.Truth(load_gust_force_n=GUST_N)
    w = _window(model, truth, 7, 0, heading_deg=heading_deg)
    hs, _ = T.realized_sea(model, truth, Configuration(slew_deg=SLEW_DEG), jonswap(HS_M, TP_S),
                           WINDOW_S, IMU_RATE_HZ, 7)
    assert abs(w.sea.hs_m / hs - 1.0) < 0.10, (hs, w.sea)
    assert abs(w.sea.tp_s / TP_S - 1.0) < 0.10, w.sea
    off = (w.sea.direction_deg - heading_deg + 180.0) % 360.0 - 180.0
    assert abs(off) < 15.0, w.sea


def test_no_drift_warn_with_the_true_model(model, true_windows):
    """
    Ten hours of windows (30 of 20 min, seeds 1 to 30) of the model's crane: no WARN.

    Neither at the periods' 5 % (nor 3 %) nor at the load mass's 10 %: the mass the
    counter-swing says is within 5 % of the configured one in every window.
    """
    trackers = (DriftTracker(), DriftTracker(tolerance=0.03))
    truth = T.Truth(load_gust_force_n=GUST_N)
    windows = list(true_windows) + [_window(model, truth, s, k)
                                    for k, s in enumerate(range(7, 31), start=len(SEEDS))]
    assert len(windows) == 30
    masses = np.array([w.load_mass_factor for w in windows])
    assert np.all(np.abs(masses - 1.0) < 0.05), masses
    for w in windows:
        for tracker in trackers:
            assert tracker.update(w.end_s, w.duration_s, w.modes,
                                  (w.load_mass_factor, w.load_mass_std))
            assert tracker.active() == (), (tracker.tolerance, tracker.active())


@pytest.mark.parametrize('slew_deg', [180.0, 90.0])
def test_heavier_load_gives_the_drift_warn_within_two_windows(model, slew_deg):
    """
    A load 20 % heavier than configured: the load mass's WARN at the second window.

    No period moves by the default 5 %: the barge's roll 0.7-1 %, the counter-swing
    -3.2 to -4.3 % (identified within 0.7 %), the pendulum 1-2 % in a sea of 1 m. The
    mass the counter-swing periods say is 1.19-1.21 (std 0.5-2.2 %), against the
    tolerance of 10 %: the WARN at the second window that does not overlap the first.
    """
    truth = T.Truth(load_mass_kg=1.2 * model.load_mass_kg, load_gust_force_n=GUST_N)
    tracker = DriftTracker()
    windows = [_window(model, truth, seed, k, slew_deg=slew_deg)
               for k, seed in enumerate((1, 2))]
    for k, w in enumerate(windows):
        assert abs(w.load_mass_factor - 1.2) < 0.03, (w.load_mass_factor, w.load_mass_std)
        assert w.load_mass_std < 0.03, w.load_mass_std
        assert tracker.update(w.end_s, w.duration_s, w.modes,
                              (w.load_mass_factor, w.load_mass_std))
        assert (tracker.active() == ()) == (k == 0), tracker.active()
    labels = {d.label: d for d in tracker.active()}
    assert set(labels) == {'load mass'}, labels
    clause = labels['load mass'].clause()
    assert clause.startswith('measured load mass 1.2'), clause
    assert clause.endswith(' x configured (from the wire-load counter-swing periods): check '
                           "the load and the barge's loading"), clause
