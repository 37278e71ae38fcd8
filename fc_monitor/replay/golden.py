"""
Golden regression files of the shipped scenarios: ``bags/<name>.expected.json``.

Each scenario in ``bags/`` is a description (``<name>.yaml``), the bag simulated
from it (``<name>.mcap``) and the decisions the monitor takes on that bag
(``<name>.expected.json``: the alert timeline, with the advice on limits as
``fc-monitor replay`` works it out, decision counts, messages read).
The tests replay the bag and compare.  When the monitor is meant to decide
differently (a new threshold, a better model), regenerate on purpose and review
the diff::

    python -m fc_monitor.replay.golden            # bags and expected decisions
    python -m fc_monitor.replay.golden --keep-bags   # expected decisions only
"""

import argparse
import json
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional

from fc_monitor.model import load_model
from fc_monitor.replay.driver import replay, ReplaySummary
from fc_monitor.replay.scenario_file import load_scenario
from fc_monitor.replay.simulate import write_scenario_bag

#: the shipped scenarios, beside the repository's package
BAGS = Path(__file__).resolve().parents[2] / 'bags'


def expected_decisions(summary: ReplaySummary, bag_name: str) -> Dict[str, Any]:
    """Return what a golden file holds for a replay (no paths, no wall-clock times)."""
    data = summary.as_dict()
    return {'bag': bag_name, 'messages_read': data['messages_read'],
            'decisions': data['decisions'], 'decision_levels': data['decision_levels'],
            'alerts': data['alerts']}


def regenerate(bags: Path = BAGS, keep_bags: bool = False) -> List[Path]:
    """Simulate every ``bags/*.yaml`` (unless ``keep_bags``) and rewrite its golden file."""
    written = []
    model = load_model()
    for scenario_file in sorted(bags.glob('*.yaml')):
        bag = scenario_file.with_suffix('.mcap')
        if not keep_bags:
            write_scenario_bag(load_scenario(scenario_file), bag, overwrite=True)
        golden = scenario_file.with_suffix('.expected.json')
        golden.write_text(json.dumps(expected_decisions(replay(bag, model), bag.name),
                                     indent=2) + '\n', encoding='utf-8')
        written += [bag, golden]
    return written


def main(argv: Optional[List[str]] = None) -> int:
    """Regenerate the golden files (``python -m fc_monitor.replay.golden``)."""
    parser = argparse.ArgumentParser(prog='python -m fc_monitor.replay.golden',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--bags', type=Path, default=BAGS, help='the scenario folder')
    parser.add_argument('--keep-bags', action='store_true',
                        help='do not simulate the bags again, only replay them')
    args = parser.parse_args(argv)
    for path in regenerate(args.bags, args.keep_bags):
        print(f'wrote {path.name}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
