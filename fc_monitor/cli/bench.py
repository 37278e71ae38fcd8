"""``fc-monitor bench``: benchmarks of this machine, as ratios to baselines."""

import argparse
import math
from typing import Any, Dict

from fc_monitor.cli.common import print_json
from fc_monitor.errors import InputError
from fc_monitor.response.waves import check_heading


def add_parser(sub: Any) -> None:
    """Register the sub-command."""
    p = sub.add_parser('bench', help='benchmarks of this machine (see BENCHMARKS.md)',
                       description='Time the model core against baselines measured in the '
                                   'same run: a bare scipy.linalg.eig(C, M), one recompute.')
    p.add_argument('--config', metavar='PATH', help="model file (default: the paper's)")
    p.add_argument('--quick', action='store_true', help='fewer repeats (about 5 s)')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.add_argument('--node', action='store_true',
                   help='instead: the live node end to end against a bare echo node, three '
                        'processes on loopback DDS (about 1 min, 15 s with --quick)')
    p.add_argument('--trace', action='store_true',
                   help="with --node: instead, where the node's time goes, step by step from "
                        "the joint state to its frequencies (stamped in the node's process, "
                        "and in the echo's), 20 s at 50 Hz each (--quick: 4 s)")
    p.add_argument('--replay', action='store_true',
                   help='instead: bag replay throughput against mcap_ros2.reader and its '
                        'memory on a 1 h and a 10 h bag, without the advice on limits '
                        '(several minutes; --quick: 6 min and 1 h bags), and what the advice '
                        'adds to replaying the shipped bags')
    p.add_argument('--soak', action='store_true',
                   help='instead: soak of the live node, JointState at 200 Hz and a wave '
                        'spectrum every 5 s for 10 min, reported per minute (--quick: 30 s, '
                        'per 5 s), with pass criteria on memory and latency trends')
    p.add_argument('--wave-heading', type=float, metavar='DEG',
                   help="with --soak: the node's fixed wave heading (waves from, deg relative "
                        'to the bow); default: none, the worst heading of each new sea')
    p.add_argument('--rate', type=float, metavar='HZ', default=200.0,
                   help="with --soak: joint states per second (default 200, a crane's; "
                        '2000 or 5000: a flood)')
    p.add_argument('--jitter', type=float, metavar='DEG', default=0.0,
                   help="with --soak: each joint state's slew off the ramp by up to this "
                        '(0.6: every one crosses the 0.5 deg deadband); default 0')
    p.add_argument('--window', action='store_true',
                   help='instead: the weather window of a 10-day hourly two-partition forecast '
                        'against a five-step plan, against the three-line advice and a direct '
                        'solve in the same run (about 1 min; --quick: 30 s)')
    p.add_argument('--measured', action='store_true',
                   help="instead: one 20 min window's identification of the measured "
                        'motions (modes, drift, the sea), CPU s')
    p.add_argument('--faults', action='store_true',
                   help='instead: kill -9 of the logging node at 20 random moments, what each '
                        'recovered log holds (2 to 3 min)')
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run and print."""
    if args.soak:
        from fc_monitor.benchmarks import soak as soak_bench
        if args.wave_heading is not None:
            check_heading(args.wave_heading, '--wave-heading')
        if not (math.isfinite(args.rate) and 1.0 <= args.rate <= 10000.0):
            raise InputError(f'--rate {args.rate:g} is not a rate from 1 to 10000 Hz')
        if not (math.isfinite(args.jitter) and 0.0 <= args.jitter <= 30.0):
            raise InputError(f'--jitter {args.jitter:g} is not an angle from 0 to 30 deg')
        figures = soak_bench.run(quick=args.quick, wave_heading_deg=args.wave_heading,
                                 rate_hz=args.rate, jitter_deg=args.jitter)
        print_json(figures) if args.json else print(soak_bench.format_report(figures))
        return 0
    if args.window:
        from fc_monitor.benchmarks import window as window_bench
        figures = window_bench.run(quick=args.quick)
        print_json(figures) if args.json else print(window_bench.format_report(figures))
        return 0
    if args.measured:
        from fc_monitor.benchmarks import measured as measured_bench
        figures = measured_bench.run(quick=args.quick)
        print_json(figures) if args.json else print(measured_bench.format_report(figures))
        return 0
    if args.faults:
        from fc_monitor.benchmarks import faults as faults_bench
        figures = faults_bench.run()
        print_json(figures) if args.json else print(faults_bench.format_report(figures))
        return 0
    if args.replay:
        from fc_monitor.benchmarks import replay as replay_bench
        figures = replay_bench.run(quick=args.quick)
        print_json(figures) if args.json else print(replay_bench.format_report(figures))
        return 0
    if args.trace and not args.node:
        raise InputError('--trace goes with --node (fc-monitor bench --node --trace)')
    if args.node and args.trace:
        from fc_monitor.benchmarks import node_trace
        figures = node_trace.run(seconds=4.0 if args.quick else 20.0)
        print_json(figures) if args.json else print(node_trace.format_report(figures))
        return 0
    if args.node:
        from fc_monitor.benchmarks import node as node_bench
        figures = node_bench.run(quick=args.quick)
        print_json(figures) if args.json else print(node_bench.format_report(figures))
        return 0
    from fc_monitor.benchmarks import model as model_bench
    figures = model_bench.run(quick=args.quick, model_path=args.config)
    from fc_monitor.benchmarks import response as response_bench
    figures['response'] = response_bench.run(quick=args.quick)
    if args.json:
        print_json(figures)
    else:
        print(format_report(figures))
        print(response_bench.format_report(figures['response']))
    return 0


def format_report(f: Dict[str, Any]) -> str:
    """Format the benchmark figures for people."""
    mach, rec, swp = f['machine'], f['recompute'], f['sweep']
    verdict = {True: 'meets', False: 'misses'}
    return '\n'.join([
        f'machine: {mach["machine"]}, {mach["cpus"]} cpus, Python {mach["python"]}, '
        f'numpy {mach["numpy"]}, scipy {mach["scipy"]}'
        + (' (quick run)' if f['quick'] else ''),
        '',
        f'one recompute (configuration -> labelled modes): {rec["median_s"] * 1e6:8.1f} us',
        f'bare scipy.linalg.eig(C, M), same matrices:      '
        f'{rec["bare_eig_median_s"] * 1e6:8.1f} us',
        f'  ratio {rec["ratio_to_bare_eig"]:.2f} (median of {rec["repeats"]} interleaved '
        f'repeats; goal <= {rec["goal_ratio"]:g}: '
        f'{verdict[rec["ratio_to_bare_eig"] <= rec["goal_ratio"]]} it)',
        f'{swp["angles"]}-angle tracked sweep, per configuration: '
        f'{swp["per_configuration_s"] * 1e6:8.1f} us',
        f'  ratio to one recompute {swp["ratio_to_recompute"]:.2f} (goal <= '
        f'{swp["goal_ratio"]:g}: {verdict[swp["ratio_to_recompute"] <= swp["goal_ratio"]]} it)',
    ])
