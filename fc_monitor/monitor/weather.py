"""
The node's weather window (issue 23): the latest forecast, its window, what the alert says.

A ``wave_forecast`` message (:func:`fc_monitor.monitor.inputs.read_wave_forecast`) and the
lift plan of ``plan_file`` give the weather window of ``fc-monitor window``
(:func:`fc_monitor.response.window.plan_window`, 2.6-5 s for 10 days hourly): the adapter
works it out where it likes (the live node in a process of its own) for a
:class:`WeatherRequest` (:func:`work_out_weather`) and hands the :class:`WeatherWindow`
back. :class:`WeatherState` keeps the latest good forecast and window and says, at any
time, the ``fc_monitor: weather window`` status: the current window (the first whose end
is still ahead), its start and end, what governs, and the sentence the operator's alert
ends with ("Weather window: within limits until 14:00 UTC (forecast of 06:00, alpha
0.85)."). A forecast whose times are all past, or whose first time is more than
``forecast_max_age_s`` behind the time, is STALE. Directions: the forecast's ``from_deg``
is the compass direction the waves come from; ``barge_heading_deg`` the bow's compass
heading (NaN: the worst heading at every time), as ``fc-monitor window --heading``.
Pure: time is passed in, no clock, no ROS.
"""

from dataclasses import dataclass
import math
from typing import Any, Optional, Tuple

from fc_monitor.assessment import Level
from fc_monitor.assessment.forecast import Forecast, utc_fields, utc_text
from fc_monitor.model.configuration import Configuration
from fc_monitor.monitor.ledger import bounded
from fc_monitor.monitor.status import Status
from fc_monitor.response import ResponseSettings
from fc_monitor.response.plan import LiftPlan
from fc_monitor.response.window import plan_window, StartDecision, Window

STATUS_WEATHER = 'fc_monitor: weather window'
#: the states of the window, key ``state`` of the status
WAITING, NO_PLAN, WORKING, FAILED, STALE, IN_WINDOW, NEXT_WINDOW, NO_WINDOW = (
    'waiting', 'no_plan', 'working_out', 'failed', 'stale', 'in_window', 'next_window',
    'no_window')
#: the configuration of a plan without steps (``fc-monitor window`` without ``--slew``)
PLAN_WITHOUT_STEPS = Configuration(180.0, None)
_MONTHS = ('Jan', 'Feb', 'Mar', 'Apr', 'May', 'Jun', 'Jul', 'Aug', 'Sep', 'Oct', 'Nov',
           'Dec')


@dataclass(frozen=True)
class WeatherRequest:
    """A window the monitor asks for: what it answers (``key``) and what the work needs."""

    key: Any                     # (forecast number, plan, response settings, heading)
    forecast: Forecast
    plan: LiftPlan
    settings: ResponseSettings
    heading_deg: Optional[float]  # the bow's compass heading; None: the worst at each time


@dataclass(frozen=True)
class WeatherWindow:
    """What the work gives back: the plan's windows and starts in one forecast."""

    plan: str
    alpha: float
    t_r_s: float
    heading_deg: Optional[float]
    first_s: float               # the forecast's first and last times, s since the epoch
    last_s: float
    times: int
    windows: Tuple[Window, ...]
    starts: Tuple[StartDecision, ...]


def work_out_weather(request: WeatherRequest, model: Any) -> WeatherWindow:
    """
    Return the weather window of a request (pure; 2.6-5 s of numpy for 10 days hourly).

    The same call as ``fc-monitor window FORECAST --plan PLAN`` (``--heading`` the
    request's heading, no ``--start``), so that the node's window is the command's.

    Raises
    ------
    fc_monitor.errors.FcMonitorError
        The plan cannot be planned (no alpha, no contingency_s, ...; the caller says it).

    """
    f = request.forecast
    result = plan_window(model, request.plan, f, request.settings, request.heading_deg,
                         None, PLAN_WITHOUT_STEPS)
    return WeatherWindow(result.plan_name, float(result.alpha), float(result.t_r_s),
                         result.heading_deg, f.states[0].time_s, f.states[-1].time_s,
                         len(f.states), tuple(result.windows), tuple(result.starts))


def clock_text(time_s: float, now_s: float) -> str:
    """Return '14:00' for a time on the day (UTC) of ``now_s``, else '23 Dec 14:00'."""
    y, mo, d, h, mi, _ = utc_fields(time_s)
    if utc_fields(now_s)[:3] == (y, mo, d):
        return f'{h:02d}:{mi:02d}'
    return f'{d} {_MONTHS[mo - 1]} {h:02d}:{mi:02d}'


def hours_text(seconds: float) -> str:
    """Return a duration in hours for a sentence: '14.5 h'."""
    return f'{seconds / 3600.0:.3g} h'


class WeatherState:
    """
    The latest good forecast, the window worked out for it, and what they say at a time.

    Parameters
    ----------
    topic : str
        The forecast's topic, named in the sentences.
    max_age_s : float
        A forecast whose first time is more than this behind the time is STALE, s (the
        parameter ``forecast_max_age_s``).

    """

    def __init__(self, topic: str = 'wave_forecast', max_age_s: float = 43200.0) -> None:
        self.topic = topic
        self.max_age_s = max_age_s
        self.forecast: Optional[Forecast] = None
        self.forecasts = 0                     # forecasts taken
        self.refused = 0
        self.last_refusal = ''
        self.received_s: Optional[float] = None
        self.asked: Any = None                 # the key of the latest request
        self.key: Any = None                   # what :attr:`window` answers
        self.window: Optional[WeatherWindow] = None
        self.error = ''                        # why the latest request failed

    # -- what comes in ----------------------------------------------------------------

    def on_forecast(self, time_s: float, forecast: Forecast) -> None:
        """Take a forecast read and checked (it replaces the one before)."""
        self.forecast = forecast
        self.forecasts += 1
        self.received_s = time_s

    def refuse(self, reason: str) -> None:
        """Count a forecast refused; the last good one and its window stay."""
        self.refused += 1
        self.last_refusal = bounded(reason)

    def request(self, plan: Optional[LiftPlan], settings: ResponseSettings,
                heading_deg: float) -> Optional[WeatherRequest]:
        """Return the window to work out now, if the forecast or the settings changed."""
        if self.forecast is None or plan is None:
            return None
        heading = None if math.isnan(heading_deg) else float(heading_deg) % 360.0
        key = (self.forecasts, plan, settings, heading)
        if key == self.asked:
            return None
        self.asked = key
        return WeatherRequest(key, self.forecast, plan, settings, heading)

    def apply(self, key: Any, window: Optional[WeatherWindow], failed: str) -> bool:
        """Take what the work gave for ``key``; return whether it answers the latest ask."""
        if key != self.asked:
            return False                        # superseded by a newer forecast or plan
        self.key = key
        if window is None:
            self.error = bounded(failed or 'the weather window could not be worked out')
            self.window = None
        else:
            self.window, self.error = window, ''
        return True

    # -- what it says -------------------------------------------------------------------

    def status(self, time_s: float, hardware_id: str, plan: Optional[LiftPlan]) -> Status:
        """Return the ``fc_monitor: weather window`` status at ``time_s``."""
        counts = (('forecasts', str(self.forecasts)), ('refused', str(self.refused)),
                  ('last_refusal', self.last_refusal))
        f = self.forecast
        if f is None:
            return Status(Level.STALE, STATUS_WEATHER, f'Weather window: waiting for a '
                          f'forecast on {self.topic}.', hardware_id,
                          (('state', WAITING),) + counts)
        issued = clock_text(f.states[0].time_s, time_s)
        about = (('forecast_utc', utc_text(f.states[0].time_s)),
                 ('forecast_last_utc', utc_text(f.states[-1].time_s)),
                 ('forecast_times', str(len(f.states))))
        if plan is None:
            return Status(Level.WARN, STATUS_WEATHER, f'Weather window: no lift plan '
                          f'(parameter plan_file) to check the forecast of {issued} '
                          f'against.', hardware_id, (('state', NO_PLAN),) + about + counts)
        stale = self._stale(f, time_s)
        if stale:
            return Status(Level.STALE, STATUS_WEATHER, f'Weather window: {stale}.',
                          hardware_id, (('state', STALE),) + about + counts)
        w = self.window
        if self.key != self.asked or (w is None and not self.error):
            return Status(Level.STALE, STATUS_WEATHER, f'Weather window: working out the '
                          f'forecast of {issued}.', hardware_id,
                          (('state', WORKING),) + about + counts)
        if w is None:
            return Status(Level.WARN, STATUS_WEATHER, f'Weather window: the forecast of '
                          f'{issued} could not be planned: {self.error}', hardware_id,
                          (('state', FAILED), ('error', self.error)) + about + counts)
        return self._window_status(w, time_s, hardware_id, issued, about + counts)

    def sentence(self, time_s: float, plan: Optional[LiftPlan]) -> str:
        """Return the sentence the alert ends with ('' before the first forecast)."""
        if self.forecast is None:
            return ''
        return self.status(time_s, '', plan).message

    def _stale(self, f: Forecast, time_s: float) -> str:
        first, last = f.states[0].time_s, f.states[-1].time_s
        if time_s > last:
            return (f'the forecast of {clock_text(first, time_s)} is past (its last time '
                    f'{clock_text(last, time_s)} UTC)')
        age = time_s - first
        if age > self.max_age_s:
            return (f'the forecast of {clock_text(first, time_s)} is {hours_text(age)} old, '
                    f'more than forecast_max_age_s ({hours_text(self.max_age_s)})')
        return ''

    def _window_status(self, w: WeatherWindow, time_s: float, hardware_id: str,
                       issued: str, extra: tuple) -> Status:
        current = next((x for x in w.windows if x.end_s > time_s), None)
        basis = f'(forecast of {issued}, alpha {w.alpha:g})'
        if current is None:
            level, state = Level.WARN, NO_WINDOW
            text = (f'no weather window in the forecast to {clock_text(w.last_s, time_s)} '
                    f'UTC {basis}')
            governs = _start_at(w.starts, time_s)
        else:
            governs = _closing(w.starts, current)
            end = clock_text(current.end_s, time_s)
            if current.start_s <= time_s:
                level, state = Level.OK, IN_WINDOW
                text = f'within limits until {end} UTC {basis}'
            else:
                level, state = Level.WARN, NEXT_WINDOW
                text = (f'next window {clock_text(current.start_s, time_s)} to {end} UTC '
                        f'{basis}')
        values = [('state', state), ('plan', w.plan), ('alpha', repr(w.alpha)),
                  ('t_r_s', repr(w.t_r_s)),
                  ('heading_deg', 'worst' if w.heading_deg is None else repr(w.heading_deg)),
                  ('windows', str(len(w.windows)))]
        if current is not None:
            values += [('window_start_utc', utc_text(current.start_s)),
                       ('window_end_utc', utc_text(current.end_s)),
                       ('window_hours', repr(current.hours)),
                       ('window_starts', str(current.starts))]
        values += _governing_values(governs)
        return Status(level, STATUS_WEATHER, f'Weather window: {text}.', hardware_id,
                      tuple(values) + extra)


def _closing(starts: Tuple[StartDecision, ...], window: Window) -> Optional[StartDecision]:
    """Return the start that ends a window: the first no-go start after its go starts."""
    inside = [s for s in starts if window.start_s <= s.time_s]
    go_seen = 0
    for s in inside:
        if s.go:
            go_seen += 1
        elif go_seen:
            return s
    return None


def _start_at(starts: Tuple[StartDecision, ...], time_s: float) -> Optional[StartDecision]:
    """Return the start decision in force at a time: the latest start at or before it."""
    before = [s for s in starts if s.time_s <= time_s]
    return before[-1] if before else (starts[0] if starts else None)


def _governing_values(s: Optional[StartDecision]) -> list:
    if s is None:
        return []
    values = [('governing_start_utc', utc_text(s.time_s)),
              ('governing_go', 'true' if s.go else 'false')]
    g = s.governing
    if g is None:
        return values + [('governing_reason', s.reason)]
    return values + [('governing_step', g.step), ('governing_response', g.response),
                     ('governing_time_utc', utc_text(g.time_s)),
                     ('governing_utilisation', repr(float(g.utilisation))),
                     ('governing_hs_m', repr(float(g.hs_m))),
                     ('governing_allowable_hs_m', repr(float(g.allowable_hs_m)))]
