"""
The monitor's decisions: crane joint states and wave spectra in, modes and alerts out.

:class:`Monitor` is what the live ROS node and bag replay share. It keeps the
last good state (configuration, modes, spectrum, alarm), recomputes the modes
when the configuration moves beyond a deadband, reassesses on every new
spectrum and on every tick, and says what to publish. It never reads a clock
and does no I/O: every call takes the time of the input that caused it, which
is what makes a replay decide exactly as the live run did.
"""

from dataclasses import dataclass, field, replace
from typing import Callable, Dict, Optional, Sequence, Tuple

from fc_monitor.assessment import (AlarmState, AlarmThresholds, assess, Decision, Level,
                                   WaveSpectrum, with_advice)
from fc_monitor.assessment.alarm import seconds_text
from fc_monitor.assessment.decision import assessment_metrics, is_clearing
from fc_monitor.errors import ConfigurationError, FcMonitorError, InputError, SolverError
from fc_monitor.model import Configuration, CraneModel, ModalResult, solve
from fc_monitor.model.checks import load_mass_warning
from fc_monitor.monitor.inputs import read_joint_state, read_spectrum

#: Diagnostic status names; the common prefix groups them in diagnostic_aggregator.
STATUS_RESONANCE = 'fc_monitor: resonance'
STATUS_INPUTS = 'fc_monitor: inputs'
STATUS_MODEL = 'fc_monitor: model'
#: The same rejection reason is logged at most once in this many seconds.
REJECTION_LOG_PERIOD_S = 60.0
#: A rejected message keeps the inputs status at WARN for this long.
REJECTION_WARN_S = 60.0

#: advisor(model, slew_deg, wire_length_m, spectrum, thresholds, formulation,
#: alarm_level=level) -> advice sentence
Advisor = Callable[..., Optional[str]]
#: Advice is worked out again only when the crane has moved to another 5 deg sector or
#: another metre of wire, the sea or the level changed, or this long [s] has passed:
#: one advice costs about 0.1 s (a batched solve over every sector and wire length).
ADVICE_SECTOR_DEG = 5.0
ADVICE_WIRE_STEP_M = 1.0
ADVICE_MAX_AGE_S = 30.0
#: ... but not more often than this [s] of input time while the level stays the same: a
#: crane slewing fast through sectors would otherwise spend its time on advice
ADVICE_MIN_INTERVAL_S = 2.0


@dataclass(frozen=True)
class MonitorSettings:
    """How the monitor reads its inputs and when it recomputes; all configuration."""

    slew_joint: str = 'slew'              # JointState name of the slew joint (rad)
    hoist_joint: str = 'hoist'            # JointState name of the hoist (m of wire); '' none
    slew_deadband_deg: float = 0.5        # a smaller slew change does not recompute
    wire_deadband_m: float = 0.05         # a smaller wire change does not recompute
    formulation: str = 'paper'
    joint_state_topic: str = 'crane/joint_states'   # named in messages only
    spectrum_topic: str = 'wave_spectrum'
    thresholds: AlarmThresholds = field(default_factory=lambda: AlarmThresholds(
        spectrum_max_age_s=300.0, configuration_max_age_s=2.0))


@dataclass(frozen=True)
class Status:
    """One ``diagnostic_msgs/DiagnosticStatus``, without ROS."""

    level: Level
    name: str
    message: str
    hardware_id: str
    values: Tuple[Tuple[str, str], ...] = ()


@dataclass(frozen=True)
class Update:
    """What one input or tick changed, for the adapter to publish and log."""

    time_s: float
    modes: Optional[ModalResult] = None   # recomputed: publish frequencies and shapes
    decision: Optional[Decision] = None   # a new assessment was made
    alert: Optional[Status] = None        # the operator alert changed: publish it
    rejected: Optional[str] = None        # the input was refused, and why
    log_rejection: bool = False           # first time this reason in the last minute

    @property
    def statuses_changed(self) -> bool:
        """Whether /diagnostics should be published now, not only at its period."""
        return bool(self.modes or self.alert or self.rejected)


@dataclass
class _InputStats:
    received: int = 0
    rejected: int = 0
    last_time_s: Optional[float] = None   # last accepted message
    last_rejection: str = ''
    last_rejection_time_s: Optional[float] = None


class Monitor:
    """
    The resonance monitor's state and decisions, with time passed in.

    Parameters
    ----------
    model : CraneModel
        The crane, barge and load.
    settings : MonitorSettings
        Joint names, deadbands, formulation and alarm thresholds.
    advisor : callable, optional
        Computes the advice sentence for a WARN or ERROR (see :data:`Advisor`);
        None for alerts without advice.

    """

    def __init__(self, model: CraneModel, settings: MonitorSettings = MonitorSettings(),
                 advisor: Optional[Advisor] = None) -> None:
        self.model = model
        self.settings = settings
        self.advisor = advisor
        self.modes: Optional[ModalResult] = None
        self.spectrum: Optional[WaveSpectrum] = None
        self.decision: Optional[Decision] = None
        self.model_error = ''             # why the latest configuration could not be solved
        self.log_error = ''               # set by the adapter when its log fails
        self.recomputes = 0
        self._alarm: Optional[AlarmState] = None
        self._wire_m = model.default_wire_length_m
        self._attempted: Optional[Tuple[float, float]] = None
        self._joints = _InputStats()
        self._spectra = _InputStats()
        self._logged: Dict[str, float] = {}
        self._alert_key: Optional[tuple] = None
        self._advice_key: Optional[tuple] = None
        self._advice: Optional[str] = None
        self._advice_time_s = 0.0
        self._metrics_key: Optional[tuple] = None
        self._metrics = None

    # -- inputs ---------------------------------------------------------------------

    def on_joint_state(self, time_s: float, names: Sequence[str],
                       positions: Sequence[float]) -> Update:
        """Take a joint-state message received at ``time_s`` [s]."""
        try:
            reading = read_joint_state(names, positions, self.settings.slew_joint,
                                       self.settings.hoist_joint)
        except InputError as err:
            return self._reject(self._joints, time_s, str(err))
        self._joints.received += 1
        self._joints.last_time_s = time_s
        if reading.wire_length_m is not None:
            self._wire_m = reading.wire_length_m
        modes = self._recompute_if_moved(reading.slew_deg, self._wire_m)
        stale = self.decision is not None and self.decision.level == Level.STALE
        if modes is None and not stale:
            return Update(time_s)          # nothing moved: the last assessment stands
        return self._assess(time_s, modes=modes)

    def on_spectrum(self, time_s: float, dims: Sequence[Tuple[str, int, int]],
                    data: Sequence[float]) -> Update:
        """Take a wave-spectrum message (layout dims and data) received at ``time_s``."""
        try:
            spectrum = read_spectrum(dims, data, self.settings.spectrum_topic)
        except InputError as err:
            return self._reject(self._spectra, time_s, str(err))
        self._spectra.received += 1
        self._spectra.last_time_s = time_s
        self.spectrum = spectrum
        return self._assess(time_s)

    def tick(self, time_s: float) -> Update:
        """Reassess at ``time_s`` with no new input: staleness and off-delays move on."""
        return self._assess(time_s)

    def update_settings(self, settings: MonitorSettings) -> None:
        """Use new settings (e.g. thresholds changed at run time) from the next call on."""
        self.settings = settings
        self._advice_key = None

    # -- what the adapter publishes -------------------------------------------------

    def alert(self, time_s: float) -> Status:
        """Return the operator alert: the resonance status."""
        return self.statuses(time_s)[0]

    def statuses(self, time_s: float) -> Tuple[Status, Status, Status]:
        """Return the ``fc_monitor: resonance``, ``inputs`` and ``model`` statuses."""
        hw = self.model.hardware_id
        waiting = self._waiting_for()
        if self.decision is None:
            resonance = Status(Level.STALE, STATUS_RESONANCE,
                               f'Waiting for {" and ".join(waiting)}.' if waiting else
                               'Waiting for the first assessment.', hw)
        else:
            resonance = Status(self.decision.level, STATUS_RESONANCE, self.decision.message,
                               hw, self.decision.key_values)
        return resonance, self._inputs_status(time_s, waiting), self._model_status()

    # -- internals ------------------------------------------------------------------

    def _reject(self, stats: _InputStats, time_s: float, reason: str) -> Update:
        stats.rejected += 1
        stats.last_rejection = reason
        stats.last_rejection_time_s = time_s
        last = self._logged.get(reason)
        log = last is None or time_s - last >= REJECTION_LOG_PERIOD_S or time_s < last
        if log:
            self._logged[reason] = time_s
            if len(self._logged) > 256:                       # bounded memory
                oldest = min(self._logged, key=self._logged.__getitem__)
                del self._logged[oldest]
        return Update(time_s, rejected=reason, log_rejection=log)

    def _recompute_if_moved(self, slew_deg: float, wire_m: float) -> Optional[ModalResult]:
        s = self.settings
        if self._attempted is not None:
            old_slew, old_wire = self._attempted
            turned = abs((slew_deg - old_slew + 180.0) % 360.0 - 180.0)
            if turned <= s.slew_deadband_deg and abs(wire_m - old_wire) <= s.wire_deadband_m:
                return None
        self._attempted = (slew_deg, wire_m)
        try:
            modes = solve(self.model, Configuration(slew_deg=slew_deg, wire_length_m=wire_m),
                          s.formulation)
        except (ConfigurationError, SolverError) as err:
            self.model_error = str(err)
            return None
        self.model_error = ''
        self.modes = modes
        self.recomputes += 1
        return modes

    def _assess(self, time_s: float, modes: Optional[ModalResult] = None) -> Update:
        if self.modes is None or self.spectrum is None:
            return Update(time_s, modes=modes)
        m, t = self.modes, self.settings.thresholds
        omega, zeta, labels = ([x.omega_rad_s for x in m.modes], [x.zeta for x in m.modes],
                               [x.label for x in m.modes])
        try:
            # the metrics depend on the modes and the sea only: a tick reuses them
            key = (self.recomputes, self._spectra.received)
            if key != self._metrics_key:
                self._metrics = assessment_metrics(omega, zeta, labels, self.spectrum)
                self._metrics_key = key
            decision, alarm = assess(
                omega, zeta, labels, self.spectrum, t, self._alarm, time_s,
                slew_deg=m.slew_deg, wire_length_m=m.wire_length_m,
                spectrum_time_s=self._spectra.last_time_s,
                configuration_time_s=self._joints.last_time_s, metrics=self._metrics)
        except FcMonitorError as err:           # e.g. a time that is not finite
            self.model_error = f'assessment failed: {err}'
            return Update(time_s, modes=modes)
        if (decision.level in (Level.WARN, Level.ERROR) and self.advisor is not None
                and not is_clearing(decision)):
            decision = with_advice(decision, self._advise(m, decision.level, time_s), t)
        self._alarm = alarm
        self.decision = decision
        critical = decision.critical_mode
        key = (decision.level, critical,
               None if critical is None else decision.modes[critical].label,
               is_clearing(decision))
        alert = None
        if key != self._alert_key:
            self._alert_key = key
            alert = self.alert(time_s)
        return Update(time_s, modes=modes, decision=decision, alert=alert)

    def _advise(self, m: ModalResult, level: Level, time_s: float) -> Optional[str]:
        key = (round((m.slew_deg % 360.0) / ADVICE_SECTOR_DEG),
               round(m.wire_length_m / ADVICE_WIRE_STEP_M), self._spectra.received,
               self.settings.thresholds, level)
        age = time_s - self._advice_time_s
        fresh = self._advice_key is not None and 0.0 <= age <= ADVICE_MAX_AGE_S
        same_level = self._advice_key is not None and self._advice_key[-1] == level
        recent = same_level and 0.0 <= age < ADVICE_MIN_INTERVAL_S
        if (key != self._advice_key or not fresh) and not recent:
            try:
                self._advice = self.advisor(self.model, m.slew_deg, m.wire_length_m,
                                            self.spectrum, self.settings.thresholds,
                                            self.settings.formulation, alarm_level=level)
            except FcMonitorError as err:
                self._advice = None
                self.model_error = f'advice failed: {err}'
            self._advice_key = key
            self._advice_time_s = time_s
        return self._advice

    def _waiting_for(self) -> list:
        s = self.settings
        waiting = []
        if self._joints.last_time_s is None:
            waiting.append(f'crane joint states on {s.joint_state_topic}')
        if self._spectra.last_time_s is None:
            waiting.append(f'a wave spectrum on {s.spectrum_topic}')
        return waiting

    def _inputs_status(self, time_s: float, waiting: list) -> Status:
        t = self.settings.thresholds
        values = []
        problems = []
        level = Level.OK
        for name, stats, limit_s in (
                ('joint_states', self._joints, t.configuration_max_age_s),
                ('wave_spectrum', self._spectra, t.spectrum_max_age_s)):
            age = None if stats.last_time_s is None else time_s - stats.last_time_s
            values += [(f'{name}_received', str(stats.received)),
                       (f'{name}_rejected', str(stats.rejected)),
                       (f'{name}_age_s', 'none' if age is None else f'{age:.3g}'),
                       (f'{name}_max_age_s', f'{limit_s:g}'),
                       (f'{name}_last_rejection', stats.last_rejection)]
            if age is not None and age > limit_s:
                level = Level.STALE
                problems.append(f'{name.replace("_", " ")} {seconds_text(age)} old (limit '
                                f'{seconds_text(limit_s)})')
            if (stats.last_rejection_time_s is not None
                    and 0.0 <= time_s - stats.last_rejection_time_s <= REJECTION_WARN_S):
                level = max(level, Level.WARN)
                problems.append(f'rejected {stats.rejected} {name.replace("_", " ")} '
                                f'message(s), latest: {stats.last_rejection}')
        if waiting:
            level = Level.STALE
            problems.insert(0, f'waiting for {" and ".join(waiting)}')
        message = '; '.join(problems) + '.' if problems else 'Inputs fresh.'
        return Status(level, STATUS_INPUTS, message[0].upper() + message[1:],
                      self.model.hardware_id, tuple(values))

    def _model_status(self) -> Status:
        model = self.model
        values = [('model', model.name), ('model_file', model.source),
                  ('formulation', self.settings.formulation),
                  ('recomputes', str(self.recomputes)), ('log_error', self.log_error),
                  ('configuration_error', self.model_error)]
        m = self.modes
        warning = load_mass_warning(model, None if m is None else m.immersion_m)
        values.append(('model_warning', warning))
        if m is not None:
            values += [('slew_deg', f'{m.slew_deg:.6g}'),
                       ('wire_length_m', f'{m.wire_length_m:.6g}'),
                       ('immersion_m', f'{m.immersion_m:.6g}'),
                       ('natural_frequencies_rad_s',
                        ' '.join(f'{x.omega_rad_s:.6g}' for x in m.modes))]
        errors = [e for e in (self.model_error, self.log_error) if e]
        if errors:
            message = '; '.join(errors)
            if m is not None:
                message += (f' (keeping the modes of slew {m.slew_deg:.1f} deg, wire '
                            f'{m.wire_length_m:.2f} m)')
            return Status(Level.ERROR, STATUS_MODEL, message, model.hardware_id,
                          tuple(values))
        if m is None:
            return Status(Level.STALE, STATUS_MODEL, f'{model.name}: no configuration yet.',
                          model.hardware_id, tuple(values))
        return Status(Level.WARN if warning else Level.OK, STATUS_MODEL,
                      f'{model.name}: {len(m.modes)} modes at slew {m.slew_deg:.1f} deg, '
                      f'wire {m.wire_length_m:.2f} m.' + (f' {warning}.' if warning else ''),
                      model.hardware_id, tuple(values))


def with_thresholds(settings: MonitorSettings, **changes: float) -> MonitorSettings:
    """Return ``settings`` with some alarm thresholds changed (validated)."""
    return replace(settings, thresholds=replace(settings.thresholds, **changes))
