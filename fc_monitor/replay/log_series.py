"""
Reading a decision log back: the series ``fc-monitor report`` draws.

A decision log is the rosbag2 bag folder the node writes (``metadata.yaml`` and MCAP
files) or one ``.mcap`` file, read by the package's one MCAP reader
(:class:`fc_monitor.log.reader.Bag`): in log-time order, a file that ``fc-monitor
recover`` has finished (``NAME.recovered.mcap`` beside ``NAME.mcap``) in place of the
damaged one, a file that was never finished as far as it goes (said in
``DecisionSeries.unfinished``). The messages are decoded as the live node and the
replay decode them (rclpy), and the joint states and spectra are read with the
monitor's own input rules, so the report shows what the monitor took in.
"""

from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment import summarize
from fc_monitor.errors import FcMonitorError, InputError, LogError
from fc_monitor.log.reader import Bag
from fc_monitor.monitor.core import STATUS_RESONANCE
from fc_monitor.monitor.inputs import read_joint_state, read_spectrum
from fc_monitor.response import RESPONSE_NAMES
from fc_monitor.ros.messages import layout_dims, status_level
import numpy as np
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

#: what the report reads, by the end of the topic name (any namespace in front)
SUFFIXES = {
    'joint_states': 'crane/joint_states',
    'wave_spectrum': 'wave_spectrum',
    'natural_frequencies': 'fc_monitor/natural_frequencies',
    'resonance_alert': 'fc_monitor/resonance_alert',
    'response': 'fc_monitor/response',
    'wave_direction': 'wave_direction',
}
#: the message class of each (a topic recorded as another type is not the monitor's)
CLASSES = {
    'joint_states': JointState, 'wave_spectrum': Float64MultiArray,
    'natural_frequencies': Float64MultiArray, 'resonance_alert': DiagnosticStatus,
    'response': Float64MultiArray, 'wave_direction': Float64,
}


@dataclass(frozen=True)
class DecisionSeries:
    """
    The series of one decision log, times in seconds from its first message.

    Attributes
    ----------
    joint_time_s, slew_deg, wire_length_m : numpy.ndarray, shape (n,)
        Crane joint states: slew [deg] as read (0 = boom over the bow) and wire
        paid out [m]; NaN where a message has no hoist joint.
    sea_time_s, hs_m, tp_s : numpy.ndarray, shape (m,)
        Wave spectra: significant height [m] and peak period [s].
    modes_time_s : numpy.ndarray, shape (p,)
        Times of the natural-frequency messages.
    omega_rad_s : numpy.ndarray, shape (p, k)
        Natural frequencies [rad/s], ascending as published; NaN where a
        message had fewer than k modes.
    alert_time_s : numpy.ndarray, shape (q,)
        Times of the operator alerts (``resonance_alert``).
    alert_level : numpy.ndarray of int, shape (q,)
        Their levels (``Level`` values); each holds until the next alert.
    alert_message : tuple of str, shape (q,)
        Their messages.
    duration_s : float
        Time of the last message of the log.
    start_ns : int
        Log time of the first message, ns since the epoch.
    model : str
        The model the monitor ran with ('' if the log does not say).
    model_file : str
        Its file, as the live node logs it ('' if the log does not say).
    source : str
        The log it came from, for the title.
    joint_names : tuple of str
        Every joint name the joint states held (to check a joint name given by a person).
    response_time_s : numpy.ndarray, shape (r,)
        Times of the predicted-response messages (``~/response``; none on a model
        without wave excitation).
    utilisation : numpy.ndarray, shape (r, len(RESPONSE_NAMES))
        Their utilisation column (MPM / limit; 0 for a response without a limit), in
        ``RESPONSE_NAMES`` order (by the names of the message's layout: a log written
        before a response existed has NaN for it).
    heading_time_s, heading_deg : numpy.ndarray, shape (h,)
        Wave directions received (deg, waves from, relative to the bow).
    unfinished : tuple of str
        One sentence per file of the log that was never finished (the monitor was
        killed): where reading it stopped. The series hold what was read up to there.

    """

    joint_time_s: np.ndarray
    slew_deg: np.ndarray
    wire_length_m: np.ndarray
    sea_time_s: np.ndarray
    hs_m: np.ndarray
    tp_s: np.ndarray
    modes_time_s: np.ndarray
    omega_rad_s: np.ndarray
    alert_time_s: np.ndarray
    alert_level: np.ndarray
    alert_message: Tuple[str, ...]
    duration_s: float
    start_ns: int = 0
    model: str = ''
    source: str = ''
    joint_names: Tuple[str, ...] = ()
    response_time_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    utilisation: np.ndarray = field(default_factory=lambda: np.zeros((0, len(RESPONSE_NAMES))))
    heading_time_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    heading_deg: np.ndarray = field(default_factory=lambda: np.zeros(0))
    unfinished: Tuple[str, ...] = ()
    model_file: str = ''

    @property
    def period_s(self) -> np.ndarray:
        """Natural periods [s], shape (p, k)."""
        with np.errstate(divide='ignore'):
            return 2.0 * np.pi / self.omega_rad_s


def response_utilisation(msg: Any) -> Optional[List[float]]:
    """
    Return the utilisation column of a ``~/response`` message in ``RESPONSE_NAMES`` order.

    The rows are named in its first dim's label (``response (barge_heave,...)``); a
    response the message does not have is NaN. None for a message of another layout.
    """
    dims = list(msg.layout.dim)
    if not dims or not dims[0].label.startswith('response (') or len(msg.data) != 4 * int(
            dims[0].size):
        return None
    rows = dims[0].label[len('response ('):].rstrip(')').split(',')
    if len(rows) != int(dims[0].size):
        return None
    column = dict(zip(rows, (float(u) for u in msg.data[3::4])))
    return [column.get(name, math.nan) for name in RESPONSE_NAMES]


def _topic_names(topics: Sequence[str], namespace: Optional[str], source: str
                 ) -> Dict[str, str]:
    """Map each key of :data:`SUFFIXES` to the log's topic of that monitor's namespace."""
    found: Dict[str, Dict[str, str]] = {}
    for topic in topics:
        for key, suffix in SUFFIXES.items():
            if topic == suffix or topic.endswith('/' + suffix):
                ns = topic[:-len(suffix)].rstrip('/') or '/'
                found.setdefault(ns, {})[key] = topic
    if namespace is not None:
        ns = '/' + namespace.strip('/') if namespace.strip('/') else '/'
        if ns not in found:
            raise LogError(f'{source} holds no topic of the monitor under namespace {ns!r}'
                           + (f' (namespaces: {", ".join(sorted(found))})' if found else ''))
        return found[ns]
    if not found:
        raise LogError(f"{source} holds none of the monitor's topics "
                       f'({", ".join(SUFFIXES.values())}, under any namespace)')
    if len(found) > 1:
        raise LogError(f'{source} holds the topics of {len(found)} monitors (namespaces '
                       f'{", ".join(sorted(found))}); choose one with --namespace')
    return next(iter(found.values()))


def _kind(topic: str, type_name: str) -> Optional[str]:
    """Return the key of :data:`SUFFIXES` a topic of the log is, if it is one of the monitor's."""
    for key, suffix in SUFFIXES.items():
        if topic == suffix or topic.endswith('/' + suffix):
            cls = CLASSES[key]
            wanted = f'{cls.__module__.split(".")[0]}/msg/{cls.__name__}'
            return key if type_name in (wanted, '') else None
    return None


def _read(path: str) -> Tuple[List[Tuple[str, int, Any]], Dict[str, str], Tuple[str, ...],
                              Optional[int]]:
    """
    Return the monitor's messages (topic, log time ns, message), custom data, stops, end.

    The end: the log time of the last message of any topic (the log runs to it).
    """
    if not Path(path).exists():
        raise LogError(f'decision log {path} does not exist')
    bag = Bag(path)
    kinds = {name: _kind(name, t.type_name) for name, t in bag.topics.items()}
    messages: List[Tuple[str, int, Any]] = []
    end_ns = None
    for m in bag.messages():
        end_ns = m.log_time_ns if end_ns is None else max(end_ns, m.log_time_ns)
        key = kinds.get(m.topic)
        if key is None:
            continue
        try:
            messages.append((m.topic, m.log_time_ns, deserialize_message(m.data, CLASSES[key])))
        except Exception:  # noqa: B902 - CDR the deserializer refuses: passed over
            continue
    unfinished = tuple(f'{stop.note}; fc-monitor recover {stop.path} writes a finished copy '
                       'beside it, which is then read in its place' for stop in bag.stops)
    return messages, bag.custom_data, unfinished, end_ns


class MonitorMessages(NamedTuple):
    """The monitor's messages of a decision log, in log-time order."""

    messages: List[Tuple[str, int, Any]]   # (key of SUFFIXES, log time ns, decoded message)
    custom: Dict[str, str]                 # the rosbag2 metadata's custom_data (model, ...)
    source: str                            # the log, as given
    unfinished: Tuple[str, ...] = ()       # a note per file that was never finished
    end_ns: Optional[int] = None           # the last message of any topic, ns


def monitor_messages(path: str, namespace: Optional[str] = None) -> MonitorMessages:
    """
    Read the monitor's messages of a decision log, each named by its key in :data:`SUFFIXES`.

    The messages are decoded with rclpy (as the node and replay decode them), in log-time
    order over every file of the log, through the package's one MCAP reader; the one
    reader behind ``fc-monitor report`` and ``fc-monitor view``.

    Raises
    ------
    LogError
        For a log that cannot be found or read, holds none of the monitor's topics, or
        the topics of several monitors without ``namespace``.

    """
    source = str(Path(path))
    found, custom, unfinished, end_ns = _read(path)
    names = _topic_names(sorted({t for t, _, _ in found}), namespace, source)
    keys = {topic: key for key, topic in names.items()}
    keyed = [(keys[topic], time_ns, msg) for topic, time_ns, msg in found if topic in keys]
    keyed.sort(key=lambda m: m[1])
    if not keyed:
        raise LogError(f'{source} holds no message of the monitor')
    return MonitorMessages(keyed, custom, source, unfinished, end_ns)


def read_decisions(path: str, namespace: Optional[str] = None, slew_joint: str = 'slew',
                   hoist_joint: str = 'hoist'):
    """
    Read a decision log into a :class:`DecisionSeries`.

    Parameters
    ----------
    path : str
        A bag folder or one ``.mcap`` file.
    namespace : str, optional
        The monitor's namespace, when the log holds several.
    slew_joint, hoist_joint : str
        Joint names of slew (rad) and hoist (m) in the joint states.

    Returns
    -------
    DecisionSeries
        Times in seconds from the log's first message of any topic read. Joint
        states and spectra the monitor would reject are left out.
        ``joint_names`` lists every joint name seen, so that a caller can say
        when ``slew_joint`` or ``hoist_joint`` matches none.

    Raises
    ------
    LogError
        For a log that cannot be found or read, or holds none of the monitor's topics.
        A file that was never finished is read as far as it goes, and said so in
        ``unfinished``.

    """
    log = monitor_messages(path, namespace)
    source, custom, messages, unfinished = log.source, log.custom, log.messages, log.unfinished
    ends = [] if log.end_ns is None else [log.end_ns]
    start_ns = messages[0][1]
    joints: List[Tuple[float, float, float]] = []
    seas: List[Tuple[float, float, float]] = []
    modes: List[Tuple[float, List[float]]] = []
    alerts: List[Tuple[float, int, str]] = []
    responses: List[Tuple[float, List[float]]] = []
    headings: List[Tuple[float, float]] = []
    hardware = ''
    wire = float('nan')
    joint_names: Dict[str, None] = {}
    for key, time_ns, msg in messages:
        t = (time_ns - start_ns) * 1e-9
        if key == 'joint_states':
            joint_names.update(dict.fromkeys(str(n) for n in msg.name))
            try:
                reading = read_joint_state(list(msg.name), list(msg.position), slew_joint,
                                           hoist_joint)
            except InputError:
                continue
            if reading.wire_length_m is not None:
                wire = reading.wire_length_m
            joints.append((t, reading.slew_deg, wire))
        elif key == 'wave_spectrum':
            dims = list(layout_dims(msg))
            try:
                summary = summarize(read_spectrum(dims, list(msg.data), key))
            except (InputError, FcMonitorError):
                continue
            seas.append((t, summary.hs_m, summary.tp_s))
        elif key == 'natural_frequencies':
            modes.append((t, [float(w) for w in msg.data]))
        elif key == 'response':
            row = response_utilisation(msg)
            if row is not None:
                responses.append((t, row))
        elif key == 'wave_direction' and math.isfinite(msg.data):
            headings.append((t, float(msg.data)))
        elif key == 'resonance_alert' and msg.name in ('', STATUS_RESONANCE):
            alerts.append((t, status_level(msg.level), str(msg.message)))
            hardware = hardware or str(msg.hardware_id)
    k = max((len(w) for _, w in modes), default=0)
    omega = np.full((len(modes), k), np.nan)
    for i, (_, w) in enumerate(modes):
        omega[i, :len(w)] = w
    return DecisionSeries(
        joint_time_s=_column(joints, 0), slew_deg=_column(joints, 1),
        wire_length_m=_column(joints, 2),
        sea_time_s=_column(seas, 0), hs_m=_column(seas, 1), tp_s=_column(seas, 2),
        modes_time_s=np.array([t for t, _ in modes], dtype=float), omega_rad_s=omega,
        alert_time_s=np.array([t for t, _, _ in alerts], dtype=float),
        alert_level=np.array([level for _, level, _ in alerts], dtype=int),
        alert_message=tuple(m for _, _, m in alerts),
        # to the log's last message of any topic: a node that ran on after its inputs
        # stopped (STALE, /diagnostics every second) is drawn to its end
        duration_s=(max([messages[-1][1]] + ends) - start_ns) * 1e-9, start_ns=start_ns,
        model=custom.get('model', '') or hardware, source=source,
        joint_names=tuple(joint_names),
        response_time_s=np.array([t for t, _ in responses], dtype=float),
        utilisation=np.array([u for _, u in responses], dtype=float).reshape(
            -1, len(RESPONSE_NAMES)),
        heading_time_s=_column(headings, 0), heading_deg=_column(headings, 1),
        unfinished=unfinished, model_file=custom.get('model_file', ''))


def _column(rows: List[Tuple[float, ...]], j: int) -> np.ndarray:
    return np.array([row[j] for row in rows], dtype=float)
