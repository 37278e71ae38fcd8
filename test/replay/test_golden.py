"""
The shipped scenarios are golden regression tests: the monitor decides what they promise.

Regenerate on purpose (and review the diff) with ``python -m fc_monitor.replay.golden``.
"""

import json
import os

from fc_monitor.replay import load_scenario, replay, write_scenario_bag
from fc_monitor.replay.golden import (alert_differences, expected_decisions,
                                      golden_differences, log_differences)
import pytest

from .conftest import BAGS, decoded_log

SCENARIOS = sorted(BAGS.glob('*.yaml'))
REGENERATE = 'regenerate on purpose with: python -m fc_monitor.replay.golden'


def test_two_to_four_scenarios_are_shipped_with_bags_under_2_mb():
    assert 2 <= len(SCENARIOS) <= 4
    for scenario in SCENARIOS:
        bag = scenario.with_suffix('.mcap')
        assert bag.is_file() and bag.stat().st_size < 2 * 1024 * 1024, bag
        assert scenario.with_suffix('.expected.json').is_file(), REGENERATE


@pytest.mark.slow
@pytest.mark.parametrize('scenario', SCENARIOS, ids=lambda p: p.stem)
def test_the_replay_decides_as_the_golden_file_says(scenario, model):
    bag = scenario.with_suffix('.mcap')
    expected = json.loads(scenario.with_suffix('.expected.json').read_text(encoding='utf-8'))
    actual = expected_decisions(replay(bag, model), bag.name)
    # levels, times and counts equal; the sentences' numbers within their last digit
    assert golden_differences(actual, expected) == [], REGENERATE


@pytest.mark.parametrize('scenario', SCENARIOS, ids=lambda p: p.stem)
def test_the_bag_is_what_its_scenario_file_simulates(scenario, tmp_path):
    out = tmp_path / scenario.with_suffix('.mcap').name
    write_scenario_bag(load_scenario(scenario), out)
    fresh, shipped = decoded_log(out), decoded_log(scenario.with_suffix('.mcap'))
    # the same messages at the same times; floats to 1e-9 relative (golden.RELATIVE_TOLERANCE):
    # numpy's SIMD paths differ by up to about 1e-13 between CPUs
    assert log_differences(fresh, shipped) == [], REGENERATE


def test_the_golden_comparison_takes_another_cpus_last_bits_and_nothing_more(model):
    bag = BAGS / 'sensor_dropout.mcap'
    log = decoded_log(bag)
    assert log_differences(log, log) == []
    topic, schema, t, pt, msg = next(m for m in log if m[0] == '/wave_spectrum')
    n = log.index((topic, schema, t, pt, msg))
    for scale, agree in ((1 + 1e-13, True), (1 + 1e-7, False)):
        changed = type(msg)(layout=msg.layout, data=[x * scale for x in msg.data])
        other = log[:n] + [(topic, schema, t, pt, changed)] + log[n + 1:]
        assert (log_differences(other, log) == []) is agree, scale
    assert log_differences(log[:-1], log) != []
    moved = [(log[0][0], log[0][1], log[0][2] + 1, log[0][3], log[0][4])] + log[1:]
    assert log_differences(moved, log) != []


@pytest.mark.parametrize('a, b, agree', [
    ('limit 2 deg, 0.974 deg', 'limit 2 deg, 0.974 deg', True),
    ('limit 2 deg, 0.974 deg', 'limit 2 deg, 0.975 deg', True),   # the other side of a rounding
    ('limit 2 deg, 0.974 deg', 'limit 2 deg, 0.976 deg', False),
    ('limit 2 deg, 0.974 deg', 'limit 2 deg, 0.99 deg', False),
    ('hook 0.97 m', 'hook 0.969 m', True),      # 0.9695 printed to 3 digits drops its 0
    ('hook 0.97 m', 'hook 0.958 m', False),
    ('limit 2 deg, 0.974 deg', 'limit 4 deg, 0.974 deg', False),
    ('limit 2 deg, 0.974 deg', 'limit 2 rad, 0.974 deg', False),
    ('utilisation 0.49; Hs 0.21 m', 'utilisation 0.49; Hs 0.21 m.', False),
    ('period 9.89 s', 'period 9.90 s', True),
])
def test_alert_sentences_agree_within_their_last_printed_digit(a, b, agree):
    alert = {'t_s': 1.0, 'level': 'OK'}
    assert (alert_differences([{**alert, 'message': a}], [{**alert, 'message': b}]) == []) \
        is agree


def test_numpy_runs_on_the_simd_path_the_environment_names():
    # `make portable` runs these tests again with NPY_DISABLE_CPU_FEATURES set: numpy
    # must then really run without those groups, or the second pass checks nothing
    from numpy._core._multiarray_umath import __cpu_features__
    named = os.environ.get('NPY_DISABLE_CPU_FEATURES', '').split()
    assert [g for g in named if __cpu_features__.get(g)] == []
