"""Configuration -> the paper's position vectors, and impossible configurations."""

from fc_monitor.errors import ConfigurationError
from fc_monitor.model import Configuration, geometry, model_from_dict, solve
import numpy as np
import pytest

# Annex A of OMAE2011-49303: the boom tip relative to CG^C at the two boom positions
P_C_STERN = [-56.888, 0.0, 99.297]
P_C_PORT = [-28.888, 28.0, 99.297]


def test_position_vectors_of_annex_a(paper_model):
    geo = geometry(paper_model, [180.0, 90.0])
    np.testing.assert_allclose(geo.p_C[0], P_C_STERN, atol=1e-9)
    np.testing.assert_allclose(geo.p_C[1], P_C_PORT, atol=1e-9)
    np.testing.assert_allclose(geo.p_W, [[0.0, 0.0, -12.837]] * 2)
    np.testing.assert_allclose(geo.p_L, [[0.0, 0.0, 50.0]] * 2)


def test_immersion_buoyancy_and_centre_of_buoyancy(paper_model):
    geo = geometry(paper_model, 180.0)
    d = 13.4
    assert geo.immersion_m[0] == pytest.approx(d, abs=1e-9)
    assert geo.F_LB0[0, 2] == pytest.approx(3.1e4 * d)
    np.testing.assert_allclose(geo.p_LB[0], [0.0, 0.0, -50.0 + d / 2.0])
    np.testing.assert_allclose(geo.G_L[0], [0.0, 0.0, -203.1e3 * 9.81])
    assert geo.load_heave_stiffness_n_m[0] == 3.1e4


def test_paying_out_wire_immerses_the_pile_metre_for_metre(paper_model):
    geo = geometry(paper_model, [180.0, 180.0], [12.837, 15.837])
    assert geo.immersion_m[1] - geo.immersion_m[0] == pytest.approx(3.0)


def test_a_load_clear_of_the_water_has_no_buoyancy(model_dict):
    # an 80 m pile hung from its top, hauled in to 0.5 m of wire: its foot is 18.9 m
    # above still water
    model_dict['load'].update(length_m=80.0, hook_offset_m=[0.0, 0.0, 40.0])
    model = model_from_dict(model_dict)
    geo = geometry(model, 180.0, 0.5)
    assert geo.immersion_m[0] == 0.0
    assert geo.F_LB0[0, 2] == 0.0
    assert geo.load_heave_stiffness_n_m[0] == 0.0
    assert len(solve(model, Configuration(wire_length_m=0.5)).modes) == 7


def test_immersion_argument_overrides_geometry(paper_model):
    result = solve(paper_model, Configuration(immersion_m=5.0))
    assert result.immersion_m == 5.0
    np.testing.assert_allclose(result.inputs['F_LB0'], [0.0, 0.0, 3.1e4 * 5.0])


def test_model_overrides_apply(model_dict):
    model_dict['overrides'] = {'buoyancy_n': 1.0e5, 'centre_of_buoyancy_m': [0.0, 0.0, -44.0]}
    geo = geometry(model_from_dict(model_dict), 180.0)
    assert geo.F_LB0[0, 2] == 1.0e5
    np.testing.assert_allclose(geo.p_LB[0], [0.0, 0.0, -44.0])


IMPOSSIBLE = [
    (Configuration(slew_deg=float('nan')), 'slew angle nan deg is not a finite number'),
    (Configuration(slew_deg=float('inf')), 'slew angle inf deg is not a finite number'),
    (Configuration(wire_length_m=float('nan')), 'wire length nan m is not a finite number'),
    (Configuration(wire_length_m=-1.0), 'wire length -1 m is not positive'),
    (Configuration(wire_length_m=0.0), 'wire length 0 m is not positive'),
    (Configuration(wire_length_m=150.0), 'puts the hook 50.56 m under still water'),
    (Configuration(immersion_m=101.0), 'immersion 101.0 m is outside 0 to 100 m'),
    (Configuration(immersion_m=-1.0), 'immersion -1.0 m is outside 0 to 100 m'),
]


@pytest.mark.parametrize('configuration, words', IMPOSSIBLE,
                         ids=[w[:30] for _, w in IMPOSSIBLE])
def test_impossible_configurations_are_refused(paper_model, configuration, words):
    with pytest.raises(ConfigurationError) as info:
        solve(paper_model, configuration)
    assert words in str(info.value)


def test_a_buoyancy_above_the_weight_would_slacken_the_wire(model_dict):
    model_dict['overrides'] = {'buoyancy_n': 2.5e6}
    with pytest.raises(ConfigurationError, match='the wire would go slack'):
        geometry(model_from_dict(model_dict), 180.0)


def test_the_bad_configuration_in_a_batch_is_named(paper_model):
    with pytest.raises(ConfigurationError, match=r'\(configuration 2\)'):
        geometry(paper_model, [0.0, 10.0, float('nan')])
