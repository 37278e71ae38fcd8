"""
``fc-monitor response``: the predicted motions of one configuration in a sea, against limits.

A table of responses (barge heave, roll, pitch; boom tip accelerations; hook
excursion; load tilt; dynamic wire tension) with their standard deviation,
zero-crossing period, most probable maximum over the operation and utilisation of
their limit; the governing one, the natural mode behind it and the allowable Hs of
this sea's shape. The physics is :mod:`fc_monitor.response`; method: docs/response.md.
"""

import argparse
from dataclasses import replace
import math
import sys
from typing import Any, Dict, Optional

from fc_monitor.assessment import Level
from fc_monitor.assessment.directional import DirectionalSea
from fc_monitor.cli.common import (add_configuration_options, add_formulation_option,
                                   boom_direction, print_json)
from fc_monitor.cli.plan_options import add_limit_options, with_plan
from fc_monitor.cli.sea import add_sea_options, sea_from, SPECTRUM_HELP
from fc_monitor.errors import ConfigurationError
from fc_monitor.model import Configuration, load_model
from fc_monitor.model.checks import load_mass_warning
from fc_monitor.model.modelfile import CraneModel, DEFAULT_MODEL_NAME
from fc_monitor.response import (check_heading, DOF_ORDER, has_excitation, predict,
                                 require_excitation, ResponsePrediction, ResponseSettings)
from fc_monitor.response.directional import predict_sea
from fc_monitor.response.limit_advice import advise_limits, line_utilisation
from fc_monitor.response.predict import (DEFAULT_DURATION_S, DEFAULT_ROLL_DAMPING_RATIO,
                                         prediction_sentence)
import numpy as np

DESCRIPTION = """\
Predict the response of one crane configuration to a long-crested sea from one
heading: per response its RAO, standard deviation, zero-crossing period, most
probable maximum over the operation, limit and utilisation; the governing response,
the natural mode behind it and the allowable Hs of this sea's shape. Damping:
the barge's radiation damping and its viscous roll damping (--roll-damping), and the
load's linearized drag (docs/response.md). The hook is measured under the boom tip."""


def response_model(args: argparse.Namespace) -> CraneModel:
    """Load ``--config`` (default: the consistent model) and require its excitation data."""
    model = load_model(args.config)     # None: the shipped default, the consistent model
    require_excitation(model)       # refused: that one sentence, no WARN line before it
    warning = load_mass_warning(model)
    if warning:
        print(f'WARN: {model.source}: {warning}', file=sys.stderr)
    cd = getattr(args, 'drag_coefficient', None)
    if cd is not None:
        if not (math.isfinite(cd) and cd >= 0.0):
            raise ConfigurationError(f'--drag-coefficient {cd!r} is not a number >= 0 (the '
                                     f"load's Morison C_D, about 1 for a cylinder)")
        model = replace(model, load_drag_coefficient=cd)
    return model


def add_common_options(p: argparse.ArgumentParser) -> None:
    """Add the options ``response`` and ``limits`` share: model, configuration, damping."""
    p.add_argument('--config', metavar='PATH',
                   help=f'model file (YAML) with the barge wave excitation; default '
                        f'config/{DEFAULT_MODEL_NAME}')
    add_formulation_option(p)
    add_configuration_options(p)
    p.add_argument('--duration-s', type=float, default=None, metavar='S',
                   help='duration of the operation for the most probable maximum, s (default: '
                        "the plan's duration_s, else 10800, 3 h: the stationary sea state)")
    p.add_argument('--zeta', type=float, default=0.0, metavar='Z',
                   help='modal damping ratio added on top of radiation and drag damping '
                        '(default 0)')
    p.add_argument('--roll-damping', type=float, default=DEFAULT_ROLL_DAMPING_RATIO,
                   metavar='RATIO',
                   help="the barge's viscous roll damping added to radiation damping, fraction "
                        f'of its critical roll damping (default {DEFAULT_ROLL_DAMPING_RATIO:g}; '
                        '0: radiation only)')
    p.add_argument('--drag-coefficient', type=float, metavar='CD',
                   help="the load's Morison drag coefficient (default: the model's, 1.0); 0 "
                        'switches the drag off')
    add_limit_options(p)


def add_parser(sub: Any) -> None:
    """Register the sub-command."""
    p = sub.add_parser(
        'response', help='predicted motions and limits of one configuration in a sea',
        formatter_class=argparse.RawDescriptionHelpFormatter, description=DESCRIPTION,
        epilog=SPECTRUM_HELP)
    add_common_options(p)
    p.add_argument('--heading', type=float, metavar='DEG',
                   help='waves coming from, deg relative to the bow, counter-clockwise (0 head '
                        'seas, 90 from port); default: the worst heading')
    add_sea_options(p)
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.set_defaults(run=run)


def settings_from(args: argparse.Namespace) -> ResponseSettings:
    """Build the prediction's settings from the options (limits: --limit > --plan > defaults)."""
    duration = getattr(args, 'duration_s', None)
    settings = ResponseSettings(duration_s=DEFAULT_DURATION_S if duration is None else duration,
                                extra_zeta=getattr(args, 'zeta', 0.0),
                                roll_damping_ratio=getattr(args, 'roll_damping',
                                                           DEFAULT_ROLL_DAMPING_RATIO),
                                formulation=args.formulation)
    return with_plan(settings, args, duration is not None)[0]


def run(args: argparse.Namespace) -> int:
    """Predict and print."""
    settings = settings_from(args)
    sea = sea_from(args)
    directional = isinstance(sea, DirectionalSea)
    spectrum = sea.omnidirectional() if directional else sea
    if args.heading is not None:
        check_heading(args.heading, '--heading')
    model = response_model(args)
    pred = predict_sea(model, Configuration(args.slew, args.wire_length), sea, args.heading,
                       settings)
    advice = None
    # the advice's lines are long-crested: not given for a sea from several directions
    if pred.level in (Level.WARN, Level.ERROR) and not directional:
        advice = advise_limits(model, pred, spectrum, settings)
        pred = replace(pred, message=prediction_sentence(pred, pred.level, advice.sentence))
    if args.json:
        doc = prediction_to_dict(pred, model.name, spectrum.source)
        if advice is not None:
            doc['advice'] = {
                'sentence': advice.sentence, 'utilisation': advice.utilisation,
                'sector_slew_deg': advice.sector_slew_deg,
                'sector_utilisation': [_num(u) for u in advice.sector_utilisation],
                'wire_lengths_m': advice.wire_lengths_m,
                'wire_utilisation': [_num(u) for u in advice.wire_utilisation],
                'headings_deg': advice.headings_deg,
                'heading_utilisation': [_num(u) for u in advice.heading_utilisation],
                'combination': None if advice.combination is None else {
                    'heading_deg': advice.combination.heading_deg,
                    'slew_range_deg': list(advice.combination.slew_range_deg),
                    'wire_range_m': list(advice.combination.wire_range_m),
                    'slew_deg': advice.combination.slew_deg,
                    'wire_length_m': advice.combination.wire_length_m,
                    'utilisation': advice.combination.utilisation},
            }
        print_json(doc)
    else:
        print(format_report(pred, model.name, spectrum.source))
    return 0


def _num(value: float) -> Any:
    """Return a float for JSON: None for NaN and infinity (JSON has neither)."""
    return value if value is not None and math.isfinite(value) else None


def prediction_to_dict(pred: ResponsePrediction, model_name: str,
                       spectrum_source: str) -> Dict[str, Any]:
    """Return the JSON object of ``fc-monitor response --json`` (keys of issue 11)."""
    sol = pred.solution
    x = sol.dof_rao[0][:, [i for i in range(12) if i != 8]]
    return {
        'model': model_name,
        'slew_deg': pred.slew_deg,
        'wire_length_m': pred.wire_length_m,
        'immersion_m': pred.immersion_m,
        'heading_deg': pred.heading_deg,
        'worst_heading': pred.worst_heading,
        'duration_s': pred.duration_s,
        'level': pred.level.name,
        'message': pred.message,
        'allowable_hs_m': _num(pred.allowable_hs_m),
        'governing': pred.governing,
        'resonant_mode': pred.resonant_mode,
        'resonant_period_s': pred.resonant_period_s,
        'resonant_share': pred.resonant_share, 'resonates': pred.resonates,
        'sea': {'source': spectrum_source, 'hs_m': pred.hs_m, 'tp_s': pred.tp_s,
                'fraction_of_m0_in_grid': pred.spectrum_fraction,
                'description': pred.sea or None},
        'damping': {'radiation': True, 'drag': pred.settings.drag,
                    'extra_zeta': pred.settings.extra_zeta,
                    'roll_damping_ratio': pred.settings.roll_damping_ratio,
                    'drag_iterations': sol.drag_iterations,
                    'drag_converged': sol.drag_converged},
        'static_tension_n': pred.static_tension_n,
        'notes': list(pred.notes),
        'omega_rad_s': pred.omega_rad_s,
        'responses': [{
            'name': r.name, 'unit': r.unit,
            'rao_amplitude': np.abs(r.rao), 'rao_phase_rad': np.angle(r.rao),
            'std': r.std, 'tz_s': _num(r.tz_s), 'mpm': r.mpm,
            'limit': r.limit, 'limit_source': r.limit_source,
            'limit_assumed': r.limit_assumed, 'utilisation': r.utilisation,
        } for r in pred.responses],
        'dof_order': list(DOF_ORDER),
        'dof_rao_re': x.real,
        'dof_rao_im': x.imag,
        'inputs': {
            'dof_order': list(DOF_ORDER),
            'convention': '[-omega^2 (M + A) - i omega B + C] X = F, x(t) = Re{X exp(-i omega '
                          't)}, per metre of wave amplitude',
            'M': sol.mass[0],
            'C': sol.stiffness[0],
            'A': sol.added_mass[0],
            'B': sol.damping[0],
            'F_re': sol.force[0].real,
            'F_im': sol.force[0].imag,
        },
    }


#: How the table marks where a limit comes from (none: a default from a standard).
LIMIT_MARKS = {'assumed': '*', 'plan': 'p', 'option': 'o', 'parameter': 'n'}
_MARK_WORDS = {'*': 'an assumed default: set it from the crane certificate or the lift '
                    'procedure (--plan, --limit)',
               'p': 'from the lift plan', 'o': 'from --limit', 'n': 'from a node parameter'}


def limit_legend(responses) -> list:
    """Return the lines that say what the limits' marks mean (those used only)."""
    used = {LIMIT_MARKS.get('assumed' if r.limit_assumed else r.limit_source)
            for r in responses if r.limit is not None} - {None}
    return [f'{m} limit {_MARK_WORDS[m]}' for m in ('*', 'p', 'o', 'n') if m in used]


def format_report(pred: ResponsePrediction, model_name: str, spectrum_source: str) -> str:
    """Format the prediction for people: the situation, the table, the verdict."""
    heading = (f'{pred.heading_deg:g} deg (the worst heading; none was given)'
               if pred.worst_heading else f'{pred.heading_deg:g} deg')
    sol = pred.solution
    drag = (f'load drag linearized ({sol.drag_iterations} iterations'
            + ('' if sol.drag_converged else ', NOT converged') + ')')
    extra = (f', barge roll {100.0 * pred.settings.roll_damping_ratio:g} % of critical'
             if pred.settings.roll_damping_ratio else '')
    extra += f', modal zeta {pred.settings.extra_zeta:g}' if pred.settings.extra_zeta else ''
    lines = [
        f'model: {model_name}',
        f'configuration: slew {pred.slew_deg:g} deg ({boom_direction(pred.slew_deg)}), '
        f'wire {pred.wire_length_m:g} m, immersion {pred.immersion_m:.2f} m',
        f'sea: {pred.sea or spectrum_source}, Hs {pred.hs_m:.3g} m, Tp {pred.tp_s:.3g} s; '
        + (f'mainly from {heading}' if pred.sea else f'waves from {heading}'),
        f'damping: barge radiation, {drag}{extra}; duration {pred.duration_s / 3600.0:g} h',
        '',
        f'{"response":<17} {"unit":<5} {"std":>9} {"Tz s":>6} {"MPM":>9} {"limit":>10} '
        f'{"util":>6}',
    ]
    for r in pred.responses:
        lim = '-' if r.limit is None else f'{r.limit:9.3g}' + LIMIT_MARKS.get(
            'assumed' if r.limit_assumed else r.limit_source, ' ')
        util = '-' if r.utilisation is None else f'{r.utilisation:6.2f}'
        tz = '-' if not math.isfinite(r.tz_s) else f'{r.tz_s:6.2f}'
        mark = ' <' if r.name == pred.governing else ''
        lines.append(f'{r.name:<17} {r.unit:<5} {r.std:9.3g} {tz:>6} {r.mpm:9.3g} {lim:>10} '
                     f'{util:>6}{mark}')
    lines += limit_legend(pred.responses)
    hs = 'unbounded' if not math.isfinite(pred.allowable_hs_m) else \
        f'{pred.allowable_hs_m:.2f} m'
    lines += ['', f'{pred.level.name}: {pred.message}',
              f'governing: {pred.governing}; allowable Hs of this sea shape: {hs}']
    lines += [f'note: {note}' for note in pred.notes]
    if pred.spectrum_fraction < 0.99:
        lines.append(f'note: {100.0 * (1.0 - pred.spectrum_fraction):.1f} % of the energy '
                     f'of the sea lies outside the frequencies of the hydrodynamic data')
    return '\n'.join(lines)


def response_summary(model: CraneModel, configuration: Configuration, spectrum,
                     settings: ResponseSettings = ResponseSettings()) -> Dict[str, Any]:
    """
    Return the predicted utilisation for ``assess`` and ``sweep`` (worst heading), or {}.

    {} for a model without barge excitation (the paper's): those commands then show the
    resonance metrics only.
    """
    if not has_excitation(model):
        return {}
    pred = predict_sea(model, configuration, spectrum, None, settings)
    return {
        'heading_deg': pred.heading_deg, 'worst_heading': True, 'level': pred.level.name,
        'message': pred.message, 'governing': pred.governing,
        'max_utilisation': pred.max_utilisation, 'allowable_hs_m': _num(pred.allowable_hs_m),
        'utilisation': {r.name: r.utilisation for r in pred.responses},
        'limits': {r.name: {'limit': r.limit, 'limit_source': r.limit_source,
                            'limit_assumed': r.limit_assumed} for r in pred.responses},
    }


def response_line(summary: Dict[str, Any]) -> str:
    """Return the one line ``assess`` prints about the predicted response ('' without one)."""
    if not summary:
        return ''
    return (f'predicted response (worst heading, waves from {summary["heading_deg"]:g} deg): '
            f'{summary["level"]}, utilisation {summary["max_utilisation"]:.2f}: '
            f'{summary["message"]}')


def sweep_utilisation(model: CraneModel, result, spectrum,
                      settings: ResponseSettings = ResponseSettings(),
                      heading_deg: Optional[float] = None):
    """
    Return the predicted utilisation along a sweep, its heading and a note, for ``sweep``.

    At ``heading_deg`` (waves from, deg), or the worst heading of the sweep's first
    configuration; ``(None, None, '')`` for a model without barge excitation.

    Returns
    -------
    (numpy.ndarray of shape (N,) or None, float or None, str)
        The largest utilisation of each configuration (NaN where refused), the
        heading, and 'predicted utilisation of the limits (waves from ...): max ...'.

    """
    if not has_excitation(model):
        return None, None, ''
    slews, wires = np.asarray(result.slew_deg), np.asarray(result.wire_length_m)
    pred = predict(model, Configuration(float(slews[0]), float(wires[0])), spectrum,
                   heading_deg, settings, allowable=False)
    util = line_utilisation(model, pred, spectrum, slews, wires, settings)
    if not np.isfinite(util).any():
        return util, pred.heading_deg, ''
    i = int(np.nanargmax(util))
    over = 'slew' if np.ptp(slews) > 0.0 else 'wire'
    where = f'slew {slews[i]:g} deg' if over == 'slew' else f'wire {wires[i]:g} m'
    below = int(np.sum(util < 1.0))
    worst = ', the worst heading' if heading_deg is None else ''
    return util, pred.heading_deg, (
        f'predicted utilisation of the limits (waves from {pred.heading_deg:g} deg{worst}): '
        f'max {util[i]:.2f} at {where}; below 1 in {below} of {len(util)} configurations')
