"""
Random edits of the shipped model file (hypothesis).

Removed keys, wrong types, non-finite numbers, asymmetric matrices, negative and
extreme values: the file is either accepted and every configuration it is asked for
solves to finite modes (or is refused as a configuration the model cannot represent),
or it is refused with :class:`ModelFileError`. Every refusal is one line.
"""

import copy
import math
from pathlib import Path

from fc_monitor.errors import ConfigurationError, ModelFileError, SolverError
from fc_monitor.model import Configuration, model_from_dict, solve
from hypothesis import event, given, HealthCheck, settings, strategies as st
import yaml

MODEL = yaml.safe_load((Path(__file__).resolve().parents[2] / 'config'
                        / 'omae2011_barge.yaml').read_text(encoding='utf-8'))


def _paths(value, prefix=()):
    """Return the path of every key, list element and leaf of the parsed file."""
    out = [prefix] if prefix else []
    if isinstance(value, dict):
        for key, item in value.items():
            out += _paths(item, prefix + (key,))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            out += _paths(item, prefix + (i,))
    return out


PATHS = _paths(MODEL)
MATRICES = [p for p in PATHS if p[-1] in ('total_mass_matrix', 'stiffness_matrix')]
WRONG_TYPE = st.one_of(st.none(), st.booleans(), st.text(max_size=8),
                       st.sampled_from(['1e6', 'nan', '.inf', '-1', '0x10', '']),
                       st.lists(st.floats(-10, 10), max_size=7), st.just({}),
                       st.dictionaries(st.text(max_size=5), st.integers(), max_size=2))
NUMBER = st.one_of(st.sampled_from([float('nan'), float('inf'), -float('inf'), 0.0, -0.0,
                                    -1.0, 5e-324, 1e-300, 1e300, -1e300]),
                   st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**20, 10**20))


def _parent(data, path):
    for key in path[:-1]:
        data = data[key]
    return data


@st.composite
def edited_models(draw):
    """Return the model file as dicts with one to three random edits."""
    data = copy.deepcopy(MODEL)
    for _ in range(draw(st.integers(1, 3))):
        edit = draw(st.sampled_from(['remove', 'wrong type', 'number', 'negate', 'scale',
                                     'asymmetric', 'unknown key']))
        if edit == 'asymmetric':
            path = draw(st.sampled_from(MATRICES))
            try:
                matrix = _parent(data, path)[path[-1]]
                i, j = draw(st.integers(0, 5)), draw(st.integers(0, 5))
                matrix[i][j] = float(matrix[i][j]) + draw(st.sampled_from([1.0, 1e3, 1e9]))
            except (KeyError, IndexError, TypeError, ValueError):
                pass                                 # an earlier edit changed its shape
            continue
        path = draw(st.sampled_from(PATHS))
        try:
            parent = _parent(data, path)
            key = path[-1]
            old = parent[key]
        except (KeyError, IndexError, TypeError):
            continue                                 # an earlier edit removed it
        if not isinstance(parent, (dict, list)):
            continue                    # an earlier edit made it a string: indexed, not edited
        if edit == 'remove':
            if isinstance(parent, list):
                parent.pop(key)
            else:
                del parent[key]
        elif edit == 'wrong type':
            parent[key] = draw(WRONG_TYPE)
        elif edit == 'number':
            parent[key] = draw(NUMBER)
        elif edit == 'negate' and isinstance(old, (int, float)) and not isinstance(old, bool):
            parent[key] = -old
        elif edit == 'scale' and isinstance(old, (int, float)) and not isinstance(old, bool):
            parent[key] = old * draw(st.sampled_from([1e-12, 1e-3, 10.0, 1e6, 1e200]))
        elif edit == 'unknown key' and isinstance(old, dict):
            old[draw(st.text(min_size=1, max_size=6))] = 1.0
    return data


def _one_line(err):
    text = str(err)
    assert text and '\n' not in text, repr(text)


@settings(deadline=None, database=None, max_examples=250,
          suppress_health_check=[HealthCheck.too_slow])
@given(edited_models(), st.sampled_from([0.0, 90.0, 180.0, 271.5]),
       st.sampled_from([None, 1.0, 12.837, 40.0]), st.sampled_from(['paper', 'symmetric']))
def test_an_edited_model_file_is_accepted_and_solvable_or_refused_in_one_line(
        data, slew_deg, wire_m, formulation):
    try:
        model = model_from_dict(data, source='edited.yaml')
    except ModelFileError as err:
        _one_line(err)
        assert str(err).startswith('edited.yaml: ')
        event('refused: model file')
        return
    try:
        result = solve(model, Configuration(slew_deg=slew_deg, wire_length_m=wire_m),
                       formulation)
    except (ConfigurationError, SolverError, ModelFileError) as err:
        _one_line(err)
        event(f'refused: {type(err).__name__}')
        return
    event('solved')
    omega = [m.omega_rad_s for m in result.modes]
    assert all(math.isfinite(w) and w > 0.0 for w in omega) and omega == sorted(omega)
    assert all(math.isfinite(m.zeta) and 0.0 <= m.zeta < 1.0 for m in result.modes)
    assert all(math.isfinite(m.period_s) for m in result.modes)
