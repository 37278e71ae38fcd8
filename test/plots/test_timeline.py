"""The report of a decision log: the series read back are the messages written, and drawn."""

import math

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from fc_monitor.assessment import AlarmThresholds, jonswap, Level, summarize
from fc_monitor.errors import LogError
from fc_monitor.log import DecisionLog
from fc_monitor.plots.timeline import alert_spans, timeline_figure
from fc_monitor.replay.log_series import read_decisions
from fc_monitor.response import RESPONSE_NAMES
import numpy as np
import pytest
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

SEAS = [(0.0, jonswap(1.0, 8.0)), (5.0, jonswap(2.0, 15.0))]
ALERTS = [(0.0, Level.STALE, 'Waiting.'), (3.0, Level.WARN, 'Resonance: mode 1.'),
          (6.0, Level.ERROR, 'Resonance: mode 1, worse.')]


def _frequencies(values):
    msg = Float64MultiArray(data=[float(v) for v in values])
    msg.layout.dim = [MultiArrayDimension(label='mode', size=len(values), stride=len(values))]
    return msg


def write_log(kit, folder, namespace='/barge'):
    """Write 10 s of a monitor under ``namespace``: times and values known here."""
    names = kit.topic_names(namespace)
    t0_ns, joint_state_message, spectrum_message = (
        kit.T0_NS, kit.joint_state_message, kit.spectrum_message)
    with DecisionLog(folder, flush_period_s=None, custom_data={'model': 'test crane'}) as log:
        kit.add_topics(log, names)
        for i in range(11):                                # 1 Hz joint states
            log.write(names['joint_states'],
                      joint_state_message(['hoist', 'slew'], [12.0 + 0.5 * i,
                                                              math.radians(350.0 + 5 * i)]),
                      t0_ns + i * 10**9)
        for t, sea in SEAS:
            log.write(names['wave_spectrum'], spectrum_message(sea.omega_rad_s, sea.s_m2s_rad),
                      t0_ns + int(t * 1e9) + 1)
        log.write(names['natural_frequencies'], _frequencies([0.3, 0.7, 3.2]), t0_ns + 10**9)
        log.write(names['natural_frequencies'], _frequencies([0.31, 0.71]), t0_ns + 2 * 10**9)
        for t, level, message in ALERTS:
            log.write(names['resonance_alert'], DiagnosticStatus(
                level=bytes([int(level)]), name='fc_monitor: resonance', message=message,
                hardware_id='hw', values=[KeyValue(key='hs_m', value='1')]),
                t0_ns + int(t * 1e9) + 2)
    return folder


def test_series_are_the_messages_written(tmp_path, logkit):
    folder = write_log(logkit, tmp_path / 'run')
    for path in (folder, folder / 'run_0.mcap'):        # a bag folder or one file
        series = read_decisions(str(path))
        np.testing.assert_allclose(series.joint_time_s, np.arange(11.0), atol=1e-9)
        np.testing.assert_allclose(series.slew_deg, 350.0 + 5 * np.arange(11), rtol=1e-12)
        np.testing.assert_allclose(series.wire_length_m, 12.0 + 0.5 * np.arange(11))
        np.testing.assert_allclose(series.sea_time_s, [0.0, 5.0], atol=1e-8)
        np.testing.assert_allclose(series.hs_m, [summarize(s).hs_m for _, s in SEAS])
        np.testing.assert_allclose(series.tp_s, [summarize(s).tp_s for _, s in SEAS])
        np.testing.assert_allclose(series.omega_rad_s, [[0.3, 0.7, 3.2], [0.31, 0.71, np.nan]])
        np.testing.assert_array_equal(series.alert_level, [int(a[1]) for a in ALERTS])
        assert series.alert_message == tuple(a[2] for a in ALERTS)
        assert series.model == 'test crane'
        assert series.duration_s == pytest.approx(10.0)


def test_figure_draws_the_series(tmp_path, logkit):
    series = read_decisions(str(write_log(logkit, tmp_path / 'run')))
    figure, drawn = timeline_figure(series, 'test crane', 'log')
    lines = {line.get_gid(): line for ax in figure.axes for line in ax.get_lines()}
    assert drawn.time_unit == 's'
    np.testing.assert_allclose(lines['wire'].get_ydata(), series.wire_length_m)
    # every step series holds its last value to the end of the log (10 s)
    np.testing.assert_allclose(lines['hs'].get_ydata(), np.append(series.hs_m, series.hs_m[-1]))
    np.testing.assert_allclose(lines['hs'].get_xdata(), [0.0, 5.0, 10.0], atol=1e-8)
    np.testing.assert_allclose(lines['tp'].get_ydata(), np.append(series.tp_s, series.tp_s[-1]))
    np.testing.assert_allclose(lines['tp-over-modes'].get_ydata(),
                               np.append(series.tp_s, series.tp_s[-1]))
    for j in range(3):
        periods = 2 * np.pi / series.omega_rad_s[:, j]
        np.testing.assert_allclose(lines[f'mode-{j}'].get_ydata(),
                                   np.append(periods, periods[-1]))
        np.testing.assert_allclose(lines[f'mode-{j}'].get_xdata(), [1.0, 2.0, 10.0],
                                   atol=1e-8)
    # slew is drawn in [0, 360), the line broken where it passes through the bow
    slew = np.asarray(lines['slew'].get_ydata(), dtype=float)
    assert np.isnan(slew).sum() == 1
    np.testing.assert_allclose(slew[~np.isnan(slew)], np.mod(series.slew_deg, 360.0),
                               atol=1e-9)
    assert [s[2] for s in drawn.spans] == [Level.STALE, Level.WARN, Level.ERROR]
    assert drawn.spans[-1][1] == pytest.approx(10.0)
    assert [entry[3] for entry in drawn.listed] == [a[2] for a in ALERTS]
    texts = ' '.join(t.get_text() for t in figure.texts)
    assert 'Resonance: mode 1, worse.' in texts


def test_a_joint_state_gap_breaks_the_crane_lines_and_a_stale_sea_stops(tmp_path, logkit):
    series = read_decisions(str(write_log(logkit, tmp_path / 'run')))
    keep = np.r_[0:4, 8:11]                       # joint states at 0-3 s and 8-10 s
    gapped = series.__class__(**{
        **series.__dict__, 'joint_time_s': series.joint_time_s[keep],
        'slew_deg': np.full(keep.size, 90.0), 'wire_length_m': series.wire_length_m[keep],
        'duration_s': 4000.0})
    figure, drawn = timeline_figure(gapped, 'test crane', 'log')
    lines = {line.get_gid(): line for ax in figure.axes for line in ax.get_lines()}
    scale = drawn.time_scale_s
    for gid in ('slew', 'wire'):
        y = np.asarray(lines[gid].get_ydata(), dtype=float)
        assert np.isnan(y).sum() == 1 and np.isnan(y[4]), (gid, y)
    # the last spectrum holds for as long as the monitor would use it, then the line stops
    hs_t = np.asarray(lines['hs'].get_xdata(), dtype=float)
    hs = np.asarray(lines['hs'].get_ydata(), dtype=float)
    age = AlarmThresholds().spectrum_max_age_s
    assert hs_t[-1] * scale == pytest.approx(5.0 + age, abs=1e-6) and np.isnan(hs[-1])
    # the modes hold to the end of the log
    assert lines['mode-0'].get_xdata()[-1] * scale == pytest.approx(4000.0)


def test_spans_merge_equal_levels(tmp_path, logkit):
    series = read_decisions(str(write_log(logkit, tmp_path / 'run')))
    same = series.__class__(**{**series.__dict__,
                               'alert_level': np.array([1, 1, 2])})
    assert [s[2] for s in alert_spans(same)] == [1, 2]


def test_two_monitors_in_one_log_need_a_namespace(tmp_path, logkit):
    folder = tmp_path / 'two'
    with DecisionLog(folder, flush_period_s=None) as log:
        for ns in ('/a', '/b'):
            names = logkit.topic_names(ns)
            logkit.add_topics(log, names)
            log.write(names['natural_frequencies'], _frequencies([0.3]), logkit.T0_NS)
    with pytest.raises(LogError, match='choose one with --namespace'):
        read_decisions(str(folder))
    assert read_decisions(str(folder), namespace='b').omega_rad_s.tolist() == [[0.3]]


def test_demo_scenario_log(demo_log):
    """The DEMO (a swell from 10 s to 18 s on the pendulum modes) as the monitor logs it."""
    series = read_decisions(str(demo_log))
    assert series.joint_time_s.size == 401
    np.testing.assert_allclose(series.slew_deg[[0, -1]], [90.0, 270.0])
    np.testing.assert_allclose(series.tp_s[series.sea_time_s == 12.0], 26.5, rtol=0.01)
    levels = dict(zip(series.alert_time_s, series.alert_level))
    assert Level.ERROR in levels.values()
    first_error = min(t for t, level in levels.items() if level == Level.ERROR)
    assert 10.0 <= first_error < 11.0
    # the default model predicts the response: its utilisation and the wave direction are
    # read back, and the report draws the largest utilisation against the thresholds
    assert series.response_time_s.size > 0
    assert series.utilisation.shape[1] == len(RESPONSE_NAMES)
    assert np.all(series.heading_deg == 0.0) and series.heading_time_s.size == 21
    umax = series.utilisation.max(axis=1)
    in_swell = (series.response_time_s >= 10.0) & (series.response_time_s < 18.0)
    assert np.all(umax[in_swell] > 1.0) and np.all(umax[~in_swell] < 0.7)
    figure, _ = timeline_figure(series, 'demo')
    (line,) = [ln for ax in figure.axes for ln in ax.get_lines() if ln.get_gid() == 'utilisation']
    assert 'waves from 0 deg' in line.get_label()
    assert float(np.nanmax(line.get_ydata())) == pytest.approx(float(umax.max()))
