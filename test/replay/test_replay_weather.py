"""
Replay of a live log with a wave forecast decides as the live node did (issue 23).

The live node works the weather window out in a process of its own and logs it on
``~/weather_window`` when it arrives; replay applies that logged window at its log time
(it does not work it out anew), so its alerts end with the same weather sentence from
the same moment. What is compared: the alerts from the first that carries the weather
sentence to the last while the inputs flowed, message for message, and the time of the
first (the same log time: both apply the window there, and both alert gates hold a
change back by the same rule).
"""

import math
import signal
import time

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment import jonswap
from fc_monitor.monitor.settings import MonitorSettings
from fc_monitor.replay import replay
from fc_monitor.ros.outputs import LATCHED
import pytest
from std_msgs.msg import Float64MultiArray

from .conftest import decoded_log, forecast_message, graph, REPO  # noqa: F401 - graph

CONSISTENT_FILE = REPO / 'config' / 'omae2011_consistent.yaml'
PLAN = str(REPO / 'config' / 'lift_plan_window_example.yaml')
CALM, HIGHER = jonswap(0.3, 8.0, 3.3), jonswap(0.35, 8.0, 3.3)
PARAMETERS = {'plan_file': PLAN, 'barge_heading_deg': 240.0}


def _level(m):
    return m.level[0] if isinstance(m.level, bytes) else int(m.level)


def _alerts(log, ns):
    """Return [(log time ns, level, message)] of the alerts while the inputs flowed."""
    last = max(t for topic, _, t, _, _ in log
               if topic in (f'{ns}/crane/joint_states', f'{ns}/wave_spectrum'))
    return [(t, _level(m), m.message) for topic, _, t, _, m in log
            if topic == f'{ns}/fc_monitor/resonance_alert' and t <= last]


@pytest.mark.dds
@pytest.mark.timeout(300)
def test_replay_of_a_live_log_with_a_forecast_says_the_same_alerts(
        graph, model, tmp_path):  # noqa: F811
    node, peer = graph(model_file=str(CONSISTENT_FILE), wave_heading_deg=0.0, **PARAMETERS)
    ns = peer.namespace
    windows = []
    peer.node.create_subscription(DiagnosticStatus, 'fc_monitor/weather_window',
                                  windows.append, LATCHED)
    forecasts = peer.node.create_publisher(Float64MultiArray, 'wave_forecast', LATCHED)
    sea = [CALM]

    def publish():
        peer.joint_state(180.0, 20.0)
        peer.spectrum(sea[0])
    assert peer.spin_until(lambda: peer.alerts[-1].level != DiagnosticStatus.STALE, 30.0,
                           publish=publish), node.output()
    forecasts.publish(forecast_message(math.floor(time.time() / 3600.0) * 3600.0 - 3600.0))
    assert peer.spin_until(lambda: windows and 'alpha 0.8' in windows[-1].message, 180.0,
                           publish=publish), node.output()
    sentence = windows[-1].message
    assert peer.spin_until(lambda: peer.alerts[-1].message.endswith(sentence), 20.0, publish)
    sea[0] = HIGHER                       # a new sea after the window: said with it too
    peer.spin_for(2.0, publish)
    assert node.stop(signal.SIGTERM) == 0, node.output()

    live = sorted((tmp_path / 'ros_home' / 'fc_monitor').iterdir())[-1]
    out = tmp_path / 'replay.mcap'
    summary = replay(live, model, MonitorSettings(wave_heading_deg=0.0), out=out,
                     node_parameters=PARAMETERS)
    assert not [n for n in summary.notes if 'weather' in n], summary.notes
    live_alerts, replay_alerts = _alerts(decoded_log(live), ns), _alerts(decoded_log(out), ns)

    def from_window(alerts):
        first = next(i for i, a in enumerate(alerts) if a[2].endswith(' ' + sentence))
        return alerts[first:]
    live_w, replay_w = from_window(live_alerts), from_window(replay_alerts)
    assert live_w[0][0] == replay_w[0][0]                   # the same log time, ns
    assert [a[1:] for a in live_w] == [a[1:] for a in replay_w]
    assert all(a[2].endswith(' ' + sentence) for a in replay_w)
    # the replay's log carries the live node's window as it was logged
    copied = [m for topic, _, _, _, m in decoded_log(out)
              if topic == f'{ns}/fc_monitor/weather_window']
    assert copied and copied[-1].message == sentence
