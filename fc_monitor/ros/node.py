"""
The live ROS 2 node ``fc_monitor``: a thin adapter around :class:`Monitor`.

Subscriptions hand each message, with the time it was received, to the pure
core; what the core says changed is published and logged. The node adds no
physics and no decisions of its own.

The executor stamps every input with the time it was received and queues it for the
decisions, which a thread of their own makes in arrival order with the monitor bag
replay runs (:mod:`fc_monitor.ros.decision_thread`): the natural frequencies, the alert,
``~/response`` and ``/diagnostics`` are published from there, and the inputs logged as
they are taken. The monitor decides on the newest state (a configuration at most every
``decision_period_s``, a new sea at most every ``sea_decision_period_s``), so the work
per second is bounded whatever the input rate; the executor's watchdog asks for a
decision that waits once it is due, and says in the alert itself (STALE, "decisions N s
behind") when the decisions fall more than :data:`LAG_ALERT_S` behind the inputs.

What arrives from outside is bounded before anything reads it: an input whose
serialized size exceeds :data:`MAX_INPUT_BYTES` is refused unread, CDR that does
not deserialize is refused, and every reason quotes at most a few dozen
characters of a message (see :mod:`fc_monitor.monitor.inputs`). The decision log is
serialized and written by a thread of its own (:mod:`fc_monitor.ros.log_writer`).
The advice on limits is worked out in a process of its own
(:mod:`fc_monitor.ros.advice_process`) and applied by the decisions when it arrives.

Measured motions (issue 24, docs/measured.md): ``barge/imu`` and ``load/imu``
(sensor_msgs/Imu) are bounded and read like the other inputs, taken by the decisions
into :class:`fc_monitor.monitor.measured.MeasuredState` (never touching the monitor's
decisions), and each full window is identified in a second worker process of the same
kind; ``~/measured`` and ``fc_monitor: measured`` say what it found, a drift is a WARN
in ``fc_monitor: model``. Each window's result is logged and then handed to the monitor
at that log time, as replay applies it (:meth:`MonitorNode._window_into_monitor`): the
drift and the measured roll damping in the alert's sentence, the sea estimated from the
barge's motion while no wave spectrum is fresh.
"""

from dataclasses import replace
import datetime
import os
from pathlib import Path
import sys
from typing import Any, Dict, List, NamedTuple, Optional, Sequence

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from fc_monitor.assessment import Level
from fc_monitor.assessment.resonance_advice import advise_sentence
from fc_monitor.errors import FcMonitorError, InputError
from fc_monitor.log import DecisionLog
from fc_monitor.model import load_model
from fc_monitor.model.checks import load_mass_warning
from fc_monitor.monitor.core import flush_all, Monitor, Update
from fc_monitor.monitor.inputs import read_wave_forecast
from fc_monitor.monitor.measured import measured_settings, MeasuredState
from fc_monitor.monitor.settings import (BY_NAME, check_value, MonitorSettings, resolve,
                                         settings_from_values)
from fc_monitor.monitor.weather import WeatherState
from fc_monitor.response import has_excitation
from fc_monitor.ros import messages, outputs, parameters
from fc_monitor.ros.advice_process import (ADVICE_MALLOC, ADVICE_NICENESS, AdviceProcess,
                                           work_weather, work_window)
from fc_monitor.ros.cdr import header_stamp_s, joint_state_fields
from fc_monitor.ros.decision_thread import DecisionThread, STOP_TIMEOUT_S
from fc_monitor.ros.log_writer import LogWriter
from fc_monitor.ros.outputs import INPUTS, OUTPUTS
from fc_monitor.ros.parameters import NODE_NAME
from fc_monitor.ros.transport import Transport
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.logging import LoggingSeverity
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray

#: a serialized input message larger than this is refused without being read, bytes
#: (the largest valid spectrum, 4096 bins, is about 64 KiB; a crane's joint state < 20 KiB)
MAX_INPUT_BYTES = 256 * 1024
#: the decision log's record of the parameters: a DiagnosticStatus on ``~/parameters``
#: (logged, not published) whose message is ``start`` (the values the node started
#: with) or ``changed`` (an accepted change), one key-value per parameter. Not
#: rcl_interfaces/ParameterEvent: rosbags cannot read Fast-CDR's ParameterValue.
PARAMETERS_STATUS = 'fc_monitor: parameters'
#: what the decisions could not decide before the node stopped: a DiagnosticStatus on
#: ``~/undecided`` (logged, not published)
UNDECIDED_STATUS = 'fc_monitor: undecided'
#: the executor's watchdog: how often it looks, s, and the decision lag it says in the
#: alert itself (STALE, "decisions N s behind"), s
WATCH_PERIOD_S = 0.02
LAG_ALERT_S = 2.0
#: how long a thread holds the interpreter before another that waits may run, s (Python's
#: default is 5 ms): the executor hands each input to the decisions thread, which must
#: not wait a whole default interval for it (the node's p99 latency, issue 20)
SWITCH_INTERVAL_S = 0.0005
#: an input handed to the decisions thread while it is idle: the executor waits at most
#: this long for its decision (a condition, the interpreter lock given up), s, so that the
#: executor's own loop does not hold the lock while the decision makes its way to the
#: outputs; a longer decision gets the executor back beside it (issue 20, BENCHMARKS.md)
HANDOVER_S = 0.002
#: a console line of one kind (an alert, a decision's failure, the log's trouble) is
#: printed at most this often, s; what it says is in /diagnostics and the log all along
CONSOLE_PERIOD_S = 1.0
#: the status of the measured motions' window worker (issue 24; in /diagnostics once an
#: IMU has spoken)
STATUS_WINDOWS = 'fc_monitor: measured windows'
#: the measured motions' inputs (issue 24), relative to the node's namespace
IMU_INPUTS = {'barge_imu': 'barge/imu', 'load_imu': 'load/imu'}
#: an Imu is 300-odd bytes; a larger message is refused unread
MAX_IMU_BYTES = 4096
#: the windows' worker runs numpy on one thread (its small matrices: BLAS's threads only
#: spin, 4 x the CPU time on a loaded machine; BENCHMARKS.md)
ONE_BLAS_THREAD = {'OPENBLAS_NUM_THREADS': '1', 'OMP_NUM_THREADS': '1',
                   'MKL_NUM_THREADS': '1'}
#: the advice on limits over every configuration (issue 23) takes 2-10 s on this 2-core
#: computer as loaded (BENCHMARKS.md), niced further than the other workers: longer
#: than this is taken for hung, s
ADVICE_TIMEOUT_S = 120.0
#: the weather window of a 10-day forecast takes 2.6-5 s; niced on a busy computer it may
#: take several times that: a computation longer than this is taken for hung, s
WEATHER_TIMEOUT_S = 120.0
_LEVEL_NAMES = {DiagnosticStatus.OK: 'OK', DiagnosticStatus.WARN: 'WARN',
                DiagnosticStatus.ERROR: 'ERROR', DiagnosticStatus.STALE: 'STALE'}

__all__ = ['MonitorNode', 'main', 'default_log_dir', 'MAX_INPUT_BYTES', 'NODE_NAME',
           'PARAMETERS_STATUS']


def default_log_dir() -> Path:
    """Return where the decision log goes by default: ``$ROS_HOME/fc_monitor``."""
    ros_home = os.environ.get('ROS_HOME') or os.path.join(os.path.expanduser('~'), '.ros')
    return Path(ros_home) / 'fc_monitor'


class MonitorNode(Node):
    """
    The ``fc_monitor`` node: crane joint states and wave spectra in, alerts out.

    Every input taken and every output published also goes to the decision log
    (rosbag2 MCAP under the ``log_dir`` parameter), with the time the input was
    received; the log is its own diagnostic status, ``fc_monitor: log``, and the
    monitor goes on alerting whatever happens to it.

    Parameters
    ----------
    warnings : sequence of str
        Warnings found before the node started (a params file's unknown keys),
        logged and shown in ``fc_monitor: model``.
    **kwargs
        Passed to :class:`rclpy.node.Node` (``context``, ``parameter_overrides``, ...).

    """

    def __init__(self, warnings: Sequence[str] = (), **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self._guard_clock()
        self.add_pre_set_parameters_callback(parameters.as_doubles)
        self._declare_parameters()
        model_file = self.get_parameter('model_file').value
        self._model = load_model(model_file or None)
        settings = self._settings_from({})
        self.monitor = Monitor(self._model, settings, advisor=advise_sentence)
        self._warnings = list(warnings) + self._unknown_overrides()
        for warning in self._warnings:
            self.get_logger().warning(warning)
        self.monitor.config_warnings = tuple(self._warnings)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._outputs = {key: self._publisher(out.msg_class, out.name, out.qos)
                         for key, out in OUTPUTS.items()}
        self.transport = Transport(self, self.get_parameter('joint_state_expected_hz').value)
        for key, topic in INPUTS.items():
            self.create_subscription(
                topic.msg_class, topic.name,
                lambda data, info, k=key: self._on_input(k, data, info),
                topic.qos, raw=True, event_callbacks=self.transport.event_callbacks(key))
        self.topics = {key: self.resolve_topic_name(topic.name)
                       for key, topic in INPUTS.items()}
        self.topics.update({key: pub.topic_name for key, pub in self._outputs.items()})
        self.topics['parameters'] = self.get_fully_qualified_name().rstrip('/') + '/parameters'
        self.topics['undecided'] = self.get_fully_qualified_name().rstrip('/') + '/undecided'
        self._diagnostics_due = False
        # the decisions, in arrival order, on a thread of their own; /diagnostics of a
        # change goes out from there once the input that made it has been decided
        self._decisions = DecisionThread(self._decide, self._decision_problem)
        self._diagnostics_guard = self.create_guard_condition(
            lambda: self._decisions.put(('diagnostics', self._now(), None, None)))
        # advice on limits (0.4-0.9 s of numpy, 2-10 s with the product of every
        # configuration, on one BLAS thread: its small matrices) in a process of its
        # own: on a thread it would hold the GIL while joint states wait; its result is
        # taken by the decisions when it arrives (the guard stamps it on the executor, so that the
        # decisions' times keep the executor's order). Only a model with wave excitation.
        self._advice_guard = self.create_guard_condition(
            lambda: self._decisions.put(('advice', self._now(), None, None)))
        self._advice = AdviceProcess(self._model, notify=self._advice_guard.trigger,
                                     warn=self._advice_warning,
                                     environment={**ONE_BLAS_THREAD, **ADVICE_MALLOC},
                                     niceness=ADVICE_NICENESS, timeout_s=ADVICE_TIMEOUT_S)
        self._start_measured()
        self._start_weather()
        self.log = self._open_log()
        # the timer runs on the steady clock: a ROS clock that steps back (NTP, /clock)
        # does not stop /diagnostics and the staleness check
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.get_parameter('diagnostics_period_s').value, self._on_timer,
                          clock=steady)
        # the decision that waits is made at its due time even when no input comes, and
        # decisions that fall behind are said in the alert itself (the watchdog)
        self._due_s: Optional[float] = None       # set by the decisions thread
        self._flush_asked: Optional[float] = None
        self._behind: Optional[float] = None      # the lag said in the alert, s
        self._last_alert: Any = None              # the alert message last published
        self.create_timer(WATCH_PERIOD_S, self._on_watch, clock=steady)

        self._view = self._start_view()     # issue 25: None unless view_port is set

    def _publisher(self, msg_class: Any, name: str, qos: Any) -> Any:
        """
        Return a publisher without rclpy's default QoS event handlers.

        By default each publisher gets two (an incompatible QoS and an incompatible type
        seen on the subscribers' side, logged): each is one more entity the executor's
        Python loop puts in its wait set at every turn (the node's 9 publishers: 18 of
        its 37; a turn with nothing ready 0.37-0.41 ms with them, 0.28-0.29 ms without). A
        subscriber that asks for what the node does not offer says so in its own log.
        """
        return self.create_publisher(msg_class, name, qos, event_callbacks=PublisherEventCallbacks(
            use_default_callbacks=False))

    def start_monitoring(self) -> None:
        """
        Publish the first alert and diagnostics, and start the decisions.

        Apart from the constructor, so that a stop that comes as soon as the first alert
        is out (Ctrl-C, SIGTERM) finds a node whose log :func:`main` closes and names.
        """
        now = self._now()
        self._log_parameters('start', [self.get_parameter(name) for name in
                                       sorted(parameters.DECLARED)], now)
        self._publish_alert(messages.status_message(self.monitor.alert(now[0])), now)
        self._publish('diagnostics', self._diagnostics(now[0]), now)
        where = f'; decision log in {self.log.folder}' if self.log.folder else ''
        self.get_logger().info(f'monitoring {self._model.name} ({self._model.source}){where}; '
                               f'{self.monitor.alert(now[0]).message}')
        warning = load_mass_warning(self._model)      # also in the fc_monitor: model status
        if warning:
            self.get_logger().warn(f'{self._model.source}: {warning}')
        self._decisions.start()     # from here on, only the decisions touch self.monitor

    def _start_measured(self) -> None:
        """Subscribe the IMUs; start the windows' worker (a model with wave excitation)."""
        values = {name: self.get_parameter(name).value for name in BY_NAME}
        self._measured = MeasuredState(measured_settings(values), self._model.gravity_m_s2)
        for key, name in IMU_INPUTS.items():
            self.create_subscription(Imu, name, lambda data, k=key: self._on_imu(k, data),
                                     qos_profile_sensor_data, raw=True)
            self.topics[key] = self.resolve_topic_name(name)
        self._measured_pub = self._publisher(DiagnosticStatus, '~/measured', outputs.LATCHED)
        self.topics['measured'] = self._measured_pub.topic_name
        self._sea_pub = self._publisher(Float64MultiArray, '~/estimated_sea', outputs.LATCHED)
        self.topics['estimated_sea'] = self._sea_pub.topic_name
        self._windows: Optional[AdviceProcess] = None
        if has_excitation(self._model):
            self._window_guard = self.create_guard_condition(
                lambda: self._decisions.put(('window', self._now(), None, None)))
            self._windows = AdviceProcess(self._model, notify=self._window_guard.trigger,
                                          warn=self._advice_warning, task=work_window,
                                          environment=ONE_BLAS_THREAD, start_now=False,
                                          name=STATUS_WINDOWS, what='Measured-motion windows')

    # -- the weather window (issue 23) ----------------------------------------------

    def _start_weather(self) -> None:
        """Make ``~/weather_window`` and the guard of the windows' results (worker: later)."""
        self._weather = WeatherState(self.topics['wave_forecast'],
                                     self.get_parameter('forecast_max_age_s').value)
        self._weather_pub = self._publisher(DiagnosticStatus, '~/weather_window', outputs.LATCHED)
        self.topics['weather_window'] = self._weather_pub.topic_name
        self._weather_said: Any = None            # the status last published
        self._weather_guard = self.create_guard_condition(
            lambda: self._decisions.put(('weather', self._now(), None, None)))
        # the worker starts with the node when it has a plan (spawning it costs 0.6-0.7 s
        # of the caller's time); without one, at the first forecast that has a plan
        self._weather_worker: Optional[AdviceProcess] = None
        if has_excitation(self._model) and self.get_parameter('plan_file').value:
            self._weather_worker = self._new_weather_worker()

    def _new_weather_worker(self) -> AdviceProcess:
        return AdviceProcess(self._model, notify=self._weather_guard.trigger,
                             warn=self._advice_warning, task=work_weather,
                             environment=ONE_BLAS_THREAD, timeout_s=WEATHER_TIMEOUT_S)

    def _decide_weather(self, kind: str, t, data, raw) -> None:
        """Take a forecast, a refusal or a worked-out window (decisions thread)."""
        state = self._weather
        if kind == 'weather':
            for key, window, failed in self._weather_worker.take():
                state.apply(key, window, failed)
        else:
            if raw is not None:
                self._record('wave_forecast', raw, t[1])
            try:
                if kind == 'reject':
                    raise InputError(data[1])
                forecast = read_wave_forecast(*data, self.topics['wave_forecast'])
                if not has_excitation(self._model):
                    raise InputError(f'{self.topics["wave_forecast"]}: the model '
                                     f'{self._model.name} has no wave excitation data: no '
                                     'weather window (docs/planning.md)')
            except InputError as err:
                state.refuse(str(err))
                self.get_logger().warning(f'rejected a wave_forecast message: {err}; the last '
                                          'good forecast stays', throttle_duration_sec=60.0)
            else:
                state.on_forecast(t[0], forecast)
        self._follow_weather(t)
        if self._diagnostics_due:
            self._diagnostics_due = False
            now = max(self._now(), t)
            self._publish('diagnostics', self._diagnostics(now[0]), now)

    def _follow_weather(self, t) -> None:
        """Ask for the window the forecast or settings want; publish what it says now."""
        state, settings = self._weather, self.monitor.settings
        state.max_age_s = settings.forecast_max_age_s
        request = state.request(settings.plan, settings.response_settings(),
                                settings.barge_heading_deg)
        if request is not None:
            if self._weather_worker is None:
                self._weather_worker = self._new_weather_worker()
            self._weather_worker.submit(request)
        elif self._weather_worker is not None:
            failed = self._weather_worker.failed
            self._weather_worker.check()
            if self._weather_worker.failed > failed:     # hung: replaced, its request lost
                state.apply(state.asked, None, f'it took longer than {WEATHER_TIMEOUT_S:g} s '
                            '(the worker was replaced); the next forecast is tried again')
        if state.forecasts == 0 and state.refused == 0:
            return                                # nothing has come: nothing to say
        status = state.status(t[0], self._model.hardware_id, settings.plan)
        said = (status.level, status.message, status.values)
        if said != self._weather_said:
            self._weather_said = said
            msg = messages.status_message(status)
            try:
                self._weather_pub.publish(msg)
            except Exception:  # noqa: B902 - rcl's error once the context is shut down
                if self.context.ok():
                    raise
            self._record('weather_window', msg, t[1])     # replay applies it at this time
            self._diagnostics_due = True
        sentence = status.message if state.forecasts else ''
        self._handle(self.monitor.apply_weather(t[0], sentence), t, None)

    def _weather_status(self, time_s: float):
        """Return ``fc_monitor: weather window`` with its worker's counts (/diagnostics)."""
        status = self._weather.status(time_s, self._model.hardware_id,
                                      self.monitor.settings.plan)
        w = self._weather_worker
        if w is None:
            return status
        return replace(status, values=status.values + (
            ('worker_pid', '' if w.pid is None else str(w.pid)),
            ('worker_computed', str(w.computed)), ('worker_failed', str(w.failed)),
            ('worker_restarts', str(w.restarts)),
            ('worker_last_duration_s', '' if w.last_duration_s is None
             else f'{w.last_duration_s:.3g}')))

    def _guard_clock(self) -> None:
        """
        Refuse a /clock message no clock can take (negative seconds, nanoseconds past 1e9).

        rclpy's time source takes every /clock message (with ``use_sim_time``) and one with
        ``sec = -1`` raises inside the executor and ends the node; it is refused here,
        counted and shown in ``fc_monitor: inputs`` instead, and the clock keeps its time.
        """
        source = self._time_source
        take = source.clock_callback

        def guarded(msg) -> None:
            stamp = msg.clock
            if stamp.sec < 0 or not 0 <= stamp.nanosec < 1_000_000_000:
                self.transport.refuse_clock(f'/clock: a time of sec {stamp.sec}, nanosec '
                                            f'{stamp.nanosec} is not a time (refused)')
                return
            take(msg)

        source.clock_callback = guarded
        if source._clock_sub is not None:       # use_sim_time given at start: subscribed
            source._clock_sub.callback = guarded

    def _declare_parameters(self) -> None:
        # rclpy does not run the pre-set callback when it declares: an integer given
        # for a double (params file, -p) is made the double it means here; every value
        # is checked by the settings table first, with the sentence replay and
        # `fc-monitor run` use too
        overrides = self._parameter_overrides
        for p in parameters.as_doubles(list(overrides.values())):
            overrides[p.name] = p
        for name, p in overrides.items():
            if name in parameters.DECLARED:
                check_value(name, p.value)
        for name, default, descriptor in parameters.declarations():
            try:
                self.declare_parameter(name, default, descriptor)
            except ParameterException as err:   # the table and rclpy disagree: a defect
                raise FcMonitorError(f'parameter {name} is refused: {err}') from None

    def _unknown_overrides(self) -> List[str]:
        return [parameters.unknown_key_warning(name) for name in sorted(self._parameter_overrides)
                if name not in parameters.DECLARED and name not in parameters.ROS_OWN]

    # -- the executor: message in, frequencies out, the input queued for the decisions --

    def _on_input(self, key: str, data: bytes, info: Optional[dict] = None) -> None:
        t = self._now()
        self.transport.count(key, t[0], info)
        topic = self.topics[key]
        if len(data) > MAX_INPUT_BYTES:
            reason = (f'{topic}: a message of {len(data)} bytes is larger than the '
                      f'{MAX_INPUT_BYTES} bytes an input may be (not read, not logged)')
            self._decisions.put(('reject', t, (key, reason), None))
            return
        if key == 'joint_states':
            # read on the decisions thread (ros/cdr.py); one that waits there is replaced
            # by the next (the decisions are on the newest state: replaced ones are
            # counted, not logged), so the thread never falls behind a fast crane
            self._decisions.put((key, t, None, data), conflate=True, wait_s=HANDOVER_S)
            return
        try:
            msg = deserialize_message(data, INPUTS[key].msg_class)
        except Exception as err:  # noqa: B902 - whatever the deserializer refuses
            reason = f'{topic}: a message does not deserialize ({type(err).__name__})'
            self._decisions.put(('reject', t, (key, reason), data))
            return
        if key in ('wave_spectrum', 'wave_partitions', 'wave_forecast'):
            event = (messages.layout_dims(msg), msg.data)
        else:
            event = msg.data
        # logged by the decisions once taken: an input dropped here is never logged
        self._decisions.put((key, t, event, data), wait_s=HANDOVER_S,
                            costly=key in ('wave_spectrum', 'wave_partitions', 'wave_forecast'))
        if self._view is not None:         # issue 25: the operator's view (never blocks)
            self._view.offer(key, msg, t[1])

    def _on_imu(self, key: str, data: bytes) -> None:
        """Read an IMU message, bounded, for the decisions to take (issue 24)."""
        t = self._now()
        topic = self.topics[key]
        if len(data) > MAX_IMU_BYTES:
            reason = f'{topic}: a message of {len(data)} bytes is not an Imu (not read)'
            self._decisions.put(('imu_refused', t, (key, reason), None))
            return
        try:
            msg = deserialize_message(data, Imu)
        except Exception as err:  # noqa: B902 - whatever the deserializer refuses
            reason = f'{topic}: a message does not deserialize ({type(err).__name__})'
            self._decisions.put(('imu_refused', t, (key, reason), None))
            return
        o, a = msg.orientation, msg.linear_acceleration
        self._decisions.put(('imu', t, (key, (o.x, o.y, o.z, o.w), (a.x, a.y, a.z)), data))

    def _on_timer(self) -> None:
        t = self._now()
        self._decisions.put(('tick', t, self.transport.update(t[0], self.get_clock()), None))

    def _on_watch(self) -> None:
        """Ask for the decision that waits once due; say it in the alert when decisions lag."""
        t = self._now()
        due = self._due_s
        if due is not None and t[0] >= due and self._flush_asked != due:
            self._flush_asked = due
            self._decisions.put(('flush', t, None, None))
        lag = self._decisions.lag_s()
        if lag > LAG_ALERT_S:
            behind = self._behind
            if behind is None or lag >= behind + 1.0:     # said again as it grows
                self._behind = lag
                self._say_behind(lag, t)

    def _say_behind(self, lag: float, t) -> None:
        """Publish the alert as STALE: the decisions are ``lag`` s behind the inputs."""
        last = self._last_alert
        was = '' if last is None else (f' The last alert ({_LEVEL_NAMES.get(last.level, "?")}) '
                                       f'said: {last.message}')
        pending = self._decisions.pending
        msg = DiagnosticStatus(
            level=DiagnosticStatus.STALE, name=last.name if last is not None else '',
            hardware_id=self._model.hardware_id,
            message=(f'Decisions {lag:.1f} s behind the inputs ({pending} waiting): this '
                     f'alert may be out of date.{was}'),
            values=[KeyValue(key='decisions_behind_s', value=f'{lag:.3g}'),
                    KeyValue(key='decisions_pending', value=str(pending))])
        self.get_logger().error(msg.message, throttle_duration_sec=CONSOLE_PERIOD_S)
        self._publish('resonance_alert', msg, t)

    # -- the decisions (their own thread): the monitor, then its outputs ---------------

    def _decide(self, event: tuple) -> None:
        """Hand one input to the monitor and publish what it says (decisions thread)."""
        # the log's thread is woken once the outputs are out: it does not take the
        # interpreter from the decision on its way to them (issue 20)
        with self.log.deferred():
            self._decide_input(event)

    def _decide_input(self, event: tuple) -> None:
        kind, t, data, raw = event
        monitor = self.monitor
        if kind in ('imu', 'imu_refused', 'window'):
            self._decide_measured(kind, t, data, raw)     # the monitor's decisions untouched
            return
        self._decide_due(t[0])
        if kind in ('wave_forecast', 'weather') or (kind == 'reject'
                                                    and data[0] == 'wave_forecast'):
            self._decide_weather(kind, t, data, raw)      # issue 23
            return
        if kind == 'joint_states':
            kind, data = self._joint_state(raw, t)
            if kind == 'joint_states' and self._view is not None:     # issue 25
                self._view.offer('joint_states', _Joints(data[0], data[1]), t[1])
        if raw is not None:
            self._record(kind if kind != 'reject' else data[0], raw, t[1])
        if kind == 'joint_states':
            names, positions, stamp_s = data
            self._handle(monitor.on_joint_state(t[0], names, positions, stamp_s), t, kind)
        elif kind == 'wave_spectrum':
            self._handle(monitor.on_spectrum(t[0], *data), t, kind)
        elif kind == 'wave_direction':
            self._handle(monitor.on_wave_direction(t[0], data), t, kind)
        elif kind == 'wave_partitions':
            self._handle(monitor.on_wave_partitions(t[0], *data), t, kind)
        elif kind == 'reject':
            source, reason = data
            self._handle(monitor.reject(source, t[0], reason), t, source)
        elif kind == 'tick':
            level, problems, values = data
            pending, dropped, errors = self._decisions.counts()
            problems = list(problems)
            if errors:
                level = max(level, Level.WARN)
                problems.append(f'{errors} decision(s) failed, latest: '
                                f'{self._decisions.last_error}')
            if dropped:
                level = max(level, Level.WARN)
                problems.append(f'{dropped} input(s) dropped: the decisions fell behind')
            values = list(values) + [
                ('decisions_pending', str(pending)), ('decisions_dropped', str(dropped)),
                ('joint_states_conflated', str(self._decisions.conflated)),
                ('decision_errors', str(errors)),
                ('decision_lag_max_s', f'{self._decisions.take_lag():.3g}')]
            monitor.set_transport(level, problems, values)
            self._handle(monitor.tick(t[0]), t, None)
            if self._advice is not None:
                self._advice.check()
            if self._windows is not None:
                self._windows.check()
            self._diagnostics_due = True
        elif kind == 'advice':
            for key, advice, _failed in self._advice.take():   # a failure was logged
                if advice is not None:
                    self._handle(monitor.apply_advice(t[0], key, advice), t, None)
        elif kind == 'settings':
            self._handle(monitor.update_settings(data, t[0]), t, 'settings')
            self._diagnostics_due = True
        elif kind == 'diagnostics':
            self._diagnostics_due = True
        if kind in ('tick', 'settings'):
            self._follow_weather(t)        # issue 23: a window that ends, goes STALE
        if self._diagnostics_due:
            self._diagnostics_due = False
            now = self._now()
            time = max(now, t)             # never before the input just decided
            self._publish('diagnostics', self._diagnostics(time[0]), time)
        self._due_s = monitor.due_s
        if self._behind is not None and self._decisions.lag_s() < LAG_ALERT_S / 2:
            self._behind = None            # caught up: the alert says the truth again
            self.get_logger().info('the decisions have caught up with the inputs')
            now = self._now()
            self._publish_alert(messages.status_message(monitor.alert(now[0])), now)

    def _decide_due(self, time_s: float) -> None:
        """Make and publish what waited and is due by ``time_s``, each at its due time."""
        for flushed in flush_all(self.monitor, time_s):
            self._handle(flushed, (flushed.time_s, round(flushed.time_s * 1e9)), 'due')

    def _decide_measured(self, kind: str, t, data, raw) -> None:
        """Take an IMU sample or a window's result (decisions thread; issue 24)."""
        state = self._measured
        if kind == 'imu':
            key, orientation, acceleration = data
            self._record(key, raw, t[1])
            if self._windows is not None:
                self._windows.start()          # its first window: a window's time from now
            reason = state.on_imu(key, t[0], orientation, acceleration, self.topics[key])
            if reason:
                self.get_logger().warning(f'rejected a {key} message: {reason}',
                                          throttle_duration_sec=60.0)
        elif kind == 'imu_refused':
            key, reason = data
            state.refused[key] += 1
            state.last_refusal = reason
            self.get_logger().warning(reason, throttle_duration_sec=60.0)
        elif kind == 'window':
            changed = False
            for _key, result, failed in self._windows.take():
                state.apply(result, failed)
                changed = True
            if changed:
                self._window_into_monitor(t)
        if self._windows is not None:
            request = state.request(t[0], self.monitor.modes,
                                    self.monitor.settings.roll_damping_ratio,
                                    self.monitor.settings.formulation)
            if request is not None:
                self._windows.submit(request)
        if self._diagnostics_due:
            self._diagnostics_due = False
            now = self._now()
            self._publish('diagnostics', self._diagnostics(max(now, t)[0]), max(now, t))

    def _window_into_monitor(self, t) -> None:
        """
        Log a window's result and hand it to the monitor, in the order replay applies it.

        The roll damping change (``~/parameters``), ``~/measured`` (its ``alert_clause``:
        the drift and the calibration in the alert) and ``~/estimated_sea`` (the sea when
        no spectrum is fresh), each logged at ``t`` and then taken by the monitor at ``t``.
        """
        state, monitor = self._measured, self.monitor
        self._decide_due(t[0])                 # what waited, as replay does
        self._calibrate(t)
        self._publish_measured('measured', self._measured_message(t[0]), t)
        if state.result is not None:
            self._handle(monitor.on_model_check(t[0], state.alert_clause()), t, 'measured')
        sea = state.result.sea if state.result is not None else None
        if sea is not None and sea.spectrum is not None:
            msg = messages.spectrum_message(sea.spectrum.omega_rad_s, sea.spectrum.s_m2s_rad)
            self._publish_measured('estimated_sea', msg, t)
            self._handle(monitor.on_estimated_sea(t[0], messages.layout_dims(msg), msg.data,
                                                  self.topics['estimated_sea']),
                         t, 'estimated_sea')
        self._diagnostics_due = True

    def _calibrate(self, t) -> None:
        """Use the identified roll damping (roll_damping_source measured); log it."""
        settings = self.monitor.settings
        ratio = self._measured.calibrated(settings.roll_damping_ratio)
        if abs(ratio - settings.roll_damping_ratio) < 1e-4:
            return
        self.get_logger().info(f'roll damping ratio {settings.roll_damping_ratio:.3g} -> '
                               f'{ratio:.3g}, identified from the barge IMU '
                               f'(roll_damping_source measured)')
        # logged as a change (replay applies it at the same time: the same decisions),
        # with who made it (a key that is no parameter: replay passes it by)
        self._log_parameters('changed', [_Value('roll_damping_ratio', ratio),
                                         _Value('changed_by', 'barge/imu: '
                                                'roll_damping_source measured')], t)
        self._handle(self.monitor.update_settings(
            replace(settings, roll_damping_ratio=ratio), t[0]), t, 'settings')

    def _measured_message(self, time_s: float) -> DiagnosticStatus:
        status = self._measured.status(time_s, self._model.hardware_id,
                                       self.monitor.prediction)
        return messages.status_message(status)

    def _publish_measured(self, key: str, msg, t) -> None:
        try:
            (self._measured_pub if key == 'measured' else self._sea_pub).publish(msg)
        except Exception:  # noqa: B902 - rcl's error once the context is shut down
            if self.context.ok():
                raise
        self._record(key, msg, t[1])

    def _joint_state(self, data: bytes, t) -> tuple:
        """Return ('joint_states', (names, positions, stamp s)), or ('reject', (key, why))."""
        fields = joint_state_fields(data)
        if fields is None:                      # not plain CDR: rclpy's verdict
            try:
                msg = deserialize_message(data, INPUTS['joint_states'].msg_class)
            except Exception as err:  # noqa: B902 - whatever the deserializer refuses
                reason = (f'{self.topics["joint_states"]}: a message does not deserialize '
                          f'({type(err).__name__})')
                return 'reject', ('joint_states', reason)
            fields = (msg.name, msg.position)
        return 'joint_states', (fields[0], fields[1], header_stamp_s(data))

    def _handle(self, update: Update, t, source: Optional[str]) -> None:
        if not (update.decision or update.modes or update.alert or update.rejected
                or update.response):
            return                             # nothing changed: nothing to publish or ask
        if update.rejected and update.log_rejection:
            self.get_logger().warning(f'rejected a {source} message: {update.rejected} '
                                      f'(this reason is logged once a minute)')
        for key, msg in outputs.update_messages(self.monitor, update, self._stamp(),
                                                with_diagnostics=False):
            if key == 'resonance_alert':
                if self._behind is None:   # while behind, the watchdog's alert stands
                    self._publish_alert(msg, t)
            else:
                self._publish(key, msg, t)
        if source is not None and update.statuses_changed:
            self._diagnostics_due = True
        if update.alert is not None:
            self.get_logger().info(f'{update.alert.level.name}: {update.alert.message}',
                                   throttle_duration_sec=CONSOLE_PERIOD_S)
        request = self.monitor.advice_request()
        if request is not None:
            self._advice.submit(request)

    def _decision_problem(self, text: str) -> None:
        self.get_logger().error(text, throttle_duration_sec=CONSOLE_PERIOD_S)

    def _advice_warning(self, text: str) -> None:
        self.get_logger().warning(text, throttle_duration_sec=CONSOLE_PERIOD_S)
        self._diagnostics_soon()

    def destroy_node(self) -> None:
        """Stop the decisions, then the advice process (its computation is not waited for)."""
        self._decisions.stop()
        if self._advice is not None:
            self._advice.close()
        if self._windows is not None:
            self._windows.close()
        if self._weather_worker is not None:      # issue 23
            self._weather_worker.close()
        if self._view is not None:         # issue 25
            self._view.close()
        super().destroy_node()

    def _diagnostics_soon(self) -> None:
        """Publish /diagnostics soon, after the inputs queued before (any thread)."""
        self._diagnostics_guard.trigger()

    def _diagnostics(self, time_s: float):
        hw = self._model.hardware_id
        extra = (self.log.status(hw),)
        if self._advice is not None:
            extra += (self._advice.status(hw),)
        if self._view is not None:         # issue 25: fc_monitor: view
            extra += (self._view.status(hw),)
        if self._weather_said is not None:      # issue 23: once a forecast has come
            extra += (self._weather_status(time_s),)
        # issue 24: once an IMU has spoken, what the windows' worker did, its status, and
        # the drift in the model's (outputs.diagnostics, as replay writes them)
        state = self._measured
        if self._windows is not None and state.spoken:
            extra += (self._windows.status(hw),)
        return outputs.diagnostics(self.monitor, time_s, self._stamp(), extra,
                                   measured=state)

    # -- outputs and the log --------------------------------------------------------

    def _publish_alert(self, msg, t) -> None:
        self._last_alert = msg
        self._publish('resonance_alert', msg, t)

    def _publish(self, key: str, msg, t) -> None:
        try:
            self._outputs[key].publish(msg)
        except Exception:  # noqa: B902 - rcl's error once the context is shut down
            if self.context.ok():
                raise
            # SIGINT/SIGTERM shut the context down while a decision was published: it
            # still goes to the log, which is closed after the decisions have stopped
        self._record(key, msg, t[1])
        if self._view is not None:         # issue 25: the operator's view (never blocks)
            self._view.offer(key, msg, t[1])

    def _start_view(self):
        """Start the operator's view (issue 25) if ``view_port`` is set, else return None."""
        port = self.get_parameter('view_port').value
        if not port:
            return None                    # and fc_monitor.view is never imported
        from fc_monitor.view.server import LiveView
        return LiveView(self._model, port, self.get_parameter('view_address').value,
                        slew_joint=self.get_parameter('slew_joint').value,
                        hoist_joint=self.get_parameter('hoist_joint').value,
                        on_problem=self.get_logger().error)

    def _open_log(self) -> LogWriter:
        enabled = self.get_parameter('log_enabled').value
        root = Path(self.get_parameter('log_dir').value or default_log_dir()).expanduser()
        run = datetime.datetime.now(datetime.timezone.utc).strftime('fc_monitor_%Y%m%d_%H%M%S')
        folder = root / run
        for n in range(1, 100):
            if not folder.exists():
                break
            folder = root / f'{run}_{n}'
        sync = self.get_parameter('log_sync_period_s').value

        def open_log() -> DecisionLog:
            return DecisionLog(
                folder, max_file_bytes=self.get_parameter('log_max_file_mb').value << 20,
                max_total_bytes=self.get_parameter('log_max_total_mb').value << 20,
                sync_period_s=sync or None,
                custom_data={'model': self._model.name, 'model_file': self._model.source})

        def event(kind: str, text: str) -> None:
            if kind == 'error':
                self.get_logger().error(text, throttle_duration_sec=CONSOLE_PERIOD_S)
            else:
                self.get_logger().info(text, throttle_duration_sec=CONSOLE_PERIOD_S)
            self._diagnostics_soon()

        if not enabled:
            return LogWriter(None, self._type_and_qos, 10, event)
        return LogWriter(open_log, self._type_and_qos,
                         self.get_parameter('log_queue_size').value, event)

    def _record(self, key: str, msg, time_ns: int) -> None:
        self.log.put(key, self.topics[key], msg, time_ns)

    def _type_and_qos(self, key: str, topic: str):
        if key in OUTPUTS:
            return OUTPUTS[key].type_name, OUTPUTS[key].qos
        if key in ('parameters', 'undecided', 'measured', 'weather_window'):
            return 'diagnostic_msgs/msg/DiagnosticStatus', outputs.LATCHED
        if key == 'estimated_sea':
            return 'std_msgs/msg/Float64MultiArray', outputs.LATCHED
        if key in IMU_INPUTS:
            return 'sensor_msgs/msg/Imu', self._offered_qos(topic)
        # an input: record what its publishers offer, as rosbag2 does
        return INPUTS[key].type_name, self._offered_qos(topic)

    def _offered_qos(self, topic: str):
        """
        Return the QoS profiles the publishers of ``topic`` offer (None if not known).

        Asked by the log writer's thread when an input's topic is first written. After a
        SIGTERM or Ctrl-C rcl's context is gone while the log still writes what was
        decided: then the offers are not known, and the topic is recorded without them
        (an RCLError here killed the writer, and the log lost every input).
        """
        try:
            offered = [info.qos_profile for info in self.get_publishers_info_by_topic(topic)]
        except Exception:  # noqa: B902 - rcl's error once the context is shut down
            return None
        return offered or None

    def close_log(self) -> None:
        """
        Decide what is queued (at most :data:`STOP_TIMEOUT_S`), then finish the log.

        What could not be decided in that time is logged as undecided: a status on
        ``~/undecided`` with how many inputs of each kind, from when to when (those
        inputs are not in the log as taken).
        """
        left = self._decisions.stop()
        if left:
            kinds: Dict[str, int] = {}
            for kind, _, _, _ in left:
                kinds[kind] = kinds.get(kind, 0) + 1
            first, last = left[0][1], left[-1][1]
            text = (f'{len(left)} input(s) received from {first[0]:.3f} to {last[0]:.3f} s '
                    f'were not decided within {STOP_TIMEOUT_S:g} s of the stop: '
                    + ', '.join(f'{n} {k}' for k, n in sorted(kinds.items())))
            self.get_logger().error(text + '; they are logged as undecided')
            status = DiagnosticStatus(
                level=DiagnosticStatus.WARN, name=UNDECIDED_STATUS, message=text,
                hardware_id=self._model.hardware_id,
                values=[KeyValue(key=k, value=str(n)) for k, n in sorted(kinds.items())]
                + [KeyValue(key='first_s', value=f'{first[0]:.9f}'),
                   KeyValue(key='last_s', value=f'{last[0]:.9f}')])
            self._record('undecided', status, last[1])
        self.log.close()

    def _stamp(self):
        return self.get_clock().now().to_msg()

    def _now(self):
        ns = self.get_clock().now().nanoseconds
        return ns * 1e-9, ns

    # -- parameters ----------------------------------------------------------------

    def _settings_from(self, changed: Dict[str, Any]) -> MonitorSettings:
        """Return the settings of the node's parameters, ``changed`` ones as given."""
        values = {name: changed.get(name, self.get_parameter(name).value)
                  for name, p in BY_NAME.items() if p.setting}
        if not values.get('formulation'):                  # '': the model file's
            values['formulation'] = self._model.formulation
        measured = getattr(self, '_measured', None)       # issue 24: measured roll damping
        if measured is not None and measured.calibrated_ratio is not None:
            values['roll_damping_ratio'] = measured.calibrated_ratio
        base = MonitorSettings(
            joint_state_topic=self.resolve_topic_name('crane/joint_states'),
            spectrum_topic=self.resolve_topic_name('wave_spectrum'),
            wave_direction_topic=self.resolve_topic_name('wave_direction'),
            partitions_topic=self.resolve_topic_name('wave_partitions'))
        return settings_from_values(values, base)

    def _on_set_parameters(self, changes: List[rclpy.parameter.Parameter]
                           ) -> SetParametersResult:
        if any(p.name == 'use_sim_time' for p in changes):
            return SetParametersResult(
                successful=False, reason='use_sim_time is read-only while the node runs: '
                'give it at start (-p use_sim_time:=true)')
        try:
            settings = self._settings_from({p.name: p.value for p in changes
                                            if p.name in parameters.DECLARED})
        except FcMonitorError as err:
            return SetParametersResult(successful=False, reason=str(err))
        t = self._now()
        self._decisions.put(('settings', t, settings, None))
        changed = [p for p in changes if p.name in parameters.DECLARED]
        if changed:
            text = ', '.join(f'{p.name} {self.get_parameter(p.name).value!r} -> {p.value!r}'
                             for p in changed)
            self.get_logger().info(f'parameters changed: {text}')
            self._log_parameters('changed', changed, t)
            self._diagnostics_soon()
        return SetParametersResult(successful=True)

    def _log_parameters(self, kind: str, changed: List[Any], t) -> None:
        """Log the parameters (``kind`` 'start': the node's values; 'changed': a change)."""
        def text(value):
            return ('true' if value else 'false') if isinstance(value, bool) else str(value)
        status = DiagnosticStatus(level=DiagnosticStatus.OK, name=PARAMETERS_STATUS,
                                  message=kind, hardware_id=self._model.hardware_id,
                                  values=[KeyValue(key=p.name, value=text(p.value))
                                          for p in changed])
        self._record('parameters', status, t[1])


class _Value(NamedTuple):
    """A value logged on ``~/parameters`` that is no parameter's (the measured roll damping)."""

    name: str
    value: Any


class _Joints(NamedTuple):
    """The fields of a joint state the view reads (``name``, ``position``)."""

    name: Sequence[str]
    position: Sequence[float]


def main(args: Optional[List[str]] = None) -> int:
    """Run the node until SIGINT or SIGTERM (``ros2 run fc_monitor monitor``)."""
    argv = list(sys.argv if args is None else args)
    try:
        # the values the node will start with, resolved as rcl will (later wins), and
        # checked as a whole before rcl starts: refused here with the table's sentence
        sources, warnings = parameters.command_line_sources(argv, parameters.node_fqn(argv))
        settings_from_values({name: value for name, value in resolve(sources).items()
                              if BY_NAME[name].setting})
    except FcMonitorError as err:
        print(f'fc_monitor: error: {err}', file=sys.stderr)
        return 2
    try:
        rclpy.init(args=argv)       # handles SIGINT and SIGTERM: spin ends, we clean up
    except Exception as err:  # noqa: B902 - rcl refuses the command line
        print(f'fc_monitor: error: the ROS arguments {" ".join(argv[1:])!r} are refused: '
              f'{str(err).splitlines()[0] if str(err) else type(err).__name__}',
              file=sys.stderr)
        return 2
    node = None
    sys.setswitchinterval(SWITCH_INTERVAL_S)        # before any thread of the node starts
    try:
        node = MonitorNode(warnings=warnings)
        node.start_monitoring()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except FcMonitorError as err:
        print(f'fc_monitor: error: {err}', file=sys.stderr)
        return 2
    except Exception:
        if rclpy.ok():
            raise                   # a real failure while running
        # a callback cut short by the shutdown (SIGINT/SIGTERM arrived during it):
        # publishing on a context that has just been shut down raises; a clean stop
    finally:
        if node is not None:
            node.close_log()
            # (after the shutdown the ROS logger cannot publish: said below, on stderr)
            says = node.get_logger().get_effective_level() <= LoggingSeverity.INFO
            node.destroy_node()
        rclpy.try_shutdown()
    if node is None:                    # stopped while the node was being made
        print('fc_monitor: stopped during start-up', file=sys.stderr)
    elif says:                          # stopped (Ctrl-C, SIGTERM): say what it leaves
        folder = node.log.folder
        print('fc_monitor: stopped; ' + (f'decision log in {folder}' if folder
                                         else 'no decision log'), file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
