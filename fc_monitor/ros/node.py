"""
The live ROS 2 node ``fc_monitor``: a thin adapter around :class:`Monitor`.

Subscriptions hand each message, with the time it was received, to the pure
core; what the core says changed is published and logged. The node adds no
physics and no decisions of its own.
"""

from dataclasses import fields
import datetime
import os
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional

from fc_monitor.assessment import AlarmThresholds
from fc_monitor.assessment.advice import advise_sentence
from fc_monitor.errors import FcMonitorError, LogError
from fc_monitor.log import DecisionLog
from fc_monitor.model import FORMULATIONS, load_model
from fc_monitor.model.checks import load_mass_warning
from fc_monitor.monitor.core import Monitor, MonitorSettings, Update
from fc_monitor.ros import messages, outputs
from fc_monitor.ros.outputs import INPUTS, OUTPUTS
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

NODE_NAME = 'fc_monitor'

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

    Every input taken and every output published also goes to the decision log
    (rosbag2 MCAP under the ``log_dir`` parameter), with the time the input was
    received. A log that cannot be written is an ERROR in ``fc_monitor: model``;
    the monitor goes on alerting without it.

    Parameters
    ----------
    **kwargs
        Passed to :class:`rclpy.node.Node` (``context``, ``parameter_overrides``, ...).

    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self._declare_parameters()
        model_file = self.get_parameter('model_file').value
        self._model = load_model(model_file or None)
        formulation = self.get_parameter('formulation').value
        if formulation not in FORMULATIONS:
            raise FcMonitorError(f'parameter formulation {formulation!r} is not one of '
                                 f'{", ".join(FORMULATIONS)}')
        self.monitor = Monitor(self._model, self._settings_from({}), advisor=advise_sentence)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._outputs = {key: self.create_publisher(out.msg_class, out.name, out.qos)
                         for key, out in OUTPUTS.items()}
        for key, callback in (('joint_states', self._on_joint_state),
                              ('wave_spectrum', self._on_spectrum)):
            topic = INPUTS[key]
            self.create_subscription(topic.msg_class, topic.name, callback, topic.qos)
        self.topics = {key: self.resolve_topic_name(topic.name)
                       for key, topic in INPUTS.items()}
        self.topics.update({key: pub.topic_name for key, pub in self._outputs.items()})
        self.log: Optional[DecisionLog] = None
        self._logged_topics: set = set()
        self._open_log()
        self.create_timer(self.get_parameter('diagnostics_period_s').value, self._on_timer)

        now = self._now()
        self._publish('resonance_alert', messages.status_message(self.monitor.alert(now[0])),
                      now)
        self._publish('diagnostics', outputs.diagnostics(self.monitor, now[0], self._stamp()),
                      now)
        where = f'; decision log in {self.log.folder}' if self.log else ''
        self.get_logger().info(f'monitoring {self._model.name} ({self._model.source}){where}; '
                               f'{self.monitor.alert(now[0]).message}')
        warning = load_mass_warning(self._model)      # also in the fc_monitor: model status
        if warning:
            self.get_logger().warn(f'{self._model.source}: {warning}')

    def _declare_parameters(self) -> None:
        defaults = MonitorSettings()
        self.declare_parameter('model_file', '', _string(
            'model file (YAML); empty: the consistent model shipped in config/ '
            '(omae2011_consistent.yaml)'))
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
        self.declare_parameter('log_dir', '', _string(
            'folder of the decision logs (one sub-folder per run, created if missing); '
            'empty: $ROS_HOME/fc_monitor'))
        self.declare_parameter('log_enabled', True, ParameterDescriptor(
            type=ParameterType.PARAMETER_BOOL, read_only=True,
            description='write the decision log'))
        self.declare_parameter('log_max_file_mb', 256, ParameterDescriptor(
            type=ParameterType.PARAMETER_INTEGER, read_only=True,
            description='a log file is closed and a new one started past this size, MiB',
            integer_range=[IntegerRange(from_value=1, to_value=65536)]))
        thresholds = defaults.thresholds
        for name, attribute in _THRESHOLD_PARAMETERS.items():
            description, low, high = _THRESHOLD_HELP[name]
            self.declare_parameter(name, float(getattr(thresholds, attribute)),
                                   _double(description, low, high))

    # -- callbacks: message in, core, publish --------------------------------------------

    def _on_joint_state(self, msg: JointState) -> None:
        t = self._now()
        self._handle(self.monitor.on_joint_state(t[0], msg.name, msg.position), t, 'joint')
        self._record('joint_states', msg, t[1])      # after the outputs: they wait less

    def _on_spectrum(self, msg: Float64MultiArray) -> None:
        t = self._now()
        self._handle(self.monitor.on_spectrum(t[0], messages.layout_dims(msg), msg.data), t,
                     'spectrum')
        self._record('wave_spectrum', msg, t[1])

    def _on_timer(self) -> None:
        t = self._now()
        self._handle(self.monitor.tick(t[0]), t, None)
        self._publish('diagnostics', outputs.diagnostics(self.monitor, t[0], self._stamp()), t)

    def _handle(self, update: Update, t, source: Optional[str]) -> None:
        if update.rejected and update.log_rejection:
            self.get_logger().warning(f'rejected a {source} message: {update.rejected} '
                                      f'(this reason is logged once a minute)')
        for key, msg in outputs.update_messages(self.monitor, update, self._stamp(),
                                                with_diagnostics=source is not None):
            self._publish(key, msg, t)
        if update.alert is not None:
            self.get_logger().info(f'{update.alert.level.name}: {update.alert.message}')

    # -- outputs and the log --------------------------------------------------------

    def _publish(self, key: str, msg, t) -> None:
        self._outputs[key].publish(msg)
        self._record(key, msg, t[1])

    def _open_log(self) -> None:
        if not self.get_parameter('log_enabled').value:
            return
        root = Path(self.get_parameter('log_dir').value or default_log_dir()).expanduser()
        run = datetime.datetime.now(datetime.timezone.utc).strftime('fc_monitor_%Y%m%d_%H%M%S')
        folder = root / run
        for n in range(1, 100):
            if not folder.exists():
                break
            folder = root / f'{run}_{n}'
        try:
            self.log = DecisionLog(
                folder, max_file_bytes=self.get_parameter('log_max_file_mb').value << 20,
                custom_data={'model': self._model.name, 'model_file': self._model.source})
        except LogError as err:
            self.monitor.log_error = str(err)
            self.get_logger().error(f'decision log: {err}; alerts go on without it')

    def _record(self, key: str, msg, time_ns: int) -> None:
        log = self.log
        if log is None:
            return
        if log.error is None:
            topic = self.topics[key]
            try:
                if topic not in self._logged_topics:
                    log.add_topic(topic, *self._type_and_qos(key, topic))
                    self._logged_topics.add(topic)
                log.write(topic, msg, time_ns)
            except LogError:
                pass                                # kept in log.error
        # a write here or the log's flush thread (disk full) may have failed
        if log.error is not None and not self.monitor.log_error:
            self.monitor.log_error = str(log.error)
            self.get_logger().error(f'decision log: {log.error}; alerts go on without it')

    def _type_and_qos(self, key: str, topic: str):
        if key in OUTPUTS:
            return OUTPUTS[key].type_name, OUTPUTS[key].qos
        # an input: record what its publishers offer, as rosbag2 does
        offered = [info.qos_profile for info in self.get_publishers_info_by_topic(topic)]
        return INPUTS[key].type_name, offered or None

    def close_log(self) -> None:
        """Finish the decision log (summary, footer, metadata.yaml)."""
        if self.log is not None:
            try:
                self.log.close()
            except LogError as err:
                self.get_logger().error(f'decision log: {err}')

    def _stamp(self):
        return self.get_clock().now().to_msg()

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
        self.monitor.update_settings(settings)
        return SetParametersResult(successful=True)


def main(args: Optional[List[str]] = None) -> int:
    """Run the node until SIGINT or SIGTERM (``ros2 run fc_monitor monitor``)."""
    rclpy.init(args=args)           # handles SIGINT and SIGTERM: spin ends, we clean up
    node = None
    try:
        node = MonitorNode()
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
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
