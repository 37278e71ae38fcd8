"""
The operator's view of the live node, seen by a real client (@foxglove/ws-protocol).

The node runs in its own process with ``view_port`` set; a ROS peer publishes the crane
and the sea and records what the node publishes; the Node.js client of test/view_client
connects to the view, subscribes to every channel and decodes each message as the
Foxglove app does. What the client gets must be what the node published on ROS.
"""

import math
import os
from pathlib import Path
import signal
import socket
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment import jonswap, summarize
from fc_monitor.assessment.spectrum import energetic_band
from fc_monitor.response import RESPONSE_NAMES
from fc_monitor.view.channels import CHANNELS
from fc_monitor.view.client import free_port, ViewClient
import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
CONSISTENT_FILE = REPO / 'config' / 'omae2011_consistent.yaml'
PAPER_FILE = REPO / 'config' / 'omae2011_barge.yaml'
SWELL = jonswap(1.0, 26.0, 3.3)
#: the Foxglove schemas of the view and the fields every client reads
ENTITIES = {'water', 'barge', 'boom', 'wire', 'load', 'label', 'hook_envelope',
            'load_envelope', 'waves'}

pytestmark = pytest.mark.timeout(180)


def view_values(peer):
    """Return the key-values of the latest ``fc_monitor: view`` status."""
    return peer.values('fc_monitor: view')


def test_a_real_client_gets_what_the_node_published_on_ros(graph):
    port = free_port()
    # (the crane stops publishing while the client connects: its joint states stay fresh)
    node, peer = graph(model_file=str(CONSISTENT_FILE), view_port=port, wave_heading_deg=0,
                       error_utilisation=1, off_delay_s=2, joint_state_max_age_s=600)

    def publish():
        peer.joint_state(0.0, 30.0)
        peer.spectrum(SWELL)

    # the alert with the advice on limits, which comes about half a second later
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR
                           and peer.responses, 30.0, publish=publish)
    assert peer.spin_until(lambda: 'brings it within limits' in peer.alerts[-1].message,
                           20.0, publish=lambda: peer.joint_state(0.0, 30.0))
    peer.spin_for(2.0)                          # nothing more is on its way
    alert, frequencies, response = peer.alerts[-1], peer.frequencies[-1], peer.responses[-1]
    assert peer.spin_until(lambda: view_values(peer).get('port') == str(port), 10.0)

    client = ViewClient(f'ws://127.0.0.1:{port}')
    try:
        assert client.wait_for(lambda: all(client.first(c.topic) for c in CHANNELS.values()),
                               20.0), client.events
        assert not client.of('error'), client.of('error')
        (advertised,) = client.of('advertise')
        assert {(c['topic'], c['schemaName'], c['encoding']) for c in advertised['channels']} \
            == {(c.topic, c.schema_name, c.encoding) for c in CHANNELS.values()}

        # the alert: the same sentence, level and name as ~/resonance_alert
        log = client.first('/alert')['data']
        assert log['message'] == alert.message
        assert log['level'] == 'ERROR' and log['name'] == alert.name
        status = client.first('/alert_status')['data']
        assert status['sentence'] == alert.message and status['level'] == 'ERROR'
        assert status['values'] == {kv.key: kv.value for kv in alert.values}
        assert status['advice'] and status['advice'].endswith('brings it within limits')
        assert f'; {status["advice"]}; allowable Hs' in alert.message
        assert status['governing_response'] == 'hook_x'

        # the modes: the very frequencies of ~/natural_frequencies (JSON holds a double's
        # shortest repr, which reads back to the same double)
        periods = client.first('/natural_periods')['data']
        assert periods['frequencies_rad_s'] == frequencies
        assert periods['periods_s'] == [2.0 * math.pi / w for w in frequencies]

        # the prediction: each row of ~/response, a limit of inf as null
        rows = np.array(response.data).reshape(len(RESPONSE_NAMES), 4)
        utilisation = client.first('/utilisation')['data']
        assert [r['name'] for r in utilisation['responses']] == list(RESPONSE_NAMES)
        for r, (std, mpm, limit, u) in zip(utilisation['responses'], rows):
            assert (r['std'], r['mpm']) == (std, mpm)
            assert (r['limit'], r['utilisation']) == ((limit, u) if math.isfinite(limit)
                                                      else (None, None))
        assert utilisation['governing'] == 'hook_x'
        assert (utilisation['warn_utilisation'], utilisation['error_utilisation']) == (0.7, 1.0)

        # the sea, as the monitor reads the spectrum (same code, another process: 1e-12)
        sea = client.first('/sea')['data']
        summary = summarize(SWELL)
        low, high = energetic_band(SWELL)
        assert sea['hs_m'] == pytest.approx(summary.hs_m, rel=1e-12)
        assert sea['tp_s'] == pytest.approx(summary.tp_s, rel=1e-12)
        assert (sea['band_low_s'], sea['band_high_s']) == pytest.approx(
            (2 * math.pi / high, 2 * math.pi / low), rel=1e-12)

        crane = client.first('/crane')['data']
        assert crane == {'slew_deg': 0.0, 'wire_length_m': 30.0, 'heading_deg': 0.0,
                         'heading_source': 'parameter wave_heading_deg'}

        # the scene decodes as foxglove.SceneUpdate; the hook's envelope has the predicted
        # hook swing as semi-axes (doubles in the protobuf: 1e-9 m)
        scene = client.first('/scene')['data']
        by_id = {e['id']: e for e in scene['entities']}
        assert set(by_id) == ENTITIES
        assert all(e['frame_id'] == 'barge' for e in scene['entities'])
        points = by_id['hook_envelope']['lines'][0]['points']
        xs, ys = [p['x'] for p in points], [p['y'] for p in points]
        hook_x, hook_y = (rows[RESPONSE_NAMES.index(n), 1] for n in ('hook_x', 'hook_y'))
        assert (max(xs) - min(xs)) / 2 == pytest.approx(hook_x, abs=1e-9)
        assert (max(ys) - min(ys)) / 2 == pytest.approx(hook_y, abs=1e-9)
        assert by_id['label']['texts'][0]['text'] == 'ERROR: slew 0 deg, wire 30.0 m'

        # the view's own status on /diagnostics: one client, nothing dropped or failed
        assert peer.spin_until(lambda: view_values(peer).get('clients') == '1', 10.0)
        values = view_values(peer)
        assert values['dropped'] == '0' and values['errors'] == '0', values
        assert peer.status('fc_monitor: view').level == DiagnosticStatus.OK
    finally:
        client.close()
    assert 'Traceback' not in node.output()


def _refused(url: str) -> bool:
    client = ViewClient(url)
    try:
        assert client.wait_for(lambda: client.of('close'), 15.0), client.events
        return any('ECONNREFUSED' in e['message'] for e in client.of('error'))
    finally:
        client.close()


def _served(url: str) -> bool:
    client = ViewClient(url)
    try:
        return client.wait_for(lambda: client.of('advertise'), 15.0)
    finally:
        client.close()


def test_the_view_listens_on_its_address_only(graph):
    # the default, 127.0.0.1: this machine's other addresses (127.0.0.2) are refused
    port = free_port()
    _, peer = graph(view_port=port)
    assert peer.spin_until(lambda: view_values(peer).get('port') == str(port), 10.0)
    assert _served(f'ws://127.0.0.1:{port}')
    assert _refused(f'ws://127.0.0.2:{port}')
    # configured for another address, it listens there and only there
    port = free_port('127.0.0.2')
    _, peer = graph(view_port=port, view_address='127.0.0.2')
    assert peer.spin_until(lambda: view_values(peer).get('url') == f'ws://127.0.0.2:{port}',
                           10.0)
    assert _served(f'ws://127.0.0.2:{port}')
    assert _refused(f'ws://127.0.0.1:{port}')


def test_a_stalled_and_a_killed_client_do_not_hold_up_the_node(graph):
    port = free_port()
    node, peer = graph(model_file=str(CONSISTENT_FILE), view_port=port, wave_heading_deg=0,
                       joint_state_max_age_s=600)
    assert peer.spin_until(lambda: peer.responses, 30.0, publish=lambda: (
        peer.joint_state(0.0, 30.0), peer.spectrum(SWELL)))
    assert peer.spin_until(lambda: view_values(peer).get('port') == str(port), 20.0)
    stalled = ViewClient(f'ws://127.0.0.1:{port}', stall=True)
    assert stalled.wait_for(lambda: stalled.of('stalled'), 15.0), stalled.events
    reader = None
    try:
        # 300 recomputes (1 deg each), five per spin of the peer, while the stalled client
        # reads nothing
        slews = iter(np.arange(1.0, 301.0))
        sent = []

        def publish_next():
            slew = next(slews, None)
            if slew is not None:
                peer.joint_state(float(slew % 170), 30.0)
                sent.append(slew)

        peer.spin_until(lambda: len(sent) == 300, 60.0, publish=lambda: [
            publish_next() for _ in range(5)])
        last = sent[-1] % 170
        # joint states are best effort: the last one again until the node has surely had it
        peer.spin_for(1.0, publish=lambda: peer.joint_state(last, 30.0))
        assert peer.spin_until(lambda: view_values(peer).get('offered', '0') != '0'
                               and peer.values('fc_monitor: inputs').get('decisions_pending')
                               == '0', 20.0)
        # the node decided every input and the view's thread kept up: its queue dropped
        # nothing (a blocked thread would have filled it within 256 messages)
        assert peer.values('fc_monitor: inputs')['decisions_dropped'] == '0'
        values = view_values(peer)
        assert values['dropped'] == '0' and values['errors'] == '0', values
        # a client that joins now gets the current state, whatever the stalled one does
        # (the view's thread may still be working through its queue on this busy machine: the
        # newest comes then)
        reader = ViewClient(f'ws://127.0.0.1:{port}')

        def newest(topic):
            found = reader.messages(topic)
            return found[-1]['data'] if found else None

        def current():
            crane, periods = newest('/crane'), newest('/natural_periods')
            return (crane is not None and periods is not None
                    and abs(crane['slew_deg'] - last) < 1e-9
                    and periods['frequencies_rad_s'] == peer.frequencies[-1])

        assert reader.wait_for(current, 15.0), reader.events[-3:]
        # the stalled client is killed (its connection reset): the node goes on, and the
        # reader gets the next recompute as ROS does
        stalled.kill()
        count = len(peer.frequencies)
        assert peer.spin_until(lambda: len(peer.frequencies) > count, 20.0,
                               publish=lambda: peer.joint_state(100.0, 30.0))
        assert reader.wait_for(lambda: any(m['data']['frequencies_rad_s'] == peer.frequencies[-1]
                                           for m in reader.messages('/natural_periods')), 15.0)
        assert peer.spin_until(lambda: view_values(peer).get('clients') == '1', 15.0)
    finally:
        stalled.close()
        if reader is not None:
            reader.close()
    assert node.process.poll() is None, node.output()


def test_a_port_it_cannot_listen_on_leaves_the_node_alerting_and_says_why(graph):
    with socket.socket() as taken:
        taken.bind(('127.0.0.1', 0))
        taken.listen()
        port = taken.getsockname()[1]
        node, peer = graph(view_port=port)
        # the view process says so once it has tried (its start: imports, the model)
        assert peer.spin_until(lambda: getattr(peer.status('fc_monitor: view'), 'level', None)
                               == DiagnosticStatus.ERROR, 30.0)
        status = peer.status('fc_monitor: view')
        assert status.level == DiagnosticStatus.ERROR
        assert status.message.startswith(f'Operator view not served: cannot listen on '
                                         f'ws://127.0.0.1:{port}: ')
        assert 'Address already in use' in status.message
        assert status.message.endswith('alerts go on.')
        count = len(peer.frequencies)
        assert peer.spin_until(lambda: len(peer.frequencies) > count, 20.0,
                               publish=lambda: peer.joint_state(45.0))
    assert 'the node runs without its view' in node.output()


def test_an_address_that_is_not_one_is_refused_in_one_sentence(graph):
    node, _ = graph(view_port=free_port(), view_address='bridge-screen', wait=False)
    assert node.process.wait(30) == 2
    out = node.output()
    assert "parameter view_address = 'bridge-screen' is refused: expected an IP address" in out
    assert 'Traceback' not in out


NODE_IMPORTS = """
import sys
import rclpy
from fc_monitor.ros.node import MonitorNode
rclpy.init()
node = MonitorNode(parameter_overrides=[rclpy.parameter.Parameter('log_enabled', value=False)]
                   + [rclpy.parameter.Parameter(k, value=v) for k, v in eval(sys.argv[1]).items()])
loaded = sorted(m for m in sys.modules if m == 'foxglove' or m.startswith('fc_monitor.view'))
node.destroy_node()
rclpy.shutdown()
print(' '.join(loaded) or '-')
"""


@pytest.mark.parametrize('parameters, loaded', [
    ({}, False), ({'view_port': 'PORT'}, True)], ids=['view_port 0', 'view_port set'])
def test_the_node_imports_the_view_only_when_its_port_is_set(parameters, loaded, tmp_path):
    if parameters.get('view_port') == 'PORT':
        parameters = {'view_port': free_port()}
    parameters = {'model_file': str(PAPER_FILE), **parameters}
    out = subprocess.run([sys.executable, '-c', NODE_IMPORTS, repr(parameters)],
                         capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    modules = out.stdout.split()
    if loaded:
        # the node's side only: the SDK and the frames are the view process's
        assert 'fc_monitor.view.server' in modules, modules
        assert not {'foxglove', 'fc_monitor.view.sdk', 'fc_monitor.view.scene'} & set(modules)
    else:
        assert modules == ['-'], modules


# -- the view process: beside the node, never in its way, never left behind ---------------

def _view_process(peer, port):
    """Return the pid of the node's view process once it listens on ``port``."""
    assert peer.spin_until(lambda: view_values(peer).get('port') == str(port), 30.0), \
        view_values(peer)
    pid = int(view_values(peer)['pid'])
    assert 'fc_monitor.view.process' in _cmdline(pid)
    return pid


def _cmdline(pid):
    try:
        return Path(f'/proc/{pid}/cmdline').read_bytes().replace(b'\0', b' ').decode()
    except OSError:
        return ''                               # it has ended


def _alive(pid):
    """Return whether ``pid`` is a view process that has not ended (nor is a zombie)."""
    try:
        stat = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return False
    return stat.rsplit(')', 1)[1].split()[0] != 'Z' and 'fc_monitor.view' in _cmdline(pid)


def _gone_within(pid, timeout_s):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if not _alive(pid):
            return True
        time.sleep(0.1)
    return not _alive(pid)


def _end(pid):
    """End a view process a test left (the test failed): continued, then killed."""
    for sig in (signal.SIGCONT, signal.SIGKILL):
        if _alive(pid):
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass


@pytest.mark.parametrize('how', ['SIGINT', 'SIGKILL'])
def test_the_view_process_ends_with_the_node(graph, how):
    port = free_port()
    node, peer = graph(view_port=port)
    pid = _view_process(peer, port)
    try:
        # no ROS in the view process: none of rcl's or the DDS's libraries are loaded
        maps = Path(f'/proc/{pid}/maps').read_text()
        assert not any(lib in maps for lib in ('librcl', 'librmw', 'rclpy', 'fastrtps',
                                               'cyclonedds')), pid
        if how == 'SIGINT':
            assert node.stop(signal.SIGINT) == 0, node.output()
        else:
            node.kill()                 # its end of the socket closes with it
        # within a minute: the view runs at SCHED_IDLE, and on cores kept busy (the
        # suite's other worker, its nodes) it waits that long for a slice to end in
        assert _gone_within(pid, 60.0), _cmdline(pid)
    finally:
        _end(pid)


def test_a_view_process_killed_or_stopped_does_not_hold_up_the_node(graph):
    port = free_port()
    node, peer = graph(view_port=port, joint_state_max_age_s=600)
    pid = _view_process(peer, port)
    slews = iter(np.arange(1.0, 1000.0))

    def recomputes_go_on():
        count = len(peer.frequencies)
        return peer.spin_until(lambda: len(peer.frequencies) >= count + 10, 20.0,
                               publish=lambda: peer.joint_state(float(next(slews) % 170)))
    try:
        # stopped (as if it hung): the node decides on, and says the view does not answer
        os.kill(pid, signal.SIGSTOP)
        assert recomputes_go_on()
        assert peer.spin_until(lambda: 'has not answered' in peer.status(
            'fc_monitor: view').message, 20.0, publish=lambda: peer.joint_state(
                float(next(slews) % 170)))
        assert peer.status('fc_monitor: view').level == DiagnosticStatus.ERROR
        assert recomputes_go_on()
        # continued: served again
        os.kill(pid, signal.SIGCONT)
        assert peer.spin_until(lambda: peer.status('fc_monitor: view').message.startswith(
            'Operator view on'), 20.0)
        # killed: the node goes on and says the view ended
        os.kill(pid, signal.SIGKILL)
        assert peer.spin_until(lambda: 'ended (exit code -9)' in peer.status(
            'fc_monitor: view').message, 20.0)
        assert peer.status('fc_monitor: view').level == DiagnosticStatus.ERROR
        assert recomputes_go_on()
    finally:
        _end(pid)
    assert node.process.poll() is None, node.output()
    assert 'ended (exit code -9); the node runs without its view' in node.output()
