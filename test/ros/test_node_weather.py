"""
The node's weather window (issue 23) through a real node on loopback.

``~/weather_window`` is ``fc-monitor window --json`` for the same forecast and plan; a bad
forecast is refused with its reason and the last good window stays; a forecast whose
times are past is STALE; the alert ends with the window's sentence.
"""

import json
import math
import time

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment import jonswap
from fc_monitor.assessment.forecast import utc_text
from fc_monitor.cli.forecast import parse_utc, read_forecast_csv
from fc_monitor.monitor.inputs import FORECAST_COLUMNS
from fc_monitor.monitor.weather import clock_text
from fc_monitor.ros.outputs import LATCHED
import pytest
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from .test_node_advice import CONSISTENT_FILE

PLAN = 'config/lift_plan_window_example.yaml'
HEADING_DEG = 240.0
CALM = jonswap(0.3, 8.0, 3.3)
#: the floats of ~/weather_window are repr() of the worker's; the command computes them in
#: another process, with BLAS's own threads: the last bits may differ
REL = 1e-9

pytestmark = [pytest.mark.dds, pytest.mark.timeout(300)]


def _example_rows(shift_s):
    """Return the example forecast's rows, its times moved by ``shift_s``."""
    f = read_forecast_csv('config/forecast_example.csv')
    return [(s.time_s + shift_s, p.hs_m, p.tp_s, p.gamma, p.from_deg, p.spreading_s)
            for s in f.states for p in s.partitions]


def _csv(rows, path):
    def cell(x):
        return '' if math.isnan(x) else repr(x)
    lines = ['time_utc,hs_m,tp_s,gamma,from_deg,spreading_s'] + [
        ','.join([utc_text(t)] + [cell(x) for x in row]) for t, *row in rows]
    path.write_text('\n'.join(lines) + '\n', encoding='utf-8')
    return path


def _message(rows):
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label='row', size=len(rows), stride=6 * len(rows)),
                      MultiArrayDimension(label=FORECAST_COLUMNS, size=6, stride=6)]
    msg.data = [float(x) for row in rows for x in row]
    return msg


def _start(graph, **parameters):
    node, peer = graph(model_file=str(CONSISTENT_FILE), plan_file=PLAN,
                       wave_heading_deg=0.0, **parameters)
    windows = []
    peer.node.create_subscription(DiagnosticStatus, 'fc_monitor/weather_window',
                                  windows.append, LATCHED)
    forecasts = peer.node.create_publisher(Float64MultiArray, 'wave_forecast', LATCHED)
    assert peer.spin_until(lambda: forecasts.get_subscription_count() > 0, 20.0)

    def sea():
        peer.joint_state(180.0, 20.0)
        peer.spectrum(CALM)
    assert peer.spin_until(lambda: peer.alerts[-1].level != DiagnosticStatus.STALE, 30.0,
                           publish=sea), node.output()
    return node, peer, windows, forecasts


def _values(msg):
    return {kv.key: kv.value for kv in msg.values}


def _decided(windows):
    return bool(windows) and _values(windows[-1])['state'] in (
        'in_window', 'next_window', 'no_window')


def test_the_weather_window_is_the_window_command_s_and_a_bad_forecast_is_refused(
        graph, fc_monitor, tmp_path):
    now = time.time()
    first = math.floor(now / 3600.0) * 3600.0 - 3600.0       # the forecast of an hour ago
    rows = _example_rows(first - _example_rows(0.0)[0][0])
    node, peer, windows, forecasts = _start(graph, barge_heading_deg=HEADING_DEG)
    forecasts.publish(_message(rows))
    assert peer.spin_until(lambda: _decided(windows), 180.0), node.output()
    got = _values(windows[-1])
    said_at = time.time()
    # worked out in the node's worker process (not on its decisions), said in /diagnostics
    assert peer.spin_until(lambda: int(peer.values('fc_monitor: weather window').get(
        'worker_computed', '0')) >= 1, 10.0), peer.values('fc_monitor: weather window')
    worker = peer.values('fc_monitor: weather window')['worker_pid']
    assert worker and int(worker) != node.pid

    out = fc_monitor('window', _csv(rows, tmp_path / 'forecast.csv'), '--plan', PLAN,
                     '--config', CONSISTENT_FILE, '--heading', str(HEADING_DEG), '--json')
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert got['plan'] == doc['plan'] and float(got['alpha']) == doc['alpha']
    assert float(got['t_r_s']) == doc['t_r_s'] and float(got['heading_deg']) == HEADING_DEG
    assert got['forecast_utc'] == utc_text(first) and got['forecast_times'] == '73'
    assert int(got['windows']) == len(doc['windows'])
    # the current window: the command's first window that has not ended
    ahead = [w for w in doc['windows'] if w['end_utc'] > utc_text(said_at - 5.0)]
    assert ahead, 'the example forecast has windows ahead'
    w = ahead[0]
    assert got['window_start_utc'] == w['start_utc'] and got['window_end_utc'] == w['end_utc']
    assert float(got['window_hours']) == pytest.approx(w['hours'], rel=REL)
    assert int(got['window_starts']) == w['starts']
    # what governs: the first no-go start after the window's go starts
    starts = doc['starts']
    i = next(k for k, s in enumerate(starts) if s['time_utc'] == w['start_utc'])
    closing = next(s for s in starts[i:] if not s['go'])
    assert got['governing_start_utc'] == closing['time_utc'] and got['governing_go'] == 'false'
    g = closing['governing']
    if g is None:
        assert got['governing_reason'] == closing['reason']
    else:
        assert (got['governing_step'], got['governing_response'], got['governing_time_utc']) \
            == (g['step'], g['response'], g['time_utc'])
        for key in ('utilisation', 'hs_m', 'allowable_hs_m'):
            assert float(got[f'governing_{key}']) == pytest.approx(g[key], rel=REL), key
    # the sentence: in the window's message and at the end of the alert
    end = clock_text(parse_utc(w['end_utc'], 'end'), said_at)      # 14:00 or 23 Dec 14:00
    message = windows[-1].message
    assert f'(forecast of {utc_text(first)[11:16]}, alpha 0.8).' in message, message
    if got['state'] == 'in_window':
        assert windows[-1].level == DiagnosticStatus.OK
        assert f'Weather window: within limits until {end}' in message, message
    assert peer.spin_until(lambda: peer.alerts[-1].message.endswith(' ' + message), 20.0), \
        peer.alerts[-1].message

    # a bad forecast: refused with its reason, the last good window stays
    bad = [rows[0], rows[2], rows[1]] + rows[3:]              # time goes back at row 2
    forecasts.publish(_message(bad))
    assert peer.spin_until(lambda: _values(windows[-1])['refused'] == '1', 30.0), node.output()
    after = _values(windows[-1])
    assert 'wave_forecast row 2: the time goes back' in after['last_refusal'], after
    assert {k: v for k, v in after.items() if k not in ('refused', 'last_refusal')} == \
        {k: v for k, v in got.items() if k not in ('refused', 'last_refusal')}
    assert 'rejected a wave_forecast message' in node.output()
    assert peer.spin_until(lambda: peer.values('fc_monitor: weather window').get(
        'refused') == '1', 10.0), peer.values('fc_monitor: weather window')
    # one larger than any input may be: refused unread, the window still stands
    huge = [rows[0]] * 5500                                   # 264 000 bytes of data
    forecasts.publish(_message(huge))
    assert peer.spin_until(lambda: _values(windows[-1])['refused'] == '2', 30.0), node.output()
    after = _values(windows[-1])
    assert 'bytes is larger than the 262144 bytes an input may be' in after['last_refusal']
    assert after['window_end_utc'] == got['window_end_utc']


def test_a_forecast_in_the_past_is_stale_and_the_alert_says_so(graph):
    node, peer, windows, forecasts = _start(graph)
    level = peer.alerts[-1].level
    first = math.floor(time.time() / 3600.0) * 3600.0 - 4 * 86400.0      # 4 to 1 days ago
    rows = _example_rows(first - _example_rows(0.0)[0][0])
    forecasts.publish(_message(rows))
    assert peer.spin_until(lambda: windows and _values(windows[-1])['state'] == 'stale',
                           30.0), node.output()
    msg = windows[-1]
    assert msg.level == DiagnosticStatus.STALE
    assert msg.message.startswith('Weather window: the forecast of '), msg.message
    assert ' is past (its last time ' in msg.message, msg.message
    assert peer.spin_until(lambda: peer.alerts[-1].message.endswith(' ' + msg.message), 20.0)
    assert peer.alerts[-1].level == level             # the response's level stands
