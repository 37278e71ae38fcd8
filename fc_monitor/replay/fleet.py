"""
Many bags, each replayed on its own: in parallel processes or on a Dask cluster.

The unit of work is one bag (:mod:`fc_monitor.replay.job`): the bag is read from a
path every worker sees (a shared folder), and its decision log is written under the
run's output folder, first under a temporary name and renamed when the replay is
complete. A job whose worker dies is run again from the start by Dask, and the
rename makes the retry's log the only one; a job that fails (a bag damaged beyond
recovery) comes back as data, so the other bags complete.

:func:`fleet_result` puts the per-bag summaries in the order the bags were given,
with the failed ones and the fleet's alert episodes, whatever ran them: ``--jobs``
and any Dask cluster give the same object.
"""

import contextlib
from pathlib import Path
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence

from fc_monitor.errors import LogError
from fc_monitor.model import CraneModel
from fc_monitor.monitor.settings import MonitorSettings
from fc_monitor.replay.dask_cluster import run_on_dask
from fc_monitor.replay.episodes import summary_rows
from fc_monitor.replay.job import BagJob, log_name, PARTIAL, remove_file, replay_job


def _absolute_plan(parameters: dict) -> dict:
    """Return ``parameters`` with a ``plan_file`` made absolute (the workers read it)."""
    out = dict(parameters)
    if out.get('plan_file'):
        out['plan_file'] = str(Path(out['plan_file']).absolute())
    return out


def plan(bags: Sequence[str], out: Optional[str], model: CraneModel,
         settings: MonitorSettings, *, joint_state_topic: Optional[str] = None,
         spectrum_topic: Optional[str] = None, force: bool = False,
         advice: bool = True, params_file: Optional[str] = None,
         parameters: Optional[dict] = None) -> List[BagJob]:
    """
    Return one job per bag, each with its own decision log ``OUT/<name>.mcap``.

    Names that repeat get ``_1``, ``_2``...; paths are made absolute here, on the
    machine that plans, so they must be the same on the workers (a shared mount).
    ``advice``: each replay works out the advice on limits (False: ``--no-advice``).
    ``params_file``: the node's params file, read by each replay for its bag's namespace;
    ``parameters``: node parameters over it (``replay --plan``, ``--limit``).

    Raises
    ------
    LogError
        A decision log exists already (and ``force`` is not given), or the output
        folder cannot be made.

    """
    names: set = set()
    jobs = []
    folder = None if out is None else Path(out).absolute()
    if folder is not None:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise LogError(f'cannot make the output folder {folder}: '
                           f'{err.strerror or err}') from err
    for index, bag in enumerate(bags):
        stem = log_name(bag)
        name = stem
        for n in range(1, 100000):
            if name not in names:
                break
            name = f'{stem}_{n}'
        names.add(name)
        target = None
        if folder is not None:
            target = folder / f'{name}.mcap'
            if target.exists() and not force:
                raise LogError(f'{target} exists already; give --force to replace it or '
                               'another --out folder')
        jobs.append(BagJob(index, str(Path(bag).absolute()), None if target is None
                           else str(target), model, settings, joint_state_topic,
                           spectrum_topic, advice,
                           None if params_file is None else str(Path(params_file).absolute()),
                           tuple(_absolute_plan(parameters or {}).items())))
    return jobs


def remove_partials(out: Optional[str]) -> int:
    """Remove what dead workers left under ``out`` (temporary logs); return how many."""
    if out is None or not Path(out).is_dir():
        return 0
    removed = 0
    for path in Path(out).iterdir():
        if PARTIAL.match(path.name):
            remove_file(path)
            removed += 1
    return removed


def run_serial(jobs: Sequence[BagJob]) -> List[Dict[str, Any]]:
    """Replay the jobs one after the other in this process."""
    return [replay_job(job) for job in jobs]


def _leave_interrupts_to_the_parent() -> None:
    """Ignore Ctrl-C in a pool's process: the parent stops it (and says what is left)."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def _interrupts_ignored_by_new_processes() -> Iterator[None]:
    """
    Start processes here that ignore Ctrl-C from their first instruction on.

    A pool's process that gets SIGINT while Python starts it (before its initializer
    runs) prints a traceback of its own; an ignored signal stays ignored across exec, so
    the processes started while this holds never see it (the parent stops them). A
    Ctrl-C in these few milliseconds of the parent's is lost, not misreported.
    """
    import signal
    import threading
    if threading.current_thread() is not threading.main_thread():
        yield                                    # signals are the main thread's to set
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def run_processes(jobs: Sequence[BagJob], processes: int) -> List[Dict[str, Any]]:
    """Replay the jobs ``processes`` at a time in fresh local processes (``--jobs N``)."""
    import concurrent.futures
    import multiprocessing

    context = multiprocessing.get_context('spawn')
    with concurrent.futures.ProcessPoolExecutor(processes, mp_context=context,
                                                initializer=_leave_interrupts_to_the_parent
                                                ) as pool:
        try:
            with _interrupts_ignored_by_new_processes():
                futures = [pool.submit(replay_job, job) for job in jobs]   # they start here
            return [future.result() for future in futures]
        except BaseException:
            # Ctrl-C or SIGTERM: no bag is begun or finished after it (the pool's
            # processes are this process's only multiprocessing children)
            pool.shutdown(wait=False, cancel_futures=True)
            for child in multiprocessing.active_children():
                child.terminate()
            raise


def fleet_result(jobs: Sequence[BagJob], results: Sequence[Dict[str, Any]]) -> Dict[str, Any]:
    """
    Return the run's summary: every replay in the bags' order, the failures, the episodes.

    Returns
    -------
    dict
        ``replays`` (each bag's summary, or ``{bags, error}``), ``failed`` (``[{bag,
        error}]``) and ``summary`` (one row per alert episode, bags in order, see
        :data:`fc_monitor.replay.episodes.COLUMNS`).

    """
    ordered = [r for _, r in sorted(zip((j.index for j in jobs), results),
                                    key=lambda pair: pair[0])]
    failed = [{'bag': r['bags'][0], 'error': r['error']} for r in ordered if 'error' in r]
    return {'replays': ordered, 'failed': failed,
            'summary': summary_rows(r for r in ordered if 'error' not in r)}


def run(jobs: Sequence[BagJob], *, processes: Optional[int] = None,
        scheduler: Optional[str] = None,
        progress: Optional[Callable[[str], None]] = None) -> Dict[str, Any]:
    """
    Replay every job, serially, in ``processes`` local processes or on a Dask cluster.

    Parameters
    ----------
    jobs
        From :func:`plan`.
    processes
        ``--jobs N``: local processes.
    scheduler
        ``--scheduler``: a Dask scheduler's address, or ``local:N``
        (:mod:`fc_monitor.replay.dask_cluster`).
    progress
        Called with one line of what happens (the cluster's address).

    Returns
    -------
    dict
        :func:`fleet_result`.

    """
    outs = {str(Path(j.out).parent) for j in jobs if j.out is not None}
    try:
        if scheduler is not None:
            results = run_on_dask(jobs, scheduler, progress=progress)
        elif processes is not None and processes > 1 and len(jobs) > 1:
            results = run_processes(jobs, processes)
        else:
            results = run_serial(jobs)
    finally:                    # also after Ctrl-C: what dead or stopped workers left
        for folder in outs:
            remove_partials(folder)
    return fleet_result(jobs, results)
