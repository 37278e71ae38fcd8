"""The time-domain mapping (eqs. 40-41) on an analytic case and on bad data."""

from fc_monitor.hydro import HydroData, move_matrix, rigid_body_mass_matrix, time_domain
from fc_monitor.hydro.retardation import retardation_function
import numpy as np
import pytest

# K(t) = exp(-a t) cos(b t): B(w) = int_0^inf K cos(w t) dt and
# int_0^inf K sin(w t) dt are known, so A(w) = A_inf - (1/w) int K sin(w t) dt
A_DECAY, B_FREQ, A_INF = 0.3, 1.0, 2.0


def _b(w):
    return 0.5 * (A_DECAY / (A_DECAY ** 2 + (w - B_FREQ) ** 2)
                  + A_DECAY / (A_DECAY ** 2 + (w + B_FREQ) ** 2))


def _sine(w):
    return 0.5 * ((w + B_FREQ) / (A_DECAY ** 2 + (w + B_FREQ) ** 2)
                  + (w - B_FREQ) / (A_DECAY ** 2 + (w - B_FREQ) ** 2))


def _analytic(w, a_inf=A_INF):
    a = np.zeros((len(w), 6, 6))
    b = np.zeros((len(w), 6, 6))
    for i in range(6):
        a[:, i, i] = a_inf - _sine(w) / w
        b[:, i, i] = _b(w)
    return HydroData(w, a, b, added_mass_inf=np.eye(6) * a_inf, source='analytic')


@pytest.mark.parametrize('step, w_max', [(0.05, 6.0), (0.1, 4.0)])
def test_analytic_case_recovers_a_inf_to_a_tenth_of_a_percent(step, w_max):
    data = _analytic(np.arange(step, w_max + 1e-9, step))
    result = time_domain(data)
    assert np.allclose(np.diag(result.added_mass_inf), A_INF, rtol=1e-3)
    assert result.quality.direct_difference[2] == pytest.approx(0.0, abs=1e-3)


def test_analytic_retardation_function_matches_exp_cos():
    data = _analytic(np.arange(0.05, 6.0 + 1e-9, 0.05))
    t = np.linspace(0.0, 20.0, 81)
    k = retardation_function(data, t)[:, 2, 2]
    exact = np.exp(-A_DECAY * t) * np.cos(B_FREQ * t)
    assert np.abs(k - exact).max() < 0.01 * np.abs(exact).max()


def test_analytic_case_passes_the_quality_checks():
    quality = time_domain(_analytic(np.arange(0.05, 6.0 + 1e-9, 0.05))).quality
    assert max(quality.k_decay) < 0.05
    assert not any(quality.negative_damping_rad_s) and not any(quality.spike_rad_s)


def test_truncated_data_are_flagged():
    # the frequency grid stops before the damping's peak (1 rad/s): A_inf by Ogilvie
    # wanders with w (24 %)
    quality = time_domain(_analytic(np.arange(0.05, 0.8 + 1e-9, 0.05))).quality
    assert not quality.ok
    assert quality.a_inf_spread[2] > 0.05
    assert any('varies' in w and 'heave' in w for w in quality.warnings)


def test_spiky_and_negative_data_are_flagged():
    w = np.arange(0.1, 4.0 + 1e-9, 0.1)
    data = _analytic(w)
    a, b = data.added_mass.copy(), data.radiation_damping.copy()
    a[25, 2, 2] += 5.0          # an irregular-frequency-like spike in heave at 2.6 rad/s
    b[25, 2, 2] = -0.5          # with negative damping there
    quality = time_domain(HydroData(w, a, b, source='spiky')).quality
    assert 2.6 in [round(x, 6) for x in quality.spike_rad_s[2]]
    assert quality.negative_damping_rad_s[2]
    assert any('spike' in s for s in quality.warnings)
    assert any('negative' in s for s in quality.warnings)


def test_slowly_decaying_retardation_function_is_flagged():
    # K(t) = exp(-0.3 t) cos(t) is still at 22 % of its peak at a 5 s cut-off
    quality = time_domain(_analytic(np.arange(0.1, 4.0 + 1e-9, 0.1)), cutoff_s=5.0).quality
    assert quality.k_decay[2] > 0.05
    assert any('decayed' in s for s in quality.warnings)


def test_moving_a_mass_matrix_to_another_point():
    m = rigid_body_mass_matrix(2.0, np.array([1.0, 2.0, 3.0]), np.zeros(3), np.zeros(3))
    moved = move_matrix(m, np.zeros(3), np.array([0.0, 0.0, -1.0]))
    # about a point 1 m below the CG: roll and pitch inertia grow by m d^2, coupling m d
    assert moved[3, 3] == pytest.approx(2.0 * 1.0 + 2.0)
    assert moved[1, 3] == pytest.approx(-2.0)   # rolling about P moves the CG to -y
    assert np.allclose(moved, moved.T)
    back = move_matrix(moved, np.array([0.0, 0.0, -1.0]), np.zeros(3))
    assert np.allclose(back, m)
