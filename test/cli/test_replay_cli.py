"""``fc-monitor replay``, ``simulate`` and ``play`` as a person runs them."""

import json
from pathlib import Path
import signal
import subprocess
import sys
import time

from fc_monitor.replay.golden import alert_differences
from fc_monitor.ros.harness import loopback_env, next_graph
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest

REPO = Path(__file__).resolve().parents[2]
BAGS = REPO / 'bags'
REAL_BAGS = REPO.parent / 'shared' / 'reference' / 'real_bags'
DROPOUT = BAGS / 'sensor_dropout.mcap'
#: the wave spectra of DROPOUT
SPECTRA = 15


@pytest.mark.slow
def test_replay_json_has_the_documented_keys_and_the_golden_timeline(fc_monitor, tmp_path):
    out = fc_monitor('replay', DROPOUT, '--out', tmp_path / 'd.mcap', '--json')
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    for key in ('messages_read', 'topics_used', 'topics_skipped', 'decisions', 'alerts'):
        assert key in doc, key
    assert doc['messages_read'] == {'/crane/joint_states': 1251, '/wave_direction': 15,
                                    '/wave_spectrum': 15}
    assert sorted(doc['topics_used']) == ['/crane/joint_states', '/wave_direction',
                                          '/wave_spectrum']
    assert doc['topics_skipped'] == [] and doc['decisions'] > 0
    golden = json.loads((BAGS / 'sensor_dropout.expected.json').read_text(encoding='utf-8'))
    assert alert_differences(doc['alerts'], golden['alerts']) == []
    assert all(set(a) == {'t_s', 'level', 'message'} for a in doc['alerts'])
    assert (tmp_path / 'd.mcap').is_file()


@pytest.mark.slow
def test_replay_prints_the_alert_timeline_and_refuses_to_overwrite(fc_monitor, tmp_path):
    out = fc_monitor('replay', DROPOUT, '--out', tmp_path / 'd.mcap')
    assert out.returncode == 0, out.stderr
    assert 'alert timeline' in out.stdout
    assert '52.0  STALE  Assessment stale: crane joint states' in out.stdout
    again = fc_monitor('replay', DROPOUT, '--out', tmp_path / 'd.mcap')
    assert again.returncode == 2 and 'exists already' in again.stderr
    assert len(again.stderr.strip().splitlines()) == 1
    assert fc_monitor('replay', DROPOUT, '--out', tmp_path / 'd.mcap', '--force').returncode == 0


def test_a_bag_without_the_inputs_ends_0_and_says_so(fc_monitor):
    assert REAL_BAGS.is_dir(), f'the real rosbag2 bags are missing ({REAL_BAGS})'
    out = fc_monitor('replay', REAL_BAGS / 'rosbag2__topics_and_services.mcap')
    assert out.returncode == 0, out.stderr
    assert "none of the monitor's inputs" in out.stdout
    assert 'service events are not an input of the monitor' in out.stdout


@pytest.mark.slow
def test_a_path_that_is_not_a_bag_ends_2_with_one_sentence(fc_monitor, tmp_path):
    (tmp_path / 'x.txt').write_text('hello', encoding='utf-8')
    for path in (tmp_path / 'x.txt', tmp_path / 'missing.mcap', tmp_path):
        out = fc_monitor('replay', path)
        assert out.returncode == 2, path
        lines = out.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith('fc-monitor replay: error: '), lines
        assert 'Traceback' not in out.stderr


@pytest.mark.slow
def test_jobs_replays_each_bag_to_its_own_output(fc_monitor, tmp_path):
    out = fc_monitor('replay', DROPOUT, REAL_BAGS / 'talker', '--jobs', '2',
                     '--out', tmp_path / 'fleet', '--json')
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    golden = json.loads((BAGS / 'sensor_dropout.expected.json').read_text(encoding='utf-8'))
    assert len(doc['replays']) == 2 and doc['replays'][1]['alerts'] == []
    assert alert_differences(doc['replays'][0]['alerts'], golden['alerts']) == []
    assert (tmp_path / 'fleet' / 'sensor_dropout.mcap').is_file()
    assert not (tmp_path / 'fleet' / 'talker.mcap').exists()   # nothing decided there


def test_simulate_writes_a_bag_and_refuses_a_bad_scenario(fc_monitor, tmp_path):
    out = fc_monitor('simulate', BAGS / 'sensor_dropout.yaml', '--out', tmp_path / 's.mcap',
                     '--json')
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc['messages'] == {'/crane/joint_states': 1251, '/wave_direction': 15,
                               '/wave_spectrum': 15}
    # the sea's heading as std_msgs/Float64 with each spectrum, as an independent reader
    # decodes it
    with open(tmp_path / 's.mcap', 'rb') as f:
        decoded = [(c.topic, s.name, m.log_time, d) for s, c, m, d in make_reader(
            f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                topics=['/wave_direction', '/wave_spectrum'])]
    directions = [(t, d.data) for topic, _, t, d in decoded if topic == '/wave_direction']
    assert {name for topic, name, _, _ in decoded if topic == '/wave_direction'} == {
        'std_msgs/msg/Float64'}
    assert [d for _, d in directions] == [0.0] * 15                    # head seas
    assert [t for t, _ in directions] == [t for topic, _, t, _ in decoded
                                          if topic == '/wave_spectrum']
    bad = tmp_path / 'bad.yaml'
    bad.write_text('name: x\nduration_s: 10\n', encoding='utf-8')
    out = fc_monitor('simulate', bad, '--out', tmp_path / 'b.mcap')
    assert out.returncode == 2
    assert out.stderr.strip().endswith("missing key 'slew_deg' (required: name, duration_s, "
                                       'slew_deg, wire_length_m, seas)')


@pytest.mark.dds
@pytest.mark.timeout(90)
def test_play_loops_until_interrupted(processes):
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64MultiArray

    domain, _ = next_graph()
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    try:
        node = rclpy.create_node('play_listener', context=context)
        received = []
        node.create_subscription(Float64MultiArray, '/wave_spectrum', received.append,
                                 QoSProfile(depth=100,
                                            reliability=ReliabilityPolicy.BEST_EFFORT))
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        proc = processes.popen(
            [sys.executable, '-m', 'fc_monitor.cli.main', 'play', DROPOUT, '--rate', '100',
             '--loop', '--topics', 'wave_spectrum', '--wait-for-subscribers', '20', '--json'],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env=loopback_env(domain))
        # more spectra than the bag holds twice: two passes are complete
        end = time.monotonic() + 60
        while len(received) <= 2 * SPECTRA and time.monotonic() < end:
            assert proc.poll() is None, processes.communicate(proc)
            executor.spin_once(timeout_sec=0.1)
        assert len(received) > 2 * SPECTRA, f'{len(received)} spectra within 60 s'
    finally:
        rclpy.try_shutdown(context=context)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = processes.communicate(proc, 30)
    assert proc.returncode == 130, stderr          # an interruption, as for every command
    assert stderr.strip() == 'fc-monitor play: interrupted (SIGINT): it was writing no output'
    doc = json.loads(stdout)
    assert doc['passes'] >= 2 and list(doc['published']) == ['/wave_spectrum']
    assert doc['published']['/wave_spectrum'] >= 2 * SPECTRA


def test_simulate_with_truth_writes_imus_and_refuses_a_crane_that_cannot_stand(
        fc_monitor, tmp_path):
    """truth: the IMUs' counts in the JSON; a true crane that is unstable: exit 2, one sentence."""
    lift = ('name: true crane\nduration_s: 60\nslew_deg: [[0, 180]]\n'
            'wire_length_m: [[0, 12.837]]\njoint_state_rate_hz: 1\nspectrum_period_s: 30\n'
            'seas: [{start_s: 0, hs_m: 1.0, tp_s: 8.0, heading_deg: 135}]\n'
            'imu: {rate_hz: 4, load: true}\n')
    good = tmp_path / 'truth.yaml'
    good.write_text(lift + 'truth: {roll_damping_ratio: 0.025}\n', encoding='utf-8')
    out = fc_monitor('simulate', good, '--out', tmp_path / 't.mcap', '--json',
                     '--config', REPO / 'config' / 'omae2011_consistent.yaml')
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc['messages']['/barge/imu'] == doc['messages']['/load/imu'] == 240
    heavy = tmp_path / 'heavy.yaml'
    heavy.write_text(lift + 'truth: {load_mass_kg: 60000}\n', encoding='utf-8')
    out = fc_monitor('simulate', heavy, '--out', tmp_path / 'h.mcap')
    assert out.returncode == 2, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and 'statically unstable' in out.stderr
    assert not (tmp_path / 'h.mcap').exists()
