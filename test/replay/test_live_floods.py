"""
Floods through a real node on loopback: the alert is never behind by more than its bound.

Replay of the flooded live log makes the live decisions; SIGTERM ends in seconds; a node
that falls behind says so in the alert itself.

Times here are the log's (the time each input was received and each decision made, as
the node logged them), so the bounds asserted are the design's, not this machine's speed;
the wall-clock figures are `fc-monitor bench --soak`'s (BENCHMARKS.md).
"""

import math
import random
import signal
import time

from fc_monitor.assessment import jonswap
from fc_monitor.model import load_model
from fc_monitor.monitor.settings import MonitorSettings
from fc_monitor.replay import replay
from fc_monitor.replay.golden import message_differences
import pytest
from rosbags.highlevel import AnyReader

from .conftest import decoded_log, graph, REPO  # noqa: F401 - graph is a fixture

pytestmark = pytest.mark.timeout(180)
PAPER = REPO / 'config' / 'omae2011_barge.yaml'
CALM = jonswap(0.3, 6.0, 3.3)
SWELL = jonswap(2.0, 2 * math.pi / 0.3418, 3.3)     # on the paper crane's slow pendulum


def _flood(peer, rate_hz, seconds, jitter_deg=0.6, at=None):
    """Publish jittering joint states at ``rate_hz`` for ``seconds``; ``at``: (s, action)."""
    rng = random.Random(3)
    start = time.monotonic()
    k, actions = 0, sorted(at or [], key=lambda a: a[0])
    while True:
        now = time.monotonic() - start
        if now >= seconds:
            return k
        while actions and actions[0][0] <= now:
            actions.pop(0)[1]()
        due = int(now * rate_hz)
        while k <= due:                      # catch up in bursts: the rate, not a rhythm
            peer.joint_state(180.0 + rng.uniform(-jitter_deg, jitter_deg))
            k += 1
        peer.executor.spin_once(timeout_sec=0.0)


def _log_times(log, ns, topic):
    return [(t, m) for tp, _, t, _, m in log if tp == f'{ns}/{topic}']


def test_a_new_sea_is_decided_within_its_period_under_a_2_khz_jittering_flood(
        graph, tmp_path):  # noqa: F811
    node, peer = graph(model_file=str(PAPER), log_dir=str(tmp_path / 'logs'))
    assert peer.spin_until(lambda: peer.alerts[-1].level[0] != 3, 30.0,
                           publish=lambda: (peer.joint_state(180.0), peer.spectrum(CALM)))
    sent = _flood(peer, 2000.0, 6.0, at=[(3.0, lambda: peer.spectrum(SWELL))])
    peer.spin_for(1.0, publish=lambda: peer.joint_state(180.0))
    assert node.stop(signal.SIGTERM) == 0, node.output()
    log = decoded_log(next((tmp_path / 'logs').iterdir()))
    ns = peer.namespace
    spectra = _log_times(log, ns, 'wave_spectrum')
    swell_t = next(t for t, m in spectra
                   if list(m.data[len(m.data) // 2:]) == list(SWELL.s_m2s_rad))
    errors = [t for t, m in _log_times(log, ns, 'fc_monitor/resonance_alert')
              if m.level[0] == 2 and t >= swell_t]
    assert errors, node.output()
    # decided within the sea period of its receipt (sea_decision_period_s 0.5 s), however
    # many joint states came meanwhile: it never waits behind them
    assert (errors[0] - swell_t) * 1e-9 <= MonitorSettings().sea_decision_period_s + 1e-9, [
        ((t - swell_t) * 1e-9, m.message[:170])
        for t, m in _log_times(log, ns, 'fc_monitor/resonance_alert')]
    joints = _log_times(log, ns, 'crane/joint_states')
    inputs = [s for d in _log_times(log, '', 'diagnostics') for s in d[1].status
              if s.name == 'fc_monitor: inputs']
    values = {kv.key: kv.value for kv in inputs[-1].values}
    assert values['decisions_dropped'] == '0'
    # every joint state that arrived was taken (and logged) or replaced by a newer one
    # while it waited for the decisions (counted), none dropped; what the node did not
    # get is estimated from the publisher's sequence numbers
    replaced = int(values['joint_states_conflated'])
    arrived = int(values['joint_states_arrived'])
    assert replaced > 0                 # the flood was more than the decisions took one by one
    # (the counts and the log are read at moments up to a tick apart: 10 %)
    taken = len(joints)
    assert taken + replaced == pytest.approx(arrived, rel=0.1), (taken, replaced, arrived)
    lost = int(values.get('joint_states_lost_estimated', '0'))
    assert arrived + lost == pytest.approx(sent, abs=0.01 * sent), (arrived, lost, sent)
    assert values['joint_states_publishers'] == '1'
    assert len(joints) >= 10 * 6.0                      # decisions went on all along
    # the recomputes: at most one per decision period (0.1 s) of the log, and one per new
    # sea (0.5 s), however many joint states crossed the deadband
    freqs = [t for t, _ in _log_times(log, ns, 'fc_monitor/natural_frequencies')]
    assert len(freqs) <= (freqs[-1] - freqs[0]) * 1e-9 * (1 / 0.1 + 1 / 0.5) + 2
    assert 'Decisions' not in ' '.join(m.message for _, m in
                                       _log_times(log, ns, 'fc_monitor/resonance_alert'))


def test_replay_of_a_flooded_live_log_makes_the_live_decisions(graph, tmp_path):  # noqa: F811
    node, peer = graph(model_file=str(PAPER), log_dir=str(tmp_path / 'logs'), off_delay_s=1.0)
    assert peer.spin_until(lambda: peer.alerts[-1].level[0] != 3, 30.0,
                           publish=lambda: (peer.joint_state(180.0), peer.spectrum(CALM)))
    _flood(peer, 1000.0, 8.0, jitter_deg=1.0,
           at=[(2.0, lambda: peer.spectrum(SWELL)), (5.0, lambda: peer.spectrum(CALM))])
    assert node.stop(signal.SIGTERM) == 0, node.output()
    folder = next((tmp_path / 'logs').iterdir())
    live = decoded_log(folder)
    out = tmp_path / 'replayed.mcap'
    settings = MonitorSettings(slew_deadband_deg=0.5)
    from fc_monitor.monitor.core import with_thresholds
    replay(folder, load_model(PAPER), with_thresholds(settings, off_delay_s=1.0), out)
    offline = decoded_log(out)
    ns = peer.namespace
    # the same recomputes at the same log times, with the same frequencies (to 1e-9)
    a = _log_times(live, ns, 'fc_monitor/natural_frequencies')
    b = _log_times(offline, ns, 'fc_monitor/natural_frequencies')
    assert [t for t, _ in a] == [t for t, _ in b]
    for (_, x), (_, y) in zip(a, b):
        assert message_differences(x, y) == []
    # the same levels, changed at the same log times, while inputs flowed (the live node
    # works the advice out in a process of its own and says it when it comes, replay at
    # once: the sentences may differ in their advice and come at other times)
    end = live_last_input(live, ns)

    def changes(log):
        out = []
        for t, m in _log_times(log, ns, 'fc_monitor/resonance_alert'):
            if t <= end and (not out or out[-1][1] != m.level[0]):
                out.append((t, m.level[0]))
        return out
    # the same levels, each changed at the same log time (a held level falls at the end
    # of its off-delay, not at the node's next tick, which replay's ticks do not share)
    live_changes = changes(live)
    assert live_changes == changes(offline)
    levels = [level for _, level in live_changes]
    assert 2 in levels                    # the swell was decided ERROR


def live_last_input(log, ns):
    """Return the log time of the last input the node took."""
    return max(t for tp, _, t, _, _ in log
               if tp in (f'{ns}/crane/joint_states', f'{ns}/wave_spectrum'))


def test_sigterm_under_a_flood_ends_in_seconds_with_a_readable_log(
        graph, tmp_path):  # noqa: F811
    node, peer = graph(model_file=str(PAPER), log_dir=str(tmp_path / 'logs'))
    assert peer.spin_until(lambda: peer.alerts[-1].level[0] != 3, 30.0,
                           publish=lambda: (peer.joint_state(180.0), peer.spectrum(SWELL)))
    _flood(peer, 2000.0, 2.0)
    node.process.send_signal(signal.SIGTERM)
    stopped = time.monotonic()
    _flood(peer, 2000.0, 0.5)                # the flood goes on while it stops
    assert node.process.wait(15.0) == 0, node.output()
    took = time.monotonic() - stopped
    assert took < 15.0
    out = node.output()
    assert 'Traceback' not in out
    folder = next((tmp_path / 'logs').iterdir())
    with AnyReader([folder]) as reader:       # an independent reader: the log is whole
        topics = {c.topic for c in reader.connections}
        assert sum(1 for _ in reader.messages()) > 50
    assert f'{peer.namespace}/crane/joint_states' in topics
    # what was taken is decided, or the log says it is not
    if 'were not decided' in out:
        assert f'{peer.namespace}/fc_monitor/undecided' in topics


def test_decisions_that_fall_behind_are_said_in_the_alert_itself(
        graph, tmp_path):  # noqa: F811
    # a misconfigured node: new seas decided every 0.05 s, each a worst-heading scan of a
    # 4096-bin spectrum (45-70 ms or more), sent at 60 Hz: more work than a second holds
    consistent = str(REPO / 'config' / 'omae2011_consistent.yaml')
    node, peer = graph(model_file=consistent, sea_decision_period_s=0.05,
                       log_dir=str(tmp_path / 'logs'))
    omega = [0.05 + 2.5 * i / 4095 for i in range(4096)]

    def new_sea(k):
        s = jonswap(0.8 + 0.001 * k, 8.0 + 0.01 * (k % 50), 3.3, omega_rad_s=omega)
        peer.spectrum(s)
    k = {'n': 0}

    def publish():
        for _ in range(6):
            k['n'] += 1
            new_sea(k['n'])
        peer.joint_state(90.0)
    behind = peer.spin_until(lambda: any(
        a.message.startswith('Decisions ') and a.level[0] == 3 for a in peer.alerts), 60.0,
        publish=publish)
    assert behind, [a.message[:80] for a in peer.alerts[-5:]]
    said = next(a for a in peer.alerts if a.message.startswith('Decisions '))
    assert 'behind the inputs' in said.message and 'may be out of date' in said.message
    values = {kv.key: kv.value for kv in said.values}
    assert float(values['decisions_behind_s']) >= 2.0       # LAG_ALERT_S, to 3 digits
    # once the sender stops, the decisions catch up and the alert says the truth again
    assert peer.spin_until(lambda: not peer.alerts[-1].message.startswith('Decisions '),
                           60.0, publish=lambda: peer.joint_state(90.0)), node.output()
