"""
``fc-monitor sweep``: natural frequencies across slew angles, each mode tracked.

The modes are solved in one batch and followed by their shapes (MAC), so one
column is one physical mode even where two frequencies cross.
"""

import argparse
import csv
import math
import sys
from typing import Any, Dict

from fc_monitor.cli.common import add_model_options, model_from, print_json
from fc_monitor.errors import ConfigurationError
from fc_monitor.model.tracking import MAC_WARNING, Sweep, sweep
import numpy as np

#: more angles than this is a typo, not a sweep (memory grows with it)
MAX_ANGLES = 100_000


def add_parser(sub: Any) -> None:
    """Register the sub-command."""
    p = sub.add_parser('sweep', help='natural frequencies across slew angles, modes tracked',
                       description='Natural frequencies across slew angles at a fixed wire '
                                   'length, each mode followed by its shape.')
    add_model_options(p)
    p.add_argument('--slew-from', type=float, default=0.0, metavar='A',
                   help='first slew angle, deg (default 0)')
    p.add_argument('--slew-to', type=float, default=360.0, metavar='B',
                   help='last slew angle, deg, included (default 360)')
    p.add_argument('--step', type=float, default=5.0, metavar='S',
                   help='slew step, deg, > 0 (default 5)')
    p.add_argument('--wire-length', type=float, metavar='M',
                   help="wire paid out from boom tip to hook, m (default: the model's)")
    p.add_argument('--immersion', type=float, metavar='M',
                   help='immersed length of the load, m (default: from geometry)')
    out = p.add_mutually_exclusive_group()
    out.add_argument('--json', action='store_true', help='print one JSON object')
    out.add_argument('--csv', action='store_true', help='print CSV, one row per angle')
    p.set_defaults(run=run)


def slew_angles(start: float, stop: float, step: float) -> np.ndarray:
    """Angles from ``start`` to ``stop`` (included when on the grid) every ``step`` deg."""
    for name, value in (('--slew-from', start), ('--slew-to', stop), ('--step', step)):
        if not math.isfinite(value):
            raise ConfigurationError(f'{name} {value!r} is not a finite number')
    if step <= 0.0:
        raise ConfigurationError(f'--step {step:g} deg must be > 0')
    n = int(math.floor(abs(stop - start) / step + 1e-9)) + 1
    if n > MAX_ANGLES:
        raise ConfigurationError(f'{n} slew angles (from {start:g} to {stop:g} every '
                                 f'{step:g} deg) is more than {MAX_ANGLES}; use a larger step')
    return start + math.copysign(step, stop - start) * np.arange(n)


def run(args: argparse.Namespace) -> int:
    """Sweep and print."""
    model = model_from(args)
    angles = slew_angles(args.slew_from, args.slew_to, args.step)
    result = sweep(model, angles, args.wire_length, args.immersion, args.formulation)
    if args.json:
        print_json(sweep_to_dict(result))
    elif args.csv:
        write_csv(result)
    else:
        print(format_table(model.name, result))
    return 0


def sweep_to_dict(result: Sweep) -> Dict[str, Any]:
    """Return the JSON object of ``fc-monitor sweep --json``."""
    return {
        'slew_deg': result.slew_deg,
        'wire_length_m': float(result.wire_length_m[0]),
        'immersion_m': result.immersion_m,
        'min_mac': result.min_mac,
        'modes': [{'label': label, 'labels': result.labels_along(j),
                   'zeta': float(result.zeta[j]),
                   'omega_rad_s': result.omega_rad_s[:, j],
                   'period_s': result.period_s[:, j]}
                  for j, label in enumerate(result.labels)],
    }


def write_csv(result: Sweep) -> None:
    """One row per angle: slew, wire, immersion, then omega of each tracked mode."""
    writer = csv.writer(sys.stdout, lineterminator='\n')
    writer.writerow(['slew_deg', 'wire_length_m', 'immersion_m']
                    + [f'mode {j + 1} {label} omega_rad_s'
                       for j, label in enumerate(result.labels)])
    for i in range(len(result.slew_deg)):
        writer.writerow([f'{result.slew_deg[i]:g}', f'{result.wire_length_m[i]:g}',
                         f'{result.immersion_m[i]:.4f}']
                        + [f'{w:.6f}' for w in result.omega_rad_s[i]])


def _other_labels(result: Sweep, j: int) -> str:
    """Where mode ``j`` has another label than its usual one: 'roll at 150-210 deg'."""
    along = result.labels_along(j)
    runs, start = [], None
    for i, label in enumerate(along + ('',)):
        if start is not None and (label != along[start]):
            if along[start] != result.labels[j]:
                runs.append(f'{along[start]} at {result.slew_deg[start]:g}'
                            + (f' to {result.slew_deg[i - 1]:g} deg' if i - 1 > start
                               else ' deg'))
            start = None
        if start is None and i < len(along):
            start = i
    return ', '.join(runs)


def format_table(model_name: str, result: Sweep) -> str:
    """Human-readable table: one row per angle, one column per tracked mode."""
    k = len(result.labels)
    lines = [f'{model_name}',
             f'natural frequencies, rad/s, wire {result.wire_length_m[0]:g} m; '
             f'each column is one mode, followed by its shape:']
    for j, label in enumerate(result.labels):
        others = _other_labels(result, j)
        lines.append(f'  mode {j + 1}: {label}' + (f'; {others}' if others else ''))
    if result.min_mac < MAC_WARNING:
        lines.append(f'  note: the worst match between two steps has MAC '
                     f'{result.min_mac:.2f}; a smaller --step follows the modes more surely')
    lines.append('')
    lines.append(f'{"slew deg":>9}  ' + '  '.join(f'{f"mode {j + 1}":>7}' for j in range(k)))
    for i in range(len(result.slew_deg)):
        lines.append(f'{result.slew_deg[i]:>9g}  '
                     + '  '.join(f'{w:>7.4f}' for w in result.omega_rad_s[i]))
    return '\n'.join(lines)
