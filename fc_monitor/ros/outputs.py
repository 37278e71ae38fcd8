"""
What the monitor publishes for an update: shared by the live node and bag replay.

Given the :class:`~fc_monitor.monitor.core.Monitor` and the
:class:`~fc_monitor.monitor.core.Update` one input or tick produced, this module
says which messages go out on which output (and so into the decision log), so
that a replay writes exactly what the live node would have published.
"""

from typing import Iterator, NamedTuple, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from fc_monitor.model import ModalResult
from fc_monitor.monitor.core import Monitor, Status, Update
from fc_monitor.monitor.measured import MeasuredState, with_drift
from fc_monitor.ros import messages
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, qos_profile_sensor_data, QoSProfile,
                       ReliabilityPolicy)
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

#: outputs other systems read at any time: the latest value, also for late joiners
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: /diagnostics as diagnostic_updater publishes it
DIAGNOSTICS_QOS = QoSProfile(depth=10)


class Topic(NamedTuple):
    """One topic of the node: its name relative to the node, type and QoS."""

    name: str
    msg_class: type
    type_name: str
    qos: QoSProfile


OUTPUTS = {
    'natural_frequencies': Topic('~/natural_frequencies', Float64MultiArray,
                                 'std_msgs/msg/Float64MultiArray', LATCHED),
    'mode_shapes': Topic('~/mode_shapes', Float64MultiArray, 'std_msgs/msg/Float64MultiArray',
                         LATCHED),
    'resonance_alert': Topic('~/resonance_alert', DiagnosticStatus,
                             'diagnostic_msgs/msg/DiagnosticStatus', LATCHED),
    'response': Topic('~/response', Float64MultiArray, 'std_msgs/msg/Float64MultiArray',
                      LATCHED),
    'diagnostics': Topic('/diagnostics', DiagnosticArray, 'diagnostic_msgs/msg/DiagnosticArray',
                         DIAGNOSTICS_QOS),
}
#: the inputs, relative to the node's namespace; the QoS is the node's subscription's
INPUTS = {
    'joint_states': Topic('crane/joint_states', JointState, 'sensor_msgs/msg/JointState',
                          qos_profile_sensor_data),
    'wave_spectrum': Topic('wave_spectrum', Float64MultiArray, 'std_msgs/msg/Float64MultiArray',
                           QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                                      reliability=ReliabilityPolicy.RELIABLE,
                                      durability=DurabilityPolicy.VOLATILE)),
    'wave_direction': Topic('wave_direction', Float64, 'std_msgs/msg/Float64',
                            QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                                       reliability=ReliabilityPolicy.RELIABLE,
                                       durability=DurabilityPolicy.VOLATILE)),
    'wave_partitions': Topic('wave_partitions', Float64MultiArray,
                             'std_msgs/msg/Float64MultiArray',
                             QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                                        reliability=ReliabilityPolicy.RELIABLE,
                                        durability=DurabilityPolicy.VOLATILE)),
    # issue 23: a forecast comes every few hours; the latest is latched (its publisher
    # is transient_local, so that a node started later has it)
    'wave_forecast': Topic('wave_forecast', Float64MultiArray, 'std_msgs/msg/Float64MultiArray',
                           LATCHED),
}


def modes_messages(modes: ModalResult) -> Iterator[Tuple[str, object]]:
    """Yield the natural frequencies, then the mode shapes, of a recompute (built in turn)."""
    yield 'natural_frequencies', messages.frequencies_message(modes)
    yield 'mode_shapes', messages.shapes_message(modes)


def update_messages(monitor: Monitor, update: Update, stamp,
                    with_diagnostics: bool = True,
                    measured: Optional[MeasuredState] = None) -> Iterator[Tuple[str, object]]:
    """
    Yield the (output key, message) pairs to publish after ``update``, in order.

    The natural frequencies come first and each message is built only when the
    previous one has been taken (the live node publishes the frequencies before the
    mode shapes are even built).

    Parameters
    ----------
    monitor : Monitor
        The monitor that made the update (for the current statuses).
    update : Update
        What the input or tick changed.
    stamp : builtin_interfaces.msg.Time
        Header stamp of the /diagnostics message.
    with_diagnostics : bool
        Also /diagnostics when a status changed (the periodic one is the caller's).
    measured : MeasuredState or None
        The IMU windows, for /diagnostics (:func:`diagnostics`).

    """
    if update.modes is not None:
        yield 'natural_frequencies', messages.frequencies_message(update.modes)
    if update.alert is not None:
        yield 'resonance_alert', messages.status_message(update.alert)
    if update.modes is not None:
        yield 'mode_shapes', messages.shapes_message(update.modes)
    if update.response is not None:
        yield 'response', messages.response_message(update.response)
    if with_diagnostics and update.statuses_changed:
        yield 'diagnostics', diagnostics(monitor, update.time_s, stamp, measured=measured)


def diagnostics(monitor: Monitor, time_s: float, stamp, extra: Sequence[Status] = (),
                measured: Optional[MeasuredState] = None):
    """
    Return the /diagnostics message of the monitor's statuses at ``time_s``.

    ``extra``: the adapter's own statuses after the monitor's three (the live node's
    ``fc_monitor: log``). ``measured``: the IMU windows (issue 24); once an IMU has
    spoken, ``fc_monitor: model`` says their drift and ``fc_monitor: measured`` comes
    last, in the live node and in a replay that works the windows out alike.
    """
    statuses = tuple(monitor.statuses(time_s))
    last: Tuple[Status, ...] = ()
    if measured is not None and measured.spoken:
        resonance, inputs, model = statuses
        statuses = (resonance, inputs, with_drift(model, measured))
        last = (measured.status(time_s, monitor.model.hardware_id, monitor.prediction),)
    return messages.diagnostics_message(statuses + tuple(extra) + last, stamp)
