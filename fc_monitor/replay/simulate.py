"""
Simulated input bags: a scenario's sensor messages written as a rosbag2 MCAP recording.

The bag holds what ``ros2 bag record`` would have recorded from the crane and the
wave radar: ``sensor_msgs/JointState`` (joints ``slew`` in rad and ``hoist`` in m,
header stamped with the sample time), ``std_msgs/Float64MultiArray`` spectra in
the documented layout and, when the seas have a heading, ``std_msgs/Float64`` on
``/wave_direction`` with each spectrum (deg, waves from); log time = publish time =
the scenario time after ``start_time_utc``.  Written by the decision log's writer,
so it is a rosbag2 file in every respect (schemas, QoS, type hashes, metadata record).
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Iterator, Union

from builtin_interfaces.msg import Time
from fc_monitor.errors import LogError
from fc_monitor.replay.driver import open_output
from fc_monitor.replay.scenario_file import (DEFAULT_DIRECTION_TOPIC, DEFAULT_START_UTC,
                                             scenario_from_dict)
from fc_monitor.ros import messages
from fc_monitor.ros.outputs import INPUTS
from fc_monitor.scenario import Scenario, scenario_messages, TimedMessage
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

#: what a crane driver's publisher offers: rclpy's default (reliable, keep last 10)
JOINT_STATE_QOS = QoSProfile(depth=10)
_NS = 1_000_000_000


@dataclass(frozen=True)
class SimulatedBag:
    """What :func:`write_scenario_bag` wrote."""

    path: Path
    messages: Dict[str, int]      # topic -> count
    start_ns: int
    duration_s: float
    file_bytes: int


def _time_ns(scenario: Scenario, time_s: float) -> int:
    return int(scenario.extra.get('start_time_ns', 0)) + int(round(time_s * _NS))


def _in_gap(scenario: Scenario, time_s: float) -> bool:
    return any(a <= time_s < b for a, b in scenario.extra.get('joint_state_gaps', ()))


def joint_state_message(m: TimedMessage, stamp_ns: int) -> JointState:
    """Return the ``JointState`` of a scenario sample (velocity and effort zero)."""
    msg = JointState(name=list(m.names), position=[float(v) for v in m.values],
                     velocity=[0.0] * len(m.names), effort=[0.0] * len(m.names))
    sec, nanosec = divmod(stamp_ns, _NS)
    msg.header.stamp = Time(sec=sec, nanosec=nanosec)
    msg.header.frame_id = 'crane'
    return msg


def spectrum_message(m: TimedMessage) -> Float64MultiArray:
    """Return the documented ``Float64MultiArray`` of a scenario spectrum (rad/s layout)."""
    return messages.spectrum_message(m.values[:m.bins], m.values[m.bins:])


def bag_messages(scenario: Scenario) -> Iterator[tuple]:
    """Yield (log time ns, input key, message) of the scenario, joint-state gaps left out."""
    for m in scenario_messages(scenario):
        t_ns = _time_ns(scenario, m.time_s)
        if m.kind == 'joint_state':
            if not _in_gap(scenario, m.time_s):
                yield t_ns, 'joint_states', joint_state_message(m, t_ns)
        elif m.kind == 'wave_direction':
            yield t_ns, 'wave_direction', Float64(data=float(m.values[0]))
        else:
            yield t_ns, 'wave_spectrum', spectrum_message(m)


def write_scenario_bag(scenario: Scenario, out: Union[str, Path], *,
                       overwrite: bool = False) -> SimulatedBag:
    """
    Write the scenario's input messages as a rosbag2 bag.

    Parameters
    ----------
    scenario
        What to simulate (``extra`` from :func:`~fc_monitor.replay.scenario_file.load_scenario`:
        start time, joint-state gaps, topic names).
    out
        ``FILE.mcap`` (one file) or a folder (a bag directory).
    overwrite
        Replace ``FILE.mcap`` if it exists.

    Returns
    -------
    SimulatedBag

    """
    if 'start_time_ns' not in scenario.extra:       # a Scenario built in code
        defaults = scenario_from_dict({'name': 'x', 'duration_s': 1, 'slew_deg': [[0, 0]],
                                       'wire_length_m': [[0, 1]],
                                       'seas': [{'start_s': 0, 'hs_m': 1, 'tp_s': 5}],
                                       'start_time_utc': DEFAULT_START_UTC}).extra
        scenario = Scenario(**{**scenario.__dict__, 'extra': {**defaults, **scenario.extra}})
    out = Path(out)
    if overwrite and out.suffix == '.mcap' and out.is_file():
        out.unlink()
    topics = scenario.extra['topics']
    log = open_output(out, {'scenario': scenario.name, 'generator': 'fc-monitor simulate'})
    counts: Dict[str, int] = {}
    first = last = None
    try:
        if any(sea.heading_deg is not None for sea in scenario.seas):
            topics = {**topics, 'wave_direction': topics.get('wave_direction',
                                                             DEFAULT_DIRECTION_TOPIC)}
        for key, topic in topics.items():
            qos = JOINT_STATE_QOS if key == 'joint_states' else INPUTS[key].qos
            log.add_topic(topic, INPUTS[key].type_name, qos)
        for t_ns, key, msg in bag_messages(scenario):
            log.write(topics[key], msg, t_ns)
            counts[topics[key]] = counts.get(topics[key], 0) + 1
            first = t_ns if first is None else first
            last = t_ns
    finally:
        log.close()
    if first is None:
        raise LogError(f'the scenario {scenario.name!r} produced no messages')
    path = log.paths[0] if out.suffix == '.mcap' else out
    size = sum(p.stat().st_size for p in log.paths)
    return SimulatedBag(path, counts, first, (last - first) * 1e-9, size)
