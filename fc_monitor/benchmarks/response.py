"""
Benchmarks of the frequency-domain response (issue 11), as ratios to baselines in the same run.

- response: one configuration at one heading in one sea (assembly, the linearized
  drag iterated, responses and statistics: :func:`fc_monitor.response.predict.solve_core`)
  against as many bare ``numpy.linalg.solve`` calls on the same (n, 11, 11) system as
  the response makes (one per drag iteration);
- worst heading: :func:`fc_monitor.response.predict` without a heading (24 headings,
  each with its drag iterated, then the allowable Hs), in seconds;
- advice: :func:`fc_monitor.response.limit_advice.advise_limits` over every configuration
  (the full product of 72 slew sectors x every wire length x 24 headings, then the
  nearest safe combination: issue 23; goal <= 1 s) against the three lines through the
  current configuration only (72 + 99 + 24, ``combinations=False``), interleaved in the
  same run;
- directional: one prediction (responses, statistics, allowable Hs) in a two-partition
  spread sea (a wind sea and a swell from two directions, cos-2s S = 4 each on the 5 deg
  quadrature: 126 directions) against the same prediction in the long-crested sea of
  one heading, in the same run (goal <= 5 x).
"""

import statistics
import time
from typing import Any, Dict, Optional

from fc_monitor.assessment.directional import sea_of_partitions, SeaPartition
from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.benchmarks.workers import advice_in_worker
from fc_monitor.model import (Configuration, default_model_path, geometry, load_model,
                              solve_batch)
from fc_monitor.response import has_excitation, predict, ResponseSettings
from fc_monitor.response import system
from fc_monitor.response.directional import predict_sea
from fc_monitor.response.predict import solve_core
import numpy as np

SLEW_DEG = 150.0
HEADING_DEG = 30.0
HS_M, TP_S = 1.0, 10.0
#: the directional benchmark's sea: a wind sea and a swell, each spread with S = 4
PARTITIONS = (SeaPartition(1.2, 8.0, 3.3, 30.0, 4.0), SeaPartition(0.8, 16.0, 3.3, 90.0, 4.0))


def run(quick: bool = False, model_path: Optional[str] = None) -> Dict[str, Any]:
    """Time the response and the advice; a model without excitation data is skipped."""
    path = model_path if model_path is not None else default_model_path()
    model = load_model(path)
    if not has_excitation(model):
        return {'skipped': f'{path}: no barge wave excitation (fc-monitor hydro box --out)'}
    repeats, calls = (5, 10) if quick else (15, 30)
    settings = ResponseSettings()
    sea = jonswap(HS_M, TP_S)
    geo = geometry(model, SLEW_DEG)
    modes = solve_batch(model, geo)
    omega = system.frequency_grid(model, modes.omega_rad_s[0])

    def response():
        return solve_core(model, geo, modes, omega, HEADING_DEG, sea, settings, True)

    core = response()
    solves = core.sol.drag_iterations + (0 if core.sol.drag_converged else 1)
    s = core.sol
    w = s.omega_rad_s[:, None, None]
    z = -w ** 2 * (s.mass[0] + s.added_mass[0]) - 1j * w * s.damping[0] + s.stiffness[0]
    f = s.force[0][..., None]

    def bare():
        for _ in range(solves):
            np.linalg.solve(z, f)

    ours, base, ratios = [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            response()
        t1 = time.perf_counter()
        for _ in range(calls):
            bare()
        t2 = time.perf_counter()
        ours.append((t1 - t0) / calls)
        base.append((t2 - t1) / calls)
        ratios.append((t1 - t0) / (t2 - t1))

    worst_s = []
    for _ in range(3 if quick else 7):
        t0 = time.perf_counter()
        predict(model, Configuration(SLEW_DEG), sea, None, settings)
        worst_s.append(time.perf_counter() - t0)
    pred = predict(model, Configuration(SLEW_DEG), sea, HEADING_DEG, settings)
    advice = advice_in_worker(model, pred, sea, settings, 2 if quick else 5)
    spread = sea_of_partitions(PARTITIONS)
    configuration = Configuration(SLEW_DEG)
    long_s, spread_s, spread_ratios = [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        predict(model, configuration, sea, HEADING_DEG, settings)
        t1 = time.perf_counter()
        predict_sea(model, configuration, spread, None, settings)
        t2 = time.perf_counter()
        long_s.append(t1 - t0)
        spread_s.append(t2 - t1)
        spread_ratios.append((t2 - t1) / (t1 - t0))
    return {
        'directional': {
            'partitions': len(PARTITIONS), 'spreading_s': 4.0, 'quadrature_deg': 5.0,
            'directions': int(len(spread.from_deg)),
            'long_crested_median_s': statistics.median(long_s),
            'median_s': statistics.median(spread_s),
            'ratio_to_long_crested': statistics.median(spread_ratios), 'goal_ratio': 5.0,
            'repeats': repeats,
        },
        'model': model.name,
        'response': {
            'frequencies': int(len(omega)), 'solves': int(solves),
            'median_s': statistics.median(ours),
            'bare_solves_median_s': statistics.median(base),
            'ratio_to_bare_solves': statistics.median(ratios), 'goal_ratio': 2.0,
            'repeats': repeats, 'calls_per_repeat': calls,
        },
        'worst_heading': {
            'headings': 24, 'median_s': statistics.median(worst_s), 'repeats': len(worst_s),
        },
        'advice': {
            'configurations': advice['configurations'], 'accepted': advice['accepted'],
            'frequencies': advice['frequencies'],
            'median_s': statistics.median(advice['full_s']), 'goal_s': 1.0,
            'first_s': advice['full_s'][0], 'second_s': advice['full_s'][1],
            'cpu_s': advice['full_cpu_s'], 'niceness': advice['niceness'],
            'lines_configurations': advice['lines_configurations'],
            'lines_median_s': statistics.median(advice['lines_s']),
            'ratio_to_lines': statistics.median(advice['full_s'])
            / statistics.median(advice['lines_s']),
            'repeats': len(advice['full_s']), 'sentence': advice['sentence'],
            'worker': 'spawned, niced, numpy on one BLAS thread, as the node runs the advice',
        },
    }


def format_report(f: Dict[str, Any]) -> str:
    """Format the response benchmark for people."""
    if 'skipped' in f:
        return f'response: skipped ({f["skipped"]})'
    r, a, d = f['response'], f['advice'], f['directional']
    verdict = {True: 'meets', False: 'misses'}
    return '\n'.join([
        f'one response ({r["frequencies"]} frequencies, {r["solves"]} drag iterations): '
        f'{r["median_s"] * 1e3:8.2f} ms',
        f'the same number of bare numpy.linalg.solve calls:        '
        f'{r["bare_solves_median_s"] * 1e3:8.2f} ms',
        f'  ratio {r["ratio_to_bare_solves"]:.2f} (goal <= {r["goal_ratio"]:g}: '
        f'{verdict[r["ratio_to_bare_solves"] <= r["goal_ratio"]]} it)',
        f'worst heading (24 headings, each iterated, and the allowable Hs): '
        f'{f["worst_heading"]["median_s"]:.3f} s',
        f'advice on limits over every configuration, in a worker as the node runs it '
        f'({a["configurations"]} slew x wire x '
        f'heading, {a["accepted"]} the model accepts, {a["frequencies"]} frequencies): '
        f'{a["median_s"]:.3f} s (goal <= {a["goal_s"]:g} s: '
        f'{verdict[a["median_s"] <= a["goal_s"]]} it)',
        f'  first call {a["first_s"]:.3f} s, second {a["second_s"]:.3f} s (cpu '
        + ', '.join(f'{c:.3f}' for c in a['cpu_s']) + f' s; niceness {a["niceness"]})',
        f'  the three lines through the current configuration only '
        f'({a["lines_configurations"]}), same run: {a["lines_median_s"]:.3f} s; ratio '
        f'{a["ratio_to_lines"]:.1f}',
        f'one prediction in a two-partition spread sea (S = {d["spreading_s"]:g}, '
        f'{d["quadrature_deg"]:g} deg quadrature, {d["directions"]} directions): '
        f'{d["median_s"] * 1e3:.1f} ms against {d["long_crested_median_s"] * 1e3:.1f} ms '
        f'long-crested',
        f'  ratio {d["ratio_to_long_crested"]:.2f} (goal <= {d["goal_ratio"]:g}: '
        f'{verdict[d["ratio_to_long_crested"] <= d["goal_ratio"]]} it)',
    ])
