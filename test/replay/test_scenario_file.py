"""Scenario description files: parsed into a Scenario, refused with the key named."""

import copy

from fc_monitor.replay import load_scenario, scenario_from_dict, ScenarioError
from fc_monitor.replay.simulate import bag_messages
import pytest

from .conftest import BAGS

GOOD = {'name': 'test', 'duration_s': 10, 'slew_deg': [[0, 90], [10, 100]],
        'wire_length_m': [[0, 12.837]], 'seas': [{'start_s': 0, 'hs_m': 1.0, 'tp_s': 8.0}]}


def test_a_shipped_scenario_file_becomes_a_scenario():
    s = load_scenario(BAGS / 'sensor_dropout.yaml')
    assert s.name == 'joint-state dropout' and s.duration_s == 140
    assert s.extra['joint_state_gaps'] == ((50.0, 65.0),)
    assert s.extra['topics']['joint_states'] == '/crane/joint_states'
    assert s.extra['topics']['wave_direction'] == '/wave_direction'
    assert [sea.heading_deg for sea in s.seas] == [0.0]                 # head seas


def test_defaults_and_gaps_reach_the_messages():
    data = dict(GOOD, joint_state_gaps=[[2, 4]], start_time_utc='2024-01-01T00:00:00Z')
    s = scenario_from_dict(data)
    msgs = list(bag_messages(s))
    joints = [t for t, key, _ in msgs if key == 'joint_states']
    start = s.extra['start_time_ns']
    assert start == 1704067200 * 10**9
    assert len(joints) == 101 - 20                           # 10 Hz, 2 s left out
    assert not any(start + 2 * 10**9 <= t < start + 4 * 10**9 for t in joints)
    assert sum(1 for _, key, _ in msgs if key == 'wave_spectrum') == 6


@pytest.mark.parametrize('change, words', [
    ({'duration_s': -1}, 'duration_s is -1; expected a number > 0'),
    ({'name': ''}, 'name is'),
    ({'slew_deg': [[0, 1], [0, 2]]}, 'times must increase'),
    ({'slew_deg': 'fast'}, "slew_deg is 'fast'; expected a list"),
    ({'seas': [{'start_s': 0, 'hs_m': 1.0}]}, "seas[0]: missing key 'tp_s'"),
    ({'seas': [{'start_s': 0, 'hs_m': 1.0, 'tp_s': 8, 'gamma': 9}]},
     'gamma is 9; expected 1 to 7'),
    ({'seas': [{'start_s': 0, 'hs_m': 1.0, 'tp_s': 8, 'Hs': 1}]}, "unknown key 'Hs'"),
    ({'speed': 3}, "unknown key 'speed'"),
    ({'start_time_utc': 'noon'}, 'start_time_utc is'),
    ({'joint_state_gaps': [[5, 4]]}, 'ends (4 s) before it starts'),
    ({'topics': {'joint_states': 'relative'}}, 'expected an absolute topic name'),
    ({'seas': [{'start_s': 0, 'hs_m': 1.0, 'tp_s': 8, 'heading_deg': 'beam'}]},
     "seas[0].heading_deg is 'beam'; expected a number"),
    ({'seas': [{'start_s': 0, 'hs_m': 1.0, 'tp_s': 8, 'heading_deg': float('nan')}]},
     'seas[0].heading_deg is nan; expected a finite number'),
    ({'seas': [{'start_s': 0, 'hs_m': 1.0, 'tp_s': 8, 'heading_deg': 400}]},
     'seas[0].heading_deg is 400; expected -360 to 360 deg (waves from'),
    ({'seas': [{'start_s': 0, 'hs_m': 1.0, 'tp_s': 8, 'heading_deg': 90},
               {'start_s': 5, 'hs_m': 1.0, 'tp_s': 8}]},
     'seas[1] has no heading_deg while seas[0] has one'),
])
def test_bad_values_are_refused_naming_the_key(change, words):
    data = copy.deepcopy(GOOD)
    data.update(change)
    with pytest.raises(ScenarioError) as err:
        scenario_from_dict(data, 'my.yaml')
    assert words in str(err.value) and str(err.value).startswith('my.yaml: ')
    assert isinstance(err.value, ValueError)


def test_a_missing_key_and_bad_yaml_are_refused(tmp_path):
    data = dict(GOOD)
    del data['seas']
    with pytest.raises(ScenarioError, match="missing key 'seas'"):
        scenario_from_dict(data)
    bad = tmp_path / 'bad.yaml'
    bad.write_text('name: [unclosed\n', encoding='utf-8')
    with pytest.raises(ScenarioError, match='not valid YAML at line'):
        load_scenario(bad)
    with pytest.raises(ScenarioError, match='cannot read'):
        load_scenario(tmp_path / 'none.yaml')


def test_a_sea_with_a_heading_sends_its_wave_direction_before_each_spectrum():
    data = dict(GOOD, seas=[{'start_s': 0, 'hs_m': 1.0, 'tp_s': 8.0, 'heading_deg': 0},
                            {'start_s': 5, 'hs_m': 2.0, 'tp_s': 26.5, 'heading_deg': -90}])
    s = scenario_from_dict(data)
    assert [sea.heading_deg for sea in s.seas] == [0.0, -90.0]
    assert s.extra['topics']['wave_direction'] == '/wave_direction'
    msgs = [(t, key, msg) for t, key, msg in bag_messages(s) if key != 'joint_states']
    assert [key for _, key, _ in msgs] == ['wave_direction', 'wave_spectrum'] * 6
    assert [m.data for _, key, m in msgs if key == 'wave_direction'] == [0.0] * 3 + [-90.0] * 3
    assert all(a[0] == b[0] for a, b in zip(msgs[::2], msgs[1::2]))   # same log time
    # without headings: no wave direction, no topic for it
    plain = scenario_from_dict(dict(GOOD, topics={'wave_direction': '/radar/direction'}))
    assert 'wave_direction' not in plain.extra['topics']
    assert not any(key == 'wave_direction' for _, key, _ in bag_messages(plain))
