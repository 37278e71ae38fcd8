"""
Replay of a bag with a wave forecast but no logged window works the window out (issue 23).

A recording of the inputs only (no live node's ``~/weather_window``): replay reads each
``wave_forecast`` as the node reads it and works its window out at the forecast's log
time with the node's worker's call, so that the alerts end with the weather sentence.
The reference is the same window worked out here, by :func:`fc_monitor.monitor.weather.
work_out_weather` and :class:`~fc_monitor.monitor.weather.WeatherState`, at the alerts'
times; the replay's log carries the window as the node logs it.
"""

import math

from fc_monitor.log import DecisionLog
from fc_monitor.log.reader import Bag
from fc_monitor.monitor.inputs import read_wave_forecast
from fc_monitor.monitor.settings import MonitorSettings, settings_from_values
from fc_monitor.monitor.weather import WeatherState, work_out_weather
from fc_monitor.replay import replay
from fc_monitor.ros.outputs import LATCHED
import pytest
from rclpy.serialization import serialize_message

from .conftest import BAGS, decoded_log, forecast_message, REPO

PLAN = str(REPO / 'config' / 'lift_plan_window_example.yaml')
PARAMETERS = {'plan_file': PLAN, 'barge_heading_deg': 240.0}


def _bag_with_a_forecast(path, at_s):
    """Copy a shipped bag and add one forecast (an hour old) at ``at_s`` s into it."""
    source = Bag(BAGS / 'swell_on_pendulum.mcap')
    log = DecisionLog(path, flush_period_s=None, single_file=True)
    for name, record in source.topics.items():
        log.add_topic(name, record.type_name, record.offered_qos_profiles or None)
    log.add_topic('/wave_forecast', 'std_msgs/msg/Float64MultiArray', LATCHED)
    forecast, start = None, None
    for m in source.messages():
        start = m.log_time_ns if start is None else start
        if forecast is None and m.log_time_ns >= start + at_s * 1e9:
            first = math.floor(m.log_time_ns * 1e-9 / 3600.0) * 3600.0 - 3600.0
            forecast = forecast_message(first)
            log.write('/wave_forecast', serialize_message(forecast), m.log_time_ns)
            written = m.log_time_ns
        log.write(m.topic, m.data, m.log_time_ns)
    log.close()
    return forecast, written


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_replay_works_out_the_window_of_a_forecast_it_has_no_window_for(model, tmp_path):
    bag = tmp_path / 'forecast.mcap'
    forecast_msg, forecast_ns = _bag_with_a_forecast(bag, 30.0)
    out = tmp_path / 'replay.mcap'
    summary = replay(bag, model, MonitorSettings(), out=out, node_parameters=PARAMETERS,
                     advice=False)
    assert [n for n in summary.notes if 'replay works it out' in n], summary.notes
    # the reference: the node's reading of the forecast and its worker's window
    settings = settings_from_values(PARAMETERS, MonitorSettings())
    state = WeatherState('/wave_forecast')
    dims = [(d.label, d.size, d.stride) for d in forecast_msg.layout.dim]
    state.on_forecast(forecast_ns * 1e-9,
                      read_wave_forecast(dims, forecast_msg.data, '/wave_forecast'))
    request = state.request(settings.plan, settings.response_settings(),
                            settings.barge_heading_deg)
    state.apply(request.key, work_out_weather(request, model), '')
    before = [a for a in summary.alerts if a.time_ns < forecast_ns]
    after = [a for a in summary.alerts if a.time_ns >= forecast_ns]
    assert before and after
    assert not [a for a in before if 'Weather window' in a.message]
    for a in after:
        sentence = state.sentence(a.time_ns * 1e-9, settings.plan)
        assert sentence.startswith('Weather window: ') and 'alpha 0.8' in sentence
        assert a.message.endswith(' ' + sentence), a.message
    # the window is in the replay's log, as the node logs it
    windows = [m for topic, _, t, _, m in decoded_log(out)
               if topic == '/fc_monitor/weather_window']
    assert windows and windows[0].message == state.sentence(forecast_ns * 1e-9, settings.plan)
