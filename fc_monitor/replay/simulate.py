"""
Simulated input bags: a scenario's sensor messages written as a rosbag2 MCAP recording.

The bag holds what ``ros2 bag record`` would have recorded from the crane and the
wave radar: ``sensor_msgs/JointState`` (joints ``slew`` in rad and ``hoist`` in m,
header stamped with the sample time), ``std_msgs/Float64MultiArray`` spectra in
the documented layout and, when the seas have a heading, ``std_msgs/Float64`` on
``/wave_direction`` with each spectrum (deg, waves from); log time = publish time =
the scenario time after ``start_time_utc``.  Written by the decision log's writer,
so it is a rosbag2 file in every respect (schemas, QoS, type hashes, metadata record).

A scenario with ``truth:`` (issue 24) also holds the ``sensor_msgs/Imu`` messages of the
barge's IMU (and the load's) of a "true" crane that differs from the model
(:mod:`fc_monitor.measured.truth`): one Gaussian record of the true crane's linear
system per sea state (the configuration the scenario holds, the sea's JONSWAP from its
heading), sampled at ``imu.rate_hz`` with the IMU's white noise, stamped and logged at
the sample time.
"""

from dataclasses import dataclass
import heapq
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Union

from builtin_interfaces.msg import Time
from fc_monitor.assessment import jonswap
from fc_monitor.errors import LogError
from fc_monitor.measured import truth as T
from fc_monitor.model import CraneModel, load_model
from fc_monitor.model.configuration import Configuration
from fc_monitor.replay.driver import open_output
from fc_monitor.replay.scenario_file import (DEFAULT_DIRECTION_TOPIC, DEFAULT_START_UTC,
                                             scenario_from_dict)
from fc_monitor.ros import messages
from fc_monitor.ros.outputs import INPUTS
from fc_monitor.scenario import Scenario, scenario_messages, TimedMessage
from rclpy.qos import qos_profile_sensor_data, QoSProfile
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64, Float64MultiArray

#: what a crane driver's publisher offers: rclpy's default (reliable, keep last 10)
JOINT_STATE_QOS = QoSProfile(depth=10)
_NS = 1_000_000_000
IMU_KEYS = ('barge_imu', 'load_imu')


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


def imu_messages(scenario: Scenario, model: CraneModel) -> List[tuple]:
    """
    Return (log time ns, 'barge_imu' or 'load_imu', Imu) of the true crane, in time order.

    One record per sea state (from its start to the next one's, or the end), seeded with
    the scenario's seed and the sea's index; nothing without ``truth:``.
    """
    truth, imu = scenario.extra.get('truth'), scenario.extra.get('imu')
    if truth is None:
        return []
    rate = imu['rate_hz']
    cfg = Configuration(slew_deg=float(scenario.slew_deg[0][1]),
                        wire_length_m=float(scenario.wire_length_m[0][1]))
    g = model.gravity_m_s2
    seas = sorted(scenario.seas, key=lambda sea: sea.start_s)
    out = []
    for i, sea in enumerate(seas):
        end = seas[i + 1].start_s if i + 1 < len(seas) else scenario.duration_s
        if int(round((end - sea.start_s) * rate)) < 2:
            continue
        seed = scenario.seed + 1 + 3 * i
        x, a = T.simulate_coordinates(model, truth, cfg, jonswap(sea.hs_m, sea.tp_s, sea.gamma),
                                      sea.heading_deg, end - sea.start_s, rate, seed)
        records = [('barge_imu', T.imu_record(
            x, a, rate, T.ImuMount(imu['barge_position_m'], imu['barge_yaw_deg']), g,
            seed + 1, start_s=sea.start_s))]
        if imu['load']:
            records.append(('load_imu', T.imu_record(
                x, a, rate, T.ImuMount(imu['load_position_m'], 0.0), g, seed + 2,
                body='load', transform=T.load_imu_transform(model, truth, cfg),
                start_s=sea.start_s)))
        for key, rec in records:
            for t, q, w, f in zip(rec.time_s, rec.orientation_xyzw,
                                  rec.angular_velocity_rad_s, rec.acceleration_m_s2):
                t_ns = _time_ns(scenario, float(t))
                out.append((t_ns, key, imu_message(q, w, f, t_ns, key)))
    out.sort(key=lambda row: (row[0], row[1]))
    return out


def imu_message(q, w, f, stamp_ns: int = 0, frame_id: str = '') -> Imu:
    """Return the Imu of orientation ``q`` (x, y, z, w), angular velocity ``w``, force ``f``."""
    msg = Imu()
    sec, nanosec = divmod(stamp_ns, _NS)
    msg.header.stamp = Time(sec=sec, nanosec=nanosec)
    msg.header.frame_id = frame_id
    o, v, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
    o.x, o.y, o.z, o.w = (float(c) for c in q)
    v.x, v.y, v.z = (float(c) for c in w)
    a.x, a.y, a.z = (float(c) for c in f)
    return msg


def bag_messages(scenario: Scenario, model: Optional[CraneModel] = None) -> Iterator[tuple]:
    """
    Yield (log time ns, input key, message) of the scenario, joint-state gaps left out.

    With ``truth:``, the IMUs' messages too (``model``: the model the truth differs from,
    default the default model), after the others of the same time.
    """
    sensors = _sensor_messages(scenario)
    if scenario.extra.get('truth') is None:
        yield from sensors
        return
    imus = imu_messages(scenario, model if model is not None else load_model())
    yield from heapq.merge(sensors, imus, key=lambda row: row[0])


def _sensor_messages(scenario: Scenario) -> Iterator[tuple]:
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
                       overwrite: bool = False,
                       model: Optional[CraneModel] = None) -> SimulatedBag:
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
    model
        The model a ``truth:`` differs from (default: the default model).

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
            if key in IMU_KEYS:         # an IMU driver's publisher: sensor data QoS
                log.add_topic(topic, 'sensor_msgs/msg/Imu', qos_profile_sensor_data)
                continue
            qos = JOINT_STATE_QOS if key == 'joint_states' else INPUTS[key].qos
            log.add_topic(topic, INPUTS[key].type_name, qos)
        for t_ns, key, msg in bag_messages(scenario, model):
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
