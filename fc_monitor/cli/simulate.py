"""
``fc-monitor simulate``: write an input bag from a scenario description.

The scenario file (YAML, see ``fc_monitor/replay/scenario_file.py`` and ``bags/``)
says how the crane slews and hoists, the sea states over time (JONSWAP), sensor
noise and message rates; the bag holds the joint states and wave spectra a crane
and a wave radar would have published, as ``ros2 bag record`` writes them, and with
``truth:`` the IMUs of a true crane that differs from the model (``--config``).
"""

import argparse
from dataclasses import replace
from pathlib import Path
from typing import Any

from fc_monitor.cli.common import add_config_option, model_from, print_json
from fc_monitor.cli.outputs import new_output


def add_parser(sub: Any) -> None:
    """Register the sub-command."""
    p = sub.add_parser('simulate', help='write an input bag (MCAP) from a scenario file',
                       description='Turn a scenario description (YAML: slew and hoist '
                                   'profiles, JONSWAP sea states over time, sensor noise, '
                                   'message rates) into a rosbag2 MCAP bag of crane joint '
                                   'states and wave spectra.')
    p.add_argument('scenario', metavar='SCENARIO', help='scenario file (YAML)')
    p.add_argument('--out', metavar='FILE.mcap', required=True,
                   help='bag to write: FILE.mcap (one file) or a new folder (bag directory)')
    p.add_argument('--force', action='store_true',
                   help='replace FILE.mcap (or the bag folder) if it exists')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    add_config_option(p)      # the model a scenario's truth: differs from (its IMUs)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Simulate and print."""
    from fc_monitor.replay.scenario_file import load_scenario
    from fc_monitor.replay.simulate import write_scenario_bag

    scenario = load_scenario(args.scenario)
    model = model_from(args) if 'truth' in scenario.extra else None
    with new_output(args.out, args.force) as partial:
        result = write_scenario_bag(scenario, partial, model=model)
    result = replace(result, path=Path(args.out))
    if args.json:
        print_json({'scenario': scenario.name, 'out': str(result.path),
                    'messages': result.messages, 'start_time_ns': result.start_ns,
                    'duration_s': result.duration_s, 'file_bytes': result.file_bytes})
        return 0
    counts = ', '.join(f'{n} on {t}' for t, n in sorted(result.messages.items()))
    print(f'{scenario.name}: wrote {result.path} ({result.file_bytes} bytes, '
          f'{result.duration_s:.1f} s): {counts}')
    return 0
