"""
The live node fed a bag over DDS (``fc-monitor play``) decides as the offline replay.

What may legitimately differ is timing: the node's receipt times and timer phase are
not the bag's, and a best-effort subscription may drop a joint state.  The scenario
holds each configuration still (a slew step with no sensor noise), so every joint
state of one step gives the same modes; what is compared is the sequence of distinct
natural-frequency vectors (to 1e-9 rad/s) and of alert levels while inputs flow.
"""

import os
import signal
import subprocess
import sys

from fc_monitor.replay import replay, scenario_from_dict, write_scenario_bag
import pytest

from .conftest import decoded_log, graph  # noqa: F401 - graph is a fixture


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


@pytest.mark.timeout(120)
def test_the_live_node_fed_with_play_decides_as_the_replay(
        graph, paper_model, tmp_path):  # noqa: F811
    node, peer = graph()
    ns = peer.namespace
    scenario = scenario_from_dict({
        'name': 'step', 'duration_s': 12, 'joint_state_rate_hz': 10, 'spectrum_period_s': 1,
        'slew_deg': [[0, 90], [7.95, 90], [8.0, 180], [12, 180]],
        'wire_length_m': [[0, 12.837]],
        'seas': [{'start_s': 0, 'hs_m': 1.5, 'tp_s': 5.0},
                 {'start_s': 4, 'hs_m': 2.0, 'tp_s': 18.5}],
        'topics': {'joint_states': f'{ns}/crane/joint_states',
                   'wave_spectrum': f'{ns}/wave_spectrum'}})
    bag = tmp_path / 'step.mcap'
    write_scenario_bag(scenario, bag)
    offline = tmp_path / 'offline.mcap'
    replay(bag, paper_model, out=offline)      # the model of the graph's node

    env = {**os.environ, 'ROS_DOMAIN_ID': str(peer.context.get_domain_id()),
           'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    played = subprocess.run([sys.executable, '-m', 'fc_monitor.cli.main', 'play', str(bag),
                             '--wait-for-subscribers', '20'], capture_output=True, text=True,
                            timeout=60, env=env)
    assert played.returncode == 0, played.stderr
    assert 'published 134 messages' in played.stdout, played.stdout
    peer.spin_for(1.0)
    assert node.stop(signal.SIGTERM) == 0, node.output()
    runs = sorted((tmp_path / 'ros_home' / 'fc_monitor').iterdir())
    live_freqs, live_levels = _decisions(decoded_log(runs[-1]), ns)
    replay_freqs, replay_levels = _decisions(decoded_log(offline), ns)
    assert len(replay_freqs) == 2 and replay_levels == [3, 0, 2]   # STALE, OK, ERROR
    assert live_levels == replay_levels
    assert len(live_freqs) == len(replay_freqs)
    for live, offline_vector in zip(live_freqs, replay_freqs):
        assert _same_vector(live, offline_vector), (live, offline_vector)
