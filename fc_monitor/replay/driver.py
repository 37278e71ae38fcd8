"""
Bag replay: recorded inputs through the live node's decisions, with the bag's clock.

:func:`replay` feeds the joint-state, wave-spectrum and wave-direction messages of a
bag, in log-time order, to the same :class:`~fc_monitor.monitor.core.Monitor` the live node runs,
with each message's log time as the time it was received, and ticks the monitor
every ``tick_period_s`` of bag time as the node's timer does.  What the node would
have published (:func:`fc_monitor.ros.outputs.update_messages`) goes into a
decision log of the live format, on the live topic names, with the log time of the
input or tick that caused it; the inputs are logged as recorded (same bytes, same
QoS).  Nothing reads a clock, so a replay decides the same way every time.

The advice on limits (:func:`fc_monitor.response.limit_advice.advise_limits`), which the live
node works out in a process of its own and applies when it arrives (about 0.5 s after
the alert it completes), is worked out here at once, after the update that asked for it
(:meth:`~fc_monitor.monitor.core.Monitor.advice_request`), and applied at the same log
time: the alert of that update is published once, with its advice clause.  ``advice=False``
(``fc-monitor replay --no-advice``) leaves it out: the same levels, figures and decisions,
the sentences without the advice.
"""

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from builtin_interfaces.msg import Time
from fc_monitor.assessment import Level
from fc_monitor.assessment.resonance_advice import advise_sentence
from fc_monitor.errors import ConfigurationError, FcMonitorError, InputError, LogError
from fc_monitor.log import DecisionLog
from fc_monitor.log.reader import Bag, FileStop, TopicRecord
from fc_monitor.model import CraneModel
from fc_monitor.monitor.advice_cache import LIMITS
from fc_monitor.monitor.core import flush_all, Monitor, Update
from fc_monitor.monitor.inputs import read_wave_forecast
from fc_monitor.monitor.measured import MeasuredState
from fc_monitor.monitor.settings import (BY_NAME, logged_value, MonitorSettings, node_fqn,
                                         read_params_file, settings_from_values)
from fc_monitor.monitor.weather import WeatherState, work_out_weather
from fc_monitor.replay.episodes import DecisionPoint, Episode, EpisodeTracker
from fc_monitor.replay.windows import imu_topics, ReplayWindows
from fc_monitor.response.limit_advice import advise_limits
from fc_monitor.response.waves import has_excitation
from fc_monitor.ros import messages, outputs
from fc_monitor.ros.cdr import header_stamp_s, joint_state_fields
from fc_monitor.ros.outputs import INPUTS, OUTPUTS
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

#: the node's timer period (parameter diagnostics_period_s), s
TICK_PERIOD_S = 1.0
#: input role -> (default topic name the node subscribes to, message type)
ROLES = {
    'joint_states': (INPUTS['joint_states'].name, INPUTS['joint_states'].type_name),
    'wave_spectrum': (INPUTS['wave_spectrum'].name, INPUTS['wave_spectrum'].type_name),
    'wave_direction': (INPUTS['wave_direction'].name, INPUTS['wave_direction'].type_name),
    'wave_partitions': (INPUTS['wave_partitions'].name, INPUTS['wave_partitions'].type_name),
}
_CLASSES = {'joint_states': JointState, 'wave_spectrum': Float64MultiArray,
            'wave_direction': Float64, 'wave_partitions': Float64MultiArray}
#: the option of ``fc-monitor replay`` that chooses a role's topic (the wave direction
#: has none: its topic is the one ending in wave_direction, or the replay's argument)
_OPTION = {'joint_states': 'slew-topic', 'wave_spectrum': 'spectrum-topic'}
_ALERTING = (Level.WARN, Level.ERROR)
_NS = 1_000_000_000
#: advise(model, prediction, spectrum, response_settings) -> LimitAdvice (its
#: ``sentence``), as :func:`fc_monitor.response.limit_advice.advise_limits`
LimitAdvisor = Callable[..., Any]
#: advice requests answered after one update at most (one, unless the advice itself
#: moves the alert to a new key)
ADVICE_ROUNDS = 3
#: failed advice noted one by one up to this many (then counted only)
MAX_ADVICE_NOTES = 5


@dataclass(frozen=True)
class AlertEvent:
    """One change of the operator alert (``~/resonance_alert``)."""

    time_ns: int            # log time, ns since the epoch
    t_s: float              # seconds since the first message of the bag
    level: Level
    message: str

    def as_dict(self) -> Dict[str, Any]:
        """Return ``{t_s, level, message}`` (the ``--json`` form)."""
        return {'t_s': round(self.t_s, 9), 'level': self.level.name, 'message': self.message}


@dataclass(frozen=True)
class SkippedTopic:
    """A topic of the bag the replay does not use, and why."""

    topic: str
    type_name: str
    reason: str


@dataclass(frozen=True)
class ReplaySummary:
    """What a replay read, used, skipped and decided."""

    bags: Tuple[str, ...]
    out: Optional[Path]
    messages_read: Dict[str, int]
    topics_used: Dict[str, str]            # role ('joint_states', 'wave_spectrum') -> topic
    topics_skipped: Tuple[SkippedTopic, ...]
    decisions: int
    decision_levels: Dict[str, int]
    alerts: Tuple[AlertEvent, ...]
    start_ns: Optional[int]
    end_ns: Optional[int]
    inputs_rejected: Dict[str, int]        # topic -> messages the monitor refused
    undecodable: Dict[str, int]            # topic -> messages that did not deserialize
    stops: Tuple[FileStop, ...]
    output_messages: int
    notes: Tuple[str, ...] = ()
    compressed_files: Tuple[str, ...] = ()  # whole files zstd-compressed (rosbag2 file mode)
    compressed_messages: int = 0            # messages that were zstd frames (message mode)
    episodes: Tuple[Episode, ...] = ()      # alert episodes (the fleet summary's rows)
    #: advice on limits: whether it was worked out, how many times, how many failed
    limit_advice: bool = True
    advice_computed: int = 0
    advice_failed: int = 0

    @property
    def message_count(self) -> int:
        """Return the number of messages read."""
        return sum(self.messages_read.values())

    def as_dict(self) -> Dict[str, Any]:
        """Return the summary as plain data (the ``--json`` output)."""
        return {
            'bags': list(self.bags),
            'out': None if self.out is None else str(self.out),
            'messages_read': dict(sorted(self.messages_read.items())),
            'topics_used': [self.topics_used[r] for r in ROLES if r in self.topics_used],
            'inputs': dict(self.topics_used),
            'topics_skipped': [{'topic': s.topic, 'type': s.type_name, 'reason': s.reason}
                               for s in self.topics_skipped],
            'decisions': self.decisions,
            'decision_levels': dict(self.decision_levels),
            'alerts': [a.as_dict() for a in self.alerts],
            'start_time_ns': self.start_ns,
            'duration_s': (None if self.start_ns is None
                           else round((self.end_ns - self.start_ns) * 1e-9, 9)),
            'inputs_rejected': dict(self.inputs_rejected),
            'undecodable': dict(self.undecodable),
            'unfinished_files': [
                {'file': str(s.path), 'stopped_at_byte': s.stopped_at_byte,
                 'file_bytes': s.file_bytes, 'reason': s.reason, 'messages': s.messages,
                 'last_log_time_ns': s.last_log_time_ns} for s in self.stops],
            'output_messages': self.output_messages,
            'compression': {'files': list(self.compressed_files),
                            'messages': self.compressed_messages},
            'episodes': [e.as_row() for e in self.episodes],
            'limit_advice': {'worked_out': self.limit_advice,
                             'computed': self.advice_computed,
                             'failed': self.advice_failed},
            'notes': list(self.notes),
        }


# -- topics ----------------------------------------------------------------------------

def _absolute(topic: str) -> str:
    return topic if topic.startswith('/') else '/' + topic


def _matches_default(topic: str, default: str) -> bool:
    return topic == '/' + default or topic.endswith('/' + default)


def choose_topics(topics: Mapping[str, TopicRecord], conflicts: Mapping[str, str] = {}, *,
                  joint_state_topic: Optional[str] = None,
                  spectrum_topic: Optional[str] = None,
                  direction_topic: Optional[str] = None
                  ) -> Tuple[Dict[str, str], List[SkippedTopic]]:
    """
    Pick the monitor's two inputs among a bag's topics; say why each other one is skipped.

    Parameters
    ----------
    topics
        The bag's topics by name.
    conflicts
        Topics whose records disagree between files (skipped), with the reason.
    joint_state_topic, spectrum_topic, direction_topic
        The topics to use; default: the one whose name ends in ``crane/joint_states``
        (``wave_spectrum``, ``wave_direction``), of the node's type.

    Returns
    -------
    used : dict
        Role (``joint_states``, ``wave_spectrum``, ``wave_direction``) -> topic.
    skipped : list of SkippedTopic

    """
    wanted = {'joint_states': joint_state_topic, 'wave_spectrum': spectrum_topic,
              'wave_direction': direction_topic, 'wave_partitions': None}
    wanted = {role: None if t is None else _absolute(t) for role, t in wanted.items()}
    used: Dict[str, str] = {}
    skipped: List[SkippedTopic] = []
    for name in sorted(topics):
        record = topics[name]
        reason = _reason_to_skip(record, conflicts.get(name), used, wanted)
        if isinstance(reason, str):
            skipped.append(SkippedTopic(name, record.type_name, reason))
        else:
            used[reason[0]] = name
    return used, skipped


def _reason_to_skip(record: TopicRecord, conflict: Optional[str], used: Dict[str, str],
                    wanted: Dict[str, Optional[str]]) -> Union[str, Tuple[str]]:
    name, type_name = record.name, record.type_name
    for role, (default, role_type) in ROLES.items():
        chosen = name == wanted[role] if wanted[role] else _matches_default(name, default)
        if not chosen:
            continue
        if conflict:
            return f'not used: {conflict}'
        if type_name != role_type:
            return f'is a {type_name or "topic without a schema"}, not the {role_type} input'
        if record.message_encoding != 'cdr':
            return f'message encoding {record.message_encoding!r} is not cdr'
        if role in used:
            choose = f'; choose with --{_OPTION[role]}' if role in _OPTION else ''
            return f'a second {role.replace("_", " ")} topic (using {used[role]}{choose})'
        return (role,)
    if name.endswith('/_service_event') or '/srv/' in type_name:
        return 'service events are not an input of the monitor (not decoded)'
    if not type_name or record.schema_encoding not in ('ros2msg', 'ros2idl'):
        return 'no ros2msg schema: cannot be decoded, not an input of the monitor'
    if any(name.endswith('/' + topic) for topic in MEASURED_TOPICS):
        return ('the logged result of a window of the IMUs: applied at its log time, '
                'not used as an input')
    if name.endswith('/' + WEATHER_TOPIC):
        return ('the weather window the live node worked out (issue 23): applied at its '
                'log time, not worked out anew')
    if name == OUTPUTS['diagnostics'].name or '/fc_monitor/' in name:
        return 'an output of the monitor (the replay decides anew)'
    if type_name == 'sensor_msgs/msg/Imu':
        return ('an IMU of the measured motions: its windows are not worked out again; '
                'their logged results (fc_monitor/measured, fc_monitor/estimated_sea) are '
                'applied at their log times')
    for role, (default, role_type) in ROLES.items():
        if type_name == role_type and wanted[role] is None and role in _OPTION:
            return f'a {type_name} topic, not {default} (use it with --{_OPTION[role]})'
    return 'not an input of the monitor'


def output_namespace(used: Mapping[str, str]) -> str:
    """Return the node namespace the inputs were recorded in (``/`` or ``/ns/``)."""
    for role, (default, _) in ROLES.items():
        topic = used.get(role)
        if topic and _matches_default(topic, default):
            return topic[:len(topic) - len(default)]
    return '/'


# -- the replay ------------------------------------------------------------------------

def _stamp(time_ns: int) -> Time:
    sec, nanosec = divmod(time_ns, _NS)
    return Time(sec=sec, nanosec=nanosec)


class _Run:
    """One replay in progress: the monitor, the log, what has been counted."""

    def __init__(self, monitor: Monitor, log: Optional[DecisionLog],
                 topics: Dict[str, str], bag_topics: Mapping[str, TopicRecord],
                 bag_name: str = '', limit_advisor: Optional[LimitAdvisor] = None,
                 notes: Optional[List[str]] = None) -> None:
        self.monitor = monitor
        self.limit_advisor = limit_advisor     # None: no advice at all
        self.advice = limit_advisor is not None
        self.notes = [] if notes is None else notes
        self.advice_computed = 0
        self.advice_failed = 0
        self.episodes = EpisodeTracker(bag_name)
        self.log = log
        self.topics = topics                   # output key or input role -> topic name
        self.bag_topics = bag_topics
        self.added: set = set()
        self.start_ns: Optional[int] = None
        self.alerts: List[AlertEvent] = []
        self.decisions = 0
        self.levels: Dict[str, int] = {}
        self.written = 0
        #: the IMU windows the replay works out (issue 24): in /diagnostics as the node's
        self.measured: Optional[MeasuredState] = None

    def record(self, key: str, msg: Any, time_ns: int) -> None:
        if self.log is None:
            return
        topic = self.topics[key]
        if topic not in self.added:
            if key in OUTPUTS:
                self.log.add_topic(topic, OUTPUTS[key].type_name, OUTPUTS[key].qos)
            elif key == 'weather_window':       # worked out in replay, as the node logs it
                self.log.add_topic(topic, 'diagnostic_msgs/msg/DiagnosticStatus',
                                   outputs.LATCHED)
            else:
                rec = self.bag_topics[topic]
                self.log.add_topic(topic, rec.type_name, rec.offered_qos_profiles or None,
                                   type_description_hash=rec.type_hash or None)
            self.added.add(topic)
        self.log.write(topic, msg, time_ns)
        self.written += 1

    def record_result(self, topic: str, type_name: str, msg: Any, time_ns: int) -> None:
        """Write a result the replay worked out (an IMU window's) on its own topic."""
        if self.log is None:
            return
        if topic not in self.added:
            self.log.add_topic(topic, type_name, outputs.LATCHED)
            self.added.add(topic)
        self.log.write(topic, msg, time_ns)
        self.written += 1

    def start(self, time_ns: int) -> None:
        self.start_ns = time_ns
        t = time_ns * 1e-9
        alert = self.monitor.alert(t)
        self._alert(alert, time_ns)
        self.record('resonance_alert', messages.status_message(alert), time_ns)
        self.record('diagnostics', outputs.diagnostics(
            self.monitor, t, _stamp(time_ns), measured=self.measured), time_ns)

    def handle(self, update: Update, time_ns: int, from_input: bool) -> None:
        if self.advice:
            update = self.advise(update, time_ns)
        if update.decision is not None:
            self.decisions += 1
            name = update.decision.level.name
            self.levels[name] = self.levels.get(name, 0) + 1
            if update.decision.level in _ALERTING or self.episodes.in_episode:
                self.episodes.add(DecisionPoint.from_key_values(
                    time_ns, update.decision.key_values, update.decision.level))
        if update.modes is not None or update.alert is not None or update.statuses_changed:
            for key, msg in outputs.update_messages(self.monitor, update, _stamp(time_ns),
                                                    with_diagnostics=from_input,
                                                    measured=self.measured):
                self.record(key, msg, time_ns)
        if update.alert is not None:
            self._alert(update.alert, time_ns)

    def advise(self, update: Update, time_ns: int) -> Update:
        """
        Work out the advice on limits the update asks for; return the update with it.

        The live node's order, without its wait: the monitor asks after an update
        (:meth:`Monitor.advice_request`), the advice is worked out and applied at the
        same time. An alert the advice changes replaces the update's own (published
        once, with the advice clause); the decision is the advised one.
        """
        t = time_ns * 1e-9
        for _ in range(ADVICE_ROUNDS):
            request = self.monitor.advice_request()
            if request is None:
                break
            try:
                if request.kind == LIMITS:
                    prediction, spectrum, response_settings = request.args
                    sentence = self.limit_advisor(self.monitor.model, prediction, spectrum,
                                                  response_settings).sentence
                else:                           # the monitor's advisor (advise_sentence)
                    slew, wire, spectrum, thresholds, formulation, level = request.args
                    sentence = self.monitor.advisor(self.monitor.model, slew, wire, spectrum,
                                                    thresholds, formulation,
                                                    alarm_level=level) or ''
            except FcMonitorError as err:
                self.advice_failed += 1
                if self.advice_failed <= MAX_ADVICE_NOTES:
                    what = 'on limits' if request.kind == LIMITS else 'on the resonance'
                    cell = request.key.cell
                    self.notes.append(
                        f'the advice {what} at {t - self.start_ns * 1e-9:.1f} s (slew sector '
                        f'{cell.sector * 5} deg, wire {cell.wire_m} m) failed: {err}; the '
                        'alert goes on without it')
                break
            self.advice_computed += 1
            if update.alert is not None:        # not yet published: it goes out advised
                self.monitor.gate.force()
            advised = self.monitor.apply_advice(t, request.key, sentence)
            update = replace(
                update, decision=advised.decision or update.decision,
                alert=advised.alert if advised.alert is not None else update.alert)
        return update

    def flush(self, time_ns: int) -> None:
        """Make the decision that waits if it is due by ``time_ns``, at its due time."""
        for update in flush_all(self.monitor, time_ns * 1e-9):   # each at its due time
            self.handle(update, round(update.time_s * 1e9), True)

    def tick(self, time_ns: int) -> None:
        self.flush(time_ns)
        t = time_ns * 1e-9
        self.handle(self.monitor.tick(t), time_ns, False)
        self.record('diagnostics', outputs.diagnostics(
            self.monitor, t, _stamp(time_ns), measured=self.measured), time_ns)

    def _alert(self, status: Any, time_ns: int) -> None:
        level = Level(int(status.level))
        self.alerts.append(AlertEvent(time_ns, (time_ns - self.start_ns) * 1e-9,
                                      level, status.message))
        if level in _ALERTING or self.episodes.in_episode:    # e.g. STALE with no new decision
            self.episodes.add(DecisionPoint.from_key_values(time_ns, status.values, level))


#: the live node logs the weather window of its forecast (issue 23) on
#: ``<ns>fc_monitor/weather_window``; replay applies it at its log time (its worker's
#: result, 2.6-5 s after the forecast live), so that the alerts say the same
WEATHER_TOPIC = 'fc_monitor/weather_window'


def _weather_sentence(data: bytes) -> Optional[str]:
    """Return the alert's weather sentence of a logged ``~/weather_window`` (None: unread)."""
    from diagnostic_msgs.msg import DiagnosticStatus
    try:
        status = deserialize_message(data, DiagnosticStatus)
    except Exception:  # noqa: B902 - any CDR the deserializer refuses
        return None
    state = {kv.key: kv.value for kv in status.values}.get('state')
    return '' if state == 'waiting' else str(status.message)


class _Weather:
    """
    The weather window of a bag's ``wave_forecast`` worked out in replay, as the node does.

    For a bag without the live node's ``~/weather_window`` (a recording of the inputs
    only): each forecast is read and checked as the node reads it, its window worked out
    (:func:`fc_monitor.monitor.weather.work_out_weather`, the node's worker's call) at
    the forecast's log time, and the alert ends with what
    :class:`~fc_monitor.monitor.weather.WeatherState` says at every decision and tick.
    The window's status is logged on ``~/weather_window`` when it changes, as the node
    logs it.
    """

    def __init__(self, model: CraneModel, topic: str, out_topic: str) -> None:
        self.model, self.topic, self.out_topic = model, topic, out_topic
        self.state = WeatherState(topic)
        self.said: Any = None
        self.windows = 0

    def on_forecast(self, time_s: float, data: bytes) -> None:
        """Read one forecast message; a refused one is counted and the last good one stays."""
        try:
            try:
                msg = deserialize_message(data, Float64MultiArray)
            except Exception as err:  # noqa: B902 - any CDR the deserializer refuses
                raise InputError(f'{self.topic}: a message does not deserialize as '
                                 f'std_msgs/msg/Float64MultiArray ({type(err).__name__})')
            forecast = read_wave_forecast(messages.layout_dims(msg), msg.data, self.topic)
            if not has_excitation(self.model):
                raise InputError(f'{self.topic}: the model {self.model.name} has no wave '
                                 'excitation data: no weather window (docs/planning.md)')
        except InputError as err:
            self.state.refuse(str(err))
        else:
            self.state.on_forecast(time_s, forecast)

    def follow(self, run: '_Run', time_ns: int) -> None:
        """Work out the window the forecast or the settings want; apply what it says now."""
        state, settings = self.state, run.monitor.settings
        t = time_ns * 1e-9
        state.max_age_s = settings.forecast_max_age_s
        request = state.request(settings.plan, settings.response_settings(),
                                settings.barge_heading_deg)
        if request is not None:
            try:
                window, failed = work_out_weather(request, self.model), ''
                self.windows += 1
            except FcMonitorError as err:
                window, failed = None, str(err)
            state.apply(request.key, window, failed)
        if state.forecasts == 0 and state.refused == 0:
            return
        status = state.status(t, self.model.hardware_id, settings.plan)
        said = (status.level, status.message, status.values)
        if said != self.said:
            self.said = said
            run.record('weather_window', messages.status_message(status), time_ns)
        run.handle(run.monitor.apply_weather(t, status.message if state.forecasts else ''),
                   time_ns, True)


#: the live node logs its parameters on ``<ns>fc_monitor/parameters`` as a
#: DiagnosticStatus: message ``start`` (its start values) or ``changed`` (a change)
PARAMETERS_TOPIC = 'fc_monitor/parameters'
#: issue 24: the live node logs each IMU window's result on ``<ns>fc_monitor/measured``
#: (``fc_monitor: measured``, its ``alert_clause``) and ``<ns>fc_monitor/estimated_sea``
#: (the sea from the barge's motion) and hands both to the monitor at that log time; the
#: windows are worked out in a worker whose results arrive when they are done, so replay
#: applies the logged results at their log times (docs/measured.md)
MEASURED_TOPICS = ('fc_monitor/measured', 'fc_monitor/estimated_sea')


def _apply_parameters(monitor: Monitor, data: bytes, time_ns: int,
                      notes: List[str]) -> Update:
    """Apply a logged parameter change to the monitor, at its log time."""
    from diagnostic_msgs.msg import DiagnosticStatus
    nothing = Update(time_ns * 1e-9)
    try:
        status = deserialize_message(data, DiagnosticStatus)
    except Exception:  # noqa: B902 - any CDR the deserializer refuses
        return nothing
    # changes only: the parameters the node started with are the caller's to choose
    # (replay --params-file)
    if status.message != 'changed':
        return nothing
    # the record's values are text, read back as the settings table's types
    values = {kv.key: logged_value(kv.key, kv.value) for kv in status.values
              if kv.key in BY_NAME}
    try:
        settings = settings_from_values(values, monitor.settings)
    except ConfigurationError as err:
        notes.append(f'a logged parameter change could not be applied: {err}')
        return nothing
    return monitor.update_settings(settings, time_ns * 1e-9) or nothing


def _apply_measured(monitor: Monitor, topic: str, data: bytes, time_ns: int,
                    notes: List[str]) -> Update:
    """Apply a logged IMU window's result (``~/measured`` or ``~/estimated_sea``)."""
    from diagnostic_msgs.msg import DiagnosticStatus
    from fc_monitor.monitor.measured import ALERT_CLAUSE_KEY
    t = time_ns * 1e-9
    nothing = Update(t)
    estimated = topic.endswith('/' + MEASURED_TOPICS[1])
    try:
        msg = deserialize_message(data, Float64MultiArray if estimated else DiagnosticStatus)
    except Exception as err:  # noqa: B902 - any CDR the deserializer refuses
        notes.append(f'{topic}: a message does not deserialize ({type(err).__name__}); '
                     'skipped')
        return nothing
    if estimated:
        return monitor.on_estimated_sea(t, messages.layout_dims(msg), msg.data, topic)
    clause = [kv.value for kv in msg.values if kv.key == ALERT_CLAUSE_KEY]
    if not clause:
        return nothing                     # no window's result in it (a failure, say)
    return monitor.on_model_check(t, clause[0])


def open_output(out: Union[str, Path], custom_data: Mapping[str, str]) -> DecisionLog:
    """Open the decision log ``out``: one MCAP file if it ends in ``.mcap``, else a bag dir."""
    out = Path(out)
    single = out.suffix == '.mcap'
    if not single and out.exists() and any(out.iterdir()):
        raise LogError(f'{out} exists and is not empty; give the replay a new folder or an '
                       'OUT.mcap file')
    return DecisionLog(out, flush_period_s=None, custom_data=custom_data, single_file=single)


def replay(bags: Union[Bag, str, Path, Sequence[Union[str, Path]]], model: CraneModel,
           settings: MonitorSettings = MonitorSettings(),
           out: Union[str, Path, None] = None, *,
           joint_state_topic: Optional[str] = None, spectrum_topic: Optional[str] = None,
           direction_topic: Optional[str] = None, namespace: Optional[str] = None,
           tick_period_s: float = TICK_PERIOD_S,
           advisor: Any = 'default', advice: bool = True,
           limit_advisor: Optional[LimitAdvisor] = None,
           params_file: Union[str, Path, None] = None,
           node_parameters: Optional[Dict[str, Any]] = None) -> ReplaySummary:
    """
    Replay recorded inputs through the monitor; optionally write the decision log.

    Parameters
    ----------
    bags
        A :class:`Bag`, or MCAP files and bag directories read as one recording.
    model
        The crane model.
    settings
        Joint names, deadbands, thresholds (the node's parameters).
    out
        Decision log to write: ``*.mcap`` one file, otherwise a bag directory;
        None: decide only.
    joint_state_topic, spectrum_topic, direction_topic
        Input topics; default: the ones the node subscribes to, in any namespace.
    namespace
        Node namespace of the outputs; default: the inputs' (``/`` if none).
    tick_period_s
        Bag time between ticks (the node's ``diagnostics_period_s``), s.
    advisor
        The resonance alerts' advice function (a model without wave excitation);
        ``'default'``: the node's.
    advice
        Work out the advice on limits as the live node does (``'default'`` advisor
        and ``limit_advisor``); False: no advice at all (``--no-advice``: faster, the
        same levels, figures and decision counts).
    limit_advisor
        The advice on limits; default
        :func:`fc_monitor.response.limit_advice.advise_limits`. A failure
        (:class:`~fc_monitor.errors.FcMonitorError`) is noted and the replay goes on.
    params_file
        The node's params file (``--params-file``): its section for the node in the
        recording's namespace (``/ns/fc_monitor``, ``fc_monitor``, ``/**``, ...) read as
        the node reads it (:func:`fc_monitor.monitor.settings.read_params_file`), over
        ``settings``; its warnings (unknown keys) become notes.
    node_parameters
        Node parameters over the params file's (``replay --plan`` and ``--limit``:
        ``plan_file`` and ``limits.NAME``); the recording's own parameter changes are
        applied over them when they come, as the node applied them.

    Returns
    -------
    ReplaySummary

    Raises
    ------
    BagError
        A path that is not a bag.
    LogError
        The decision log cannot be written.
    ConfigurationError
        A value of the params file that the node would refuse (the node's sentence).

    """
    bag = bags if isinstance(bags, Bag) else Bag(bags)
    used, skipped = choose_topics(bag.topics, bag.conflicts,
                                  joint_state_topic=joint_state_topic,
                                  spectrum_topic=spectrum_topic,
                                  direction_topic=direction_topic)
    ns = namespace if namespace is not None else output_namespace(used)
    ns = '/' + ns.strip('/') + '/' if ns.strip('/') else '/'
    names = {role: used.get(role, _absolute(ns + default))
             for role, (default, _) in ROLES.items()}
    notes: List[str] = []
    node_values: Dict[str, Any] = {}          # the node's parameters (the IMU windows')
    if params_file is not None:
        given = read_params_file(params_file, node_fqn(ns))
        node_values.update(given.values)
        settings = settings_from_values(
            {k: v for k, v in given.values.items() if BY_NAME[k].setting}, settings)
        notes += given.warnings
    if node_parameters:
        settings = settings_from_values(node_parameters, settings)
        node_values.update(node_parameters)
    settings = replace(settings, joint_state_topic=names['joint_states'],
                       spectrum_topic=names['wave_spectrum'],
                       wave_direction_topic=names['wave_direction'],
                       partitions_topic=names['wave_partitions'],
                       formulation=settings.formulation or model.formulation)
    if not advice:
        advisor = None
    elif advisor == 'default':
        advisor = advise_sentence
    monitor = Monitor(model, settings, advisor=advisor)
    if limit_advisor is None:
        limit_advisor = advise_limits
    topics = {key: out_.name.replace('~/', ns + 'fc_monitor/') for key, out_ in OUTPUTS.items()}
    roles = {topic: role for role, topic in used.items()}
    topics.update({topic: topic for topic in roles})
    measured = {ns + name for name in MEASURED_TOPICS} & set(bag.topics)    # issue 24
    topics.update({topic: topic for topic in measured})
    # issue 24: IMUs without the node's logged results (a simulated bag): replay works
    # the windows out itself (fc_monitor.replay.windows)
    imus = imu_topics(bag.topics, ns) if not measured and used else {}
    windows = None
    if imus and has_excitation(model):
        windows = ReplayWindows(model, monitor, node_values, imus, ns)
        topics.update({topic: topic for topic in imus})
        skipped = [s for s in skipped if s.topic not in imus]
        notes.append('the IMU windows were worked out by the replay (the bag has no logged '
                     'results of a live node): each applied at the IMU message that asked '
                     'for it')
    if ns + WEATHER_TOPIC in bag.topics:
        topics[ns + WEATHER_TOPIC] = ns + WEATHER_TOPIC
    weather = None
    if ns + WEATHER_TOPIC not in bag.topics:
        forecasts = sorted(name for name in bag.topics
                           if name.endswith('/' + INPUTS['wave_forecast'].name)
                           and bag.topics[name].type_name == 'std_msgs/msg/Float64MultiArray')
        if forecasts:
            weather = _Weather(model, forecasts[0], ns + WEATHER_TOPIC)
            topics[forecasts[0]] = forecasts[0]
            topics['weather_window'] = ns + WEATHER_TOPIC
            notes.append(f'{forecasts[0]}: the bag has no weather window of a live node '
                         f"({ns}{WEATHER_TOPIC}): replay works it out at each forecast's log "
                         'time, as the node does in its worker (which says it 2.6-5 s later)')
    if not used:
        notes.append("none of the monitor's inputs (" + ', '.join(
            f'{d} ({t})' for d, t in ROLES.values()) + ') is in the bag: nothing to decide')
    log = None
    if out is not None and used:
        log = open_output(out, {'model': model.name, 'replay_of': ', '.join(
            p.name for p in bag.paths)})
    elif out is not None:
        notes.append(f'no decision log written to {out}')
    run = _Run(monitor, log, topics, bag.topics, ', '.join(str(p) for p in bag.paths),
               limit_advisor=limit_advisor if advice else None,
               notes=notes)
    if windows is not None:
        run.measured = windows.state
    counts: Dict[str, int] = {}
    rejected: Dict[str, int] = {}
    undecodable: Dict[str, int] = {}
    period_ns = int(round(tick_period_s * _NS))
    if period_ns <= 0:
        raise ValueError(f'tick_period_s {tick_period_s!r} must be > 0')
    th = settings.thresholds
    # without input nothing changes once every age is past its limit and the off-delay
    # has run: a longer gap between messages (bags of other days) is not ticked through
    gap_ticks = int((max(th.spectrum_max_age_s, th.configuration_max_age_s) + th.off_delay_s)
                    / tick_period_s) + 60
    skipped_ticks = 0
    next_tick = None
    start_ns = end_ns = None
    try:
        for m in bag.messages():
            counts[m.topic] = counts.get(m.topic, 0) + 1
            if end_ns is None:
                start_ns = end_ns = m.log_time_ns
            end_ns = max(end_ns, m.log_time_ns)
            if not used:
                continue
            if next_tick is None:
                run.start(m.log_time_ns)
                next_tick = m.log_time_ns + period_ns
            due = (m.log_time_ns - next_tick) // period_ns + 1
            if due > gap_ticks:
                for _ in range(gap_ticks):
                    run.tick(next_tick)
                    if weather is not None:
                        weather.follow(run, next_tick)
                    next_tick += period_ns
                jump = (m.log_time_ns - next_tick) // period_ns
                skipped_ticks += jump
                next_tick += jump * period_ns
            while next_tick <= m.log_time_ns:
                run.tick(next_tick)
                if weather is not None:         # a window that ends, a forecast gone STALE
                    weather.follow(run, next_tick)
                next_tick += period_ns
            run.flush(m.log_time_ns)
            if m.topic == ns + PARAMETERS_TOPIC:
                run.handle(_apply_parameters(monitor, m.data, m.log_time_ns, notes),
                           m.log_time_ns, True)
                continue
            if m.topic in measured:
                run.record(m.topic, m.data, m.log_time_ns)     # a replay of it has it too
                run.handle(_apply_measured(monitor, m.topic, m.data, m.log_time_ns, notes),
                           m.log_time_ns, True)
                continue
            if weather is not None and m.topic == weather.topic:
                run.record(m.topic, m.data, m.log_time_ns)
                weather.on_forecast(m.log_time_ns * 1e-9, m.data)
                weather.follow(run, m.log_time_ns)
                continue
            if m.topic == ns + WEATHER_TOPIC:
                sentence = _weather_sentence(m.data)
                if sentence is not None:
                    run.record(m.topic, m.data, m.log_time_ns)
                    run.handle(monitor.apply_weather(m.log_time_ns * 1e-9, sentence),
                               m.log_time_ns, True)
                continue
            if windows is not None and m.topic in imus:
                run.record(m.topic, m.data, m.log_time_ns)
                windows.on_imu(m.topic, m.data, m.log_time_ns,
                               lambda update, t_ns: run.handle(update, t_ns, True),
                               run.record_result)
                continue
            role = roles.get(m.topic)
            if role is None:
                continue
            # a joint state's two fields straight from its CDR (rclpy when that gives up)
            fields = joint_state_fields(m.data) if role == 'joint_states' else None
            if fields is None:
                try:
                    msg = deserialize_message(m.data, _CLASSES[role])
                except Exception as err:  # noqa: B902 - any CDR the deserializer refuses
                    if m.topic not in undecodable:
                        notes.append(f'{m.topic}: a message does not deserialize as '
                                     f'{ROLES[role][1]} ({type(err).__name__}); skipped')
                    undecodable[m.topic] = undecodable.get(m.topic, 0) + 1
                    continue
                if role == 'joint_states':
                    fields = (msg.name, msg.position)
            run.record(m.topic, m.data, m.log_time_ns)
            t = m.log_time_ns * 1e-9
            if role == 'joint_states':
                update = monitor.on_joint_state(t, fields[0], fields[1], header_stamp_s(m.data))
            elif role == 'wave_direction':
                update = monitor.on_wave_direction(t, msg.data)
            elif role == 'wave_partitions':
                update = monitor.on_wave_partitions(t, messages.layout_dims(msg), msg.data)
            else:
                update = monitor.on_spectrum(t, messages.layout_dims(msg), msg.data)
            if update.rejected:
                rejected[m.topic] = rejected.get(m.topic, 0) + 1
            run.handle(update, m.log_time_ns, True)
        if used and end_ns is not None:
            run.flush(end_ns)           # what waited and was due by the end of the bag
    finally:
        if log is not None:
            log.close()
    if run.advice_failed > MAX_ADVICE_NOTES:
        notes.append(f'the advice on limits failed {run.advice_failed} times in all')
    if windows is not None and windows.failed:
        notes.append(f'{len(windows.failed)} IMU windows could not be worked out (first: '
                     f'{windows.failed[0]})')
    if skipped_ticks:
        notes.append(f'{skipped_ticks} ticks were left out in gaps of the recording longer '
                     f'than {gap_ticks} s (nothing changes there without input)')
    compression = bag.compression
    for name in compression['files']:
        notes.append(f'{name} is compressed whole with zstd (rosbag2 compression mode file): '
                     'decompressed as it was read')
    if compression['messages']:
        notes.append(f'{compression["messages"]} messages were zstd frames (rosbag2 '
                     'compression mode message): decompressed one by one')
    for stop in bag.stops:
        last = ('' if stop.last_log_time_ns is None else
                f', last message logged at {stop.last_log_time_ns * 1e-9:.3f} s')
        where = (f'byte {stop.stopped_at_byte} of the decompressed data ({stop.file_bytes} '
                 f'bytes compressed)' if stop.compression else
                 f'byte {stop.stopped_at_byte} of {stop.file_bytes}')
        notes.append(f'{stop.path.name} is unfinished: read {stop.messages} messages up to '
                     f'{where} ({stop.reason}{last})')
    return ReplaySummary(
        bags=tuple(str(p) for p in bag.paths), out=Path(out) if log is not None else None,
        messages_read=counts, topics_used=dict(used), topics_skipped=tuple(skipped),
        decisions=run.decisions, decision_levels=run.levels, alerts=tuple(run.alerts),
        start_ns=start_ns,
        end_ns=end_ns, inputs_rejected=rejected, undecodable=undecodable,
        stops=tuple(bag.stops), output_messages=run.written, notes=tuple(notes),
        compressed_files=tuple(compression['files']),
        compressed_messages=compression['messages'],
        episodes=run.episodes.finish(end_ns),
        limit_advice=run.advice and monitor.response_enabled,
        advice_computed=run.advice_computed,
        advice_failed=run.advice_failed)
