"""
The monitor's settings: one table of every parameter, read by every entry point.

Each parameter of the ``fc_monitor`` node has one row in :data:`PARAMETERS`: its name,
type, range, unit, default, whether it may change while the node runs, and a line
saying what it means. The live node declares its ROS parameters from this table
(:mod:`fc_monitor.ros.parameters`), ``fc-monitor run`` and ``fc-monitor replay
--params-file`` read params files with :func:`read_params_file`, and the parameter
changes a decision log records are read back with :func:`logged_value`; all of them
check a value with :func:`check_value` and build the monitor's settings with
:func:`settings_from_values`, so a value one of them refuses, every one refuses, with
the same sentence. No ROS here: this module is the core's.
"""

from dataclasses import dataclass, field, replace
import difflib
import math
from pathlib import Path
import re
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from fc_monitor.assessment import AlarmThresholds
from fc_monitor.errors import ConfigurationError, read_small_text
from fc_monitor.model import FORMULATIONS
from fc_monitor.monitor.inputs import MAX_DIRECTION_TURNS, quoted
from fc_monitor.response import DEFAULT_DURATION_S, ResponseSettings
from fc_monitor.response.plan import LiftPlan, read_plan, resolved_limits
from fc_monitor.response.predict import (DEFAULT_LIMITS, DEFAULT_ROLL_DAMPING_RATIO,
                                         MAX_LIMIT, RESPONSE_NAMES,
                                         RESPONSE_UNITS)
import yaml

NODE_NAME = 'fc_monitor'
DOUBLE, INTEGER, BOOL, STRING = 'double', 'integer', 'bool', 'string'
_KIND_WORDS = {DOUBLE: 'number', INTEGER: 'integer', BOOL: 'true or false', STRING: 'string'}
#: a params file larger than this is not a params file (not read), bytes
MAX_PARAMS_FILE_BYTES = 1 << 20


@dataclass(frozen=True)
class Parameter:
    """One parameter of the node: what it is, its type and range, and where it goes."""

    name: str
    kind: str                     # DOUBLE, INTEGER, BOOL or STRING
    default: Any
    unit: str                     # '' for a dimensionless number or a text
    meaning: str                  # one line
    low: Optional[float] = None   # the range of a number (both ends included)
    high: Optional[float] = None
    #: may change while the node runs (``ros2 param set``); else given at start
    runtime: bool = False
    #: a double that may be NaN, and what NaN means ('' : NaN is refused)
    nan_means: str = ''
    choices: Tuple[str, ...] = ()
    #: the :class:`MonitorSettings` field it sets (``thresholds.X`` for an alarm
    #: threshold); '' for a setting of the node's own (its log, its timer)
    setting: str = ''

    def range_text(self) -> str:
        """Return the accepted values in words (``from 0 to 3600``, ``one of ...``)."""
        if self.choices:
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        if self.low is None:
            return ''
        nan = f', or NaN ({self.nan_means})' if self.nan_means else ''
        return f'from {number_text(self.low)} to {number_text(self.high)}{nan}'


def number_text(x: float) -> str:
    """Return a number as people write it: whole numbers in full, others to 6 digits."""
    if isinstance(x, float) and math.isnan(x):
        return 'NaN'
    if float(x).is_integer() and abs(x) < 1e15:
        return str(int(x))
    return f'{x:g}'


def _threshold(name: str, attribute: str, meaning: str, unit: str, low: float,
               high: float) -> Parameter:
    default = getattr(_DEFAULTS.thresholds, attribute)
    return Parameter(name, DOUBLE, float(default), unit, meaning, low, high, runtime=True,
                     setting=f'thresholds.{attribute}')


@dataclass(frozen=True)
class MonitorSettings:
    """How the monitor reads its inputs and when it recomputes; all configuration."""

    slew_joint: str = 'slew'              # JointState name of the slew joint (rad)
    hoist_joint: str = 'hoist'            # JointState name of the hoist (m of wire); '' none
    slew_deadband_deg: float = 0.5        # a smaller slew change does not recompute
    wire_deadband_m: float = 0.05         # a smaller wire change does not recompute
    formulation: str = ''                 # stiffness formulation; '': the model file's
    joint_state_topic: str = 'crane/joint_states'   # named in messages only
    spectrum_topic: str = 'wave_spectrum'
    thresholds: AlarmThresholds = field(default_factory=lambda: AlarmThresholds(
        spectrum_max_age_s=300.0, configuration_max_age_s=2.0))
    wave_direction_topic: str = 'wave_direction'
    partitions_topic: str = 'wave_partitions'     # named in messages only
    #: fixed heading, deg (waves from, relative to the bow, counter-clockwise); NaN: none
    #: (a ``wave_direction`` message, or else the worst heading)
    wave_heading_deg: float = math.nan
    warn_utilisation: float = 0.7         # predicted MPM / limit that warns
    error_utilisation: float = 1.0        # ... that errs (the limit itself)
    utilisation_deadband: float = 0.05    # a level falls below its threshold minus this
    duration_s: float = DEFAULT_DURATION_S   # operation duration of the MPM, s
    #: the barge's viscous roll damping, fraction of its critical roll damping
    roll_damping_ratio: float = DEFAULT_ROLL_DAMPING_RATIO
    #: a configuration change is decided at most this often, s (the newest joint state
    #: then; a new sea at most every :attr:`sea_decision_period_s`)
    decision_period_s: float = 0.1
    sea_decision_period_s: float = 0.5
    #: the node's ``limits.NAME`` per response (RESPONSE_NAMES order), NaN: the plan's,
    #: else the model's default
    limits: Tuple[float, ...] = (math.nan,) * len(RESPONSE_NAMES)
    #: the lift plan's file ('' none) and the plan read from it (:func:`settings_from_values`
    #: reads it when ``plan_file`` is given)
    plan_file: str = ''
    plan: Optional[LiftPlan] = None
    #: the weather window (issue 23): the bow's compass heading, deg (NaN: the worst
    #: heading at every forecast time), and the age of a forecast (now - its first
    #: time) past which its window is STALE, s
    barge_heading_deg: float = math.nan
    forecast_max_age_s: float = 43200.0

    def __post_init__(self) -> None:
        for name in ('warn_utilisation', 'error_utilisation', 'duration_s',
                     'decision_period_s', 'sea_decision_period_s'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise ConfigurationError(f'parameter {name} must be a finite number > 0, '
                                         f'got {value!r}')
        if self.warn_utilisation > self.error_utilisation:
            raise ConfigurationError(
                f'parameter warn_utilisation = {self.warn_utilisation!r} is above '
                f'error_utilisation = {self.error_utilisation!r}')
        band = self.utilisation_deadband
        if not (isinstance(band, (int, float)) and math.isfinite(band)
                and 0.0 <= band < self.warn_utilisation):
            raise ConfigurationError(
                f'parameter utilisation_deadband must be >= 0 and below warn_utilisation = '
                f'{self.warn_utilisation!r}, got {band!r}')
        ratio = self.roll_damping_ratio
        if not (isinstance(ratio, (int, float)) and math.isfinite(ratio) and 0.0 <= ratio < 1.0):
            raise ConfigurationError(f'parameter roll_damping_ratio must be a fraction of '
                                     f'critical from 0 to below 1, got {ratio!r}')
        heading = self.wave_heading_deg
        if not (isinstance(heading, (int, float)) and (
                math.isnan(heading) or abs(heading) <= MAX_DIRECTION_TURNS * 360.0)):
            raise ConfigurationError(
                f'parameter wave_heading_deg must be a heading in deg within '
                f'{MAX_DIRECTION_TURNS} turns (waves from, relative to the bow, '
                f'counter-clockwise) or NaN for none, got {heading!r}')
        if self.formulation and self.formulation not in FORMULATIONS:    # '': the file's
            raise ConfigurationError(f'parameter formulation {self.formulation!r} is not one '
                                     f'of {", ".join(FORMULATIONS)}')

    def limit_overrides(self) -> Dict[str, float]:
        """Return the ``limits.NAME`` parameters that are set (not NaN), by response name."""
        return {n: float(v) for n, v in zip(RESPONSE_NAMES, self.limits) if not math.isnan(v)}

    def response_settings(self) -> ResponseSettings:
        """
        Return the prediction's settings (duration, limits, WARN utilisation, roll damping).

        Limits: ``limits.NAME`` over the plan's over the model's defaults; the duration:
        the plan's ``duration_s`` if it gives one, else the ``duration_s`` parameter.
        """
        plan = self.plan
        duration = plan.duration_s if plan is not None and plan.duration_s else \
            self.duration_s
        return ResponseSettings(duration_s=float(duration),
                                warn_utilisation=float(self.warn_utilisation),
                                error_utilisation=float(self.error_utilisation),
                                formulation=self.formulation,
                                roll_damping_ratio=float(self.roll_damping_ratio),
                                limits=resolved_limits(plan, self.limit_overrides(),
                                                       'parameter'))


_DEFAULTS = MonitorSettings()

#: Every parameter of the node, in the order docs/ros.md lists them.
PARAMETERS: Tuple[Parameter, ...] = (
    Parameter('model_file', STRING, '', '', 'model file (YAML); empty: the consistent model '
              'shipped in config/ (omae2011_consistent.yaml)'),
    Parameter('formulation', STRING, _DEFAULTS.formulation, '',
              "stiffness formulation; empty: the model file's (its formulation key)",
              choices=('',) + FORMULATIONS, setting='formulation'),
    Parameter('slew_joint', STRING, _DEFAULTS.slew_joint, '',
              'JointState name of the slew joint (rad; 0 = boom over the bow, +90 deg = '
              'port)', setting='slew_joint'),
    Parameter('hoist_joint', STRING, _DEFAULTS.hoist_joint, '',
              'JointState name of the hoist joint (m of wire, boom tip to hook); empty: none',
              setting='hoist_joint'),
    Parameter('slew_deadband_deg', DOUBLE, _DEFAULTS.slew_deadband_deg, 'deg',
              'a smaller slew change does not recompute the modes', 0.0, 30.0, runtime=True,
              setting='slew_deadband_deg'),
    Parameter('wire_deadband_m', DOUBLE, _DEFAULTS.wire_deadband_m, 'm',
              'a smaller wire length change does not recompute the modes', 0.0, 10.0,
              runtime=True, setting='wire_deadband_m'),
    Parameter('decision_period_s', DOUBLE, _DEFAULTS.decision_period_s, 's',
              'a configuration change is decided at most this often (on the newest joint '
              'state): the work per second whatever the joint-state rate', 0.01, 1.0,
              setting='decision_period_s'),
    Parameter('sea_decision_period_s', DOUBLE, _DEFAULTS.sea_decision_period_s, 's',
              'a new sea (spectrum, wave direction, parameter change) is decided at most '
              'this often (on the newest)', 0.05, 5.0, setting='sea_decision_period_s'),
    Parameter('diagnostics_period_s', DOUBLE, 1.0, 's',
              'period of /diagnostics and of the staleness check', 0.05, 60.0),
    Parameter('joint_state_expected_hz', DOUBLE, 0.0, 'Hz',
              'rate the crane publishes joint states at; fewer than half of it received is '
              'a WARN in fc_monitor: inputs; 0: not checked', 0.0, 10000.0),
    Parameter('log_dir', STRING, '', '', 'folder of the decision logs (one sub-folder per '
              'run, created if missing); empty: $ROS_HOME/fc_monitor'),
    Parameter('log_enabled', BOOL, True, '', 'write the decision log'),
    Parameter('log_max_file_mb', INTEGER, 256, 'MiB',
              'a log file is closed and a new one started past this size', 1, 65536),
    Parameter('log_max_total_mb', INTEGER, 4096, 'MiB',
              "the run's decision log in all: past it the oldest file is deleted (the run "
              'keeps its newest files)', 2, 1048576),
    Parameter('log_sync_period_s', DOUBLE, 1.0, 's',
              'the decision log is fsynced at least this often; 0: never', 0.0, 3600.0),
    Parameter('log_queue_size', INTEGER, 1000, '',
              'messages waiting for the log writer; more are dropped and counted', 10,
              1000000),
    # the operator's view (issue 25, fc_monitor/view): off unless a port is given
    Parameter('view_port', INTEGER, 0, '',
              "TCP port of the operator's view, a Foxglove WebSocket server (the optional "
              'extra view); 0: off', 0, 65535),
    Parameter('view_address', STRING, '127.0.0.1', '',
              "IP address the operator's view listens on: 127.0.0.1 this machine only, the "
              'address of one of its networks, 0.0.0.0 every network'),
    # measured motions (issue 24, fc_monitor/measured, docs/measured.md): IMUs on
    # barge/imu and load/imu checking the model; nothing here changes the alert
    Parameter('barge_imu_x_m', DOUBLE, 0.0, 'm',
              "the barge IMU's position from the barge's centre of gravity: forward",
              -500.0, 500.0),
    Parameter('barge_imu_y_m', DOUBLE, 0.0, 'm', '... to port', -500.0, 500.0),
    Parameter('barge_imu_z_m', DOUBLE, 0.0, 'm', '... up', -500.0, 500.0),
    Parameter('barge_imu_yaw_deg', DOUBLE, 0.0, 'deg',
              "the barge IMU's x axis from the bow, counter-clockwise (its z axis up)",
              -360.0, 360.0),
    Parameter('load_imu_yaw_deg', DOUBLE, 0.0, 'deg',
              "the load IMU's x axis from the barge's x axis, counter-clockwise", -360.0,
              360.0),
    Parameter('measured_window_s', DOUBLE, 1200.0, 's',
              'the window of measured motions each identification uses', 60.0, 7200.0),
    Parameter('measured_update_period_s', DOUBLE, 60.0, 's',
              'a full window is worked out again this often (input time)', 1.0, 3600.0),
    Parameter('drift_tolerance', DOUBLE, 0.05, '',
              "an identified period this far from the model's (a fraction), in two windows "
              'that do not overlap, is a WARN in fc_monitor: model', 0.005, 0.5),
    Parameter('load_mass_tolerance', DOUBLE, 0.10, '',
              "the load's mass the counter-swing periods say this far from the configured "
              '(a fraction), in two windows that do not overlap, is a WARN in fc_monitor: '
              'model', 0.01, 0.5),
    Parameter('imu_max_age_s', DOUBLE, 2.0, 's',
              'a barge IMU silent for longer makes fc_monitor: measured STALE', 0.05, 3600.0),
    Parameter('roll_damping_source', STRING, 'assumed', '',
              'assumed: the response uses roll_damping_ratio; measured: the roll damping '
              'ratio identified from barge/imu replaces it once its standard deviation is '
              'below roll_damping_max_std (logged)', choices=('assumed', 'measured')),
    Parameter('roll_damping_max_std', DOUBLE, 0.02, '',
              "the identified roll damping ratio's standard deviation below which it "
              'replaces the assumed one (roll_damping_source measured)', 0.001, 0.5),
    Parameter('wave_heading_deg', DOUBLE, math.nan, 'deg',
              'fixed wave heading: waves coming from, relative to the bow, counter-clockwise '
              '(0 head seas, 90 from port); a wave_direction message overrides it',
              -MAX_DIRECTION_TURNS * 360.0, MAX_DIRECTION_TURNS * 360.0, runtime=True,
              nan_means='none: the worst heading', setting='wave_heading_deg'),
    Parameter('warn_utilisation', DOUBLE, _DEFAULTS.warn_utilisation, '',
              'predicted most probable maximum / limit that warns', 0.01, 100.0,
              runtime=True, setting='warn_utilisation'),
    Parameter('error_utilisation', DOUBLE, _DEFAULTS.error_utilisation, '',
              'predicted most probable maximum / limit that is an error', 0.01, 100.0,
              runtime=True, setting='error_utilisation'),
    Parameter('utilisation_deadband', DOUBLE, _DEFAULTS.utilisation_deadband, '',
              'the utilisation must fall this far below a threshold before the level falls',
              0.0, 10.0, runtime=True, setting='utilisation_deadband'),
    Parameter('duration_s', DOUBLE, _DEFAULTS.duration_s, 's',
              'duration of the operation for the most probable maximum', 1.0,
              30.0 * 86400.0, runtime=True, setting='duration_s'),
    Parameter('roll_damping_ratio', DOUBLE, _DEFAULTS.roll_damping_ratio, '',
              "the barge's viscous roll damping, fraction of its critical roll damping (from "
              'a roll-decay test; potential flow alone under-predicts it)', 0.0, 0.9,
              runtime=True, setting='roll_damping_ratio'),
    Parameter('plan_file', STRING, '', '',
              "lift plan (YAML, docs/response.md): the operation's limits and duration_s "
              '(which then replaces duration_s); empty: none', runtime=True,
              setting='plan_file'),
    Parameter('barge_heading_deg', DOUBLE, math.nan, 'deg',
              "the barge's heading for the weather window of wave_forecast: the bow's compass "
              'direction, deg clockwise from true north (fc-monitor window --heading)',
              -MAX_DIRECTION_TURNS * 360.0, MAX_DIRECTION_TURNS * 360.0, runtime=True,
              nan_means='none: the worst heading at every forecast time',
              setting='barge_heading_deg'),
    Parameter('forecast_max_age_s', DOUBLE, _DEFAULTS.forecast_max_age_s, 's',
              'a wave_forecast whose first time is more than this behind the time makes the '
              'weather window STALE (so does one whose times are all past)', 600.0,
              10.0 * 86400.0, runtime=True, setting='forecast_max_age_s'),
) + tuple(
    Parameter(f'limits.{name}', DOUBLE, math.nan, '' if name == 'wire_tension' else unit,
              f"limit on the most probable maximum of {name}; over the plan's"
              + (' (a fraction of the static tension)' if name == 'wire_tension' else ''),
              0.001, MAX_LIMIT[unit], runtime=True,
              nan_means="the plan's, else the model's default" + (
                  '' if any(lim.name == name for lim in DEFAULT_LIMITS) else ' (none)'),
              setting=f'limits.{name}')
    for name, unit in zip(RESPONSE_NAMES, RESPONSE_UNITS)
) + (
    _threshold('joint_state_max_age_s', 'configuration_max_age_s',
               'joint states older than this make the assessment STALE', 's', 0.05, 3600.0),
    _threshold('spectrum_max_age_s', 'spectrum_max_age_s',
               'a wave spectrum older than this makes the assessment STALE', 's', 1.0,
               86400.0),
    _threshold('min_hs_m', 'min_hs_m', 'below this significant wave height nothing alarms',
               'm', 0.0, 10.0),
    _threshold('hs_deadband_m', 'hs_deadband_m',
               'an alarm is kept until Hs falls this far below min_hs_m', 'm', 0.0, 5.0),
    _threshold('warn_amplification', 'warn_amplification',
               'effective spectral amplification that warns', '', 1.0, 100.0),
    _threshold('error_amplification', 'error_amplification',
               'effective spectral amplification that is an error', '', 1.0, 100.0),
    _threshold('amplification_deadband', 'amplification_deadband',
               'amplification must fall this far below a threshold before the level falls',
               '', 0.0, 50.0),
    _threshold('warn_band_energy', 'warn_band_energy',
               'share of the wave energy near a mode that warns', '', 0.0, 1.0),
    _threshold('error_band_energy', 'error_band_energy',
               'share of the wave energy near a mode that is an error', '', 0.0, 1.0),
    _threshold('band_energy_deadband', 'band_energy_deadband',
               'band energy must fall this far below a threshold', '', 0.0, 1.0),
    _threshold('off_delay_s', 'off_delay_s',
               'how long the metrics must stay low before the level falls', 's', 0.0,
               3600.0),
)
BY_NAME: Dict[str, Parameter] = {p.name: p for p in PARAMETERS}
#: parameters every rclpy node declares itself (never "unknown", not ours to check)
ROS_OWN = frozenset(('use_sim_time', 'start_type_description_service'))


# -- one value ---------------------------------------------------------------------------

def nearest(name: str, names: Iterable[str] = BY_NAME) -> Optional[str]:
    """Return the parameter name nearest to ``name``, or None if none is near."""
    close = difflib.get_close_matches(name, sorted(names), n=1, cutoff=0.6)
    return close[0] if close else None


def unknown_key_warning(name: str, where: str = '') -> str:
    """Return the warning for a parameter the node does not declare (it is ignored)."""
    near = nearest(name)
    hint = f'; did you mean {near!r}?' if near else ''
    return (f'parameter {name!r}{where} is not a parameter of {NODE_NAME} and is '
            f'ignored{hint}')


def refusal(p: Parameter, value: Any, where: str = '') -> str:
    """Return the sentence that refuses ``value`` for ``p`` (what was given, what is wanted)."""
    if isinstance(value, str):
        shown = quoted(value)
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        shown = number_text(value)      # 500 and 500.0 (a params file, rclpy) alike
    else:
        shown = repr(value)
    wanted = _KIND_WORDS[p.kind]
    if p.kind == DOUBLE and p.unit:
        wanted += f' of {p.unit}'
    rng = p.range_text()
    rng = f' {rng}' if rng else ''
    hint = ''
    if p.kind in (DOUBLE, INTEGER) and isinstance(value, str):
        hint = (f'; write the value in the unit its name says, without the unit (e.g. '
                f'{p.name}: {p.default!r})')
    return f'parameter {p.name} = {shown}{where} is refused: expected a {wanted}{rng}{hint}'


def check_value(name: str, value: Any, where: str = '') -> Any:
    """
    Return ``value`` as parameter ``name`` takes it; refuse it in one sentence.

    An integer given for a double (``off_delay_s: 60``) is the double it means; a bool is
    never a number; a number must lie in the parameter's range (NaN only where the
    parameter says what it means); a text must be one of its choices, if it has any.

    Raises
    ------
    ConfigurationError
        An unknown name (naming the nearest) or a refused value (:func:`refusal`).

    """
    p = BY_NAME.get(name)
    if p is None:
        near = nearest(name)
        hint = f'; did you mean {near!r}?' if near else ''
        raise ConfigurationError(f'{name!r}{where} is not a parameter of {NODE_NAME}{hint}')
    ok = True
    if p.kind == DOUBLE:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if ok:
            value = float(value)
            if math.isnan(value):
                ok = bool(p.nan_means)
            elif p.low is not None:
                ok = p.low <= value <= p.high
    elif p.kind == INTEGER:
        ok = isinstance(value, int) and not isinstance(value, bool) and (
            p.low is None or p.low <= value <= p.high)
    elif p.kind == BOOL:
        ok = isinstance(value, bool)
    else:
        ok = isinstance(value, str) and (not p.choices or value in p.choices)
    if not ok:
        raise ConfigurationError(refusal(p, value, where))
    return value


def logged_value(name: str, text: str) -> Any:
    """Return a parameter's value from the text a decision log records it as."""
    p = BY_NAME.get(name)
    if p is None or p.kind == STRING:
        return text
    if p.kind == BOOL:
        return {'true': True, 'false': False}.get(text.lower(), text)
    try:
        number = float(text)
    except ValueError:
        return text
    if p.kind == INTEGER and number.is_integer():
        return int(number)
    return number


# -- a set of values -----------------------------------------------------------------------

def defaults() -> Dict[str, Any]:
    """Return every parameter's default, by name."""
    return {p.name: p.default for p in PARAMETERS}


def settings_from_values(values: Mapping[str, Any],
                         base: MonitorSettings = MonitorSettings(),
                         where: str = '') -> MonitorSettings:
    """
    Return ``base`` with the settings ``values`` give (parameter name -> value).

    Every value is checked (:func:`check_value`), then the settings as a whole (a WARN
    threshold above its ERROR threshold, ...). Names that are not parameters raise;
    the node's own parameters (its log, its timer) are checked and leave the
    settings as they are.

    Raises
    ------
    ConfigurationError
        The first value or combination refused, in one sentence.

    """
    changes: Dict[str, Any] = {}
    thresholds: Dict[str, Any] = {}
    limits = list(base.limits)
    for name, value in values.items():
        value = check_value(name, value, where)
        target = BY_NAME[name].setting
        if target.startswith('thresholds.'):
            thresholds[target.split('.', 1)[1]] = value
        elif target.startswith('limits.'):
            limits[RESPONSE_NAMES.index(target.split('.', 1)[1])] = value
            changes['limits'] = tuple(limits)
        elif target == 'plan_file':
            changes['plan_file'] = value
            changes['plan'] = read_plan(value) if value else None
        elif target:
            changes[target] = value
    try:
        if thresholds:
            changes['thresholds'] = replace(base.thresholds, **thresholds)
        return replace(base, **changes)
    except ConfigurationError:
        raise
    except (ValueError, TypeError) as err:       # AlarmThresholds' own checks
        raise ConfigurationError(f'parameters{where}: {err}') from None


def setting_values(settings: MonitorSettings) -> Dict[str, Any]:
    """Return the parameters' values that ``settings`` hold (those that set a field)."""
    out = {}
    for p in PARAMETERS:
        if p.setting.startswith('thresholds.'):
            out[p.name] = getattr(settings.thresholds, p.setting.split('.', 1)[1])
        elif p.setting.startswith('limits.'):
            out[p.name] = settings.limits[RESPONSE_NAMES.index(p.setting.split('.', 1)[1])]
        elif p.setting:
            out[p.name] = getattr(settings, p.setting)
    return out


# -- params files ----------------------------------------------------------------------------

class _RclLoader(yaml.SafeLoader):
    """YAML as rcl reads a params file: ``1e6`` is a number (PyYAML alone says a string)."""


_RclLoader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                  |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                  |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                  |[-+]?\.(?:inf|Inf|INF)
                  |\.(?:nan|NaN|NAN))$""", re.X),
    list('-+0123456789.'))


@dataclass(frozen=True)
class ParamsFile:
    """What a params file gives the node: its values (checked) and what it ignores."""

    path: str
    values: Dict[str, Any]
    warnings: Tuple[str, ...]


def node_fqn(namespace: str = '', name: str = NODE_NAME) -> str:
    """Return a node's fully qualified name (``/ns/fc_monitor``) from its namespace."""
    namespace = namespace.strip('/')
    return f'/{namespace}/{name}' if namespace else f'/{name}'


def section_applies(section: str, fqn: str) -> Optional[bool]:
    """
    Say whether a params-file section applies to the node ``fqn`` (None: a pattern).

    ``/**`` and ``**`` apply to every node; ``fc_monitor`` and ``/fc_monitor`` to the node
    in the root namespace; ``/ns/fc_monitor`` to the node in ``/ns``; a name with another
    wildcard is rcl's to match (not judged here).
    """
    if section in ('/**', '**'):
        return True
    if '*' in section:
        return None
    name = section if section.startswith('/') else '/' + section
    return name == fqn


def _rcl_yaml(text: str) -> Any:
    """Return the YAML document ``text`` read by :class:`_RclLoader` (a SafeLoader)."""
    loader = _RclLoader(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def command_line_value(text: str) -> Any:
    """Return the value of a ``-p name:=TEXT`` rule, read as YAML as rcl reads it."""
    try:
        return _rcl_yaml(text)
    except yaml.YAMLError:
        return text                      # rcl takes it as a string


def read_params_file(path: Union[str, Path], fqn: str = '/' + NODE_NAME) -> ParamsFile:
    """
    Read the node's parameters from a ROS 2 params file, as rcl would give them to it.

    The sections that apply (:func:`section_applies`) are read in the file's order, a
    later one winning; a key that is no parameter, or a section meant for a node of
    this name in another namespace, is a warning naming the nearest name. Nested keys
    are read as dotted names (``limits: {tip_x: 1.0}`` is ``limits.tip_x``).

    Raises
    ------
    ConfigurationError
        The file is missing, unreadable, not YAML, not a mapping of node names to
        ``ros__parameters``, or a value is refused (:func:`check_value`, naming the file).

    """
    text = read_small_text(path, 'params file', MAX_PARAMS_FILE_BYTES, 'not a params file')
    try:
        data = _rcl_yaml(text)
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark else ''
        raise ConfigurationError(f'params file {path} is not valid YAML{where}') from None
    if not isinstance(data, dict) or not all(
            isinstance(v, dict) and isinstance(v.get('ros__parameters'), dict)
            for v in data.values()):
        raise ConfigurationError(f'params file {path} is not a ROS 2 parameter file (expected '
                                 f'node names, each with a ros__parameters: mapping)')
    values: Dict[str, Any] = {}
    warnings: List[str] = []
    for section, body in data.items():
        applies = section_applies(str(section), fqn)
        if applies is False:
            warnings += _other_section(str(section), fqn, str(path))
            continue
        if applies is None:
            continue
        for key, value in _flat(body['ros__parameters']):
            if key in ROS_OWN:
                continue
            if key not in BY_NAME:
                warnings.append(unknown_key_warning(key, f' in {path}'))
                continue
            values[key] = check_value(key, value, f' in {path}')
    return ParamsFile(str(path), values, tuple(warnings))


def _other_section(section: str, fqn: str, path: str) -> List[str]:
    last = section.strip('/').split('/')[-1]
    if last == NODE_NAME:
        return [f'params file {path}: section {section!r} is for another namespace than the '
                f'one of this node ({fqn}) and is ignored; use {fqn}: or /**:']
    near = nearest(last, [NODE_NAME])
    if near:
        return [f'params file {path}: section {section!r} names no node here (this node is '
                f'{fqn}); did you mean {near!r}?']
    return []


def _flat(mapping: Mapping[str, Any], prefix: str = '') -> List[Tuple[str, Any]]:
    out: List[Tuple[str, Any]] = []
    for key, value in mapping.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            out += _flat(value, name + '.')
        else:
            out.append((name, value))
    return out


def resolve(sources: Sequence[Union[ParamsFile, Tuple[str, Any]]]) -> Dict[str, Any]:
    """
    Return the values the node starts with, from its command line's sources in order.

    As rcl resolves a command line, the later source wins: a :class:`ParamsFile` gives
    its values, a ``(name, value)`` pair is one ``-p name:=value`` (checked like a
    file's; an unknown name is left to the caller's warning).
    """
    values: Dict[str, Any] = {}
    for source in sources:
        if isinstance(source, ParamsFile):
            values.update(source.values)
            continue
        name, value = source
        if name in BY_NAME:
            values[name] = check_value(name, value, ' (-p on the command line)')
    return values


__all__ = ['BY_NAME', 'check_value', 'defaults', 'logged_value', 'MonitorSettings',
           'nearest', 'node_fqn', 'Parameter', 'PARAMETERS', 'ParamsFile', 'read_params_file',
           'resolve', 'ROS_OWN', 'section_applies', 'setting_values', 'settings_from_values',
           'unknown_key_warning']


def markdown_table() -> str:
    """Return the parameters as the Markdown table of docs/ros.md (tested to agree)."""
    rows = ['| parameter | type | default | accepted | changes at run time | meaning |',
            '|---|---|---|---|---|---|']
    for p in PARAMETERS:
        default = ("''" if p.default == '' else 'true' if p.default is True else
                   'false' if p.default is False else number_text(p.default)
                   if isinstance(p.default, (int, float)) else str(p.default))
        unit = f' {p.unit}' if p.unit and p.kind == DOUBLE else ''
        accepted = p.range_text() or 'any'
        rows.append(f'| `{p.name}` | {_KIND_WORDS[p.kind]} | {default}{unit} | {accepted} | '
                    f'{"yes" if p.runtime else "no"} | {p.meaning} |')
    return '\n'.join(rows)
