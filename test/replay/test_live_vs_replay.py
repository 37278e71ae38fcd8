"""
The live node fed a bag over DDS (``fc-monitor play``) decides as the offline replay.

What may legitimately differ is timing: the node's receipt times and timer phase are
not the bag's, and a best-effort subscription may drop a joint state.  The scenario
holds each configuration still (a slew step with no sensor noise), so every joint
state of one step gives the same modes; what is compared is the sequence of distinct
natural-frequency vectors (to 1e-9 rad/s) and of alert levels while inputs flow, and the
last predicted response (``~/response``) at the wave direction the bag carries, and the
advice on limits in the last alert. The bag has a spectrum each second, each another sea
(as a wave radar's): the advice keeps up with them (issue 20, docs/ros.md) and comes
within a bound derived from the worker's own measured computations.

The node runs the default, consistent model, whose alert is the predicted response's
utilisation. DDS does not order messages across topics, so a spectrum may reach the node
before the wave direction sent with it; both the node and the replay are given the bag's
heading as ``wave_heading_deg`` too, so that such a spectrum is predicted at the same
heading, and the alerts say the heading came from ``wave_direction`` once it has.
"""

from collections import Counter
import math
import os
import signal
import subprocess
import sys

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.monitor.alert_gate import ALERT_MIN_INTERVAL_S
from fc_monitor.monitor.settings import MonitorSettings
from fc_monitor.replay import replay, scenario_from_dict, write_scenario_bag
from fc_monitor.response import RESPONSE_NAMES
import numpy as np
import pytest

from .conftest import decoded_log, graph, log_messages, REPO  # noqa: F401 - graph: a fixture

#: the default model, the one ``model`` loads
CONSISTENT_FILE = REPO / 'config' / 'omae2011_consistent.yaml'


def _distinct(values, same):
    out = []
    for v in values:
        if not out or not same(out[-1], v):
            out.append(v)
    return out


def _same_vector(a, b):
    return len(a) == len(b) and all(abs(x - y) <= 1e-9 for x, y in zip(a, b))


def _decisions(log, ns):
    """Return (distinct frequency vectors, distinct alert levels while inputs flow)."""
    inputs = [t for topic, _, t, _, _ in log
              if topic in (f'{ns}/crane/joint_states', f'{ns}/wave_spectrum')]
    last_input = max(inputs)
    freqs = [list(m.data) for topic, _, _, _, m in log
             if topic == f'{ns}/fc_monitor/natural_frequencies']
    levels = [m.level[0] if isinstance(m.level, bytes) else int(m.level)
              for topic, _, t, _, m in log
              if topic == f'{ns}/fc_monitor/resonance_alert' and t <= last_input]
    return _distinct(freqs, _same_vector), _distinct(levels, lambda a, b: a == b)


def _level(msg):
    return msg.level[0] if isinstance(msg.level, bytes) else int(msg.level)


def _last(log, topic, until=None):
    return [m for name, _, t, _, m in log if name == topic and (until is None or t <= until)][-1]


def _last_input(log, ns):
    return max(t for topic, _, t, _, _ in log
               if topic in (f'{ns}/crane/joint_states', f'{ns}/wave_spectrum'))


@pytest.mark.timeout(120)
def test_the_live_node_fed_with_play_decides_as_the_replay(
        graph, model, tmp_path):  # noqa: F811
    node, peer = graph(model_file=str(CONSISTENT_FILE), wave_heading_deg=0.0)
    ns = peer.namespace
    # head seas: a wind sea within limits, then a swell on the load pendulum (ERROR), a
    # spectrum each second as a wave radar gives it, each a little different (Hs within 1 %
    # of 2.2 m): each is another sea, and the advice worked out for the first ERROR's sea
    # stands for the others (within 5 %: monitor.advice_cache), so it lands and is said
    # although a new sea came each second while it was worked out (issue 20). The slew
    # steps half way between two spectra: DDS does not order the topics, and a step at a
    # spectrum's time would be decided in the sea before it or in that one by chance.
    # (22.5 s at slew 180: time for the advice process on a loaded machine, niced below
    # the node; 12 s were not always enough beside two busy processes)
    swell = [{'start_s': t, 'hs_m': round(2.2 * (1.0 + 0.01 * math.sin(t)), 6),
              'tp_s': 26.5, 'heading_deg': 0} for t in range(4, 31)]
    scenario = scenario_from_dict({
        'name': 'step', 'duration_s': 30, 'joint_state_rate_hz': 10, 'spectrum_period_s': 1,
        'slew_deg': [[0, 90], [7.45, 90], [7.5, 180], [30, 180]],
        'wire_length_m': [[0, 12.837]],
        'seas': [{'start_s': 0, 'hs_m': 0.3, 'tp_s': 5.0, 'heading_deg': 0}] + swell,
        'topics': {'joint_states': f'{ns}/crane/joint_states',
                   'wave_spectrum': f'{ns}/wave_spectrum',
                   'wave_direction': f'{ns}/wave_direction'}})
    bag = tmp_path / 'step.mcap'
    write_scenario_bag(scenario, bag)
    offline = tmp_path / 'offline.mcap'
    summary = replay(bag, model, MonitorSettings(wave_heading_deg=0.0), out=offline)
    # one advice per configuration of the ERROR (slew 90 from 4 s, 180 from 7.5 s): 27
    # seas each within 2 % of the one the advice was worked out for
    assert summary.advice_computed == 2, summary.advice_computed

    env = {**os.environ, 'ROS_DOMAIN_ID': str(peer.context.get_domain_id()),
           'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    # the peer spins while the bag plays: its alert subscription is latched (depth 1), and
    # a peer that waited for the play to end saw only the STALE alerts the node says each
    # second after it, never the ERROR before them (a busy machine, the play slow to exit)
    out, err = tmp_path / 'play.out', tmp_path / 'play.err'
    with open(out, 'w') as stdout_file, open(err, 'w') as stderr_file:
        played = subprocess.Popen([sys.executable, '-m', 'fc_monitor.cli.main', 'play',
                                   str(bag), '--wait-for-subscribers', '20'],
                                  stdout=stdout_file, stderr=stderr_file, env=env)
        try:
            assert peer.spin_until(lambda: played.poll() is not None, 60.0)
        finally:
            if played.poll() is None:
                played.kill()
            played.wait(10)
    stdout, stderr = out.read_text(), err.read_text()
    assert played.returncode == 0, stderr
    assert 'published 363 messages' in stdout, stdout
    # the node has taken every sea played (reliable topics: its inputs status counts them
    # all; a best-effort joint state may be lost) and said the advice on limits of the
    # last decision (from its advice process; on a loaded machine the alert may already be
    # STALE again, 2 s after the last joint state played, when the check looks). The swell
    # (Hs 2.2 m, utilisation about 1.05) is one that a single change clears: at Hs 2.5 m none
    # does and the advice works out every configuration, seconds in a process niced at 15,
    # and a new sea every second asks for another before it is done on a busy machine)
    reliable = Counter(topic.rsplit('/', 1)[-1] for topic, *_ in log_messages(bag)
                       if not topic.endswith('joint_states'))

    def caught_up():
        values = peer.values('fc_monitor: inputs')
        return (all(values.get(f'{key}_received') == str(n) for key, n in reliable.items())
                and any(a.level == DiagnosticStatus.ERROR
                        and 'brings it within limits' in a.message for a in peer.alerts))
    assert peer.spin_until(caught_up, 30.0), (reliable, peer.values('fc_monitor: advice'),
                                              peer.values('fc_monitor: inputs'),
                                              list(dict.fromkeys(a.message for a in peer.alerts)))
    assert node.stop(signal.SIGTERM) == 0, node.output()
    runs = sorted((tmp_path / 'ros_home' / 'fc_monitor').iterdir())
    live_log, replay_log = decoded_log(runs[-1]), decoded_log(offline)
    live_freqs, live_levels = _decisions(live_log, ns)
    replay_freqs, replay_levels = _decisions(replay_log, ns)
    assert len(replay_freqs) == 2 and replay_levels == [3, 0, 2]   # STALE, OK, ERROR
    assert live_levels == replay_levels
    assert len(live_freqs) == len(replay_freqs)
    for live, offline_vector in zip(live_freqs, replay_freqs):
        assert _same_vector(live, offline_vector), (live, offline_vector)
    # the last prediction: the bag's wave direction applied by both, the same responses
    # (to the drag linearization's tolerance, 1e-3: the two may have warm-started it from
    # different predictions when the direction and the spectrum crossed on DDS)
    # (the replay's last alert while inputs flowed; the live node's last before it went
    # STALE: it says the advice when its advice process has worked it out, after the
    # play has ended on a busy machine, and a node slow to stop goes STALE then)
    advice = []
    live_alerts = [m for name, _, _, _, m in live_log
                   if name == f'{ns}/fc_monitor/resonance_alert'
                   and (m.level[0] if isinstance(m.level, bytes) else int(m.level)) != 3]
    for log, alert in ((live_log, live_alerts[-1]), (replay_log, _last(
            replay_log, f'{ns}/fc_monitor/resonance_alert', _last_input(replay_log, ns)))):
        values = {kv.key: kv.value for kv in alert.values}
        assert values['heading_source'] == f'{ns}/wave_direction', values
        assert alert.message.startswith('Predicted load tilt about y'), alert.message
        advice.append(alert.message.split('resonates with the sea; ')[-1].split(
            '; allowable Hs')[0])
    # the advice on limits: the live node's from its process (the alert said again when
    # it came) and the replay's, worked out at once, in the same words, both for the sea
    # of the first ERROR and saying so (the last sea is another one, within 5 % of it)
    assert ' brings it within limits; advice for the sea of Hs 2.' in advice[1], advice
    assert advice[0] == advice[1]
    # live, the advice at slew 180 came in the alert within two computations of its first
    # ERROR there (the one at slew 90 may still run when it is asked, and one runs at a
    # time), by the worker's own measure of each (a niced process's wall time: 0.2-0.8 s
    # for these seas on a quiet machine, about 10 s beside two CPU hogs), the alert's
    # interval (0.5 s) and 1 s for the decisions thread and the executor on a loaded
    # machine: none of its computations was wasted, although a new sea came each second
    alerts = [(t, m) for name, _, t, _, m in live_log
              if name == f'{ns}/fc_monitor/resonance_alert' and _level(m) == 2
              and {kv.key: kv.value for kv in m.values}.get('slew_deg') == '180']
    first_error = alerts[0][0]
    first_advised = next(t for t, m in alerts if ' brings it within limits' in m.message)
    worker = [(t, {kv.key: kv.value for kv in status.values})
              for name, _, t, _, m in live_log if name.endswith('/diagnostics')
              for status in m.status if status.name == 'fc_monitor: advice']
    after = [w for t, w in worker if t >= first_advised]
    assert after[0]['computed'] == '2' and after[-1]['computed'] == '2', after
    took = {w['computed']: float(w['last_duration_s']) for _, w in worker
            if w.get('computed') in ('1', '2')}
    # (the first's duration, or the second's where the diagnostics, said once a second,
    # did not show the first)
    bound_s = took.get('1', took['2']) + took['2'] + ALERT_MIN_INTERVAL_S + 1.0
    assert (first_advised - first_error) * 1e-9 <= bound_s, (first_advised - first_error,
                                                             took)
    rows = (len(RESPONSE_NAMES), 4)
    live_rows = np.array(_last(live_log, f'{ns}/fc_monitor/response').data).reshape(rows)
    replay_rows = np.array(_last(replay_log, f'{ns}/fc_monitor/response').data).reshape(rows)
    np.testing.assert_allclose(live_rows, replay_rows, rtol=1e-3, atol=1e-12)
