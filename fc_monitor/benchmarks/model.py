"""
Benchmarks of the model core, each quoted as a ratio to a baseline in the same run.

- recompute: one configuration -> labelled modes (:func:`fc_monitor.model.solve`)
  against a bare ``scipy.linalg.eig(C, M)`` on the same matrices;
- sweep: the per-configuration cost of a 3600-angle tracked sweep against one
  recompute.

Timings are interleaved (ours, baseline, ours, ...) so that a slow spell of a
shared machine hits both, and the median of the repeats is reported.
"""

import os
import platform
import statistics
import time
from typing import Any, Callable, Dict

from fc_monitor.model import Configuration, load_model, solve
from fc_monitor.model.tracking import sweep
import numpy as np
import scipy
import scipy.linalg

SWEEP_ANGLES = 3600


def _per_call_s(fn: Callable[[], Any], calls: int) -> float:
    start = time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.perf_counter() - start) / calls


def machine() -> Dict[str, Any]:
    """Describe this machine and the numeric stack, for the benchmark record."""
    return {
        'python': platform.python_version(),
        'platform': platform.platform(),
        'machine': platform.machine(),
        'cpus': os.cpu_count(),
        'numpy': np.__version__,
        'scipy': scipy.__version__,
        'openblas_coretype': os.environ.get('OPENBLAS_CORETYPE', ''),
    }


def run(quick: bool = False, model_path=None) -> Dict[str, Any]:
    """Run the benchmarks and return their figures (seconds and ratios)."""
    repeats, calls, sweep_repeats = (5, 50, 2) if quick else (21, 200, 5)
    model = load_model(model_path)
    configuration = Configuration(slew_deg=180.0)
    result = solve(model, configuration)
    c, m = result.stiffness_matrix, result.mass_matrix

    def recompute():
        return solve(model, configuration)

    def bare_eig():
        return scipy.linalg.eig(c, m)

    recompute(), bare_eig()                                   # warm up
    ours, base, ratios = [], [], []
    for _ in range(repeats):
        t_ours = _per_call_s(recompute, calls)
        t_base = _per_call_s(bare_eig, calls)
        ours.append(t_ours)
        base.append(t_base)
        ratios.append(t_ours / t_base)

    angles = np.linspace(0.0, 360.0, SWEEP_ANGLES, endpoint=False)
    sweep_ratios, sweep_per_config = [], []
    for _ in range(sweep_repeats):
        t_single = _per_call_s(recompute, calls)
        start = time.perf_counter()
        sweep(model, angles)
        per_config = (time.perf_counter() - start) / SWEEP_ANGLES
        sweep_per_config.append(per_config)
        sweep_ratios.append(per_config / t_single)

    return {
        'machine': machine(),
        'quick': quick,
        'recompute': {
            'median_s': statistics.median(ours),
            'bare_eig_median_s': statistics.median(base),
            'ratio_to_bare_eig': statistics.median(ratios),
            'goal_ratio': 2.0,
            'repeats': repeats,
            'calls_per_repeat': calls,
        },
        'sweep': {
            'angles': SWEEP_ANGLES,
            'per_configuration_s': statistics.median(sweep_per_config),
            'ratio_to_recompute': statistics.median(sweep_ratios),
            'goal_ratio': 0.5,
            'repeats': sweep_repeats,
        },
    }
