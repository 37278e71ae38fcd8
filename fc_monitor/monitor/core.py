"""
The monitor's decisions: crane joint states and wave spectra in, modes and alerts out.

:class:`Monitor` is what the live ROS node and bag replay share. It keeps the last good
state (configuration, modes, spectrum, alarm), and decides on the newest state, not on
every message (:mod:`fc_monitor.monitor.schedule`): a configuration that moved beyond a
deadband, a new sea, a new heading or new settings are decided at once when the last
decision of that kind is old enough, else at the due time the schedule gives, on the
newest inputs received before it (:meth:`Monitor.flush`). Every input is counted and
checked at once (:mod:`fc_monitor.monitor.ledger`). It never reads a clock and does no
I/O: every call takes the time of the input that caused it, which is what makes a
replay decide exactly as the live run did.

Its parts, each owning its state and what a clock jump resets in it: the settings
(:mod:`~fc_monitor.monitor.settings`), the :class:`ModeTracker`, the input ledger, the
decision schedule, the alert gate (:mod:`~fc_monitor.monitor.alert_gate`), the advice
caches (:mod:`~fc_monitor.monitor.advice_cache`) and the status texts
(:mod:`~fc_monitor.monitor.status`).
"""

from dataclasses import dataclass, replace
import math
from typing import Callable, List, Optional, Sequence, Tuple

from fc_monitor.assessment import (AlarmState, assess, Decision, Level, WaveSpectrum,
                                   with_advice)
from fc_monitor.assessment.alarm import alarm_release_s, seconds_text, update_alarm
from fc_monitor.assessment.decision import assessment_metrics, is_clearing, key_values
from fc_monitor.assessment.directional import DirectionalSea
from fc_monitor.assessment.spectrum import summarize
from fc_monitor.errors import ConfigurationError, FcMonitorError, InputError, SolverError
from fc_monitor.model import Configuration, CraneModel, ModalResult, solve
from fc_monitor.monitor.advice_cache import (ADVICE_MAX_AGE_S, ADVICE_MIN_INTERVAL_S,
                                             AdviceCache, AdviceCell, AdviceKey,
                                             AdviceRequest, LimitAdviceKey, LIMITS,
                                             RESONANCE, ResonanceAdviceKey)
from fc_monitor.monitor.alert_gate import AlertGate
from fc_monitor.monitor.inputs import (is_directional_layout, JointReading,
                                       read_directional_spectrum, read_joint_state,
                                       read_spectrum, read_wave_direction,
                                       read_wave_partitions)
from fc_monitor.monitor.ledger import (bounded, InputLedger, MAX_LOGGED_REASONS,
                                       MAX_REASON_CHARS, REJECTION_LOG_PERIOD_S)
from fc_monitor.monitor.live_response import live_prediction, LiveState
from fc_monitor.monitor.schedule import (CONFIGURATION, DecisionSchedule, SEA,
                                         TIME_RESOLUTION_S)
from fc_monitor.monitor.settings import MonitorSettings
from fc_monitor.monitor.status import (BASIS_RESONANCE, BASIS_UTILISATION, inputs_status,
                                       model_status, SEA_ESTIMATED, SEA_MEASURED, Status,
                                       STATUS_INPUTS, STATUS_MODEL, STATUS_RESONANCE,
                                       Transport, waiting_for)
from fc_monitor.response import has_excitation, ResponsePrediction
from fc_monitor.response.predict import (clearing_sentence, held_sentence,
                                         level_of_utilisation, prediction_sentence)
import numpy as np

__all__ = ['ALLOWABLE_FROM_SHARE', 'Advisor', 'BASIS_RESONANCE', 'BASIS_UTILISATION',
           'bounded', 'FUTURE_STAMP_TOLERANCE_S', 'MAX_LOGGED_REASONS', 'MAX_REASON_CHARS',
           'ModeTracker', 'Monitor', 'MonitorSettings', 'REJECTION_LOG_PERIOD_S', 'Status',
           'STATUS_INPUTS', 'STATUS_MODEL', 'STATUS_RESONANCE', 'Update', 'with_thresholds']

#: A joint state stamped more than this ahead of the time it was received is suspect, s.
FUTURE_STAMP_TOLERANCE_S = 1.0
#: advisor(model, slew_deg, wire_length_m, spectrum, thresholds, formulation,
#: alarm_level=level) -> advice sentence
Advisor = Callable[..., Optional[str]]
#: The allowable Hs (about 10 ms with the drag iteration) is computed only from this
#: share of the WARN utilisation (below it the alert does not show it), and again only
#: per advice cell (5 deg of slew, 1 m of wire, one sea) and heading.
ALLOWABLE_FROM_SHARE = 0.5
#: what the measured motions add to the alert (issue 24) is cut to this many characters
MAX_MODEL_CHECK_CHARS = 400


@dataclass(frozen=True)
class Update:
    """What one input, tick or due decision changed, for the adapter to publish and log."""

    time_s: float
    modes: Optional[ModalResult] = None   # recomputed: publish frequencies and shapes
    decision: Optional[Decision] = None   # a new assessment was made
    alert: Optional[Status] = None        # the operator alert changed: publish it
    rejected: Optional[str] = None        # the input was refused, and why
    log_rejection: bool = False           # first time this reason in the last minute
    response: Optional[ResponsePrediction] = None   # predicted anew: publish ~/response

    @property
    def statuses_changed(self) -> bool:
        """Whether /diagnostics should be published now, not only at its period."""
        return bool(self.modes or self.alert or self.rejected or self.response)


class ModeTracker:
    """
    The crane's configuration from its joint states, and its modes when it has moved.

    Parameters
    ----------
    model : CraneModel
        The crane, barge and load.
    settings : MonitorSettings
        Joint names, deadbands and formulation (the rest is not used).

    """

    def __init__(self, model: CraneModel, settings: MonitorSettings = MonitorSettings()) -> None:
        self.model = model
        self.settings = settings
        self.modes: Optional[ModalResult] = None
        self.recomputes = 0
        self.error = ''                   # why the latest configuration could not be solved
        self.wire_length_m = model.default_wire_length_m
        self._attempted: Optional[Tuple[float, float]] = None

    def read(self, names: Sequence[str], positions: Sequence[float]) -> JointReading:
        """Read a joint-state message's fields (raises :class:`InputError`, the reason)."""
        s = self.settings
        return read_joint_state(names, positions, s.slew_joint, s.hoist_joint,
                                self.model.min_wire_length_m)

    def target(self, reading: JointReading) -> Tuple[float, float]:
        """Return (slew deg wrapped to one turn, wire m) a reading puts the crane at."""
        wire = self.wire_length_m if reading.wire_length_m is None else reading.wire_length_m
        # the slew wrapped to one turn, sign kept (4.5 pi rad is the crane at 90 deg)
        return math.fmod(reading.slew_deg, 360.0), wire

    def moves(self, reading: JointReading) -> bool:
        """Say whether a reading moves the crane beyond a deadband of the last solved one."""
        if self._attempted is None:
            return True
        slew_deg, wire_m = self.target(reading)
        old_slew, old_wire = self._attempted
        turned = abs((slew_deg - old_slew + 180.0) % 360.0 - 180.0)
        s = self.settings
        return turned > s.slew_deadband_deg or abs(wire_m - old_wire) > s.wire_deadband_m

    def move(self, reading: JointReading) -> Tuple[bool, Optional[ModalResult]]:
        """
        Take a reading; recompute the modes if it moved beyond a deadband.

        Returns
        -------
        attempted : bool
            The configuration moved beyond a deadband (:attr:`error` says whether it
            could be solved).
        modes : ModalResult or None
            The new modes; None when nothing moved or the solve failed.

        """
        moves = self.moves(reading)
        slew_deg, wire_m = self.target(reading)
        self.wire_length_m = wire_m
        if not moves:
            return False, None
        self._attempted = (slew_deg, wire_m)
        try:
            modes = solve(self.model, Configuration(slew_deg=slew_deg, wire_length_m=wire_m),
                          self.settings.formulation)
        except (ConfigurationError, SolverError) as err:
            self.error = str(err)
            return True, None
        self.error = ''
        self.modes = modes
        self.recomputes += 1
        return True, modes


#: at most this many reassessments due at once (a decision, a hold's end, a held alert)
MAX_FLUSHES = 3


def flush_all(monitor: 'Monitor', time_s: float) -> List[Update]:
    """Return what :meth:`Monitor.flush` makes due by ``time_s``, in time order."""
    out: List[Update] = []
    for _ in range(MAX_FLUSHES):
        update = monitor.flush(time_s)
        if update is None:
            break
        out.append(update)
    return out


class Monitor:
    """
    The resonance monitor's state and decisions, with time passed in.

    Adapters hand every input to an ``on_*`` method and, before each input or tick,
    call :meth:`flush` with its time, so that a decision that waited is made at its due
    time, before what came after it (the live node's timer calls it too when nothing
    else arrives).

    Parameters
    ----------
    model : CraneModel
        The crane, barge and load.
    settings : MonitorSettings
        Joint names, deadbands, formulation, alarm thresholds, decision periods.
    advisor : callable, optional
        Whether to ask for resonance advice for a WARN or ERROR on the resonance metrics
        (a model without excitation data; the function that works it out, see
        :data:`Advisor`): asked for with :meth:`advice_request` and worked out by the
        adapter, like the advice on limits. None: alerts without it.

    """

    def __init__(self, model: CraneModel, settings: MonitorSettings = MonitorSettings(),
                 advisor: Optional[Advisor] = None) -> None:
        self.model = model
        settings = _with_formulation(settings, model)
        self.settings = settings
        self.advisor = advisor
        self._tracker = ModeTracker(model, settings)
        self.ledger = InputLedger()
        self.schedule = DecisionSchedule(settings.decision_period_s,
                                         settings.sea_decision_period_s)
        self.gate = AlertGate()
        self.limit_advice = AdviceCache()
        self.resonance_advice = AdviceCache(ADVICE_MAX_AGE_S, ADVICE_MIN_INTERVAL_S)
        self.spectrum: Optional[WaveSpectrum] = None
        #: the sea from several directions (partitions, a 2-D spectrum), None: long-crested
        #: (``spectrum`` is then its sum over directions)
        self.sea: Optional[DirectionalSea] = None
        self.decision: Optional[Decision] = None
        self.decisions = 0                # decisions made (a configuration, sea, heading)
        self.model_error = ''             # why the latest configuration could not be solved
        self.log_error = ''               # set by an adapter whose log fails
        #: configuration warnings (e.g. unknown parameters), a WARN in the model status
        self.config_warnings: Tuple[str, ...] = ()
        self._alarm: Optional[AlarmState] = None
        self._resonance_alarm: Optional[AlarmState] = None
        self._metrics_key: Optional[Tuple[int, int]] = None
        self._metrics = None
        #: what the adapter sees of the inputs' transport (QoS, graph, rates, decisions)
        self.transport = Transport()
        #: the predicted response drives the alert when the model has wave excitation
        self.response_enabled = has_excitation(model)
        self.prediction: Optional[ResponsePrediction] = None
        self.response_error = ''          # why the latest prediction failed
        self.heading_scans = 0
        self._heading_msg: Optional[float] = None
        self._live = LiveState()
        self._prediction_key: Optional[tuple] = None
        self._allowable_key: Optional[tuple] = None
        self._scanned_sea: Optional[int] = None
        #: the sea: counts spectra that differ from the one before (a wave sensor that
        #: sends the same spectrum again is the same sea: nothing is worked out again)
        self._sea = 0
        #: (sea count, Hs m, Tp s) of the current sea, for the advice cells
        self._signature: Tuple[int, float, float] = (-1, math.nan, math.nan)
        # the newest inputs that wait for the decision the schedule has due
        self._next_reading: Optional[JointReading] = None
        self._next_spectrum: Optional[WaveSpectrum] = None
        self._next_sea: Optional[DirectionalSea] = None
        self._next_heading: Optional[float] = None
        self._settings_waiting = False
        #: the end of an off-delay last assessed at (so that it is assessed there once)
        self._released_s: Optional[float] = None
        # issue 24 (docs/measured.md): the sea of the wave inputs, the sea estimated from
        # the barge's motion (``~/estimated_sea``, used when no wave spectrum is fresh), which
        # of the two :attr:`spectrum` is, and the clause of the drift and the calibration
        self._wave: Tuple[Optional[WaveSpectrum], Optional[DirectionalSea]] = (None, None)
        self.estimated: Optional[WaveSpectrum] = None
        self.estimated_time_s: Optional[float] = None
        self.sea_source = SEA_MEASURED
        self.model_check = ''
        #: the weather window's sentence (issue 23; the adapter's :meth:`apply_weather`):
        #: the alert's last sentence, '' for none
        self.weather_sentence = ''

    @property
    def modes(self) -> Optional[ModalResult]:
        """Return the modes of the latest configuration solved (None before the first)."""
        return self._tracker.modes

    @property
    def recomputes(self) -> int:
        """Return how many times the modes were recomputed."""
        return self._tracker.recomputes

    @property
    def clock_jumps(self) -> int:
        """Return how many times the input clock stepped back."""
        return self.ledger.clock_jumps

    @property
    def due_s(self) -> Optional[float]:
        """
        Return when a decision that waits, an alert held back or a hold's end is due.

        None: nothing is due. The end of an off-delay (a level held while clearing) is
        due too: the level falls at exactly that time, live and in replay, not at
        whichever tick or input comes next (the node's ticks and replay's are at other
        times).
        """
        dues = [d for d in (self.schedule.due_s, self.gate.due_s, self._release_s())
                if d is not None]
        return min(dues) if dues else None

    def _release_s(self) -> Optional[float]:
        """Return when the alert's off-delay ends (None: no level is held clearing)."""
        alarm = self._alarm
        if alarm is None or alarm.clearing_since_s is None or alarm.level == Level.STALE:
            return None
        release = alarm_release_s(alarm, self.settings.thresholds)
        latest = self.ledger.latest_s
        if release == self._released_s or (latest is not None and release < latest):
            return None                   # assessed there already (or not in the future)
        return release

    # -- inputs ---------------------------------------------------------------------

    def flush(self, time_s: float) -> Optional[Update]:
        """
        Make the earliest decision or reassessment due by ``time_s``; return it (or None).

        It is made at its due time, not at ``time_s``: adapters call this (until it
        returns None: :func:`flush_all`) before they hand over an input or a tick of that
        time, so that a decision covers exactly the inputs received before its due time,
        live and in replay. An alert held back by its interval
        (:mod:`~fc_monitor.monitor.alert_gate`) and the end of an off-delay are due the
        same way: the monitor reassesses at that time and publishes what it says.
        """
        latest = self.ledger.latest_s
        if latest is not None and time_s < latest:
            self._see_time(time_s)              # the clock stepped back: rewind first
        # the earliest of what is due first (an adapter calls again until None: the
        # others follow in time order, each at its own time)
        dues = [(d, k) for k, d in enumerate((self.schedule.due_s, self._release_s(),
                                              self.gate.due_s))
                if d is not None and time_s + TIME_RESOLUTION_S >= d]
        if not dues:
            return None
        due, kind = min(dues)
        due = float(due)
        self._see_time(due)
        if kind == 0:                           # the decision that waited
            return self._decide(due)
        if kind == 1:                           # the off-delay ends: the level falls now
            self._released_s = due
            return self._assess(due)
        # an alert held back by its interval: said, not a decision
        return replace(self._assess(due), decision=None)

    def on_joint_state(self, time_s: float, names: Sequence[str],
                       positions: Sequence[float], stamp_s: Optional[float] = None) -> Update:
        """
        Take a joint-state message received at ``time_s`` [s].

        ``stamp_s`` is its header stamp [s] (same clock), if known: a message
        stamped more than :data:`FUTURE_STAMP_TOLERANCE_S` after it was received is
        used, counted and shown as suspect in the inputs status. A reading that moves
        the crane beyond a deadband is decided at once, or on the newest reading when
        the schedule says the decision is due.
        """
        early = self._before_input(time_s)
        try:
            reading = self._tracker.read(names, positions)
        except InputError as err:
            return self._refuse('joint_states', time_s, str(err), early)
        if stamp_s is not None and stamp_s - time_s > FUTURE_STAMP_TOLERANCE_S:
            self.ledger.stamped_ahead('joint_states', time_s, stamp_s - time_s)
        revived = self._was_stale('joint_states', time_s)
        self.ledger.take('joint_states', time_s)
        if self._tracker.moves(reading):
            self._next_reading = reading
            if self.schedule.want(CONFIGURATION, time_s):
                return self._decide(time_s, CONFIGURATION)
        elif self._next_reading is not None:
            self._next_reading = reading       # moved back within the deadband: newest
        else:
            self._tracker.wire_length_m = self._tracker.target(reading)[1]
        return self._fresh(time_s, early, revived)

    def on_spectrum(self, time_s: float, dims: Sequence[Tuple[str, int, int]],
                    data: Sequence[float]) -> Update:
        """
        Take a wave-spectrum message (layout dims and data) received at ``time_s``.

        The 1-D layout is a long-crested spectrum; the 2-D one (``omega_rad_s`` or
        ``f_hz`` by ``from_deg``) a directional spectrum.
        """
        early = self._before_input(time_s)
        try:
            sea = None
            if is_directional_layout(dims):
                sea = read_directional_spectrum(dims, data, self.settings.spectrum_topic)
                spectrum = sea.omnidirectional()
            else:
                spectrum = read_spectrum(dims, data, self.settings.spectrum_topic)
        except InputError as err:
            return self._refuse('wave_spectrum', time_s, str(err), early)
        return self._take_sea('wave_spectrum', time_s, spectrum, sea, early)

    def on_wave_partitions(self, time_s: float, dims: Sequence[Tuple[str, int, int]],
                           data: Sequence[float]) -> Update:
        """Take a ``wave_partitions`` message (rows of Hs, Tp, gamma, from, spreading)."""
        early = self._before_input(time_s)
        try:
            sea = read_wave_partitions(dims, data, self.settings.partitions_topic)
        except InputError as err:
            return self._refuse('wave_partitions', time_s, str(err), early)
        return self._take_sea('wave_partitions', time_s, sea.omnidirectional(), sea, early)

    def _take_sea(self, name: str, time_s: float, spectrum: WaveSpectrum,
                  sea: Optional[DirectionalSea], early: Optional[Update]) -> Update:
        """Take a sea read from input ``name``: decided at once or when due, if it is new."""
        revived = self._was_stale(name, time_s)
        self.ledger.take(name, time_s)
        pending = self._next_spectrum is not None
        latest = self._next_spectrum if pending else self._wave[0]
        latest_sea = self._next_sea if pending else self._wave[1]
        if not (_same_sea(spectrum, latest) and _same_directions(sea, latest_sea)):
            self._next_spectrum, self._next_sea = spectrum, sea
            if self.schedule.want(SEA, time_s):
                return self._decide(time_s, SEA)
        return self._fresh(time_s, early, revived)

    def on_wave_direction(self, time_s: float, value_deg: float) -> Update:
        """
        Take a wave direction [deg] received at ``time_s``: waves coming FROM it.

        Degrees relative to the bow, counter-clockwise (0 head seas, 90 from port). It
        overrides the ``wave_heading_deg`` parameter; refused (last good kept) when not
        finite or beyond a few turns.
        """
        early = self._before_input(time_s)
        try:
            heading = read_wave_direction(value_deg, self.settings.wave_direction_topic)
        except InputError as err:
            return self._refuse('wave_direction', time_s, str(err), early)
        self.ledger.take('wave_direction', time_s)
        latest = self._next_heading if self._next_heading is not None else self._heading_msg
        if heading != latest:
            self._next_heading = heading
            if self.schedule.want(SEA, time_s):
                return self._decide(time_s, SEA)
        return self._fresh(time_s, early, False)

    def on_estimated_sea(self, time_s: float, dims: Sequence[Tuple[str, int, int]],
                         data: Sequence[float], topic: str = '~/estimated_sea') -> Update:
        """
        Take the sea estimated from the barge's motion (issue 24), at ``time_s``.

        The wave_spectrum layout (``~/estimated_sea``: the node's window worker, or its
        log in replay). It is the sea of the decisions while no wave spectrum (or
        partitions) is fresh: a fresh spectrum always wins.
        """
        early = self._before_input(time_s)
        try:
            spectrum = read_spectrum(dims, data, topic)
        except InputError as err:
            base = early if early is not None else Update(time_s)
            return replace(base, rejected=bounded(str(err)), log_rejection=True)
        self.estimated, self.estimated_time_s = spectrum, time_s
        if self._wave_fresh(time_s):
            return early or Update(time_s)     # the wave spectrum is the sea: nothing new
        if self.schedule.want(SEA, time_s):
            return self._decide(time_s, SEA)
        return early or Update(time_s)

    def on_model_check(self, time_s: float, clause: str) -> Update:
        """
        Take what the measured motions add to the alert (issue 24), at ``time_s``.

        ``clause``: the drift of an identified period and the measured roll damping in use
        ('' none; :meth:`fc_monitor.monitor.measured.MeasuredState.alert_clause`), said in
        the alert's sentence from the next assessment, which is made now.
        """
        early = self._before_input(time_s)
        clause = str(clause)[:MAX_MODEL_CHECK_CHARS]
        if clause == self.model_check:
            return early or Update(time_s)
        self.model_check = clause
        return self._assess(time_s)

    def tick(self, time_s: float) -> Update:
        """Reassess at ``time_s`` with no new input: staleness and off-delays move on."""
        self._before_input(time_s)
        return self._assess(time_s)

    def reject(self, source: str, time_s: float, reason: str) -> Update:
        """
        Count a message the adapter could not even read (too large, malformed).

        Parameters
        ----------
        source : str
            ``'joint_states'``, ``'wave_spectrum'`` or ``'wave_direction'``.
        time_s : float
            When it was received, s.
        reason : str
            One sentence (cut to :data:`MAX_REASON_CHARS`).

        """
        early = self._before_input(time_s)
        name = source if source in self.ledger.stats else 'wave_spectrum'
        return self._refuse(name, time_s, reason, early)

    def set_transport(self, level: Level, problems: Sequence[str],
                      values: Sequence[Tuple[str, str]]) -> None:
        """
        Say what the adapter sees of the inputs' transport, for the inputs status.

        The node reports here what never reaches the core (incompatible QoS,
        publishers of another type or several of them, another node of the same name,
        the rate of messages received, how the decisions keep up); ``problems`` are
        phrases, ``values`` key-value pairs.
        """
        self.transport = Transport.bounded(level, problems, values)

    def update_settings(self, settings: MonitorSettings,
                        time_s: Optional[float] = None) -> Optional[Update]:
        """
        Use new settings (parameters changed at run time).

        How inputs are read changes at once; the decision on the new settings is made
        at ``time_s`` (a parameter change is decided like a new sea) or, without a time,
        with the next decision.
        """
        settings = _with_formulation(settings, self.model)
        self.settings = settings
        self._tracker.settings = settings
        self.schedule.set_periods(settings.decision_period_s, settings.sea_decision_period_s)
        self.resonance_advice.forget()
        self.limit_advice.forget()
        self._settings_waiting = True
        if time_s is None:
            return None
        early = self._before_input(time_s)
        if self.schedule.want(SEA, time_s):
            return self._decide(time_s, SEA)
        return early or Update(time_s)

    # -- what the adapter publishes -------------------------------------------------

    def alert(self, time_s: float) -> Status:
        """Return the operator alert: the resonance status."""
        return self.statuses(time_s)[0]

    def statuses(self, time_s: float) -> Tuple[Status, Status, Status]:
        """Return the ``fc_monitor: resonance``, ``inputs`` and ``model`` statuses."""
        hw = self.model.hardware_id
        s = self.settings
        waiting = waiting_for(self.ledger, s.joint_state_topic, s.spectrum_topic,
                              sea_estimated=self.estimated is not None)
        if self.decision is None:
            resonance = Status(Level.STALE, STATUS_RESONANCE,
                               f'Waiting for {" and ".join(waiting)}.' if waiting else
                               'Waiting for the first assessment.', hw)
        else:
            resonance = Status(self.decision.level, STATUS_RESONANCE, self.decision.message,
                               hw, self.decision.key_values)
        heading = self.heading() if self.response_enabled else None
        inputs = inputs_status(self.ledger, s.thresholds, time_s, waiting, heading,
                               self.transport, hw, sea_source=self._sea_source_text(time_s))
        basis = BASIS_UTILISATION if self.response_enabled else BASIS_RESONANCE
        model = model_status(
            self.model, self.modes, s.formulation, basis,
            errors=(('configuration_error', self.model_error), ('log_error', self.log_error),
                    ('response_error', self.response_error)),
            counts=(('heading_scans', str(self.heading_scans)),
                    ('recomputes', str(self.recomputes)),
                    ('decisions', str(self.decisions))),
            config_warnings=self.config_warnings)
        return resonance, inputs, model

    def _sea_source_text(self, time_s: float) -> str:
        """Return which sea the decisions use, for the inputs status ('' no estimate yet)."""
        if self.estimated is None:
            return ''
        if self.sea_source != SEA_ESTIMATED:
            return SEA_MEASURED
        summary = summarize(self.estimated)
        return (f'{SEA_ESTIMATED} (Hs {summary.hs_m:.2g} m, Tp {summary.tp_s:.3g} s, '
                f'{seconds_text(time_s - self.estimated_time_s)} old)')

    def heading(self) -> Tuple[Optional[float], str]:
        """Return the heading the prediction uses [deg] (None: worst) and where it is from."""
        if self._heading_msg is not None:
            return self._heading_msg, self.settings.wave_direction_topic
        if math.isfinite(self.settings.wave_heading_deg):
            return float(self.settings.wave_heading_deg) % 360.0, 'parameter wave_heading_deg'
        return None, 'worst heading'

    def advice_request(self) -> Optional[AdviceRequest]:
        """
        Return the advice the alert wants now, if any (asked once per key).

        The adapter works it out (:func:`fc_monitor.monitor.advice_cache.work_out`,
        0.1-0.9 s) where it likes, off the decisions, and hands the sentence back with
        :meth:`apply_advice`: the advice on limits of a predicted response
        (:class:`~fc_monitor.monitor.advice_cache.LimitAdviceKey`), or the resonance
        advice of a model without excitation data.
        """
        key = self._limit_advice_key()
        if self.limit_advice.ask(key):
            return AdviceRequest(key, LIMITS, (self.prediction, self.spectrum,
                                               self.settings.response_settings()))
        key = self._resonance_advice_key()
        time_s = self.ledger.latest_s or 0.0
        if self.resonance_advice.ask(key, time_s):
            m, s = self.modes, self.settings
            return AdviceRequest(key, RESONANCE, (m.slew_deg, m.wire_length_m, self.spectrum,
                                                  s.thresholds, s.formulation, key.level))
        return None

    def apply_advice(self, time_s: float, key: AdviceKey, advice: str) -> Update:
        """Take the advice for ``key``; the alert says it if the key is still current."""
        self._see_time(time_s)
        if isinstance(key, LimitAdviceKey):
            self.limit_advice.take(key, advice, time_s)
            current = self._limit_advice_key()
        else:
            self.resonance_advice.take(key, advice, time_s)
            current = self._resonance_advice_key()
        cache = self.limit_advice if isinstance(key, LimitAdviceKey) else self.resonance_advice
        if not cache.stands_for(current):
            return Update(time_s)               # for a configuration or sea moved on
        return self._assess(time_s)

    def apply_weather(self, time_s: float, sentence: str) -> Update:
        """Take the weather window's sentence (issue 23): the alert ends with it from now."""
        if sentence == self.weather_sentence:
            return Update(time_s)
        self._see_time(time_s)
        self.weather_sentence = sentence
        return self._assess(time_s)

    def apply_limit_advice(self, time_s: float, key: AdviceKey, advice: str) -> Update:
        """Take the advice for ``key`` (:meth:`apply_advice`, by its older name)."""
        return self.apply_advice(time_s, key, advice)

    # -- internals ------------------------------------------------------------------

    def _before_input(self, time_s: float) -> Optional[Update]:
        """
        Notice the time; make a decision that waited and is due (if the adapter did not).

        Returns that decision's update (made at ``time_s``), or None.
        """
        self._see_time(time_s)
        if self.schedule.is_due(time_s):
            return self._decide(time_s)
        return None

    def _fresh(self, time_s: float, early: Optional[Update], revived: bool) -> Update:
        """
        Return the update of an input with nothing new to decide.

        ``revived``: the input had been older than its limit; when the alert is STALE it is
        reassessed at once (out of STALE with the first fresh message, not at the tick).
        """
        if early is not None:
            return early
        if revived and self.decision is not None and self.decision.level == Level.STALE:
            return self._assess(time_s)
        return Update(time_s)

    def _was_stale(self, name: str, time_s: float) -> bool:
        """Say whether input ``name`` is older than its limit at ``time_s`` (before taken)."""
        t = self.settings.thresholds
        limit = {'joint_states': t.configuration_max_age_s,
                 'wave_spectrum': t.spectrum_max_age_s,
                 'wave_partitions': t.spectrum_max_age_s}.get(name)
        age = self.ledger.age_s(name, time_s)
        return limit is not None and age is not None and age > limit

    def _refuse(self, name: str, time_s: float, reason: str,
                early: Optional[Update]) -> Update:
        reason, log = self.ledger.refuse(name, time_s, reason)
        base = early if early is not None else Update(time_s)
        return replace(base, rejected=reason, log_rejection=log)

    def _see_time(self, time_s: float) -> None:
        """Notice a clock that stepped back: every part rewinds its times to the jump."""
        if self.ledger.see(time_s) is None:
            return
        self.schedule.rewind(time_s)
        self.gate.rewind(time_s)
        self.resonance_advice.rewind(time_s)
        self.limit_advice.rewind(time_s)
        for attr in ('_alarm', '_resonance_alarm'):
            alarm = getattr(self, attr)
            if alarm is not None:
                since = alarm.clearing_since_s
                setattr(self, attr, replace(
                    alarm, time_s=time_s,
                    clearing_since_s=None if since is None else min(since, time_s)))

    def _decide(self, time_s: float, kind: Optional[str] = None) -> Update:
        """Decide at ``time_s`` on the newest inputs that waited (and the change of ``kind``)."""
        modes = None
        if self._next_reading is not None:
            attempted, modes = self._tracker.move(self._next_reading)
            if attempted:
                self.model_error = self._tracker.error
            self._next_reading = None
        if self._next_spectrum is not None:
            if not (_same_sea(self._next_spectrum, self._wave[0])
                    and _same_directions(self._next_sea, self._wave[1])):
                self._wave = (self._next_spectrum, self._next_sea)   # a new sea (counted
            self._next_spectrum = self._next_sea = None             # in _choose_sea)
        if self._next_heading is not None:
            self._heading_msg, self._next_heading = self._next_heading, None
        self._settings_waiting = False
        self.schedule.decided(time_s, kind)
        self.decisions += 1
        return self._assess(time_s, modes=modes)

    def _assess(self, time_s: float, modes: Optional[ModalResult] = None) -> Update:
        self._choose_sea(time_s)
        if self.modes is None or self.spectrum is None:
            return Update(time_s, modes=modes)
        m, t = self.modes, self.settings.thresholds
        omega, zeta, labels = ([x.omega_rad_s for x in m.modes], [x.zeta for x in m.modes],
                               [x.label for x in m.modes])
        try:
            # the metrics depend on the modes and the sea only: a tick reuses them
            key = (self.recomputes, self._sea)
            if key != self._metrics_key:
                self._metrics = assessment_metrics(omega, zeta, labels, self.spectrum)
                self._metrics_key = key
            decision, alarm = assess(
                omega, zeta, labels, self.spectrum, t,
                self._resonance_alarm if self.response_enabled else self._alarm, time_s,
                slew_deg=m.slew_deg, wire_length_m=m.wire_length_m,
                spectrum_time_s=self._sea_time_s(),
                configuration_time_s=self.ledger.last_time_s('joint_states'),
                metrics=self._metrics)
        except FcMonitorError as err:           # e.g. a time that is not finite
            self.model_error = f'assessment failed: {err}'
            return Update(time_s, modes=modes)
        predicted = None
        if self.response_enabled:
            self._resonance_alarm = alarm
            predicted = self._predict(m)
            if self.prediction is not None:
                decision, alarm = self._utilisation_decision(decision, time_s)
        elif (decision.level in (Level.WARN, Level.ERROR) and self.advisor is not None
                and not is_clearing(decision)):
            key = self._resonance_key_of(m, Level(decision.level))
            decision = with_advice(decision, self.resonance_advice.sentence_for(key) or None, t)
        if self.prediction is None:              # no excitation data, or no prediction yet
            basis = BASIS_RESONANCE if not self.response_enabled else \
                f'resonance metrics ({self.response_error or "no prediction yet"})'
            decision = replace(decision, key_values=decision.key_values + (
                ('alert_basis', basis),))
        if self.weather_sentence:                # issue 23: the weather window's sentence
            decision = replace(decision, message=f'{decision.message} {self.weather_sentence}')
        self._alarm = alarm
        self.decision = decision
        alert = None
        if self.gate.offer(time_s, decision.level, decision.message, self._sea,
                           is_clearing(decision)):
            alert = self.alert(time_s)
        return Update(time_s, modes=modes, decision=decision, alert=alert, response=predicted)

    def _wave_fresh(self, time_s: float) -> bool:
        """Say whether the wave inputs' sea is fresh at ``time_s`` (issue 24)."""
        wave_s = self.ledger.sea_time_s()
        return (self._wave[0] is not None and wave_s is not None
                and time_s - wave_s <= self.settings.thresholds.spectrum_max_age_s)

    def _choose_sea(self, time_s: float) -> None:
        """
        Make :attr:`spectrum` the wave inputs' sea when fresh, else the estimated one.

        The sea estimated from the barge's motion stands in while it is fresh (the same age
        limit, ``spectrum_max_age_s``) or newer than the wave inputs' (it is then STALE in
        its turn). Another sea than before is counted as a new one (``_sea``).
        """
        limit = self.settings.thresholds.spectrum_max_age_s
        wave_s = self.ledger.sea_time_s()
        chosen, source = self._wave, SEA_MEASURED
        if self.estimated is not None and not self._wave_fresh(time_s) and (
                time_s - self.estimated_time_s <= limit or wave_s is None
                or self.estimated_time_s > wave_s):
            chosen, source = (self.estimated, None), SEA_ESTIMATED
        if chosen[0] is not self.spectrum or chosen[1] is not self.sea:
            self._sea += 1
        self.spectrum, self.sea = chosen
        self.sea_source = source

    def _sea_time_s(self) -> Optional[float]:
        """Return when the sea in use was taken (the estimated one's time, or the inputs')."""
        if self.sea_source == SEA_ESTIMATED:
            return self.estimated_time_s
        return self.ledger.sea_time_s()

    def _measured_clauses(self) -> Tuple[str, ...]:
        """Return the alert's clauses of the measured motions (issue 24), or ()."""
        clauses = []
        if self.sea_source == SEA_ESTIMATED and self.spectrum is not None:
            summary = summarize(self.spectrum)
            clauses.append(f'sea estimated from barge motion (Hs {summary.hs_m:.2g} m, '
                           f'Tp {summary.tp_s:.3g} s; no wave spectrum is fresh)')
        if self.model_check:
            clauses.append(self.model_check)
        return tuple(clauses)

    def _limit_advice_key(self) -> Optional[LimitAdviceKey]:
        d, pred = self.decision, self.prediction
        if (not self.response_enabled or d is None or pred is None
                or d.level not in (Level.WARN, Level.ERROR) or is_clearing(d)
                or self.sea is not None):     # the advice's lines are long-crested
            return None
        s = self.settings
        if d.level > level_of_utilisation(pred.max_utilisation, s.warn_utilisation,
                                          s.error_utilisation):
            # held within the deadband: its sentence has no advice, and advice worked out
            # for a prediction below the limits would answer this cell's ERROR with ''
            return None
        return self._limit_advice_key_of(d, pred)

    def _limit_advice_key_of(self, d: Decision, pred: ResponsePrediction) -> LimitAdviceKey:
        return LimitAdviceKey(self._cell(pred.slew_deg, pred.wire_length_m), pred.heading_deg,
                              Level(d.level), float(pred.max_utilisation))

    def _cell(self, slew_deg: float, wire_length_m: float) -> AdviceCell:
        """Return the advice cell of a configuration in the current sea (with its Hs, Tp)."""
        if self._signature[0] != self._sea:
            hs = tp = math.nan
            if self.spectrum is not None:
                summary = summarize(self.spectrum)
                hs, tp = summary.hs_m, summary.tp_s
            self._signature = (self._sea, hs, tp)
        return AdviceCell.of(slew_deg, wire_length_m, self._sea, *self._signature[1:])

    def _predict(self, m: ModalResult) -> Optional[ResponsePrediction]:
        """Predict anew when the configuration, sea or heading changed; return it if so."""
        heading, _ = self.heading()
        settings = self.settings.response_settings()
        key = (self.recomputes, self._sea, heading, settings)
        if key == self._prediction_key:
            return None
        full = heading is None and self._scanned_sea != self._sea
        # the allowable Hs (10 ms) per advice cell and heading
        allow_key = (self._cell(m.slew_deg, m.wire_length_m), heading, settings)
        allowable = None
        if (allow_key == self._allowable_key and self.prediction is not None
                and math.isfinite(self.prediction.allowable_hs_m)):
            allowable = self.prediction.allowable_hs_m
        try:
            pred, live = live_prediction(
                self.model, Configuration(slew_deg=m.slew_deg, wire_length_m=m.wire_length_m),
                self.sea if self.sea is not None else self.spectrum, heading, settings,
                self._live, full_scan=full,
                allowable_from=ALLOWABLE_FROM_SHARE * settings.warn_utilisation,
                allowable_hs_m=allowable)
        except FcMonitorError as err:
            self.response_error = f'response prediction failed: {err}'
            self._prediction_key = key
            return None
        self.response_error = ''
        if live.scans != self._live.scans:
            self._scanned_sea = self._sea
            self.heading_scans = live.scans
        self._live = live
        self._allowable_key = allow_key
        self._prediction_key = key
        self.prediction = pred
        return pred

    def _utilisation_decision(self, resonance: Decision, time_s: float) -> tuple:
        """Return the decision and alarm state driven by the governing utilisation."""
        s, t, pred = self.settings, self.settings.thresholds, self.prediction
        u = pred.max_utilisation
        rising = level_of_utilisation(u, s.warn_utilisation, s.error_utilisation)
        holding = level_of_utilisation(u + s.utilisation_deadband, s.warn_utilisation,
                                       s.error_utilisation)
        alarm = update_alarm(self._alarm if self._alarm is not None else AlarmState(),
                             int(rising), int(holding), time_s, t,
                             stale=bool(resonance.stale_inputs))
        level = alarm.level
        critical = None
        if level in (Level.WARN, Level.ERROR) and pred.resonant_mode is not None:
            labels = [mode.label for mode in resonance.modes]
            if pred.resonant_mode in labels:
                critical = labels.index(pred.resonant_mode)
        decision = replace(resonance, level=level, critical_mode=critical,
                           holding_level=Level(holding), advice=None)
        decision = replace(decision, message=self._utilisation_message(decision, pred,
                                                                       rising))
        heading, source = self.heading()
        gov = pred.governing or ''
        extra = [('alert_basis', BASIS_UTILISATION),
                 ('heading_deg', f'{pred.heading_deg:.6g}'),
                 ('heading_source', source),
                 ('governing_response', gov),
                 ('max_utilisation', f'{u:.6g}'),
                 ('warn_utilisation', f'{s.warn_utilisation:g}'),
                 ('error_utilisation', f'{s.error_utilisation:g}'),
                 ('allowable_hs_m', f'{pred.allowable_hs_m:.6g}'),
                 ('duration_s', f'{pred.duration_s:g}'),
                 ('resonant_mode', pred.resonant_mode or ''),
                 ('resonant_period_s', '' if pred.resonant_period_s is None
                  else f'{pred.resonant_period_s:.6g}')]
        if pred.sea:                              # a sea from several directions: which
            extra.append(('sea', pred.sea))
        if self.estimated is not None or self.model_check:        # issue 24
            extra += [('sea_source', self.sea_source), ('model_check', self.model_check)]
        for r in pred.responses:
            extra += [(f'response_{r.name}_mpm', f'{r.mpm:.6g}'),
                      (f'response_{r.name}_utilisation',
                       'none' if r.utilisation is None else f'{r.utilisation:.6g}')]
        return replace(decision, key_values=key_values(decision) + tuple(extra)), alarm

    def _utilisation_message(self, decision: Decision, pred: ResponsePrediction,
                             rising: Level) -> str:
        """Return the alert's sentence: the prediction's, or why its level is held."""
        if decision.level == Level.STALE:
            # the drift and the calibration hold whatever input is old (issue 24)
            said = list(decision.stale_inputs) + ([self.model_check] if self.model_check
                                                  else [])
            return f'Assessment stale: {"; ".join(said)}.'
        s = self.settings
        clauses = self._measured_clauses()
        if is_clearing(decision):
            return clearing_sentence(pred, Level(decision.level), decision.holding_level,
                                     decision.off_delay_s, clauses)
        if decision.level > rising:              # within the deadband of its threshold
            return held_sentence(pred, Level(decision.level), s.warn_utilisation,
                                 s.error_utilisation, s.utilisation_deadband,
                                 decision.off_delay_s, clauses)
        advice = ''
        if decision.level in (Level.WARN, Level.ERROR):
            advice = self.limit_advice.sentence_for(
                self._limit_advice_key_of(decision, pred))
        return prediction_sentence(pred, Level(decision.level), advice, clauses)

    def _resonance_advice_key(self) -> Optional[ResonanceAdviceKey]:
        d, m = self.decision, self.modes
        if (self.response_enabled or self.advisor is None or d is None or m is None
                or d.level not in (Level.WARN, Level.ERROR) or is_clearing(d)):
            return None
        return self._resonance_key_of(m, Level(d.level))

    def _resonance_key_of(self, m: ModalResult, level: Level) -> ResonanceAdviceKey:
        return ResonanceAdviceKey(self._cell(m.slew_deg, m.wire_length_m),
                                  self.settings.thresholds, level)


def _with_formulation(settings: MonitorSettings, model: CraneModel) -> MonitorSettings:
    """Return ``settings`` with the model file's formulation where they give none ('')."""
    if settings.formulation:
        return settings
    return replace(settings, formulation=model.formulation)


def _same_sea(new: WaveSpectrum, old: Optional[WaveSpectrum]) -> bool:
    """Say whether ``new`` is ``old`` again, bin for bin (the same sea)."""
    return (old is not None and np.array_equal(new.omega_rad_s, old.omega_rad_s)
            and np.array_equal(new.s_m2s_rad, old.s_m2s_rad))


def _same_directions(new: Optional[DirectionalSea], old: Optional[DirectionalSea]) -> bool:
    """Say whether two seas come from the same directions alike (None: long-crested)."""
    if new is None or old is None:
        return new is None and old is None
    return (np.array_equal(new.from_deg, old.from_deg) and np.array_equal(new.known, old.known)
            and np.array_equal(new.density, old.density))


def with_thresholds(settings: MonitorSettings, **changes: float) -> MonitorSettings:
    """Return ``settings`` with some alarm thresholds changed (validated)."""
    return replace(settings, thresholds=replace(settings.thresholds, **changes))
