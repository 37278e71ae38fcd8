"""
``fc-monitor replay``: recorded bags through the live node's decisions, offline.

Reads rosbag2 MCAP files and bag directories in log-time order, feeds the crane's
joint states and the wave spectra to the same monitor as the live node with the
bag's log times as the clock, writes the decision log (``--out``) and prints what
it read, skipped and decided, with the alert timeline.
"""

import argparse
import datetime
from pathlib import Path
from typing import Any, Dict, List

from fc_monitor.cli.common import model_from, print_json


def add_parser(sub: Any) -> None:
    """Register the sub-command."""
    p = sub.add_parser('replay', help='replay recorded bags through the monitor (offline)',
                       description='Replay rosbag2 MCAP bags (files or bag directories) '
                                   'through the same decisions as the live node, with the '
                                   "bag's log times as the clock; print the alert timeline "
                                   'and write the decision log.')
    p.add_argument('bags', nargs='+', metavar='BAG',
                   help='MCAP file or bag directory; several are read as one recording '
                        '(merged by log time), or each on its own with --jobs')
    p.add_argument('--out', metavar='OUT.mcap',
                   help='decision log to write: OUT.mcap (one file) or a new folder (a bag '
                        'directory); with --jobs a folder that gets one OUT/<bag>.mcap each')
    p.add_argument('--force', action='store_true', help='replace an existing OUT.mcap')
    p.add_argument('--config', metavar='PATH',
                   help='model file (YAML); default: config/omae2011_consistent.yaml')
    p.add_argument('--params-file', metavar='PATH',
                   help='node parameters (YAML, as for the live node: thresholds, joint '
                        'names, deadbands)')
    p.add_argument('--slew-topic', metavar='T',
                   help='joint-state topic (default: the one ending in crane/joint_states)')
    p.add_argument('--spectrum-topic', metavar='T',
                   help='wave-spectrum topic (default: the one ending in wave_spectrum)')
    p.add_argument('--jobs', type=_positive_int, metavar='N',
                   help='replay each BAG on its own, N at a time in parallel processes')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.set_defaults(run=run)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a whole number') from None
    if value < 1:
        raise argparse.ArgumentTypeError(f'{value} is not >= 1')
    return value


def _options(args: argparse.Namespace) -> Dict[str, Any]:
    return {'config': args.config, 'params_file': args.params_file,
            'slew_topic': args.slew_topic, 'spectrum_topic': args.spectrum_topic,
            'force': args.force}


def replay_one(bags: List[str], out: Any, options: Dict[str, Any]) -> Dict[str, Any]:
    """Replay ``bags`` as one recording; return the summary as plain data."""
    from fc_monitor.monitor.core import MonitorSettings
    from fc_monitor.replay.driver import read_params_file, replay, settings_from_parameters

    model = model_from(argparse.Namespace(config=options['config']))
    settings = MonitorSettings()
    if options['params_file']:
        settings = settings_from_parameters(read_params_file(options['params_file']))
    if out is not None and options['force'] and Path(out).suffix == '.mcap' \
            and Path(out).is_file():
        Path(out).unlink()
    summary = replay(bags, model, settings, out, joint_state_topic=options['slew_topic'],
                     spectrum_topic=options['spectrum_topic'])
    return summary.as_dict()


def _job(item: tuple) -> Dict[str, Any]:
    """Replay one bag in a worker process; an error comes back as data."""
    from fc_monitor.errors import FcMonitorError
    bag, out, options = item
    try:
        return replay_one([bag], out, options)
    except FcMonitorError as err:
        return {'bags': [bag], 'error': str(err)}


def run(args: argparse.Namespace) -> int:
    """Replay and print."""
    if args.jobs is None:
        result = replay_one(args.bags, args.out, _options(args))
        if args.json:
            print_json(result)
        else:
            print(format_summary(result))
        return 0
    import concurrent.futures
    import multiprocessing

    items = []
    names = set()
    for bag in args.bags:
        stem = Path(bag).name[:-5] if bag.endswith('.mcap') else Path(bag).name
        name = stem
        for n in range(1, 1000):
            if name not in names:
                break
            name = f'{stem}_{n}'
        names.add(name)
        out = None if args.out is None else str(Path(args.out) / f'{name}.mcap')
        items.append((bag, out, _options(args)))
    if args.out is not None:
        Path(args.out).mkdir(parents=True, exist_ok=True)
    context = multiprocessing.get_context('spawn')
    with concurrent.futures.ProcessPoolExecutor(args.jobs, mp_context=context) as pool:
        results = list(pool.map(_job, items))
    failed = [r for r in results if 'error' in r]
    if args.json:
        print_json({'replays': results, 'failed': len(failed)})
    else:
        print('\n\n'.join(f'fc-monitor replay: error: {r["error"]}' if 'error' in r
                          else format_summary(r) for r in results))
    return 2 if failed else 0


def _utc(ns: int) -> str:
    when = datetime.datetime.fromtimestamp(ns // 1_000_000_000, datetime.timezone.utc)
    return when.strftime('%Y-%m-%d %H:%M:%S UTC')


def format_summary(s: Dict[str, Any]) -> str:
    """Format a replay summary for people."""
    lines = []
    total = sum(s['messages_read'].values())
    span = '' if s['start_time_ns'] is None else \
        f', {s["duration_s"]:.1f} s of bag time from {_utc(s["start_time_ns"])}'
    lines.append(f'replayed {", ".join(s["bags"])}: {total} messages{span}')
    role = {topic: r.replace('_', ' ') + ' input' for r, topic in s['inputs'].items()}
    skipped = {t['topic']: t for t in s['topics_skipped']}
    topics = sorted(set(s['messages_read']) | set(skipped) | set(role))
    width = max((len(t) for t in topics), default=5)
    for topic in topics:
        what = role.get(topic) or f'skipped: {skipped[topic]["reason"]}' \
            if topic in role or topic in skipped else ''
        lines.append(f'  {topic:<{width}}  {s["messages_read"].get(topic, 0):>8d}  {what}')
    for note in s['notes']:
        lines.append(f'note: {note}')
    if not s['inputs']:
        return '\n'.join(lines)
    levels = ', '.join(f'{k} {v}' for k, v in s['decision_levels'].items())
    rejected = sum(s['inputs_rejected'].values())
    lines.append(f'{s["decisions"]} decisions' + (f' ({levels})' if levels else '')
                 + (f'; {rejected} input messages refused' if rejected else ''))
    if s['out']:
        lines.append(f'decision log: {s["out"]} ({s["output_messages"]} messages)')
    lines.append('alert timeline (s from the start of the bag):')
    for a in s['alerts']:
        lines.append(f'  {a["t_s"]:8.1f}  {a["level"]:<5}  {a["message"]}')
    return '\n'.join(lines)
