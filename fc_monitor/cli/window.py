"""
``fc-monitor window``: the weather window of a lift plan in a wave forecast (DNV-ST-N001).

Go or no-go for every start the forecast gives, what governs each, the windows in which
the whole plan with its contingency fits, the same by an Hs-only criterion, and with
``--heading best`` the barge heading of the longest window. The work is
:func:`fc_monitor.response.window.plan_window`; the method: docs/planning.md.
"""

import argparse
import math
from typing import Any, Dict, Optional, Tuple, Union

from fc_monitor.assessment.forecast import Forecast
from fc_monitor.cli.common import print_json
from fc_monitor.cli.forecast import parse_utc, read_forecast, utc_text
from fc_monitor.cli.forecast_spectra import FORMATS
from fc_monitor.cli.outputs import check_new_output, new_output, plot_file
from fc_monitor.cli.plan_options import plan_option
from fc_monitor.cli.response import response_model
from fc_monitor.errors import ConfigurationError
from fc_monitor.model import Configuration
from fc_monitor.model.modelfile import DEFAULT_MODEL_NAME
from fc_monitor.response import check_heading, ResponseSettings
from fc_monitor.response.plan import resolved_limits
from fc_monitor.response.window import plan_window, WindowPlan

DESCRIPTION = """\
The weather window of a lift plan in a wave forecast (DNV-ST-N001): for every forecast
time as a start, go or no-go by the forecast Hs against alpha x the allowable Hs of
that sea's shape and the barge's heading for each step's configurations, over the
plan's T_R = T_POP + T_C; the step, response and time that govern; the windows in which
the whole plan fits; the same by an Hs-only criterion (the plan's hs_limit_m)."""

EPILOG = """\
forecast file (CSV): a header line, then one row per sea partition per forecast time
(rows of one time are the partitions of that sea state, on consecutive rows):
  time_utc,hs_m,tp_s[,gamma][,from_deg][,spreading_s]
time_utc: ISO 8601 (2026-12-22T06:00Z; no offset: UTC); from_deg: waves from, deg
clockwise from true north (empty: not known); spreading_s: cos-2s exponent (0 or
empty: long-crested); gamma: JONSWAP peak enhancement (empty: 3.3). Up to 10 days.
Or a spectral forecast, told by its content: SWAN ASCII spectra (a first line SWAN) or
WAVEWATCH III netCDF spectra of one site (--site N picks one of several), each time's
spectrum split into partitions by wavespectra (optional extra: pip install .[spectra];
docs/planning.md).
The plan (YAML) gives steps, contingency_s, alpha and optionally hs_limit_m
(docs/planning.md)."""


def heading_option(text: str) -> Union[float, str]:
    """Return ``--heading``: 'best' or a heading in deg (argparse type)."""
    if text.strip().lower() == 'best':
        return 'best'
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a heading in deg nor best') from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'{text!r} is not a finite heading in deg')
    return value


def add_parser(sub: Any) -> None:
    """Register the sub-command."""
    p = sub.add_parser('window', help='weather window of a lift plan in a wave forecast',
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       description=DESCRIPTION, epilog=EPILOG)
    p.add_argument('forecast', metavar='FORECAST',
                   help='forecast file (CSV, or SWAN or WAVEWATCH III spectra: below)')
    p.add_argument('--site', type=int, metavar='N',
                   help='the site of a spectral forecast of several stations or locations '
                        "(1: the first, in the file's order)")
    p.add_argument('--plan', metavar='PLAN.yaml', required=True,
                   help='lift plan: steps, contingency_s, alpha, hs_limit_m, limits')
    p.add_argument('--config', metavar='PATH',
                   help=f'model file (YAML) with the barge wave excitation; default '
                        f'config/{DEFAULT_MODEL_NAME}')
    p.add_argument('--slew', type=float, metavar='DEG',
                   help='slew angle of a plan without steps, deg (default 180)')
    p.add_argument('--wire-length', type=float, metavar='M',
                   help="wire length of a plan without steps, m (default: the model's)")
    p.add_argument('--heading', type=heading_option, metavar='DEG|best',
                   help="the barge's heading, the bow's compass direction, deg; best: the "
                        'heading (every 15 deg) of the longest window; default: the worst '
                        'heading at every time')
    p.add_argument('--start', metavar='UTC',
                   help='the earliest start, ISO 8601 UTC (default: the first forecast time)')
    p.add_argument('--plot', type=plot_file, metavar='FILE.png',
                   help="draw the forecast, each step's utilisation against alpha and the "
                        'go / no-go bands (PNG or SVG); an existing file is kept unless '
                        '--force is given')
    p.add_argument('--force', action='store_true', help='replace the --plot file if it exists')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Read, plan, print (and draw)."""
    if args.plot is not None:
        check_new_output(args.plot, args.force, '--plot')       # refused before the work
    plan = plan_option(args)
    if plan.steps and (args.slew is not None or args.wire_length is not None):
        raise ConfigurationError(f'--slew and --wire-length set the configuration of a plan '
                                 f'without steps; the steps of {plan.source} give their own')
    heading: Union[float, str, None] = args.heading
    if isinstance(heading, float):
        heading = check_heading(heading, '--heading')
    start = None if args.start is None else parse_utc(args.start, '--start')
    forecast, fmt = read_forecast(args.forecast, args.site)
    if start is not None and start > forecast.states[-1].time_s:
        raise ConfigurationError(f'--start {args.start}: after the last time of '
                                 f'{forecast.source} ({utc_text(forecast.states[-1].time_s)})')
    model = response_model(args)
    settings = ResponseSettings(limits=resolved_limits(plan))
    configuration = Configuration(180.0 if args.slew is None else args.slew, args.wire_length)
    result = plan_window(model, plan, forecast, settings, heading, start, configuration)
    if args.plot is not None:
        from fc_monitor.plots import window as window_plot
        with new_output(args.plot, args.force, '--plot') as partial:
            window_plot.save(result, forecast, partial)
    assumed = tuple(lim.name for lim in settings.limits if lim.assumed)
    if args.json:
        print_json({**window_to_dict(result, args.forecast, args.plot, forecast, fmt),
                    'limits': [{'name': lim.name, 'limit': lim.value, 'unit': lim.unit,
                                'limit_source': lim.source, 'limit_assumed': lim.assumed}
                               for lim in settings.limits]})
    else:
        print(format_report(result, args.forecast, args.plot, assumed, fmt))
    return 0


def _num(value: Optional[float]) -> Optional[float]:
    return None if value is None or not math.isfinite(value) else float(value)


def _windows(windows) -> list:
    return [{'start_utc': utc_text(w.start_s), 'end_utc': utc_text(w.end_s), 'hours': w.hours,
             'starts': w.starts} for w in windows]


def window_to_dict(result: WindowPlan, source: str, plot: Optional[str],
                   forecast: Optional[Forecast] = None, fmt: str = 'csv') -> Dict[str, Any]:
    """
    Return the JSON object of ``fc-monitor window --json`` (keys of issue 23).

    With the forecast read: ``forecast_format`` and ``forecast_partitions``, the partitions
    of every forecast time as read (those of a spectral file as split).
    """
    starts = []
    for s in result.starts:
        g = s.governing
        starts.append({
            'time_utc': utc_text(s.time_s), 'go': s.go,
            'governing': None if g is None else {
                'step': g.step, 'response': g.response, 'time_utc': utc_text(g.time_s),
                'utilisation': g.utilisation, 'hs_m': g.hs_m,
                'allowable_hs_m': _num(g.allowable_hs_m), 'margin_m': _num(s.margin_m(
                    result.alpha)), 'slew_deg': g.slew_deg, 'wire_length_m': g.wire_length_m,
                'heading_deg': _num(g.heading_deg)},
            'hs_only_go': s.hs_only_go, 'reason': s.reason or None})
    hs_hours = result.hs_only_hours
    return {
        'plan': result.plan_name, 'forecast': source, 'alpha': result.alpha,
        't_pop_s': result.t_pop_s, 't_c_s': result.t_c_s, 't_r_s': result.t_r_s,
        'heading': result.heading, 'heading_deg': result.heading_deg,
        'best_heading': [{'heading_deg': h, 'longest_window_hours': length,
                          'decided_in_full': full} for h, length, full in result.best],
        'steps': [{'name': s.name, 'start_s': s.start_s, 'end_s': s.end_s,
                   'configurations': [{'slew_deg': c.slew_deg,
                                       'wire_length_m': c.wire_length_m}
                                      for c in s.configurations]} for s in result.steps],
        'starts': starts, 'windows': _windows(result.windows), 'hours': result.hours,
        'hs_limit_m': result.hs_limit_m,
        'hs_only_windows': None if result.hs_only_windows is None else
        _windows(result.hs_only_windows),
        'hs_only_hours': hs_hours,
        'response_gain_hours': None if hs_hours is None else result.hours - hs_hours,
        'full_solves': result.refined, 'configurations': result.configurations,
        'plot': plot,
        'forecast_format': fmt,
        'forecast_partitions': None if forecast is None else [
            {'time_utc': utc_text(state.time_s),
             'partitions': [{'hs_m': p.hs_m, 'tp_s': p.tp_s, 'gamma': p.gamma,
                             'from_deg': _num(p.from_deg), 'spreading_s': p.spreading_s}
                            for p in state.partitions]} for state in forecast.states],
    }


def _heading_line(result: WindowPlan) -> str:
    if result.heading == 'best':
        longest = max(length for _, length, full in result.best if full)
        return (f"barge heading: best {result.heading_deg:g} deg (the bow's compass "
                f'direction; longest window {longest:.1f} h of the {len(result.best)} '
                'headings every 15 deg)')
    if result.heading_deg is not None:
        return f"barge heading: {result.heading_deg:g} deg (the bow's compass direction)"
    return 'barge heading: not given, the worst of 24 headings (every 15 deg) at every time'


def _read_as(fmt: str) -> str:
    if fmt == 'csv':
        return ''
    return f' ({FORMATS[fmt]}, split into partitions by wavespectra)'


def format_report(result: WindowPlan, source: str, plot: Optional[str],
                  assumed: Tuple[str, ...] = (), fmt: str = 'csv') -> str:
    """Format the windows and every start's decision for people."""
    hours = result.t_pop_s / 3600.0, result.t_c_s / 3600.0, result.t_r_s / 3600.0
    lines = [f'lift plan: {result.plan_name}; T_POP {hours[0]:g} h + T_C {hours[1]:g} h = '
             f'T_R {hours[2]:g} h; alpha {result.alpha:g}',
             f'forecast: {source}{_read_as(fmt)}, {len(result.times_s)} forecast times from '
             f'{utc_text(result.times_s[0])} to {utc_text(result.times_s[-1])}',
             _heading_line(result)]
    if assumed:
        lines.append(f'assumed default limits (set them in the plan): {", ".join(assumed)}')
    lines.append('')
    if result.windows:
        lines.append('windows (the whole plan with its contingency fits):')
        lines += [f'  {utc_text(w.start_s)} to {utc_text(w.end_s)}  {w.hours:6.1f} h '
                  f'({w.starts} starts)' for w in result.windows]
    else:
        lines.append('no window: no start fits the whole plan with its contingency')
    if result.hs_only_windows is not None:
        gain = result.hours - result.hs_only_hours
        lines += ['', f'by Hs alone (Hs <= {result.alpha:g} x {result.hs_limit_m:g} m): '
                      f'{result.hs_only_hours:.1f} h of windows; the response criterion '
                      f'{"gains" if gain >= 0 else "loses"} {abs(gain):.1f} h']
        lines += [f'  {utc_text(w.start_s)} to {utc_text(w.end_s)}  {w.hours:6.1f} h'
                  for w in result.hs_only_windows]
    lines += ['', f'{"start (UTC)":<21} {"":5} {"util":>5}  {"step":<18} {"response":<18} '
                  f'{"at (UTC)":<21} {"Hs m":>5} {"allow m":>7}']
    for s in result.starts:
        g = s.governing
        if g is None:
            lines.append(f'{utc_text(s.time_s):<21} {"no-go":5} {s.reason}')
            continue
        allow = f'{g.allowable_hs_m:7.2f}' if math.isfinite(g.allowable_hs_m) else '      -'
        lines.append(f'{utc_text(s.time_s):<21} {"go" if s.go else "no-go":5} '
                     f'{g.utilisation:5.2f}  {g.step[:18]:<18} {g.response[:18]:<18} '
                     f'{utc_text(g.time_s):<21} {g.hs_m:5.2f} {allow}')
    lines += ['', f'util: forecast Hs / allowable Hs of that sea for the step (go: at most '
                  f'alpha {result.alpha:g} over T_R); {result.configurations} configurations, '
                  f'{result.refined} utilisations near alpha solved in full']
    if plot is not None:
        lines.append(f'plot written to {plot}')
    return '\n'.join(lines)
