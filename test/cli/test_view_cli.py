"""``fc-monitor view LOG``: a decision log on the operator's view, seen by a real client."""

import os
from pathlib import Path
import signal
import socket
import subprocess
import sys

from fc_monitor.replay.log_series import monitor_messages
from fc_monitor.view.client import ViewClient
import pytest

REPO = Path(__file__).resolve().parents[2]
BAG = REPO / 'bags' / 'roll_sea_slew.mcap'

pytestmark = pytest.mark.timeout(240)


@pytest.fixture(scope='module')
def decisions(tmp_path_factory):
    """Return a replay's decision log of a shipped bag (the default, consistent model)."""
    out = tmp_path_factory.mktemp('view') / 'decisions.mcap'
    done = subprocess.run([sys.executable, '-m', 'fc_monitor.cli.main', 'replay', str(BAG),
                           '--out', str(out), '--no-advice'], capture_output=True, text=True,
                          timeout=180, cwd=REPO)
    assert done.returncode == 0, done.stderr
    return out


def start_view(*args):
    """Start ``fc-monitor view ARGS``; return the process and the address it serves on."""
    process = subprocess.Popen([sys.executable, '-m', 'fc_monitor.cli.main', 'view', *args],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               cwd=REPO, env={**os.environ, 'PYTHONUNBUFFERED': '1'})
    first = process.stdout.readline()
    assert first.startswith('serving '), first + process.stderr.read()
    return process, first.split(' on ')[1].split(',')[0]


def test_a_log_is_served_as_the_operator_saw_it(decisions):
    log = monitor_messages(str(decisions))
    alerts = [str(m.message) for k, _, m in log.messages if k == 'resonance_alert']
    frequencies = [[float(w) for w in m.data] for k, _, m in log.messages
                   if k == 'natural_frequencies']
    responses = [m for k, _, m in log.messages if k == 'response']
    assert alerts and frequencies and responses
    process, url = start_view(str(decisions), '--port', '0', '--play', '--speed', '100')
    client = ViewClient(url)

    def received(topic):
        return [m['data'] for m in client.messages(topic)]

    try:
        # the last recompute comes to the client at the end of the log
        assert client.wait_for(lambda: received('/natural_periods') and received(
            '/natural_periods')[-1]['frequencies_rad_s'] == frequencies[-1], 60.0), \
            client.events[-3:]
        assert client.wait_for(lambda: len(client.messages('/alert')) == len(alerts), 10.0)
        (info,) = client.of('serverInfo')
        assert {'playbackControl', 'time'} <= set(info['capabilities'])
        # every alert in order, with the log time of the input that made it
        assert [m['data']['message'] for m in client.messages('/alert')] == alerts
        times = [t for k, t, _ in log.messages if k == 'resonance_alert']
        assert [int(m['logTime']) for m in client.messages('/alert')] == times
        # the recomputes at 10 Hz of log time at most, each one of the log's, in order
        got = [m['frequencies_rad_s'] for m in received('/natural_periods')]
        assert got[0] == frequencies[0]
        at = iter(frequencies)
        assert all(any(w == f for f in at) for w in got)
        assert 0 < len(received('/utilisation')) <= len(responses)
        assert client.messages('/scene') and client.messages('/crane')
        assert not client.of('error'), client.of('error')
    finally:
        client.close()
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=30)
    assert process.returncode == 0, err
    assert out.startswith('stopped: ') and 'Traceback' not in err


def test_bad_input_is_one_sentence(fc_monitor, refused, decisions, tmp_path):
    refused(fc_monitor('view', tmp_path / 'none.mcap'), 'decision log', 'does not exist')
    refused(fc_monitor('view', decisions, '--address', 'screen'),
            "--address = 'screen' is refused: expected an IP address")
    refused(fc_monitor('view', decisions, '--port', '70000'), 'is not a TCP port')
    refused(fc_monitor('view', decisions, '--speed', '0'), 'is not a playback speed')
    with socket.socket() as taken:
        taken.bind(('127.0.0.1', 0))
        taken.listen()
        port = taken.getsockname()[1]
        refused(fc_monitor('view', decisions, '--port', port),
                f'cannot listen on ws://127.0.0.1:{port}', 'Address already in use')
