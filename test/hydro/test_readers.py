"""The WAMIT .1 reader on a file written from known values, and its errors."""

from fc_monitor.errors import HydroError
from fc_monitor.hydro.readers import read_wamit_1, wamit_exponent
import numpy as np
import pytest

RHO, ULEN = 1025.0, 10.0


def _known():
    rng = np.random.default_rng(3)
    omega = np.array([0.5, 1.0, 1.5, 2.0])
    a = rng.uniform(1.0, 2.0, (4, 6, 6)) * 1e6
    b = rng.uniform(0.1, 1.0, (4, 6, 6)) * 1e6
    return omega, a, b, np.full((6, 6), 3e6), np.full((6, 6), 4e6)


def _write(path, omega, a, b, a_inf, a_zero):
    lines = []
    for per, m in ((-1.0, a_zero), (0.0, a_inf)):          # PER < 0: omega = 0; PER = 0: inf
        for i in range(6):
            for j in range(6):
                k = wamit_exponent(i, j)
                value = m[i, j] / (RHO * ULEN ** k)
                lines.append(f'{per:14.6E} {i + 1:5d} {j + 1:5d} {value:14.6E}')
    for n, w in enumerate(omega):
        for i in range(6):
            for j in range(6):
                k = wamit_exponent(i, j)
                norm = RHO * ULEN ** k
                lines.append(f'{2 * np.pi / w:14.6E} {i + 1:5d} {j + 1:5d} '
                             f'{a[n, i, j] / norm:14.6E} {b[n, i, j] / (norm * w):14.6E}')
    path.write_text('\n'.join(lines) + '\n', encoding='utf-8')


def test_wamit_reader_restores_si_values(tmp_path):
    omega, a, b, a_inf, a_zero = _known()
    path = tmp_path / 'body.1'
    _write(path, omega[::-1], a[::-1], b[::-1], a_inf, a_zero)   # WAMIT lists by period
    data = read_wamit_1(path, rho_kg_m3=RHO, length_scale_m=ULEN)
    assert np.allclose(data.omega_rad_s, omega, rtol=1e-6)
    assert np.allclose(data.added_mass, a, rtol=1e-6)
    assert np.allclose(data.radiation_damping, b, rtol=1e-6)
    assert np.allclose(data.added_mass_inf, a_inf, rtol=1e-6)
    assert np.allclose(data.added_mass_zero, a_zero, rtol=1e-6)


@pytest.mark.parametrize('bad, what', [
    ('  6.28 1 1 x 2.0', 'line 2'),
    ('  6.28 1 7 1.0 2.0', 'line 2'),
    ('  6.28 1 1 1.0', 'line 2'),
    ('  0.0 1 1 1.0 2.0', 'line 2'),
])
def test_malformed_wamit_line_names_file_and_line(tmp_path, bad, what):
    path = tmp_path / 'bad.1'
    path.write_text('  6.28 1 1 1.0 2.0\n' + bad + '\n', encoding='utf-8')
    with pytest.raises(HydroError) as err:
        read_wamit_1(path)
    message = str(err.value)
    assert str(path) in message and what in message and '\n' not in message


def test_too_few_periods_and_missing_file(tmp_path):
    path = tmp_path / 'short.1'
    path.write_text('  6.28 3 3 1.0 2.0\n', encoding='utf-8')
    with pytest.raises(HydroError, match='at least 3'):
        read_wamit_1(path)
    with pytest.raises(HydroError, match='cannot read'):
        read_wamit_1(tmp_path / 'none.1')
