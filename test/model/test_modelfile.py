"""The model file: the shipped one loads, every bad one is refused with a clear message."""

import math
from pathlib import Path

from fc_monitor.errors import ModelFileError
from fc_monitor.model import default_model_path, load_model, model_from_dict
import numpy as np
import pytest
import yaml


def test_shipped_model_is_the_papers_annex_a(paper_model):
    assert paper_model.barge_mass_matrix[4, 4] == 1.5e10
    assert paper_model.barge_stiffness_matrix[2, 2] == 2.3e7
    assert paper_model.load_mass_matrix[3, 3] == 1.1e8
    assert paper_model.load_heave_stiffness_n_m == 3.1e4
    assert paper_model.load_mass_kg == 203.1e3
    np.testing.assert_array_equal(paper_model.hook_offset_m, [0.0, 0.0, 50.0])
    assert paper_model.default_wire_length_m == 12.837
    assert paper_model.damping_ratio == (0.02,)
    assert paper_model.hardware_id == 'mali-ston-crane-barge'


def test_default_model_path_is_the_shipped_file():
    assert default_model_path().name == 'omae2011_consistent.yaml'
    assert load_model(None).name == load_model(default_model_path()).name
    # the paper's example stays shipped beside it, by name
    assert default_model_path('omae2011_barge.yaml').name == 'omae2011_barge.yaml'
    with pytest.raises(ModelFileError, match='shipped model nothere.yaml not found'):
        default_model_path('nothere.yaml')


def test_waterplane_area_is_the_same_as_heave_stiffness(model_dict):
    del model_dict['load']['heave_waterplane_stiffness_n_m']
    model_dict['load']['waterplane_area_m2'] = 3.1e4 / (1025.0 * 9.81)
    model = model_from_dict(model_dict)
    assert model.load_heave_stiffness_n_m == pytest.approx(3.1e4, rel=1e-12)


def _write(tmp_path, data, text=None):
    path = tmp_path / 'crane.yaml'
    path.write_text(text if text is not None else yaml.safe_dump(data), encoding='utf-8')
    return path


def _set(d, key, value):
    *parents, last = key.split('.')
    for p in parents:
        d = d[p]
    if value is _DELETE:
        del d[last]
    else:
        d[last] = value


class _Deleted:
    """The key is taken out of the file (a stable name in the test's id: pytest -n)."""

    def __repr__(self) -> str:
        return '<deleted>'


_DELETE = _Deleted()
_BAD_MASS = [[1.0 if i == j else 0.0 for j in range(6)] for i in range(6)]
_ASYMMETRIC = [row[:] for row in _BAD_MASS]
_ASYMMETRIC[0][4] = 0.5
_INDEFINITE = [row[:] for row in _BAD_MASS]
_INDEFINITE[3][3] = -1.0

BAD_FILES = [
    # (edit, value, words the message must contain)
    ('barge.total_mass_matrix', _DELETE, ["missing key 'barge.total_mass_matrix'"]),
    ('wire', _DELETE, ["missing key 'wire'"]),
    ('barge.total_mass_matrix', [[1.0] * 6] * 5, ["'barge.total_mass_matrix'", '5 rows',
                                                  '6x6']),
    ('barge.stiffness_matrix', [[0.0] * 5] * 6, ["'barge.stiffness_matrix'", 'row 0',
                                                 '5 entries', 'expected 6']),
    ('load.total_mass_matrix', _ASYMMETRIC, ["'load.total_mass_matrix'", 'not symmetric',
                                             '[0][4] = 0.5', '[4][0] = 0']),
    ('barge.total_mass_matrix', _INDEFINITE, ["'barge.total_mass_matrix'",
                                              'not positive definite']),
    ('load.length_m', -100.0, ["'load.length_m'", '-100.0', '> 0']),
    ('wire.default_length_m', 0.0, ["'wire.default_length_m'", '> 0']),
    ('load.mass_kg', float('nan'), ["'load.mass_kg'", 'nan', 'finite']),
    ('barge.cg_height_above_water_m', float('inf'), ["'barge.cg_height_above_water_m'",
                                                     'finite']),
    ('crane.tip_radius_m', 'long', ["'crane.tip_radius_m'", "'long'", 'a number']),
    ('crane.slew_axis_m', [1.0], ["'crane.slew_axis_m'", 'a list of 2 numbers']),
    ('load.hook_offset_m', [0.0, 0.0, None], ["'load.hook_offset_m[2]'", 'None']),
    ('barge.stifness_matrix', [[0.0]], ["unknown key 'barge.stifness_matrix'",
                                        'stiffness_matrix']),
    ('damping_ratio', 1.5, ["'damping_ratio'", '< 1']),
    ('damping_ratio', [0.02, 0.03], ['damping_ratio has 2 values', '7 non-zero modes']),
    ('load.waterplane_area_m2', 3.0, ['exactly one of heave_waterplane_stiffness_n_m']),
    ('overrides', {'immersion_m': 150.0}, ["'overrides.immersion_m'", '<= 100']),
    ('barge', [1, 2], ["key 'barge'", 'a mapping']),
]


@pytest.mark.parametrize('key, value, words', BAD_FILES,
                         ids=[f'{k}={v!r}'[:40] for k, v, _ in BAD_FILES])
def test_bad_model_file_names_file_key_and_expectation(tmp_path, model_dict, key, value,
                                                       words):
    from fc_monitor.model import Configuration, solve
    _set(model_dict, key, value)
    path = _write(tmp_path, model_dict)
    with pytest.raises(ModelFileError) as info:
        solve(load_model(path), Configuration())   # per-mode damping is checked here
    message = str(info.value)
    assert str(path) in message
    for word in words:
        assert word in message, message
    assert '\n' not in message


def test_not_yaml_says_where(tmp_path):
    path = _write(tmp_path, None, text='barge: [1, 2\nload: {')
    with pytest.raises(ModelFileError, match=r'not valid YAML at line \d+, column \d+'):
        load_model(path)


def test_missing_file(tmp_path):
    with pytest.raises(ModelFileError, match='cannot read the model file'):
        load_model(tmp_path / 'nothing.yaml')


def test_error_types_are_value_errors():
    assert issubclass(ModelFileError, ValueError)


def test_overrides_are_read(model_dict):
    model_dict['overrides'] = {'immersion_m': 10.0, 'buoyancy_n': 2.0e5,
                               'centre_of_buoyancy_m': [0.0, 0.0, -45.0]}
    model = model_from_dict(model_dict)
    assert model.immersion_override_m == 10.0
    assert model.buoyancy_override_n == 2.0e5
    np.testing.assert_array_equal(model.centre_of_buoyancy_override_m, [0.0, 0.0, -45.0])
    assert not math.isnan(model.gravity_m_s2)


def test_the_fast_yaml_parser_reads_what_safe_load_reads_and_refuses_objects():
    from fc_monitor.model.modelfile import _safe_yaml
    for name in ('omae2011_barge.yaml', 'omae2011_consistent.yaml'):
        text = (Path(__file__).resolve().parents[2] / 'config' / name).read_text()
        assert _safe_yaml(text) == yaml.safe_load(text)
    with pytest.raises(yaml.constructor.ConstructorError, match='python/object/apply'):
        _safe_yaml("!!python/object/apply:os.system ['true']")
