"""
``fc-monitor replay --scheduler``: the per-bag replays on a real Dask cluster, on loopback.

The reference is ``--jobs 2`` (local processes): a local cluster of 2 workers, one of
which is killed in the middle of a bag, and an external scheduler with one worker
(started with ``dask scheduler`` and ``dask worker``, as docs/fleet.md says) must give
the same summary object, the same fleet CSV and the same decision logs.
"""

import json
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time

from fc_monitor.replay.fleet import PARTIAL
import pytest

from .conftest import BAGS, decoded_log

BIN = Path(sys.executable).parent
CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'omae2011_barge.yaml'
ENV = {**os.environ, 'PYTHONWARNINGS': 'error,ignore:module:DeprecationWarning'}


def _command(*args):
    # without the advice (the same decisions, the sentences without their advice clause):
    # what these tests check is how the bags are spread over the workers, and the advice
    # is half of a replay's CPU (test_the_fleet_summary_is_printed_for_people keeps it)
    return [str(BIN / 'fc-monitor'), 'replay', *[str(a) for a in args], '--no-advice']


@pytest.fixture(scope='module')
def fleet_bags(tmp_path_factory):
    """Three shipped bags in a shared folder, and one damaged beyond recovery."""
    folder = tmp_path_factory.mktemp('shared')
    for name in ('sensor_dropout', 'swell_on_pendulum', 'roll_sea_slew'):
        shutil.copy(BAGS / f'{name}.mcap', folder / f'{name}.mcap')
    (folder / 'broken.mcap').write_bytes(b'\x89MCAP0\r\n' + os.urandom(3000))
    return [folder / 'sensor_dropout.mcap', folder / 'swell_on_pendulum.mcap',
            folder / 'broken.mcap', folder / 'roll_sea_slew.mcap']


@pytest.fixture(scope='module')
def serial(fleet_bags, tmp_path_factory):
    """Return (JSON, CSV text, out folder) of the reference run, ``--jobs 2``."""
    out = tmp_path_factory.mktemp('jobs')
    done = subprocess.run(_command(*fleet_bags, '--jobs', '2', '--config', CONFIG, '--out',
                                   out / 'logs', '--summary', out / 'fleet.csv', '--json'),
                          capture_output=True, text=True, timeout=240, env=ENV)
    assert done.returncode == 2, done.stderr              # one bag failed
    return json.loads(done.stdout), (out / 'fleet.csv').read_text(), out / 'logs'


def _same_as_serial(doc, csv_text, logs, serial):
    expected, expected_csv, expected_logs = serial
    text = json.dumps(doc).replace(str(logs), str(expected_logs))
    assert json.loads(text) == expected
    assert csv_text == expected_csv
    for name in ('sensor_dropout', 'swell_on_pendulum', 'roll_sea_slew'):
        assert decoded_log(logs / f'{name}.mcap') == decoded_log(expected_logs / f'{name}.mcap')
    assert not [p for p in logs.iterdir() if PARTIAL.match(p.name)]     # no leftovers


@pytest.mark.slow
@pytest.mark.timeout(240)
def test_the_serial_run_reports_the_broken_bag_and_the_episodes(serial, fleet_bags):
    doc, csv_text, logs = serial
    assert [r['bags'] for r in doc['replays']] == [[str(b)] for b in fleet_bags]
    assert doc['failed'] == [{'bag': str(fleet_bags[2]), 'error': doc['replays'][2]['error']}]
    assert 'damaged beyond recovery' in doc['failed'][0]['error']
    assert [r['bag'] for r in doc['summary']] == [str(fleet_bags[1]), str(fleet_bags[3])]
    assert doc['summary'] == doc['replays'][1]['episodes'] + doc['replays'][3]['episodes']
    assert csv_text.splitlines()[0].startswith('bag,start_utc,end_utc,')
    assert len(csv_text.splitlines()) == 3
    assert sorted(p.name for p in logs.iterdir()) == [
        'roll_sea_slew.mcap', 'sensor_dropout.mcap', 'swell_on_pendulum.mcap']


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_a_local_cluster_survives_a_worker_killed_mid_bag(serial, fleet_bags, tmp_path,
                                                          processes):
    logs = tmp_path / 'logs'
    proc = processes.popen(_command(*fleet_bags, '--scheduler', 'local:2', '--config', CONFIG,
                                    '--out', logs, '--summary', tmp_path / 'fleet.csv',
                                    '--json'),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    killed = None
    end = time.monotonic() + 200
    while killed is None and time.monotonic() < end and proc.poll() is None:
        for path in (logs.iterdir() if logs.is_dir() else ()):
            match = PARTIAL.match(path.name)
            if match and match.group('name') == 'swell_on_pendulum':
                os.kill(int(match.group('pid')), signal.SIGKILL)   # the worker, mid-bag
                killed = path
                break
        time.sleep(0.05)                    # polling the folder, not a wait
    assert killed is not None, 'the swell bag was never seen in progress'
    assert killed.exists()            # died before its log was complete
    stdout, stderr = processes.communicate(proc, 240)
    assert proc.returncode == 2, stderr
    _same_as_serial(json.loads(stdout), (tmp_path / 'fleet.csv').read_text(), logs, serial)


def _start_scheduler(processes, info):
    """Start ``dask scheduler`` on loopback; return it and its address, from ``info``."""
    scheduler = processes.popen([BIN / 'dask', 'scheduler', '--host', '127.0.0.1', '--port',
                                 '0', '--no-dashboard', '--scheduler-file', info],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=ENV)
    end = time.monotonic() + 60
    while not info.exists() and time.monotonic() < end:
        assert scheduler.poll() is None, scheduler.communicate()
        time.sleep(0.1)                     # polling for its file, not a wait
    address = json.loads(info.read_text())['address']
    assert address.startswith('tcp://127.0.0.1:')
    return scheduler, address


def _interrupt(proc):
    """Stop a Dask process with SIGINT (its clean stop), killing it after 20 s."""
    if proc is not None and proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_an_external_scheduler_and_worker_give_the_same_summary(serial, fleet_bags, tmp_path,
                                                                processes):
    info = tmp_path / 'scheduler.json'
    scheduler, address = _start_scheduler(processes, info)
    worker = None
    try:
        worker = processes.popen([BIN / 'dask', 'worker', '--scheduler-file', info, '--host',
                                  '127.0.0.1', '--nthreads', '1', '--nworkers', '1',
                                  '--no-dashboard'],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=ENV)
        logs = tmp_path / 'logs'
        done = subprocess.run(_command(*fleet_bags, '--scheduler', address, '--config', CONFIG,
                                       '--out', logs, '--summary', tmp_path / 'fleet.csv',
                                       '--json'),
                              capture_output=True, text=True, timeout=240, env=ENV)
        assert done.returncode == 2, done.stderr
        assert f'replaying 4 bags on the Dask cluster at {address} (1 workers)' in done.stderr
        _same_as_serial(json.loads(done.stdout), (tmp_path / 'fleet.csv').read_text(), logs,
                        serial)
    finally:
        for proc in (worker, scheduler):
            _interrupt(proc)


@pytest.mark.timeout(120)
def test_a_scheduler_without_workers_is_waited_for_then_one_sentence(tmp_path, monkeypatch,
                                                                     processes):
    from fc_monitor.replay import dask_cluster
    scheduler, address = _start_scheduler(processes, tmp_path / 'scheduler.json')
    try:
        monkeypatch.setattr(dask_cluster, 'WORKER_WAIT_S', 1.0)   # 60 s in use
        with pytest.raises(dask_cluster.SchedulerError) as err:
            dask_cluster.run_on_dask([], address)
        assert str(err.value) == (f'--scheduler {address}: no Dask worker joined that '
                                  f'scheduler within 1 s (start one with: dask worker '
                                  f'{address})')
    finally:
        _interrupt(scheduler)


@pytest.mark.slow
def test_the_fleet_summary_is_printed_for_people(fc_monitor, tmp_path):
    # the scenarios' model (their swell is tuned to its 26 s pendulum)
    consistent = CONFIG.with_name('omae2011_consistent.yaml')
    # (without the advice on limits: the episodes do not depend on it)
    out = fc_monitor('replay', BAGS / 'swell_on_pendulum.mcap', BAGS / 'sensor_dropout.mcap',
                     '--jobs', '1', '--config', consistent, '--summary', tmp_path / 'f.csv',
                     '--no-advice', '--limit', 'wire_sidelead_deg=8')
    assert out.returncode == 0, out.stderr
    # (a certificate's side-lead limit of 8 deg: at the assumed 4 deg the swell bag's wind
    # sea holds a WARN on the side-lead between the swell and the pay-out, one episode)
    # the predicted response drives the alert, at the bags' wave direction (head seas):
    # the swell bag alerts on the pendulum and, wire paid out, to its end on the
    # counter-swing; the dropout bag once, its STALE gap inside (the held ERROR clearing
    # after it is the same episode)
    assert '3 alert episodes in 2 bags:' in out.stdout
    assert 'brings it within limits' not in out.stdout          # --no-advice reached the jobs
    assert ('2024-06-01T08:00:40.000Z to 2024-06-01T08:04:20.000Z  ERROR  load pendulum, '
            'longitudinal  Hs 2.503 m, Tp 26.6 s, heading 0 deg, utilisation 1.164; slew 90.01 '
            'deg, wire 12.837 m') in out.stdout
    assert ('to the end  ERROR  wire-load counter-swing, longitudinal  Hs 0.3 m, Tp 4.99 s, '
            'heading 0 deg, utilisation 1.684') in out.stdout
    assert ('2024-06-01T10:00:00.000Z to 2024-06-01T10:02:05.000Z  ERROR  wire-load '
            'counter-swing, longitudinal') in out.stdout
    assert len((tmp_path / 'f.csv').read_text().splitlines()) == 4
    # one recording (no --jobs): its episodes, in --json too
    doc = json.loads(fc_monitor('replay', BAGS / 'swell_on_pendulum.mcap', '--config',
                                consistent, '--json', '--no-advice', '--limit',
                                'wire_sidelead_deg=8').stdout)
    assert doc['summary'] == doc['episodes'] and len(doc['summary']) == 2


@pytest.mark.slow
def test_a_bad_scheduler_is_refused_in_one_sentence(fc_monitor, refused, fleet_bags):
    refused(fc_monitor('replay', fleet_bags[0], '--scheduler', 'local:0'), 'at least 1 worker')
    refused(fc_monitor('replay', fleet_bags[0], '--scheduler', 'local:1', '--jobs', '2'),
            'not both')
    refused(fc_monitor('replay', fleet_bags[0], '--scheduler', 'local:x'), 'local:N')
    refused(fc_monitor('replay', fleet_bags[0], '--scheduler', 'tcp://127.0.0.1:1'),
            'cannot reach a Dask scheduler')
