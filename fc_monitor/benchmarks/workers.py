"""
Benchmarks of the node's workers (issue 23): the advice, and the weather behind it.

The advice over every configuration is timed in a process spawned as the node spawns
the advice's worker (numpy on one BLAS thread: in a process whose BLAS runs threads, the
threads that spin after a large product take the CPU from the many small ones, 5 x the
time on this 2-core machine as loaded), interleaved with the three lines only.

The node works the advice on limits out in one worker process and the weather window in
another (:class:`fc_monitor.ros.advice_process.AdviceProcess`). Both are niced below the
node's executor; on a busy computer a weather window that starts while the advice works
out its full product of configurations shares the CPU with it. Timed here: the window of
the window benchmark's forecast and plan alone, then started 0.5 s after an advice run
(an over-limit sea: the product is worked out), with the advice's worker at the other
workers' niceness (as it was) and at :data:`~fc_monitor.ros.advice_process.
ADVICE_NICENESS` (as it is).
"""

from concurrent.futures import ProcessPoolExecutor
import multiprocessing
import os
import threading
import time
from typing import Any, Dict, Optional

from fc_monitor.monitor.advice_cache import AdviceRequest, LIMITS
from fc_monitor.monitor.weather import WeatherRequest
from fc_monitor.ros.advice_process import (ADVICE_MALLOC, ADVICE_NICENESS, AdviceProcess,
                                           NICENESS, spawn_environment, work_weather)

#: the workers' numpy on one BLAS thread, as the node starts them
ONE_BLAS_THREAD = {'OPENBLAS_NUM_THREADS': '1', 'OMP_NUM_THREADS': '1', 'MKL_NUM_THREADS': '1'}
#: a worker that gives nothing back within this is taken for stuck, s
WAIT_S = 600.0


def _worker(model: Any, task: Optional[Any], niceness: int) -> tuple:
    done = threading.Event()
    kwargs = {} if task is None else {'task': task}
    environment = {**ONE_BLAS_THREAD, **ADVICE_MALLOC} if task is None else ONE_BLAS_THREAD
    worker = AdviceProcess(model, notify=done.set, environment=environment,
                           timeout_s=WAIT_S, niceness=niceness, **kwargs)
    t0 = time.monotonic()
    while worker.pid is None and time.monotonic() - t0 < 60.0:
        time.sleep(0.05)
    return worker, done


def _wait(worker: AdviceProcess, done: threading.Event) -> Any:
    if not done.wait(WAIT_S):
        raise RuntimeError('a worker gave nothing back')
    done.clear()
    results = worker.take()
    if not results or results[0][2]:
        raise RuntimeError(f'a worker failed: {results}')
    return results[0][1]


def weather_behind_advice(model: Any, plan: Any, forecast: Any, settings: Any,
                          heading_deg: float, prediction: Any, sea: Any) -> Dict[str, Any]:
    """Time the weather window alone and behind an advice run at both nicenesses, s."""
    request = WeatherRequest(('bench',), forecast, plan, settings, heading_deg)
    advice = AdviceRequest(('bench',), LIMITS, (prediction, sea, settings))
    weather, w_done = _worker(model, work_weather, NICENESS)
    try:
        t0 = time.monotonic()
        weather.submit(request)
        _wait(weather, w_done)
        out: Dict[str, Any] = {'alone_s': time.monotonic() - t0}
        for name, niceness in (('same_niceness', NICENESS), ('advice_niced', ADVICE_NICENESS)):
            adviser, a_done = _worker(model, None, niceness)
            try:
                t_a = time.monotonic()
                adviser.submit(advice)
                time.sleep(0.5)
                t0 = time.monotonic()
                weather.submit(request)
                _wait(weather, w_done)
                window_s = time.monotonic() - t0
                _wait(adviser, a_done)
                out[name] = {'window_s': window_s, 'advice_s': time.monotonic() - t_a,
                             'advice_niceness': niceness}
            finally:
                adviser.close()
        out['worker_niceness'] = NICENESS
        return out
    finally:
        weather.close()


def _time_advice(model: Any, prediction: Any, sea: Any, settings: Any,
                 repeats: int) -> Dict[str, Any]:
    """Run in a worker: time the advice over every configuration and the three lines, s."""
    from fc_monitor.response.limit_advice import advise_limits
    full_s, full_cpu_s, lines_s = [], [], []
    advice = None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        advice = advise_limits(model, prediction, sea, settings)
        t1, c1 = time.perf_counter(), time.process_time()
        advise_limits(model, prediction, sea, settings, combinations=False)
        full_s.append(t1 - t0)
        full_cpu_s.append(c1 - c0)
        lines_s.append(time.perf_counter() - t1)
    product = advice.product
    return {'full_s': full_s, 'full_cpu_s': full_cpu_s, 'lines_s': lines_s,
            'sentence': advice.sentence, 'niceness': os.nice(0),
            'configurations': int(product.utilisation.size),
            'accepted': int((product.utilisation == product.utilisation).sum()),
            'frequencies': int(product.frequencies),
            'lines_configurations': int(len(advice.sector_slew_deg)
                                        + len(advice.wire_lengths_m)
                                        + len(advice.headings_deg))}


def advice_in_worker(model: Any, prediction: Any, sea: Any, settings: Any,
                     repeats: int, niceness: int = ADVICE_NICENESS) -> Dict[str, Any]:
    """
    Time the advice (interleaved: every configuration, then the three lines) in a worker.

    A process spawned as the node spawns its advice's worker: numpy on one BLAS thread
    and :data:`~fc_monitor.ros.advice_process.ADVICE_MALLOC` (the variables set for the
    spawn only), niced by ``niceness`` (default the advice
    worker's, :data:`~fc_monitor.ros.advice_process.ADVICE_NICENESS`). The first call is
    the worker's first (its imports and first allocations in it); the CPU seconds of
    each call are given beside its wall seconds (on a busy computer a niced worker waits).
    """
    pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context('spawn'),
                               initializer=os.nice, initargs=(int(niceness),))
    try:
        with spawn_environment({**ONE_BLAS_THREAD, **ADVICE_MALLOC}):
            future = pool.submit(_time_advice, model, prediction, sea, settings, repeats)
        return future.result(WAIT_S)
    finally:
        pool.shutdown(wait=True)
