"""The model file's keys for the response: B(omega), wave excitation, Morison coefficients."""

from fc_monitor.errors import ModelFileError
from fc_monitor.model import model_from_dict
import numpy as np
import pytest

OMEGA = [0.5, 1.0, 1.5]
HEADINGS = [0.0, 90.0, 180.0, 270.0]


def _eye(scale):
    return [[scale if i == j else 0.0 for j in range(6)] for i in range(6)]


def _table():
    """Return a small but complete table: 3 frequencies, 4 headings."""
    return {
        'own_mass_matrix': _eye(1.0e6),
        'omega_rad_s': list(OMEGA),
        'matrices': [_eye(1.0e5) for _ in OMEGA],
        'damping_matrices': [_eye(1.0e4 * (k + 1)) for k in range(len(OMEGA))],
        'excitation': {
            'heading_deg': list(HEADINGS),
            're': [[[float(h + 1), 0.0, 2.0e6, 0.0, 1.0e7, 0.0] for _ in OMEGA]
                   for h in range(len(HEADINGS))],
            'im': [[[0.0, float(w), -1.0e5, 3.0, 0.0, 0.0] for w in OMEGA]
                   for _ in HEADINGS],
        },
    }


@pytest.fixture()
def with_table(model_dict):
    model_dict['barge']['added_mass_by_frequency'] = _table()
    return model_dict


def test_damping_and_excitation_are_read_in_the_contract_shapes(with_table):
    table = model_from_dict(with_table).barge_added_mass_by_frequency
    assert table.damping.shape == (3, 6, 6)
    assert table.damping[2, 4, 4] == 3.0e4
    np.testing.assert_array_equal(table.heading_deg, HEADINGS)
    assert table.excitation.shape == (4, 3, 6)
    assert table.excitation.dtype == complex
    assert table.excitation[1, 0, 0] == 2.0
    assert table.excitation[0, 2, 1] == 1.5j
    assert table.excitation[3, 1, 2] == 2.0e6 - 1.0e5j


def test_without_the_new_keys_they_are_none_and_coefficients_default(model_dict):
    model = model_from_dict(model_dict)
    assert model.barge_added_mass_by_frequency is None
    assert model.load_drag_coefficient == 1.0
    assert model.load_inertia_coefficient == 2.0
    table = _table()
    del table['damping_matrices'], table['excitation']
    model_dict['barge']['added_mass_by_frequency'] = table
    read = model_from_dict(model_dict).barge_added_mass_by_frequency
    assert read.damping is None and read.heading_deg is None and read.excitation is None


def test_morison_coefficients_are_read(model_dict):
    model_dict['load']['drag_coefficient'] = 0.7
    model_dict['load']['inertia_coefficient'] = 1.8
    model = model_from_dict(model_dict)
    assert (model.load_drag_coefficient, model.load_inertia_coefficient) == (0.7, 1.8)


def _edit(key, value):
    def apply(table, load):
        if key.startswith('load.'):
            load[key[5:]] = value
            return
        *parents, last = key.split('.')
        d = table
        for p in parents:
            d = d[p]
        d[last] = value(d[last]) if callable(value) else value
    return apply


T = 'barge.added_mass_by_frequency'
_ASYMMETRIC = [[1.0 if (i, j) == (0, 1) else 0.0 for j in range(6)] for i in range(6)]
BAD = [
    ('damping_matrices', lambda m: m[:2], f'{T}.damping_matrices has 2 entries; expected 3'),
    ('damping_matrices', lambda m: [m[0], m[1], _eye(-1.0e4)], 'negative radiation damping'),
    ('damping_matrices', lambda m: [m[0], m[1], [r[:] for r in m[2][:5]]], 'has 5 rows'),
    ('damping_matrices', lambda m: [m[0], m[1], _ASYMMETRIC], 'not symmetric'),
    ('excitation.heading_deg', [0.0, 90.0, 90.0, 270.0], 'not increasing at entry 2'),
    ('excitation.heading_deg', [0.0, 90.0, 180.0, 360.0], '< 360'),
    ('excitation.heading_deg', [], 'a list of headings'),
    ('excitation.re', lambda r: r[:3],
     f'{T}.excitation.re has 3 entries; expected 4, one per heading'),
    ('excitation.im', lambda r: [r[0][:2]] + r[1:],
     f'{T}.excitation.im[0] has 2 entries; expected 3, one per frequency'),
    ('excitation.re', lambda r: [[row[:5] for row in r[0]]] + r[1:],
     f"'{T}.excitation.re[0][0]' is"),
    ('excitation.im', lambda r: [[['x'] * 6] + r[0][1:]] + r[1:], 'expected a number'),
    ('excitation', {'heading_deg': HEADINGS, 're': []}, f"missing key '{T}.excitation.im'"),
    ('excitation', {'heading_deg': HEADINGS, 're': [], 'im': [], 'phase': 0},
     f"unknown key '{T}.excitation.phase'"),
    ('load.drag_coefficient', -1.0, "'load.drag_coefficient' is -1.0; expected a number >= 0"),
    ('load.inertia_coefficient', 'two',
     "'load.inertia_coefficient' is 'two'; expected a number"),
]


@pytest.mark.parametrize('key, value, words', BAD, ids=[f'{k}-{i}' for i, (k, _, _) in
                                                        enumerate(BAD)])
def test_bad_values_are_one_clear_sentence(with_table, key, value, words):
    _edit(key, value)(with_table['barge']['added_mass_by_frequency'], with_table['load'])
    with pytest.raises(ModelFileError) as err:
        model_from_dict(with_table, source='crane.yaml')
    message = str(err.value)
    assert message.startswith('crane.yaml: ')
    assert words in message
    assert '\n' not in message
