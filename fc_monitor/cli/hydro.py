"""
``fc-monitor hydro``: added mass of a box barge or a vertical cylinder with Capytaine.

Solves the radiation problems (optional extra ``pip install .[hydro]``),
maps them to the time domain by Ogilvie's relation (paper eqs. 40-41),
compares with Capytaine's direct infinite-frequency solution, adds own mass
and can write a model file for ``fc-monitor modes``.
"""

import argparse
import math
from pathlib import Path
import sys
import time
from typing import Any, Dict, Optional

from fc_monitor.cli.common import print_json
from fc_monitor.cli.outputs import check_new_output, new_output, warn
from fc_monitor.errors import HydroError, ModelFileError, OutputError
from fc_monitor.hydro import bodies
from fc_monitor.hydro.retardation import (DOF_NAMES, move_matrix, rigid_body_mass_matrix,
                                          time_domain)
from fc_monitor.model.modelfile import default_model_path, model_from_dict
import numpy as np
import yaml


def add_parser(sub: Any) -> None:
    """Register the sub-command and its two bodies."""
    p = sub.add_parser('hydro', help='added mass of a box barge or a vertical cylinder '
                                     '(Capytaine)',
                       description='Radiation problems with Capytaine, A_inf by Ogilvie '
                                   "(paper eq. 41) against Capytaine's direct solution, "
                                   'own mass added, optionally written into a model file. '
                                   'Needs pip install .[hydro].')
    bodies_sub = p.add_subparsers(dest='body', metavar='BODY', parser_class=sub._parser_class)
    bodies_sub.required = True
    box = bodies_sub.add_parser('box', help='box barge L x B x T',
                                description='Box barge, deck at still water + freeboard.')
    box.add_argument('--length', type=float, required=True, metavar='M', help='length L, m')
    box.add_argument('--breadth', type=float, required=True, metavar='M', help='breadth B, m')
    box.add_argument('--draught', type=float, required=True, metavar='M', help='draught T, m')
    cyl = bodies_sub.add_parser('cylinder', help='vertical cylinder piercing the surface',
                                description='Vertical circular cylinder (a pile), bottom at '
                                            '-d.')
    cyl.add_argument('--diameter', type=float, required=True, metavar='M', help='diameter, m')
    cyl.add_argument('--immersed-length', type=float, required=True, metavar='M',
                     help='immersed length d, m')
    for q, role in ((box, 'barge'), (cyl, 'load')):
        _common_options(q, role)
        q.set_defaults(run=run)


def _common_options(p: argparse.ArgumentParser, role: str) -> None:
    p.add_argument('--cog', type=float, nargs=3, metavar=('X', 'Y', 'Z'), default=None,
                   help='centre of gravity relative to the centre of the waterplane, m; '
                        'the matrices are given about it (default: the centre of the '
                        'waterplane)')
    p.add_argument('--mass', type=float, metavar='KG',
                   help='own mass, kg (box: default the displaced mass, as it floats; '
                        'cylinder: needed with --out, the pile is heavier than its buoyancy)')
    p.add_argument('--radii-of-gyration', type=float, nargs=3, metavar=('RX', 'RY', 'RZ'),
                   help='own radii of gyration about the CG, m (default: box 0.35 B, 0.25 L, '
                        '0.26 L; cylinder: solid cylinder of the immersed length)')
    p.add_argument('--omega-max', type=float, metavar='RAD_S',
                   help='largest frequency, rad/s (default sqrt(g / T))')
    p.add_argument('--n-omega', type=int, metavar='N',
                   help='number of frequencies (default 20)')
    p.add_argument('--panel-size', type=float, metavar='M',
                   help='panel edge, m (default: a sixth of the shortest wavelength)')
    p.add_argument('--out', metavar='FILE.yaml',
                   help=f"write a model file: --config (default the paper's) with the "
                        f"{role}'s total mass matrix replaced")
    p.add_argument('--force', action='store_true', help='replace --out if it exists')
    p.add_argument('--role', choices=('barge', 'load'), default=role,
                   help=f'which body of the model file --out replaces (default {role})')
    p.add_argument('--config', metavar='PATH', help='model file --out starts from')
    p.add_argument('--json', action='store_true', help='print one JSON object')


def _settings(args: argparse.Namespace, draught: float, size: float,
              max_panel: Optional[float] = None) -> bodies.SolveSettings:
    d = bodies.default_settings(draught, size)
    panel = d.panel_size_m if max_panel is None else min(d.panel_size_m, max_panel)
    s = bodies.SolveSettings(args.omega_max or d.omega_max_rad_s, args.n_omega or d.n_omega,
                             args.panel_size or panel)
    if not (s.omega_max_rad_s > 0 and s.n_omega >= 3 and s.panel_size_m > 0):
        raise HydroError(f'--omega-max {s.omega_max_rad_s}, --n-omega {s.n_omega} and '
                         f'--panel-size {s.panel_size_m} must be positive, n at least 3')
    return s


def _progress(start: float):
    def show(done: int, total: int) -> None:
        if time.monotonic() - start > 2.0 or done == total:
            print(f'fc-monitor hydro: solved {done}/{total} frequencies '
                  f'({time.monotonic() - start:.0f} s)', file=sys.stderr, flush=True)
    return show


def run(args: argparse.Namespace) -> int:
    """Solve, map, print and optionally write the model file."""
    if args.out:
        check_new_output(args.out, args.force)      # before a solve of minutes
    if args.body == 'cylinder' and args.mass is None:
        displaced_kg = 1025.0 * math.pi * args.diameter ** 2 / 4.0 * args.immersed_length
        if args.out:
            raise HydroError(
                "--mass KG is needed with --out for a cylinder: the load's own mass (the "
                f'{displaced_kg:.4g} kg of water its immersed part displaces is not the '
                "pile's mass, and a load no heavier than its buoyancy slackens the wire)")
    start = time.monotonic()
    rho = 1025.0
    if args.body == 'box':
        length, breadth, draught = args.length, args.breadth, args.draught
        settings = _settings(args, draught, max(length, breadth))
        data = bodies.box_barge(length, breadth, draught, settings, _progress(start))
        displaced = rho * length * breadth * draught
        radii = (0.35 * breadth, 0.25 * length, 0.26 * length)
        body = {'body': 'box', 'length_m': length, 'breadth_m': breadth, 'draught_m': draught}
    else:
        diameter, depth = args.diameter, args.immersed_length
        settings = _settings(args, min(depth, diameter), depth, diameter / 4.0)
        data = bodies.vertical_cylinder(diameter, depth, settings, _progress(start))
        displaced = rho * math.pi * diameter ** 2 / 4.0 * depth
        r = diameter / 2.0
        radii = (math.sqrt(depth ** 2 / 12 + r ** 2 / 4),) * 2 + (r / math.sqrt(2.0),)
        body = {'body': 'cylinder', 'diameter_m': diameter, 'immersed_length_m': depth}
    result = time_domain(data)

    cog = np.zeros(3) if args.cog is None else np.asarray(args.cog, float)
    mass = displaced if args.mass is None else args.mass
    if args.body == 'cylinder' and args.mass is None:
        warn('hydro', f'no --mass: own mass taken as the displaced mass, {displaced:.4g} kg, '
                      "which is not the pile's; give its mass with --mass KG")
    radii = radii if args.radii_of_gyration is None else tuple(args.radii_of_gyration)
    own = rigid_body_mass_matrix(mass, np.asarray(radii), cog, cog)
    a_ogilvie = move_matrix(result.added_mass_inf, data.reference_point_m, cog)
    a_direct = move_matrix(data.added_mass_inf, data.reference_point_m, cog)
    total = own + a_ogilvie
    out: Dict[str, Any] = {
        **body,
        'reference_point_m': cog,
        'dof_order': list(DOF_NAMES),
        'omega_rad_s': data.omega_rad_s,
        'panel_size_m': settings.panel_size_m,
        'A_inf_ogilvie': a_ogilvie,
        'A_inf_direct': a_direct,
        'own_mass_kg': mass,
        'radii_of_gyration_m': list(radii),
        'own_mass_matrix': own,
        'total_mass_matrix': total,
        'quality': result.quality.to_dict(),
        'solve_time_s': time.monotonic() - start,
    }
    if args.out:
        by_frequency = {
            'own_mass_matrix': own,
            'omega_rad_s': data.omega_rad_s,
            # BEM matrices are symmetric up to the solver's round-off: make them exactly so
            'matrices': [0.5 * (m + m.T) for m in
                         (move_matrix(a, data.reference_point_m, cog) for a in data.added_mass)],
        }
        out['model_file'] = write_model_file(args, total, mass, result.quality.to_dict(), body,
                                             by_frequency)
    if args.json:
        print_json(out)
    else:
        print(format_report(out))
    return 0


def write_model_file(args: argparse.Namespace, total: np.ndarray, mass_kg: float,
                     quality: Dict[str, Any], body: Dict[str, Any],
                     by_frequency: Optional[Dict[str, Any]] = None) -> str:
    """Write the base model with the body's total mass matrix replaced; return the path."""
    base = Path(args.config) if args.config else default_model_path()
    try:
        data = yaml.safe_load(base.read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError) as err:
        raise ModelFileError(f'{base}: cannot read the model file to start from ({err})') \
            from err
    matrix = [[float(f'{x:.6g}') for x in row] for row in total]
    if args.role == 'barge':
        data['barge']['total_mass_matrix'] = matrix
        if by_frequency is not None:      # for fc-monitor modes --added-mass frequency-dependent
            data['barge']['added_mass_by_frequency'] = {
                'own_mass_matrix': [[float(f'{x:.6g}') for x in row]
                                    for row in by_frequency['own_mass_matrix']],
                'omega_rad_s': [float(f'{w:.6g}') for w in by_frequency['omega_rad_s']],
                'matrices': [[[float(f'{x:.6g}') for x in row] for row in a]
                             for a in by_frequency['matrices']]}
    else:
        data['load']['total_mass_matrix'] = matrix
        data['load']['mass_kg'] = float(mass_kg)
    desc = ', '.join(f'{k} {v:g}' for k, v in body.items() if k != 'body')
    data['source'] = (f'{data.get("source", base.name)}; {args.role} total mass from fc-monitor '
                      f'hydro {body["body"]} ({desc}): own mass + A_inf (Ogilvie, Capytaine)')
    data.setdefault('hydrodynamics', {})[args.role] = {
        'source': f'fc-monitor hydro {body["body"]} ({desc})', 'quality': quality}
    model_from_dict(data, source=args.out)      # refuse to write a file modes would refuse
    header = ['# fc_monitor model file written by fc-monitor hydro',
              f'# {args.role}.total_mass_matrix: own mass + A_inf by Ogilvie (eq. 41) about '
              f'the CG {list(args.cog or [0.0, 0.0, 0.0])} m',
              f'# data quality: {"ok" if quality["ok"] else "WARNINGS"}']
    header += [f'#   {w}' for w in quality['warnings']]
    text = '\n'.join(header) + '\n' + yaml.safe_dump(data, sort_keys=False)
    try:
        with new_output(args.out, args.force) as partial:
            partial.write_text(text, encoding='utf-8')
    except OutputError:
        raise
    except OSError as err:
        raise ModelFileError(f'{args.out}: cannot write the model file ({err.strerror})') \
            from err
    return str(args.out)


def format_report(out: Dict[str, Any]) -> str:
    """Format the diagonal A_inf comparison and the quality warnings for people."""
    q = out['quality']
    lines = [f'{out["body"]}: {len(out["omega_rad_s"])} frequencies to '
             f'{out["omega_rad_s"][-1]:.3g} rad/s, panels {out["panel_size_m"]:.3g} m, '
             f'K(t) cut off at {q["cutoff_s"]:.1f} s; about {out["reference_point_m"].tolist()} m',
             '',
             f'{"dof":<6} {"A_inf Ogilvie":>14} {"A_inf direct":>14} {"diff %":>7} '
             f'{"spread %":>8} {"total mass":>12}']
    for i, name in enumerate(DOF_NAMES):
        a, d = out['A_inf_ogilvie'][i, i], out['A_inf_direct'][i, i]
        diff = 100 * (a - d) / abs(d) if d else 0.0
        total = out['total_mass_matrix'][i, i]
        lines.append(f'{name:<6} {a:>14.4g} {d:>14.4g} {diff:>+7.1f} '
                     f'{100 * q["a_inf_spread"][name]:>8.1f} {total:>12.4g}')
    lines.append('')
    lines += ['data quality: ok'] if q['ok'] else \
        ['data quality warnings:'] + [f'  - {w}' for w in q['warnings']]
    if 'model_file' in out:
        lines.append(f'model file written: {out["model_file"]}')
    return '\n'.join(lines)
