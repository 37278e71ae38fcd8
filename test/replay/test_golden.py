"""
The shipped scenarios are golden regression tests: the monitor decides what they promise.

Regenerate on purpose (and review the diff) with ``python -m fc_monitor.replay.golden``.
"""

import json

from fc_monitor.replay import load_scenario, replay, write_scenario_bag
from fc_monitor.replay.golden import expected_decisions
import pytest

from .conftest import BAGS, decoded_log

SCENARIOS = sorted(BAGS.glob('*.yaml'))
REGENERATE = 'regenerate on purpose with: python -m fc_monitor.replay.golden'


def test_two_or_three_scenarios_are_shipped_with_bags_under_2_mb():
    assert 2 <= len(SCENARIOS) <= 3
    for scenario in SCENARIOS:
        bag = scenario.with_suffix('.mcap')
        assert bag.is_file() and bag.stat().st_size < 2 * 1024 * 1024, bag
        assert scenario.with_suffix('.expected.json').is_file(), REGENERATE


@pytest.mark.parametrize('scenario', SCENARIOS, ids=lambda p: p.stem)
def test_the_replay_decides_as_the_golden_file_says(scenario, model):
    bag = scenario.with_suffix('.mcap')
    expected = json.loads(scenario.with_suffix('.expected.json').read_text(encoding='utf-8'))
    actual = expected_decisions(replay(bag, model), bag.name)
    assert actual['alerts'] == expected['alerts'], REGENERATE
    assert actual == expected, REGENERATE


@pytest.mark.parametrize('scenario', SCENARIOS, ids=lambda p: p.stem)
def test_the_bag_is_what_its_scenario_file_simulates(scenario, tmp_path):
    out = tmp_path / scenario.with_suffix('.mcap').name
    write_scenario_bag(load_scenario(scenario), out)
    fresh, shipped = decoded_log(out), decoded_log(scenario.with_suffix('.mcap'))
    assert len(fresh) == len(shipped), REGENERATE
    assert fresh == shipped, REGENERATE
