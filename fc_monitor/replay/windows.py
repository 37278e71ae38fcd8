"""
The IMU windows worked out by the replay: a bag with IMUs and no logged results (issue 24).

A live node's log holds each window's result (``fc_monitor/measured``,
``fc_monitor/estimated_sea``), which replay applies at its log time. A bag of the IMUs
alone (``fc-monitor simulate`` of a scenario with ``truth:``, the shipped drift bag)
has none: replay then keeps the windows as the node does
(:class:`fc_monitor.monitor.measured.MeasuredState`, its settings the node's parameters:
the params file's and the defaults), asks for a window after each IMU message as the
node's decisions thread does, works it out at once
(:func:`fc_monitor.measured.window.work_out_window`) and hands the result to the monitor
at the time of the IMU message that asked for it, in the node's order: the roll damping
change, ``~/measured`` (its ``alert_clause``), ``~/estimated_sea``; both written into the
replay's log (a replay of the replay applies them as logged). The live node applies the
same results when its worker has them, seconds of input time later: the same sentences
in the same order, at other times (docs/measured.md).
"""

from dataclasses import replace
import math
from typing import Any, Callable, Dict, List, Mapping

from fc_monitor.errors import ConfigurationError, FcMonitorError
from fc_monitor.model import CraneModel
from fc_monitor.monitor.core import Monitor, Update
from fc_monitor.monitor.measured import measured_settings, MeasuredState
from fc_monitor.ros import messages

#: the node's IMU inputs, relative to its namespace, and their keys
IMU_TOPICS = {'barge/imu': 'barge_imu', 'load/imu': 'load_imu'}
#: the largest IMU message read (the node's bound)
MAX_IMU_BYTES = 4096
#: the window's results, relative to the namespace: topic, type
RESULT_TOPICS = {'measured': ('fc_monitor/measured', 'diagnostic_msgs/msg/DiagnosticStatus'),
                 'estimated_sea': ('fc_monitor/estimated_sea',
                                   'std_msgs/msg/Float64MultiArray')}


def imu_topics(bag_topics: Mapping[str, Any], ns: str) -> Dict[str, str]:
    """Return the bag's IMU topics in the namespace ``ns`` ('/' or '/ns/'): topic -> key."""
    out = {}
    for relative, key in IMU_TOPICS.items():
        topic = ns + relative
        rec = bag_topics.get(topic)
        if rec is not None and rec.type_name == 'sensor_msgs/msg/Imu':
            out[topic] = key
    return out


class ReplayWindows:
    """The node's IMU windows in a replay: taken, asked for, worked out, applied."""

    def __init__(self, model: CraneModel, monitor: Monitor, values: Mapping[str, Any],
                 topics: Dict[str, str], ns: str) -> None:
        """
        Keep the windows of ``topics`` (topic -> 'barge_imu' or 'load_imu').

        Raises
        ------
        ConfigurationError
            A measured parameter the node would refuse.

        """
        self.model = model
        self.monitor = monitor
        self.topics = topics
        self.state = MeasuredState(measured_settings(values), model.gravity_m_s2)
        self.results = {key: ns + name for key, (name, _) in RESULT_TOPICS.items()}
        self.worked = 0
        self.failed: List[str] = []

    def on_imu(self, topic: str, data: bytes, time_ns: int,
               handle: Callable[[Update, int], None],
               record: Callable[[str, str, Any, int], None]) -> None:
        """
        Take one IMU message at ``time_ns``; work out and apply a window when one is due.

        ``handle(update, time_ns)`` takes the monitor's updates (the replay's handle),
        ``record(topic, type, msg, time_ns)`` writes a result into the replay's log.
        """
        from rclpy.serialization import deserialize_message
        from sensor_msgs.msg import Imu
        key = self.topics[topic]
        t = time_ns * 1e-9
        state = self.state
        if len(data) > MAX_IMU_BYTES:
            state.refused[key] += 1
            state.last_refusal = f'{topic}: a message of {len(data)} bytes is not an Imu'
            return
        try:
            msg = deserialize_message(data, Imu)
        except Exception as err:  # noqa: B902 - whatever the deserializer refuses
            state.refused[key] += 1
            state.last_refusal = f'{topic}: a message does not deserialize ({type(err).__name__})'
            return
        o, a = msg.orientation, msg.linear_acceleration
        state.on_imu(key, t, (o.x, o.y, o.z, o.w), (a.x, a.y, a.z), topic)
        m = self.monitor
        request = state.request(t, m.modes, m.settings.roll_damping_ratio, m.settings.formulation)
        if request is None:
            return
        from fc_monitor.measured.window import work_out_window
        try:
            result = work_out_window(request, self.model)
        except FcMonitorError as err:
            state.apply(None, str(err))
            self.failed.append(f'{t:.1f} s: {err}')
            return
        state.apply(result)
        self.worked += 1
        self._into_monitor(time_ns, handle, record)

    def _into_monitor(self, time_ns: int, handle: Callable[[Update, int], None],
                      record: Callable[[str, str, Any, int], None]) -> None:
        """Apply in the node's order: roll damping change, ``~/measured``, ``~/estimated_sea``."""
        t = time_ns * 1e-9
        state, monitor = self.state, self.monitor
        ratio = state.calibrated(monitor.settings.roll_damping_ratio)
        if abs(ratio - monitor.settings.roll_damping_ratio) >= 1e-4 and math.isfinite(ratio):
            try:
                update = monitor.update_settings(
                    replace(monitor.settings, roll_damping_ratio=ratio), t)
            except ConfigurationError:
                update = None
            if update is not None:
                handle(update, time_ns)
        status = messages.status_message(state.status(t, self.model.hardware_id,
                                                      monitor.prediction))
        record(self.results['measured'], RESULT_TOPICS['measured'][1], status, time_ns)
        if state.result is not None:
            handle(monitor.on_model_check(t, state.alert_clause()), time_ns)
        sea = state.result.sea if state.result is not None else None
        if sea is not None and sea.spectrum is not None:
            msg = messages.spectrum_message(sea.spectrum.omega_rad_s, sea.spectrum.s_m2s_rad)
            record(self.results['estimated_sea'], RESULT_TOPICS['estimated_sea'][1], msg,
                   time_ns)
            handle(monitor.on_estimated_sea(t, messages.layout_dims(msg), msg.data,
                                            self.results['estimated_sea']), time_ns)
