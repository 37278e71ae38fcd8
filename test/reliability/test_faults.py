"""
Faults injected into the live node, which runs in its own process on its own domain.

(a) ``kill -9`` at random moments while it logs: every recovered log is readable and
holds every joint state the peer published more than a second before the kill;
(b) a log file that cannot grow (``RLIMIT_FSIZE`` on the node process: real 'File
too large' write errors, no privileges needed): ``fc_monitor: model`` turns ERROR
with the reason and alerts go on; (c) the spectrum source stops and restarts: STALE,
then recovery without a restart; (d) the slew jumps 180 deg between two messages:
one recompute, the frequencies of the new configuration.

The fast version kills the node 5 times; ``FC_MONITOR_LONG_FAULTS=1`` kills it 20
times (``FC_MONITOR_LONG_FAULTS=1 .venv/bin/python -m pytest test/reliability/test_faults.py``).
"""

import math
import os
import random
import signal
import time

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment import jonswap, WaveSpectrum
from fc_monitor.log import recover
from fc_monitor.model import Configuration, load_model, solve
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import numpy as np
import pytest
from sensor_msgs.msg import JointState

KILLS = 20 if os.environ.get('FC_MONITOR_LONG_FAULTS') else 5
SWELL = jonswap(2.0, 2 * math.pi / 0.3418, 3.3)          # on the slow pendulum: ERROR
CALM = jonswap(0.1, 6.0, 3.3)                             # below min_hs_m: OK


def _decoded(path):
    with open(path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [(c.topic, m.log_time, msg) for _, c, m, msg in reader.iter_decoded_messages()]


def _level(value):
    return value[0] if isinstance(value, bytes) else int(value)


@pytest.mark.timeout(60 + 30 * KILLS)
def test_kill_9_at_random_moments_loses_nothing_older_than_a_second(node_graph, tmp_path):
    rng = random.Random(8)
    figures = []
    for k in range(KILLS):
        folder = tmp_path / f'kill{k}'
        node, peer = node_graph(folder=folder)
        sent = []                                   # (wall time published, slew rad)
        counter = iter(range(10**6))

        def publish():
            i = next(counter)
            # each one distinct, all within the slew deadband: the node logs them at the
            # rate they come instead of recomputing (and advising) on each
            slew = math.pi + 1e-6 * i
            peer.joints.publish(JointState(name=['slew', 'hoist'], position=[slew, 12.837],
                                           velocity=[0.0, 0.0], effort=[0.0, 0.0]))
            sent.append((time.time(), slew))
            if i % 5 == 0:
                peer.spectrum(SWELL)
        # logging for real: the node has taken a joint state and a spectrum
        assert peer.spin_until(lambda: peer.frequencies and peer.alerts[-1].level ==
                               DiagnosticStatus.ERROR, publish=publish), node.output()
        del sent[:]                 # what went before the subscription matched may be lost
        peer.spin_for(rng.uniform(1.2, 4.0), publish=publish)
        killed_at = time.time()
        node.process.send_signal(signal.SIGKILL)
        node.process.wait(10)
        files = sorted((folder / 'ros_home' / 'fc_monitor').glob('*/*.mcap'))
        assert files, f'kill {k}: no log file'
        result = recover(files[-1], folder / 'recovered.mcap')
        logged = {round(msg.position[0], 12) for topic, _, msg in _decoded(result.output)
                  if topic.endswith('crane/joint_states')}
        old = [slew for t, slew in sent if t < killed_at - 1.0]
        missing = [slew for slew in old if round(slew, 12) not in logged]
        assert not missing, (f'kill {k}: {len(missing)} of {len(old)} joint states older '
                             f'than 1 s before the kill are not in the recovered log')
        figures.append((len(old), len(logged), result.message_count))
    print(f'{KILLS} kills: joint states older than 1 s / logged / all messages recovered: '
          f'{figures}')


@pytest.mark.timeout(90)
def test_a_log_file_that_cannot_grow_is_a_model_error_and_alerts_go_on(node_graph):
    # 96 KiB: the node's output and ROS's own log fit; three 2048-bin spectra do not
    # (Fast DDS cannot size its shared-memory segments under the limit either and talks
    # over UDP on loopback instead)
    node, peer = node_graph(file_size_limit=96 * 1024)
    rng = np.random.default_rng(8)

    def publish_calm():
        # noisy densities: zstd cannot shrink them, so the log grows by about 16 KiB each
        peer.joint_state(180.0)
        peer.spectrum(WaveSpectrum(CALM.omega_rad_s,
                                   CALM.s_m2s_rad * rng.uniform(0.5, 1.0, CALM.omega_rad_s.size)))

    def log_failed():
        s = peer.status('fc_monitor: model')
        return s is not None and s.level == DiagnosticStatus.ERROR
    assert peer.spin_until(log_failed, 40.0, publish=publish_calm), node.output()
    message = peer.status('fc_monitor: model').message
    assert 'File too large' in message and 'decision log' in message, message
    assert peer.alerts[-1].level == DiagnosticStatus.OK
    # the sea changes after the log failed: the operator is still told
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR,
                           publish=lambda: (peer.joint_state(180.0), peer.spectrum(SWELL)))
    assert node.process.poll() is None
    assert 'File too large' in peer.status('fc_monitor: model').message


@pytest.mark.timeout(90)
def test_a_spectrum_source_that_stops_makes_it_stale_and_restarting_it_recovers(node_graph):
    node, peer = node_graph(spectrum_max_age_s=1.0)

    def publish_both():
        peer.joint_state(180.0)
        peer.spectrum(SWELL)
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR,
                           publish=publish_both)
    stopped = time.monotonic()
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.STALE,
                           publish=lambda: peer.joint_state(180.0))
    assert time.monotonic() - stopped >= 1.0
    assert 'spectrum' in peer.alerts[-1].message, peer.alerts[-1].message
    pid = node.process.pid
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR,
                           publish=publish_both)
    assert node.process.poll() is None and node.process.pid == pid


@pytest.mark.timeout(90)
def test_a_slew_jump_of_180_deg_is_one_recompute_of_the_new_configuration(node_graph):
    node, peer = node_graph()
    assert peer.spin_until(lambda: peer.frequencies, publish=lambda: peer.joint_state(0.0))
    peer.spin_for(1.5, publish=lambda: peer.joint_state(0.0))    # the same slew again
    before = len(peer.frequencies)

    def model_values():
        s = peer.status('fc_monitor: model')
        return {} if s is None else {v.key: v.value for v in s.values}
    assert peer.spin_until(lambda: model_values().get('slew_deg') == '0')
    recomputes = int(model_values()['recomputes'])
    peer.spin_for(2.0, publish=lambda: peer.joint_state(180.0))   # jump, then held there
    assert peer.spin_until(lambda: model_values().get('slew_deg') == '180')
    assert len(peer.frequencies) == before + 1, peer.frequencies[before:]
    assert int(model_values()['recomputes']) == recomputes + 1
    expected = [m.omega_rad_s for m in solve(load_model(), Configuration(
        slew_deg=180.0, wire_length_m=12.837)).modes]
    np.testing.assert_allclose(peer.frequencies[-1], expected, rtol=1e-12)
    shape = np.asarray(peer.shapes[-1].data).reshape(len(expected), 12)
    assert np.isfinite(shape).all()
    assert 'slew 180.0 deg' in peer.status('fc_monitor: model').message
    assert node.process.poll() is None
