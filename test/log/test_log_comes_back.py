"""
The decision log comes back after a fault, on a real small filesystem (issue 13).

A 1 MiB tmpfs is mounted by the test (skipped, with the reason, where mounting is
refused). The live node logs into it; a filler file leaves little room, so the log
fails with 'No space left on device' while the node keeps alerting and reports
``fc_monitor: log``; the filesystem is then made read-only (the retries fail with
'Read-only file system') and writable again with room; the log resumes in a new
file of the same bag. Afterwards every file of the bag reads (mcap's seeking reader
and rosbags), ``metadata.yaml`` lists every file and states the gap.
"""

import math
import os
from pathlib import Path
import subprocess
import uuid

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment import jonswap, WaveSpectrum
from mcap.reader import make_reader
import numpy as np
import pytest
from rosbags.highlevel import AnyReader
import yaml

REPO = Path(__file__).resolve().parents[2]
PAPER = str(REPO / 'config' / 'omae2011_barge.yaml')
CALM = jonswap(0.1, 6.0, 3.3)
SWELL = jonswap(2.0, 2 * math.pi / 0.3418, 3.3)


def _mount(*args):
    return subprocess.run(['mount', *args], capture_output=True, text=True, timeout=20)


@pytest.fixture()
def small_fs(tmp_path):
    """Mount a 1 MiB tmpfs; unmount it afterwards."""
    point = tmp_path / f'fs_{uuid.uuid4().hex[:6]}'
    point.mkdir()
    done = _mount('-t', 'tmpfs', '-o', 'size=1m', 'tmpfs', str(point))
    if done.returncode != 0:
        pytest.skip(f'cannot mount a tmpfs here: {done.stderr.strip() or done.returncode}')
    try:
        yield point
    finally:
        subprocess.run(['umount', '-l', str(point)], capture_output=True, timeout=20)


def _fill(folder: Path, leave_bytes: int) -> Path:
    filler = folder / 'filler'
    st = os.statvfs(folder)
    free = st.f_bavail * st.f_frsize
    with open(filler, 'wb') as f:
        f.write(b'\0' * max(0, free - leave_bytes))
    return filler


def _chunks_on_disk(logs: Path) -> int:
    """Return how many whole MCAP chunk records the bag's first file holds on disk."""
    files = sorted(logs.glob('fc_monitor_*/*.mcap'))
    data = files[0].read_bytes() if files else b''
    at, chunks = 8, 0                                   # after the magic
    while at + 9 <= len(data):
        opcode, length = data[at], int.from_bytes(data[at + 1:at + 9], 'little')
        if at + 9 + length > len(data):
            break
        chunks += opcode == 0x06
        at += 9 + length
    return chunks


@pytest.mark.dds
@pytest.mark.slow
@pytest.mark.timeout(150)
def test_a_full_then_read_only_disk_is_survived_and_the_log_resumes(small_fs, processes):
    logs = small_fs / 'logs'
    node, peer = processes.graph({'model_file': PAPER, 'log_dir': str(logs),
                                  'log_sync_period_s': 0.5})
    try:
        # the bag's first file holds a chunk of messages before the disk fills (a disk full
        # before the first chunk leaves a first file of no messages: a race of this test)
        assert peer.spin_until(lambda: _chunks_on_disk(logs) > 0, 20.0,
                               publish=lambda: peer.joint_state(180.0)), node.output()
        filler = _fill(small_fs, 150 * 1024)
        rng = np.random.default_rng(8)

        def publish_noisy(sea=CALM):
            # noisy densities: zstd cannot shrink them, ~16 KiB of log each
            peer.joint_state(180.0)
            peer.spectrum(WaveSpectrum(sea.omega_rad_s, sea.s_m2s_rad
                                       * rng.uniform(0.5, 1.0, sea.omega_rad_s.size)))

        def log_level(level):
            s = peer.status('fc_monitor: log')
            return s is not None and s.level == level

        assert peer.spin_until(lambda: log_level(DiagnosticStatus.ERROR), 40.0,
                               publish=publish_noisy), node.output()
        assert 'No space left on device' in peer.status('fc_monitor: log').message
        assert peer.status('fc_monitor: model').level != DiagnosticStatus.ERROR
        # alerts go on without the log
        assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR,
                               publish=lambda: publish_noisy(SWELL))
        # read-only now (the failed file is closed: nothing holds the filesystem)
        done = _mount('-o', 'remount,ro', str(small_fs))
        assert done.returncode == 0, done.stderr
        assert peer.spin_until(lambda: 'Read-only file system' in
                               peer.status('fc_monitor: log').message, 20.0,
                               publish=publish_noisy), peer.status('fc_monitor: log').message
        lost = int(peer.values('fc_monitor: log')['lost_while_failed'])
        assert lost > 0
        # writable again, with room: the log resumes in a new file of the same bag
        assert _mount('-o', 'remount,rw', str(small_fs)).returncode == 0
        filler.unlink()
        assert peer.spin_until(lambda: log_level(DiagnosticStatus.WARN), 20.0,
                               publish=lambda: publish_noisy(SWELL)), (
            peer.status('fc_monitor: log').message)
        message = peer.status('fc_monitor: log').message
        assert 'resumed 1 time(s)' in message and 'lost' in message, message
        # and the new file takes messages: the count written grows
        written = int(peer.values('fc_monitor: log')['written'])
        assert peer.spin_until(lambda: int(peer.values('fc_monitor: log')['written']) > written,
                               20.0, publish=lambda: peer.joint_state(180.0))
    finally:
        peer.close()
        assert node.stop() == 0, node.output()
    assert 'decision log resumed in' in node.output()
    folder, = logs.glob('fc_monitor_*')
    files = sorted(folder.glob('*.mcap'))
    assert len(files) >= 2, files
    meta = yaml.safe_load((folder / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['relative_file_paths'] == [p.name for p in files]
    assert 'message(s) lost' in meta['custom_data']['gaps']
    for path in files:                              # every file of the bag reads
        with open(path, 'rb') as f:
            summary = make_reader(f).get_summary()
        assert summary is not None and summary.statistics.message_count > 0, path
    with AnyReader([folder]) as bag:
        topics = {c.topic for c in bag.connections}
        count = sum(1 for _ in bag.messages())
    assert any(t.endswith('resonance_alert') for t in topics)
    assert count == meta['message_count']


def test_a_full_writer_queue_drops_and_counts_and_never_blocks(tmp_path):
    import time as _time

    from fc_monitor.log import DecisionLog
    from fc_monitor.ros.log_writer import LogWriter
    from std_msgs.msg import Float64MultiArray
    events = []
    writer = LogWriter(lambda: DecisionLog(tmp_path / 'bag', sync_period_s=0.5),
                       lambda key, topic: ('std_msgs/msg/Float64MultiArray', None), 10,
                       lambda kind, text: events.append((kind, text)))
    msg = Float64MultiArray(data=[float(i) for i in range(4096)])
    start = _time.perf_counter()
    for i in range(5000):
        writer.put('spectrum', '/wave_spectrum', msg, 10**18 + i)
    put_s = _time.perf_counter() - start
    writer.close()
    status = writer.status('crane')
    values = dict(status.values)
    assert int(values['dropped_queue_full']) > 0
    assert int(values['written']) + int(values['dropped_queue_full']) == 5000
    assert put_s < 2.0, put_s                      # 5000 puts: never waited for the disk
    assert 'dropped: the writer could not keep up' in status.message
    assert not events


def test_the_writer_outlives_a_message_it_cannot_write(tmp_path):
    # a topic whose type and QoS cannot be found (rcl's context gone after SIGTERM raised
    # RCLError there and killed the thread: the log lost every input after it)
    from fc_monitor.log import DecisionLog
    from fc_monitor.ros.log_writer import LogWriter
    from std_msgs.msg import Float64MultiArray

    def topic_info(key, topic):
        if key == 'broken':
            raise RuntimeError("rcl node's context is invalid")
        return 'std_msgs/msg/Float64MultiArray', None
    events = []
    writer = LogWriter(lambda: DecisionLog(tmp_path / 'bag', sync_period_s=0.5), topic_info,
                       10, lambda kind, text: events.append((kind, text)))
    msg = Float64MultiArray(data=[1.0, 2.0])
    writer.put('spectrum', '/wave_spectrum', msg, 10**18)
    writer.put('broken', '/broken', msg, 10**18 + 1)
    writer.put('spectrum', '/wave_spectrum', msg, 10**18 + 2)
    writer.close()
    status = writer.status('crane')
    values = dict(status.values)
    assert (values['written'], values['lost_to_errors']) == ('2', '1')
    said = "1 message(s) not written (latest: RuntimeError: rcl node's context is invalid)"
    assert status.level == 1 and said in status.message
    assert events == [('error', 'decision log: a message on /broken was not written '
                                "(RuntimeError: rcl node's context is invalid); the log goes on")]
    (path,) = (tmp_path / 'bag').glob('*.mcap')
    with open(path, 'rb') as f:
        times = [m.log_time for _, _, m in make_reader(f).iter_messages()]
    assert times == [10**18, 10**18 + 2]


def test_what_a_decision_logs_is_written_after_it_in_order(tmp_path):
    from fc_monitor.log import DecisionLog
    from fc_monitor.ros.log_writer import LogWriter
    from std_msgs.msg import Float64MultiArray
    writer = LogWriter(lambda: DecisionLog(tmp_path / 'bag', sync_period_s=0.5),
                       lambda key, topic: ('std_msgs/msg/Float64MultiArray', None), 100,
                       lambda kind, text: None)
    with writer.deferred():                 # a decision: its thread is not woken meanwhile
        for i in range(20):
            writer.put('out', '/out', Float64MultiArray(data=[float(i)]), 10**18 + i)
        assert not writer._wake.is_set()
    writer.put('out', '/out', Float64MultiArray(data=[20.0]), 10**18 + 20)
    writer.close()
    assert dict(writer.status('crane').values)['written'] == '21'
    with AnyReader([tmp_path / 'bag']) as bag:
        got = [(t, bag.deserialize(raw, c.msgtype).data[0]) for c, t, raw in bag.messages()]
    assert got == [(10**18 + i, float(i)) for i in range(21)]
