"""
The live ROS 2 node ``fc_monitor``: a thin adapter around :class:`Monitor`.

Subscriptions hand each message, with the time it was received, to the pure
core; what the core says changed is published and logged. The node adds no
physics and no decisions of its own.
"""

from dataclasses import fields, replace
import os
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from fc_monitor.assessment import AlarmThresholds
from fc_monitor.errors import FcMonitorError
from fc_monitor.model import FORMULATIONS, load_model
from fc_monitor.monitor.core import Monitor, MonitorSettings, Update
from fc_monitor.ros import messages
from rcl_interfaces.msg import (FloatingPointRange, ParameterDescriptor, ParameterType,
                                SetParametersResult)
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, qos_profile_sensor_data, QoSProfile,
                       ReliabilityPolicy)
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

NODE_NAME = 'fc_monitor'

#: outputs other systems read at any time: the latest value, also for late joiners
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: the spectrum comes seldom and matters: reliable (matches reliable publishers)
SPECTRUM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
#: joint states come fast: best effort matches both reliable and best-effort publishers
JOINT_STATE_QOS = qos_profile_sensor_data
#: /diagnostics as diagnostic_updater publishes it
DIAGNOSTICS_QOS = QoSProfile(depth=10)

# ROS parameter name -> AlarmThresholds field, for the thresholds changeable at run time
_THRESHOLD_PARAMETERS = {f.name: f.name for f in fields(AlarmThresholds)}
_THRESHOLD_PARAMETERS['joint_state_max_age_s'] = _THRESHOLD_PARAMETERS.pop(
    'configuration_max_age_s')
_THRESHOLD_HELP = {
    'min_hs_m': ('below this significant wave height nothing alarms, m', 0.0, 10.0),
    'hs_deadband_m': ('an alarm is kept until Hs falls this far below min_hs_m, m', 0.0, 5.0),
    'warn_amplification': ('effective spectral amplification that warns', 1.0, 100.0),
    'error_amplification': ('effective spectral amplification that is an error', 1.0, 100.0),
    'amplification_deadband': ('amplification must fall this far below a threshold '
                               'before the level falls', 0.0, 50.0),
    'warn_band_energy': ('share of the wave energy near a mode that warns', 0.0, 1.0),
    'error_band_energy': ('share of the wave energy near a mode that is an error', 0.0, 1.0),
    'band_energy_deadband': ('band energy must fall this far below a threshold', 0.0, 1.0),
    'off_delay_s': ('how long the metrics must stay low before the level falls, s',
                    0.0, 3600.0),
    'spectrum_max_age_s': ('a wave spectrum older than this makes the assessment STALE, s',
                           1.0, 86400.0),
    'joint_state_max_age_s': ('joint states older than this make the assessment STALE, s',
                              0.05, 3600.0),
}


def _double(description: str, low: float, high: float,
            read_only: bool = False) -> ParameterDescriptor:
    return ParameterDescriptor(
        type=ParameterType.PARAMETER_DOUBLE, description=description, read_only=read_only,
        floating_point_range=[FloatingPointRange(from_value=low, to_value=high)])


def _string(description: str) -> ParameterDescriptor:
    return ParameterDescriptor(type=ParameterType.PARAMETER_STRING, description=description,
                               read_only=True)


def default_log_dir() -> Path:
    """Return where the decision log goes by default: ``$ROS_HOME/fc_monitor``."""
    ros_home = os.environ.get('ROS_HOME') or os.path.join(os.path.expanduser('~'), '.ros')
    return Path(ros_home) / 'fc_monitor'


class MonitorNode(Node):
    """
    The ``fc_monitor`` node: crane joint states and wave spectra in, alerts out.

    Parameters
    ----------
    recorder : callable, optional
        Called as ``recorder(topic, message, time_ns)`` for every input taken and
        every output published (the decision log); None for no log.
    **kwargs
        Passed to :class:`rclpy.node.Node` (``context``, ``parameter_overrides``, ...).

    """

    def __init__(self, recorder=None, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self._recorder = recorder
        defaults = MonitorSettings()
        self.declare_parameter('model_file', '', _string(
            "model file (YAML); empty: the paper's example shipped in config/"))
        self.declare_parameter('formulation', defaults.formulation, _string(
            f'stiffness formulation, one of {", ".join(FORMULATIONS)}'))
        self.declare_parameter('slew_joint', defaults.slew_joint, _string(
            'JointState name of the slew joint (rad; 0 = boom over the bow, +90 deg = port)'))
        self.declare_parameter('hoist_joint', defaults.hoist_joint, _string(
            'JointState name of the hoist joint (m of wire, boom tip to hook); empty: none'))
        self.declare_parameter('slew_deadband_deg', defaults.slew_deadband_deg, _double(
            'a smaller slew change does not recompute the modes, deg', 0.0, 30.0))
        self.declare_parameter('wire_deadband_m', defaults.wire_deadband_m, _double(
            'a smaller wire length change does not recompute the modes, m', 0.0, 10.0))
        self.declare_parameter('diagnostics_period_s', 1.0, _double(
            'period of /diagnostics and of the staleness check, s', 0.05, 60.0, True))
        thresholds = defaults.thresholds
        for name, attribute in _THRESHOLD_PARAMETERS.items():
            description, low, high = _THRESHOLD_HELP[name]
            self.declare_parameter(name, float(getattr(thresholds, attribute)),
                                   _double(description, low, high))

        model_file = self.get_parameter('model_file').value
        self._model = load_model(model_file or None)
        formulation = self.get_parameter('formulation').value
        if formulation not in FORMULATIONS:
            raise FcMonitorError(f'parameter formulation {formulation!r} is not one of '
                                 f'{", ".join(FORMULATIONS)}')
        settings = self._settings_from({})
        self.monitor = Monitor(self._model, settings, advisor=_advisor())
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._frequencies = self.create_publisher(Float64MultiArray, '~/natural_frequencies',
                                                  LATCHED)
        self._shapes = self.create_publisher(Float64MultiArray, '~/mode_shapes', LATCHED)
        self._alert = self.create_publisher(DiagnosticStatus, '~/resonance_alert', LATCHED)
        self._diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics',
                                                  DIAGNOSTICS_QOS)
        self.create_subscription(JointState, 'crane/joint_states', self._on_joint_state,
                                 JOINT_STATE_QOS)
        self.create_subscription(Float64MultiArray, 'wave_spectrum', self._on_spectrum,
                                 SPECTRUM_QOS)
        period = self.get_parameter('diagnostics_period_s').value
        self.create_timer(period, self._on_timer)
        self.topics = {
            'joint_states': self.resolve_topic_name('crane/joint_states'),
            'wave_spectrum': self.resolve_topic_name('wave_spectrum'),
            'natural_frequencies': self._frequencies.topic_name,
            'mode_shapes': self._shapes.topic_name,
            'resonance_alert': self._alert.topic_name,
            'diagnostics': self._diagnostics.topic_name,
        }
        now = self._now()
        self._publish_alert(now)
        self._publish_diagnostics(now)
        self.get_logger().info(f'monitoring {self._model.name} ({self._model.source}); '
                               f'{self.monitor.alert(now[0]).message}')

    # -- callbacks: message in, core, publish --------------------------------------------

    def _on_joint_state(self, msg: JointState) -> None:
        t = self._now()
        self._record(self.topics['joint_states'], msg, t[1])
        self._handle(self.monitor.on_joint_state(t[0], msg.name, msg.position), t, 'joint')

    def _on_spectrum(self, msg: Float64MultiArray) -> None:
        t = self._now()
        self._record(self.topics['wave_spectrum'], msg, t[1])
        self._handle(self.monitor.on_spectrum(t[0], messages.layout_dims(msg), msg.data), t,
                     'spectrum')

    def _on_timer(self) -> None:
        t = self._now()
        self._handle(self.monitor.tick(t[0]), t, None)
        self._publish_diagnostics(t)

    def _handle(self, update: Update, t, source: Optional[str]) -> None:
        if update.rejected and update.log_rejection:
            self.get_logger().warning(f'rejected a {source} message: {update.rejected} '
                                      f'(this reason is logged once a minute)')
        if update.modes is not None:
            self._publish(self._frequencies, messages.frequencies_message(update.modes), t)
            self._publish(self._shapes, messages.shapes_message(update.modes), t)
        if update.alert is not None:
            self._publish_alert(t)
            self.get_logger().info(f'{update.alert.level.name}: {update.alert.message}')
        if update.statuses_changed and source is not None:
            self._publish_diagnostics(t)

    # -- outputs -------------------------------------------------------------------

    def _publish(self, publisher, msg, t) -> None:
        publisher.publish(msg)
        self._record(publisher.topic_name, msg, t[1])

    def _publish_alert(self, t) -> None:
        self._publish(self._alert, messages.status_message(self.monitor.alert(t[0])), t)

    def _publish_diagnostics(self, t) -> None:
        msg = messages.diagnostics_message(self.monitor.statuses(t[0]),
                                           self.get_clock().now().to_msg())
        self._publish(self._diagnostics, msg, t)

    def _record(self, topic: str, msg, time_ns: int) -> None:
        if self._recorder is None:
            return
        try:
            self._recorder(topic, msg, time_ns)
            self.monitor.log_error = ''
        except FcMonitorError as err:
            if self.monitor.log_error != str(err):
                self.get_logger().error(f'decision log: {err}; alerts go on')
            self.monitor.log_error = str(err)

    def _now(self):
        ns = self.get_clock().now().nanoseconds
        return ns * 1e-9, ns

    # -- parameters ----------------------------------------------------------------

    def _settings_from(self, changed: Dict[str, Any]) -> MonitorSettings:
        def value(name):
            return changed[name] if name in changed else self.get_parameter(name).value

        thresholds = AlarmThresholds(**{attribute: float(value(name))
                                        for name, attribute in _THRESHOLD_PARAMETERS.items()})
        return MonitorSettings(
            slew_joint=value('slew_joint'), hoist_joint=value('hoist_joint'),
            slew_deadband_deg=float(value('slew_deadband_deg')),
            wire_deadband_m=float(value('wire_deadband_m')),
            formulation=value('formulation'),
            joint_state_topic=self.resolve_topic_name('crane/joint_states'),
            spectrum_topic=self.resolve_topic_name('wave_spectrum'),
            thresholds=thresholds)

    def _on_set_parameters(self, parameters: List[rclpy.parameter.Parameter]
                           ) -> SetParametersResult:
        try:
            settings = self._settings_from({p.name: p.value for p in parameters})
        except (FcMonitorError, TypeError, ValueError) as err:
            return SetParametersResult(successful=False, reason=str(err))
        self.monitor.update_settings(replace(settings))
        return SetParametersResult(successful=True)


def _advisor():
    """Return the advice function of the assessment, if that module is installed."""
    try:
        from fc_monitor.assessment import advice
    except ImportError:
        return None
    return getattr(advice, 'advise_sentence', None)


def main(args: Optional[List[str]] = None, recorder_factory=None) -> int:
    """Run the node until SIGINT or SIGTERM (``ros2 run fc_monitor monitor``)."""
    rclpy.init(args=args)           # handles SIGINT and SIGTERM: spin ends, we clean up
    node = None
    recorder = None
    try:
        recorder = recorder_factory() if recorder_factory else None
        node = MonitorNode(recorder=recorder)
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except FcMonitorError as err:
        print(f'fc_monitor: error: {err}', file=sys.stderr)
        return 2
    finally:
        if recorder is not None and hasattr(recorder, 'close'):
            recorder.close()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
