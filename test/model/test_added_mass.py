"""The load's added mass by immersion: strip theory, tables, and the model file keys."""

from fc_monitor.errors import ModelFileError
from fc_monitor.model import Configuration, geometry, model_from_dict, solve
from fc_monitor.model.added_mass import strip_theory_added_mass
from fc_monitor.model.modelfile import uniform_pile_mass_matrix
import numpy as np
import pytest

RHO = 1025.0
D, L = 2.0, 100.0


def test_strip_theory_is_the_integral_over_the_immersed_length():
    d = 13.4
    a = strip_theory_added_mass([d], D, L, RHO)[0]
    m_a = RHO * np.pi * D ** 2 / 4.0
    z = np.linspace(-L / 2, -L / 2 + d, 200001)            # the immersed part, about CG
    assert a[0, 0] == pytest.approx(m_a * d)
    assert a[0, 4] == pytest.approx(np.trapezoid(m_a * z, z), rel=1e-9)
    assert a[1, 3] == pytest.approx(-a[0, 4])
    assert a[3, 3] == pytest.approx(np.trapezoid(m_a * z ** 2, z), rel=1e-9)
    assert a[2, 2] == pytest.approx(RHO * D ** 3 / 6.0)
    assert a[5, 5] == 0.0
    np.testing.assert_array_equal(a, a.T)
    np.testing.assert_array_equal(strip_theory_added_mass([0.0], D, L, RHO)[0], 0.0)


def _by_immersion(model_dict, added_mass):
    load = model_dict['load']
    del load['total_mass_matrix']
    load['diameter_m'] = D
    load['added_mass'] = added_mass
    return model_from_dict(model_dict)


def _fixed(model_dict, total):
    model_dict['load']['total_mass_matrix'] = total.tolist()
    return model_from_dict(model_dict)


def test_strip_theory_model_equals_a_fixed_model_with_the_same_matrix(model_dict):
    import copy
    fixed_dict = copy.deepcopy(model_dict)
    model = _by_immersion(model_dict, {'method': 'strip_theory'})
    for wire in (12.837, 20.0, 30.0):
        geo = geometry(model, 180.0, wire)
        own = uniform_pile_mass_matrix(203.1e3, L, D)
        expected = own + strip_theory_added_mass(geo.immersion_m, D, L, RHO)[0]
        np.testing.assert_allclose(geo.load_mass_matrix[0], expected)
        moving = solve(model, Configuration(180.0, wire))
        still = solve(_fixed(copy.deepcopy(fixed_dict), expected), Configuration(180.0, wire))
        np.testing.assert_allclose(moving.omega_rad_s, still.omega_rad_s, rtol=1e-12)
        np.testing.assert_allclose(moving.inputs['M_L'], expected)


def test_more_immersion_more_added_mass_slower_pendulum(model_dict):
    model = _by_immersion(model_dict, {'method': 'strip_theory'})
    geo = geometry(model, [180.0, 180.0], [12.837, 22.837])
    assert geo.load_mass_matrix[1, 0, 0] - geo.load_mass_matrix[0, 0, 0] == pytest.approx(
        RHO * np.pi * D ** 2 / 4.0 * 10.0)


def test_table_is_interpolated_in_immersion(model_dict):
    a0 = np.zeros((6, 6))
    a1 = np.diag([4e4, 4e4, 1e3, 8e7, 8e7, 0.0])
    model = _by_immersion(model_dict, {'method': 'table', 'immersion_m': [0.0, 20.0],
                                       'matrices': [a0.tolist(), a1.tolist()]})
    own = uniform_pile_mass_matrix(203.1e3, L, D)
    geo = geometry(model, [180.0, 180.0, 180.0], [0.5, 12.837, 60.0 - 0.563])
    # 13.4 m of 20 m; beyond the table the last row holds
    np.testing.assert_allclose(geo.load_mass_matrix[1], own + a1 * 13.4 / 20.0, rtol=1e-12)
    np.testing.assert_allclose(geo.load_mass_matrix[2], own + a1)


def test_own_mass_matrix_may_be_given(model_dict):
    own = np.diag([2.031e5, 2.031e5, 2.031e5, 1.7e8, 1.7e8, 1e5])
    model_dict['load']['own_mass_matrix'] = own.tolist()
    model = _by_immersion(model_dict, {'method': 'strip_theory'})
    np.testing.assert_allclose(model.load_added_mass.own_mass_matrix, own)


@pytest.mark.parametrize('edit, words', [
    (lambda d: d['load'].update(added_mass={'method': 'strip_theory'}),
     'exactly one of total_mass_matrix'),
    (lambda d: (d['load'].pop('total_mass_matrix'),
                d['load'].update(added_mass={'method': 'panel'}, diameter_m=2.0)),
     "'load.added_mass.method' is 'panel'"),
    (lambda d: (d['load'].pop('total_mass_matrix'),
                d['load'].update(added_mass={'method': 'strip_theory'})),
     "needs 'load.own_mass_matrix' or 'load.diameter_m'"),
    (lambda d: (d['load'].pop('total_mass_matrix'),
                d['load'].update(added_mass={'method': 'table', 'immersion_m': [0.0, 5.0, 5.0],
                                             'matrices': [np.zeros((6, 6)).tolist()] * 3},
                                 diameter_m=2.0)),
     'not increasing at entry 2'),
    (lambda d: (d['load'].pop('total_mass_matrix'),
                d['load'].update(added_mass={'method': 'table', 'immersion_m': [0.0, 5.0],
                                             'matrices': [np.zeros((6, 6)).tolist()]},
                                 diameter_m=2.0)),
     'has 1 entries; expected 2'),
    (lambda d: d['load'].update(diameter_m=2.0), "'load.diameter_m' goes with load.added_mass"),
])
def test_bad_added_mass_keys_are_refused(model_dict, edit, words):
    edit(model_dict)
    with pytest.raises(ModelFileError) as info:
        model_from_dict(model_dict, source='crane.yaml')
    assert words in str(info.value)
    assert str(info.value).startswith('crane.yaml: ')


def test_hydrodynamics_records_are_carried(model_dict):
    model_dict['hydrodynamics'] = {'barge': {'source': 'fc-monitor hydro box',
                                             'quality': {'ok': True, 'warnings': []}}}
    model = model_from_dict(model_dict)
    assert model.hydrodynamics['barge']['quality']['ok'] is True
    model_dict['hydrodynamics'] = {'hull': {}}
    with pytest.raises(ModelFileError, match="unknown key 'hydrodynamics.hull'"):
        model_from_dict(model_dict)


def _with_table(model_dict, added_of_omega):
    """Give the paper's barge an A(omega) table: own = total - A_inf, A(w) given."""
    total = np.array(model_dict['barge']['total_mass_matrix'], dtype=float)
    a_inf = np.diag([1.0e6, 1.2e6, 2.8e7, 1.0e9, 1.0e10, 1.7e8])
    omegas = [0.2, 0.5, 1.0, 2.0]
    model_dict['barge']['added_mass_by_frequency'] = {
        'own_mass_matrix': (total - a_inf).tolist(), 'omega_rad_s': omegas,
        'matrices': [(added_of_omega(w) * a_inf).tolist() for w in omegas]}
    return model_from_dict(model_dict), total - a_inf, a_inf


def test_frequency_dependent_with_a_constant_table_is_the_a_inf_solution(model_dict):
    from fc_monitor.model.frequency_dependent import frequency_dependent_modes
    model, _, _ = _with_table(model_dict, lambda w: 1.0)
    modes = frequency_dependent_modes(model, Configuration(180.0))
    base = solve(model, Configuration(180.0))
    assert all(m.converged for m in modes)
    np.testing.assert_allclose([m.omega_rad_s for m in modes], base.omega_rad_s, rtol=1e-9)


def test_frequency_dependent_modes_are_fixed_points(model_dict):
    import dataclasses
    from fc_monitor.model.frequency_dependent import frequency_dependent_modes
    # added mass falling with frequency, as a barge's heave added mass does
    model, own, a_inf = _with_table(model_dict, lambda w: 1.0 + 0.6 / (1.0 + 4.0 * w))
    modes = frequency_dependent_modes(model, Configuration(180.0))
    table = model.barge_added_mass_by_frequency
    heave = next(m for m in modes if m.label == 'barge heave')
    assert heave.converged and heave.omega_rad_s < heave.omega_inf_rad_s
    # solving with A(omega) at the returned omega gives that omega back
    at = solve(dataclasses.replace(model, barge_mass_matrix=table.total_at(heave.omega_rad_s)),
               Configuration(180.0))
    found = [m.omega_rad_s for m in at.modes if m.label == 'barge heave']
    assert found[0] == pytest.approx(heave.omega_rad_s, rel=1e-6)
    # heave alone: omega^2 = C33 / (M33 own + A33(omega)) holds at the fixed point
    k33 = 2.3e7 + 3.1e4
    m33 = own[2, 2] + (1.0 + 0.6 / (1.0 + 4.0 * heave.omega_rad_s)) * a_inf[2, 2]
    assert heave.omega_rad_s == pytest.approx(np.sqrt(k33 / (m33 + 4.5e4)), rel=0.02)


def test_frequency_dependent_needs_the_table(paper_model):
    from fc_monitor.model.frequency_dependent import frequency_dependent_modes
    with pytest.raises(ModelFileError, match='no barge.added_mass_by_frequency'):
        frequency_dependent_modes(paper_model, Configuration(180.0))
