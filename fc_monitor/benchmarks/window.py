"""
Benchmark of the weather window (issue 23), against baselines timed in the same run.

A 10-day forecast every hour of two partitions (a wind sea that rises and falls over
two-day cycles, veering, and a swell; both spread) against a five-step plan (the
example plan's steps: 17 configurations) at a fixed barge heading
(:func:`fc_monitor.response.window.plan_window`; goal <= 5 s), and with ``'best'``
(every heading every 15 deg). Baselines in the same run: the three-line advice on
limits of one prediction (:func:`fc_monitor.response.limit_advice.advise_limits`, 195
configurations), and one direct allowable-Hs solve of one configuration in one
forecast sea (what a window of direct solves would repeat for every configuration and
time).
"""

import math
import statistics
import time
from typing import Any, Dict

from fc_monitor.assessment.directional import sea_of_partitions, SeaPartition
from fc_monitor.assessment.forecast import Forecast, forecast_of_rows, relative_partitions
from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.benchmarks.workers import weather_behind_advice
from fc_monitor.model import Configuration, default_model_path, load_model
from fc_monitor.response import has_excitation, predict, ResponseSettings
from fc_monitor.response.directional import directional_allowable_hs, directional_core
from fc_monitor.response.limit_advice import advise_limits
from fc_monitor.response.plan import LiftPlan, plan_from_mapping, resolved_limits
from fc_monitor.response.predict import configuration_grid
from fc_monitor.response.window import plan_window

#: The benchmark's plan: the steps and limits of config/lift_plan_window_example.yaml.
PLAN = {
    'name': 'bench: pile upend and lower', 'contingency_s': 3600, 'alpha': 0.8,
    'hs_limit_m': 1.2,
    'limits': {'wire_offlead_deg': 5.0, 'wire_sidelead_deg': 3.0, 'tip_z': 1.47,
               'hook_x': 1.5, 'hook_y': 1.5, 'load_tilt_x': 3.0, 'load_tilt_y': 3.0},
    'steps': [
        {'name': 'lift off deck', 'duration_s': 1800, 'slew_deg': 180, 'wire_length_m': 6},
        {'name': 'slew out', 'duration_s': 1800, 'slew_deg': [180, 120], 'wire_length_m': 6},
        {'name': 'lower to the water', 'duration_s': 3600, 'slew_deg': 120,
         'wire_length_m': [6, 10]},
        {'name': 'through the splash zone', 'duration_s': 1800, 'slew_deg': 120,
         'wire_length_m': [10, 12], 'limits': {'hook_x': 1.2, 'hook_y': 1.2}},
        {'name': 'set down', 'duration_s': 1800, 'slew_deg': 120, 'wire_length_m': 12},
    ],
}
#: The barge's heading of the fixed-heading run, deg (the bow's compass direction).
HEADING_DEG = 240.0
DAYS, STEP_S = 10, 3600.0
#: the forecast's days with ``quick`` (a smoke run of every part: make test runs it)
QUICK_DAYS = 2
T0 = 1798761600.0                   # 2027-01-01T00:00Z


def bench_plan() -> LiftPlan:
    """Return the benchmark's five-step plan."""
    return plan_from_mapping(PLAN, 'bench plan')


def bench_forecast(days: int = DAYS) -> Forecast:
    """Return the benchmark's forecast: ``days`` every hour, a wind sea and a swell."""
    rows = []
    for k in range(int(days * 86400 / STEP_S) + 1):
        h = k * STEP_S / 3600.0
        x = math.sin(math.pi * h / 48.0) ** 2                   # a two-day cycle
        wind = SeaPartition(round(0.3 + 1.0 * x, 2), round(4.5 + 3.0 * x, 1), 3.3,
                            float(round(190.0 + 40.0 * x)), 4.0)
        swell = SeaPartition(0.15, round(13.0 + 1.5 * math.sin(h / 40.0), 1), 3.3, 260.0,
                             10.0)
        rows += [(2 * k + 2, T0 + k * STEP_S, wind), (2 * k + 3, T0 + k * STEP_S, swell)]
    return forecast_of_rows(rows, 'bench forecast')


def run(quick: bool = False) -> Dict[str, Any]:
    """Time the window at a fixed heading and at 'best', and the baselines."""
    path = default_model_path()
    model = load_model(path)
    if not has_excitation(model):
        return {'skipped': f'{path}: no barge wave excitation'}
    plan, forecast = bench_plan(), bench_forecast(QUICK_DAYS if quick else DAYS)
    settings = ResponseSettings(limits=resolved_limits(plan))
    repeats = 1 if quick else 3
    fixed_s = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = plan_window(model, plan, forecast, settings, HEADING_DEG)
        fixed_s.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    best = plan_window(model, plan, forecast, settings, 'best')
    best_s = time.perf_counter() - t0
    sea = jonswap(1.0, 10.0)
    pred = predict(model, Configuration(150.0), sea, 30.0, settings)
    advice_s = []
    for _ in range(repeats + 1):
        t0 = time.perf_counter()
        advise_limits(model, pred, sea, settings, combinations=False)
        advice_s.append(time.perf_counter() - t0)
    state = forecast.states[len(forecast.states) // 2]
    geo, modes, omega = configuration_grid(model, Configuration(120.0, 10.0), 'paper')
    direct_s = []
    for _ in range(repeats + 1):
        t0 = time.perf_counter()
        solved = directional_core(model, geo, modes, omega, sea_of_partitions(
            relative_partitions(state.partitions, HEADING_DEG), omega), settings)
        directional_allowable_hs(solved, state.hs_m, settings)
        direct_s.append(time.perf_counter() - t0)
    pairs = result.configurations * len(forecast.states)
    over = jonswap(1.0, 10.0)
    workers = weather_behind_advice(model, plan, forecast, settings, HEADING_DEG,
                                    predict(model, Configuration(150.0), over, 30.0, settings),
                                    over)
    return {
        'workers': workers,
        'forecast_times': len(forecast.states), 'partitions': 2, 'steps': len(plan.steps),
        'configurations': result.configurations, 'heading_deg': HEADING_DEG,
        'median_s': statistics.median(fixed_s), 'goal_s': 5.0, 'repeats': repeats,
        'full_solves': result.refined, 'windows': len(result.windows),
        'window_hours': result.hours,
        'best': {'headings': len(best.best), 'seconds': best_s, 'full_solves': best.refined,
                 'heading_deg': best.heading_deg},
        'advice_median_s': statistics.median(advice_s),
        'ratio_to_advice': statistics.median(fixed_s) / statistics.median(advice_s),
        'direct_solve_median_s': statistics.median(direct_s),
        'direct_pairs': pairs,
        'direct_estimate_s': pairs * statistics.median(direct_s),
    }


def format_report(f: Dict[str, Any]) -> str:
    """Format the window benchmark for people."""
    if 'skipped' in f:
        return f'window: skipped ({f["skipped"]})'
    verdict = {True: 'meets', False: 'misses'}
    b = f['best']
    w = f['workers']
    s, n = w['same_niceness'], w['advice_niced']
    return '\n'.join([
        f'weather window: {f["forecast_times"]} forecast times x {f["partitions"]} '
        f'partitions, {f["steps"]} steps ({f["configurations"]} configurations), heading '
        f'{f["heading_deg"]:g} deg: {f["median_s"]:.2f} s (goal <= {f["goal_s"]:g} s: '
        f'{verdict[f["median_s"] <= f["goal_s"]]} it; {f["full_solves"]} full solves near '
        f'alpha, {f["windows"]} windows, {f["window_hours"]:.0f} h)',
        f'  with --heading best ({b["headings"]} headings, {b["full_solves"]} full solves): '
        f'{b["seconds"]:.2f} s, best {b["heading_deg"]:g} deg',
        f'  the three-line advice on limits (195 configurations), same run: '
        f'{f["advice_median_s"]:.2f} s; ratio {f["ratio_to_advice"]:.1f}',
        f'  one direct allowable-Hs solve of one configuration in one forecast sea: '
        f'{f["direct_solve_median_s"] * 1e3:.0f} ms; {f["direct_pairs"]} of them (every '
        f'configuration at every time): {f["direct_estimate_s"]:.0f} s',
        f"  the node's weather worker: the window alone {w['alone_s']:.2f} s; started 0.5 s "
        f"after an advice run (the full product) with the advice's worker at niceness "
        f"{s['advice_niceness']} (as the weather's): {s['window_s']:.2f} s (the advice "
        f'{s["advice_s"]:.2f} s); at niceness {n["advice_niceness"]}: {n["window_s"]:.2f} s '
        f'(the advice {n["advice_s"]:.2f} s)',
    ])
