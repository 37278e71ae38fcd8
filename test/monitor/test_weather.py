"""The node's weather window, pure (issue 23): the wave_forecast reader and what the state says."""

import math

from fc_monitor.assessment import Level
from fc_monitor.assessment.forecast import forecast_of_rows, utc_text
from fc_monitor.cli.forecast import read_forecast_csv
from fc_monitor.errors import InputError, SpectrumError
from fc_monitor.monitor.inputs import FORECAST_COLUMNS, MAX_FORECAST_ROWS, read_wave_forecast
from fc_monitor.monitor.weather import (clock_text, IN_WINDOW, NEXT_WINDOW, NO_PLAN,
                                        NO_WINDOW, STALE, WAITING, WeatherState, WeatherWindow,
                                        WORKING)
from fc_monitor.response.plan import LiftPlan
from fc_monitor.response.window import Governing, StartDecision, Window
import pytest

T0 = 1797919200.0                      # 2026-12-22T06:00:00Z
H = 3600.0
PLAN = LiftPlan(name='test lift', source='plan.yaml')


def dims(rows):
    return [('row', rows, 6 * rows), (FORECAST_COLUMNS, 6, 6)]


def message(rows):
    return dims(len(rows)), [float(x) for row in rows for x in row]


def test_a_message_reads_as_the_csv_of_the_window_command_reads():
    csv = read_forecast_csv('config/forecast_example.csv')
    rows = [(s.time_s, p.hs_m, p.tp_s, p.gamma, p.from_deg, p.spreading_s)
            for s in csv.states for p in s.partitions]
    got = read_wave_forecast(*message(rows))
    assert [s.time_s for s in got.states] == [s.time_s for s in csv.states]
    assert [s.partitions for s in got.states] == [s.partitions for s in csv.states]
    assert got.source == 'wave_forecast'


def test_nan_gamma_spreading_and_direction_mean_what_they_mean_in_wave_partitions():
    got = read_wave_forecast(*message([(T0, 1.0, 8.0, math.nan, math.nan, math.nan),
                                       (T0, 0.5, 14.0, 2.0, 370.0, 10.0)]))
    wind, swell = got.states[0].partitions
    assert wind.gamma == 3.3 and wind.spreading_s == 0.0 and math.isnan(wind.from_deg)
    assert swell.from_deg == 10.0 and swell.gamma == 2.0    # compass, wrapped


@pytest.mark.parametrize('dims_, data, words', [
    ([('row', 1, 6)], [T0, 1, 8, 3.3, 0, 0], 'is not'),
    ([('row', 1, 6), ('hs_m,tp_s,gamma,from_deg,spreading_s', 5, 5)], [T0, 1, 8, 3.3, 0],
     FORECAST_COLUMNS),
    (dims(2), [T0, 1, 8, 3.3, 0, 0], 'data has 6 values; the layout says 2 x 6'),
    (dims(0), [T0], '0 rows; expected 1 to 4096'),
    (dims(MAX_FORECAST_ROWS + 1), [0.0], f'{MAX_FORECAST_ROWS + 1} rows'),
    (dims(1), [], 'empty forecast message'),
    ([('x' * 300, 1, 6), (FORECAST_COLUMNS, 6, 6)], [T0, 1, 8, 3.3, 0, 0], '300 characters'),
])
def test_a_layout_that_is_not_the_documented_one_is_refused(dims_, data, words):
    with pytest.raises(InputError, match='^wave_forecast: ') as err:
        read_wave_forecast(dims_, data)
    assert words in str(err.value)


@pytest.mark.parametrize('rows, words', [
    ([(math.nan, 1, 8, 3.3, 0, 0)], 'row 0: the time is not a finite time'),
    ([(math.inf, 1, 8, 3.3, 0, 0)], 'row 0: the time is not a finite time'),
    ([(T0, 1, 8, 3.3, 0, 0), (T0 - 1, 1, 8, 3.3, 0, 0)], 'row 1: the time goes back'),
    ([(T0, 0, 8, 3.3, 0, 0)], 'row 0: hs_m 0.0 is not a number above 0'),
    ([(T0, 1, math.nan, 3.3, 0, 0)], 'row 0: tp_s nan is not a number above 0'),
    ([(T0, 1, 8, 3.3, math.inf, 0)], 'row 0: direction inf deg is not a finite heading'),
    ([(T0, 1, 8, 3.3, 0, -1)], 'row 0: spreading -1.0 is not a cos-2s exponent'),
    ([(T0, 1, 8, 3.3, 0, 0)] * 17, 'row 16: more than 16 partitions at one time'),
    ([(T0, 1, 8, 3.3, 0, 0), (T0 + 11 * 86400, 1, 8, 3.3, 0, 0)],
     'row 1: the forecast spans 11 days; at most 10 days are read'),
])
def test_a_bad_row_is_refused_naming_it(rows, words):
    with pytest.raises(InputError, match='^wave_forecast row |^wave_forecast: ') as err:
        read_wave_forecast(*message(rows))
    assert words in str(err.value)


def test_the_rows_share_their_checks_with_the_csv_reader(tmp_path):
    """The same bad value gives the same sentence after its place (one set of checks)."""
    path = tmp_path / 'f.csv'
    path.write_text('time_utc,hs_m,tp_s,gamma,from_deg,spreading_s\n'
                    '2026-12-22T06:00Z,1,8,3.3,0,200\n', encoding='utf-8')
    with pytest.raises(SpectrumError) as from_csv:
        read_forecast_csv(str(path))
    with pytest.raises(InputError) as from_message:
        read_wave_forecast(*message([(T0, 1, 8, 3.3, 0, 200)]))
    assert str(from_csv.value).split('line 2', 1)[1] == \
        str(from_message.value).split('row 0', 1)[1]


def test_utc_text_is_the_calendar_s():
    assert utc_text(T0) == '2026-12-22T06:00:00Z'
    assert utc_text(951782400.0) == '2000-02-29T00:00:00Z'
    assert utc_text(-1.5) == '1969-12-31T23:59:58Z'
    assert clock_text(T0 + 8 * H, T0) == '14:00'
    assert clock_text(T0 + 20 * H, T0) == '23 Dec 02:00'


def _forecast(hours=48):
    return forecast_of_rows([(i, T0 + i * H, _part()) for i in range(hours + 1)], 'test')


def _part():
    from fc_monitor.assessment.directional import SeaPartition
    return SeaPartition(1.0, 8.0, 3.3, 200.0, 4.0)


def _start(hour, go, utilisation):
    g = Governing('lift', 'hook_x', T0 + (hour + 1) * H, utilisation, 1.0,
                  1.0 / utilisation, 180.0, 20.0, 240.0)
    return StartDecision(T0 + hour * H, go, g, None)


def _window(windows):
    """Return the window of a 4 h plan going at the hours of ``windows`` (first, last)."""
    go = {h for first, last in windows for h in range(first, last + 1)}
    starts = tuple(_start(h, h in go, 0.5 if h in go else 0.9) for h in range(45)) + tuple(
        StartDecision(T0 + h * H, False, None, None, 'the forecast ends') for h in range(45, 49))
    return WeatherWindow('test lift', 0.85, 4 * H, 240.0, T0, T0 + 48 * H, 49,
                         tuple(Window(T0 + a * H, T0 + b * H + 4 * H, b - a + 1)
                               for a, b in windows), starts)


def _state(window):
    state = WeatherState('/wave_forecast', max_age_s=12 * H)
    state.on_forecast(T0, _forecast())
    request = state.request(PLAN, 'settings', 240.0)
    assert request is not None and request.heading_deg == 240.0
    assert state.apply(request.key, window, '')
    return state


def test_in_a_window_the_sentence_says_until_when_and_what_ends_it():
    state = _state(_window([(0, 3), (10, 20)]))
    s = state.status(T0 + 1 * H, 'hw', PLAN)
    assert s.level == Level.OK
    assert s.message == ('Weather window: within limits until 13:00 UTC (forecast of 06:00, '
                         'alpha 0.85).')
    v = dict(s.values)
    assert v['state'] == IN_WINDOW and v['window_start_utc'] == '2026-12-22T06:00:00Z'
    assert v['window_end_utc'] == '2026-12-22T13:00:00Z' and v['window_starts'] == '4'
    assert v['governing_start_utc'] == '2026-12-22T10:00:00Z'   # the first no-go after it
    assert v['governing_go'] == 'false' and v['governing_utilisation'] == '0.9'
    assert state.sentence(T0 + 1 * H, PLAN) == s.message


def test_between_windows_the_next_one_and_after_them_none():
    state = _state(_window([(0, 3), (10, 20)]))
    s = state.status(T0 + 8 * H, 'hw', PLAN)
    assert s.level == Level.WARN and dict(s.values)['state'] == NEXT_WINDOW
    assert s.message == ('Weather window: next window 16:00 to 23 Dec 06:00 UTC (forecast of '
                         '06:00, alpha 0.85).')
    late = _state(_window([(0, 3)]))
    late.max_age_s = 86400.0
    s = late.status(T0 + 9 * H, 'hw', PLAN)
    assert dict(s.values)['state'] == NO_WINDOW and s.level == Level.WARN
    assert s.message == ('Weather window: no weather window in the forecast to 24 Dec 06:00 '
                         'UTC (forecast of 06:00, alpha 0.85).')
    assert dict(s.values)['governing_start_utc'] == '2026-12-22T15:00:00Z'


def test_a_window_that_runs_to_the_forecast_s_end_is_closed_by_its_end():
    state = _state(_window([(40, 44)]))
    state.max_age_s = 10 * 86400.0
    v = dict(state.status(T0 + 41 * H, 'hw', PLAN).values)
    assert v['governing_start_utc'] == '2026-12-24T03:00:00Z'
    assert v['governing_reason'] == 'the forecast ends'


def test_a_forecast_too_old_or_past_is_stale_and_says_why():
    state = _state(_window([(0, 3)]))
    s = state.status(T0 + 12 * H + 1, 'hw', PLAN)
    assert s.level == Level.STALE and dict(s.values)['state'] == STALE
    assert 'the forecast of 06:00 is 12 h old, more than forecast_max_age_s (12 h)' in s.message
    state.max_age_s = 10 * 86400.0
    s = state.status(T0 + 48 * H + 1, 'hw', PLAN)
    assert s.level == Level.STALE
    assert s.message == ('Weather window: the forecast of 22 Dec 06:00 is past (its last time '
                         '06:00 UTC).')
    assert state.status(T0 + 48 * H, 'hw', PLAN).level != Level.STALE


def test_waiting_no_plan_working_failed_and_a_superseded_answer():
    state = WeatherState('/wave_forecast')
    assert dict(state.status(T0, 'hw', PLAN).values)['state'] == WAITING
    assert state.sentence(T0, PLAN) == ''
    state.on_forecast(T0, _forecast())
    assert state.request(None, 'settings', math.nan) is None
    assert dict(state.status(T0, 'hw', None).values)['state'] == NO_PLAN
    first = state.request(PLAN, 'settings', math.nan)
    assert first.heading_deg is None and state.request(PLAN, 'settings', math.nan) is None
    assert dict(state.status(T0, 'hw', PLAN).values)['state'] == WORKING
    state.on_forecast(T0 + H, _forecast())
    second = state.request(PLAN, 'settings', math.nan)
    assert not state.apply(first.key, _window([(0, 3)]), '')     # a newer one was asked
    assert dict(state.status(T0, 'hw', PLAN).values)['state'] == WORKING
    assert state.apply(second.key, None, 'ConfigurationError: no contingency_s')
    s = state.status(T0 + H, 'hw', PLAN)
    assert s.level == Level.WARN and 'could not be planned: ConfigurationError' in s.message


def test_a_refusal_is_counted_and_the_last_good_window_stays():
    state = _state(_window([(0, 3)]))
    before = state.status(T0 + H, 'hw', PLAN)
    state.refuse('wave_forecast row 3: the time goes back')
    after = dict(state.status(T0 + H, 'hw', PLAN).values)
    assert after['refused'] == '1' and after['last_refusal'].endswith('goes back')
    assert after['window_end_utc'] == dict(before.values)['window_end_utc']


def test_compass_directions_are_placed_off_the_bow_as_docs_planning_md_says():
    """from_deg 330 and a bow heading 240: 90 deg clockwise off the bow, from starboard."""
    from fc_monitor.assessment.directional import SeaPartition
    from fc_monitor.assessment.forecast import relative_partitions
    from_starboard = relative_partitions([SeaPartition(1.0, 8.0, 3.3, 330.0, 0.0)], 240.0)[0]
    assert from_starboard.from_deg == 270.0          # the response's: 90 from port
    head_on = relative_partitions([SeaPartition(1.0, 8.0, 3.3, 240.0, 0.0)], 240.0)[0]
    assert head_on.from_deg == 0.0
