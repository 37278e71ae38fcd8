"""``replay``, ``play``, ``report`` and ``recover`` on compressed bags, as a person runs them."""

import json
import os
import subprocess
import sys
import time

from mcap.reader import make_reader
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader
from sensor_msgs.msg import JointState
import zstandard

from .bag_forms import serialized, write_bag, write_sqlite_bag
from .conftest import ros_graph
from .test_compressed import _rewrite, SCENARIO


@pytest.fixture(scope='module')
def bags(tmp_path_factory):
    """Return form -> bag folder of the 40 s scenario (serialized once)."""
    root = tmp_path_factory.mktemp('cli_forms')
    messages = serialized(SCENARIO)
    return {form: write_bag(root / form, SCENARIO, form, messages=messages)
            for form in ('none', 'file', 'message')}


@pytest.mark.slow
def test_replay_reads_a_lone_mcap_zstd_and_a_message_compressed_folder(fc_monitor, bags,
                                                                       tmp_path):
    # (the reading is what is tested: the advice, seconds a decision where no single change
    # helps, is left out)
    plain = json.loads(fc_monitor('replay', bags['none'], '--json', '--no-advice').stdout)
    lone = fc_monitor('replay', bags['file'] / 'file.mcap.zstd', '--out', tmp_path / 'f.mcap',
                      '--json', '--no-advice')
    assert lone.returncode == 0, lone.stderr
    doc = json.loads(lone.stdout)
    assert doc['compression'] == {'files': ['file.mcap.zstd'], 'messages': 0}
    assert doc['alerts'] == plain['alerts'] and doc['decisions'] == plain['decisions'] > 0
    folder = fc_monitor('replay', bags['message'], '--no-advice')
    assert folder.returncode == 0, folder.stderr
    assert 'zstd frames (rosbag2 compression mode message)' in folder.stdout
    assert 'alert timeline' in folder.stdout


@pytest.mark.slow
def test_a_db3_bag_is_refused_in_one_sentence(fc_monitor, refused, tmp_path):
    folder = write_sqlite_bag(tmp_path / 'lift', SCENARIO)
    (db3,) = folder.glob('*.db3')
    for path in (folder, db3):
        refused(fc_monitor('replay', path), 'SQLite', 'ros2 bag convert', 'storage_id: mcap')
    refused(fc_monitor('recover', db3), 'SQLite', 'ros2 bag convert')


def test_recover_makes_plain_mcap_of_a_cut_zstd_file(fc_monitor, bags, tmp_path):
    chunks = tmp_path / 'chunks.mcap'
    _rewrite(bags['none'] / 'none.mcap', chunks, lambda i, data: data, chunk_size=16384)
    plain = chunks.read_bytes()
    cut = tmp_path / 'lift_0.mcap.zstd'
    cut.write_bytes(zstandard.ZstdCompressor().compress(plain[:len(plain) // 2]))
    out = fc_monitor('recover', cut, '--json')
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc['output'] == str(tmp_path / 'lift_0.recovered.mcap')
    assert doc['complete'] is False and 0 < doc['message_count'] < 810
    assert doc['decompressed'] == {'file': 'zstd', 'messages': 0}
    with Reader(tmp_path / 'lift_0.recovered.mcap') as reader:       # an independent reader
        assert sum(1 for _ in reader.messages()) == doc['message_count']
    # message mode: the recovered file holds the CDR, not the zstd frames
    out = fc_monitor('recover', bags['message'] / 'message.mcap', '--out', tmp_path / 'm.mcap',
                     '--json')
    doc = json.loads(out.stdout)
    assert doc['complete'] is True and doc['decompressed']['messages'] == 810
    with open(tmp_path / 'm.mcap', 'rb') as f:
        datas = [m.data for _, _, m in make_reader(f).iter_messages()]
    assert len(datas) == 810 and all(d[:2] == b'\x00\x01' for d in datas)


@pytest.mark.slow
def test_report_draws_compressed_decision_logs(fc_monitor, bags, tmp_path):
    log = tmp_path / 'decisions.mcap'
    assert fc_monitor('replay', bags['none'], '--out', log, '--no-advice').returncode == 0
    whole = tmp_path / 'decisions.mcap.zstd'                 # rosbag2 file mode
    whole.write_bytes(zstandard.ZstdCompressor().compress(log.read_bytes()))
    framed = tmp_path / 'framed.mcap'                        # rosbag2 message mode
    _rewrite(log, framed, lambda i, data: zstandard.ZstdCompressor().compress(data))
    lines = []
    for source in (log, whole, framed):
        png = tmp_path / (source.name.replace('.', '_') + '.png')
        out = fc_monitor('report', source, '--out', png)
        assert out.returncode == 0, out.stderr
        assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
        lines.append(out.stdout.split(': ', 1)[1].split(' of ')[0] + out.stdout.split(',', 1)[1])
    assert lines[0] == lines[1] == lines[2] and 'alert changes' in lines[0]


@pytest.mark.dds
@pytest.mark.timeout(90)
def test_play_republishes_the_decompressed_cdr(bags, tmp_path, processes):
    domain, namespace = ros_graph.next_graph()
    topic = namespace + '/crane/joint_states'
    bag = tmp_path / 'framed'
    joint_states = [(t, tp, ty, d) for t, tp, ty, d in serialized(SCENARIO)
                    if tp == '/crane/joint_states'][:100]
    write_bag(bag, SCENARIO, 'message', messages=[(t, topic, ty, d)
                                                  for t, _, ty, d in joint_states])
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    received = []
    try:
        node = rclpy.create_node('play_listener', context=context)
        node.create_subscription(JointState, topic, received.append, 200)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        env = {**os.environ, 'ROS_DOMAIN_ID': str(domain),
               'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
        proc = processes.popen([sys.executable, '-m', 'fc_monitor.cli.main', 'play', bag,
                                '--rate', '5', '--wait-for-subscribers', '20', '--json'],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=env)
        # every message arrives (reliable, as recorded): spin until the 100th has
        end = time.monotonic() + 60
        while time.monotonic() < end and len(received) < len(joint_states):
            assert proc.poll() in (None, 0), processes.communicate(proc)
            executor.spin_once(timeout_sec=0.1)
        stdout, stderr = processes.communicate(proc, 30)
        assert proc.returncode == 0, stderr
        assert json.loads(stdout)['published'] == {topic: 100}
        recorded = [deserialize_message(d, JointState) for _, _, _, d in joint_states]
        # offered as recorded (rclpy's default: reliable), so every message arrives, in order
        assert [(list(m.name), list(m.position)) for m in received] == \
            [(list(m.name), list(m.position)) for m in recorded]
    finally:
        rclpy.try_shutdown(context=context)


def test_recover_copies_a_damaged_frame_and_goes_on(fc_monitor, bags, tmp_path):
    damaged = tmp_path / 'damaged.mcap'
    _rewrite(bags['message'] / 'message.mcap', damaged,
             lambda i, data: data[:12] if i == 30 else data)
    out = fc_monitor('recover', damaged, '--json')
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc['message_count'] == 810 and doc['decompressed']['messages'] == 809
