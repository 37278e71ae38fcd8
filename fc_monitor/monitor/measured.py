"""
The measured motions in the live monitor: IMU samples in, windows asked for, drift out.

Pure (time passed in, no ROS): the node hands each ``barge/imu`` and ``load/imu``
message's orientation and specific force to :class:`MeasuredState` with the time it was
received; once the barge's window is full, :meth:`MeasuredState.request` asks for its
work (:class:`fc_monitor.measured.window.WindowRequest`) every ``update_period_s`` of
input time, which the adapter works out where it likes
(:func:`fc_monitor.measured.window.work_out_window`; this module imports only the light
:mod:`fc_monitor.measured.request`) and hands back to
:meth:`MeasuredState.apply`. The state says:

- ``fc_monitor: measured`` (:meth:`MeasuredState.status`, also published on
  ``~/measured``): what the IMUs gave, the last window's identified periods and damping,
  its measured standard deviations beside the predicted ones (and the skill, measured
  over predicted), the sea from the barge's motion; STALE when
  the barge IMU has stopped (older than ``imu_max_age_s``): only this status, nothing
  else of the monitor depends on the IMUs;
- the drift (:class:`fc_monitor.measured.drift.DriftTracker`), which
  :func:`with_drift` turns into a WARN of ``fc_monitor: model`` (the model no longer
  describes the barge).

Nothing here changes the alert by itself: the node hands the monitor
:meth:`MeasuredState.alert_clause` (the drift and the calibration, said in the alert's
sentence) and the estimated sea after each window, logged first (replay applies them
from the log). With ``roll_damping_source: measured`` the
identified roll damping ratio, once its standard deviation is below
``roll_damping_max_std``, is what :meth:`MeasuredState.calibrated` gives the node for
the response's ``roll_damping_ratio`` (the node logs the change).
"""

from dataclasses import dataclass, replace
import math
from typing import Any, Mapping, Optional, Sequence, Tuple

from fc_monitor.assessment import Level
from fc_monitor.errors import ConfigurationError, InputError
from fc_monitor.measured.channels import MotionWindow, read_imu, WINDOW_RATE_HZ
from fc_monitor.measured.drift import drift_clause, DriftTracker
from fc_monitor.measured.request import WindowRequest, WindowResult
from fc_monitor.model import ModalResult
from fc_monitor.monitor.settings import BY_NAME
from fc_monitor.monitor.status import Status
from fc_monitor.response import RESPONSE_NAMES

STATUS_MEASURED = 'fc_monitor: measured'
#: the key of ``fc_monitor: measured`` that holds the alert's clause (replay reads it)
ALERT_CLAUSE_KEY = 'alert_clause'
#: the load's window goes with the barge's when they share all but this many bins (4 s)
MAX_LOAD_OFFSET_BINS = 8
#: an identified roll damping ratio is held to this at most (the parameter's range)
MAX_CALIBRATED_RATIO = 0.9


@dataclass(frozen=True)
class MeasuredSettings:
    """Where the IMUs are and how the windows are kept (the node's parameters)."""

    imu_position_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)   # from the barge's CG
    imu_yaw_deg: float = 0.0              # the barge IMU's x axis from the bow, CCW
    load_imu_yaw_deg: float = 0.0         # the load IMU's x axis from the barge's x
    window_s: float = 1200.0
    update_period_s: float = 60.0
    drift_tolerance: float = 0.05
    load_mass_tolerance: float = 0.10
    imu_max_age_s: float = 2.0
    roll_damping_source: str = 'assumed'  # or 'measured'
    roll_damping_max_std: float = 0.02

    def __post_init__(self) -> None:
        if not all(math.isfinite(x) for x in self.imu_position_m):
            raise ConfigurationError(f'the IMU position {self.imu_position_m!r} is not finite')
        if not (60.0 <= self.window_s <= 7200.0):
            raise ConfigurationError(f'measured_window_s = {self.window_s!r} is outside 60 '
                                     f'to 7200 s')
        if self.roll_damping_source not in ('assumed', 'measured'):
            raise ConfigurationError(f'roll_damping_source {self.roll_damping_source!r} is '
                                     f'not assumed or measured')
        if not (0.0 < self.update_period_s <= self.window_s):
            raise ConfigurationError(f'measured_update_period_s = {self.update_period_s!r} '
                                     f'is not above 0 and within the window')


def measured_settings(values: Mapping[str, Any]) -> MeasuredSettings:
    """
    Return the measured motions' settings of node parameter values (defaults else).

    One reader for the node (its parameters' values) and replay (the logged ones).
    """
    def p(name: str) -> Any:
        return values.get(name, BY_NAME[name].default)
    return MeasuredSettings(
        imu_position_m=(float(p('barge_imu_x_m')), float(p('barge_imu_y_m')),
                        float(p('barge_imu_z_m'))),
        imu_yaw_deg=float(p('barge_imu_yaw_deg')), load_imu_yaw_deg=float(p('load_imu_yaw_deg')),
        window_s=float(p('measured_window_s')),
        update_period_s=float(p('measured_update_period_s')),
        drift_tolerance=float(p('drift_tolerance')),
        load_mass_tolerance=float(p('load_mass_tolerance')),
        imu_max_age_s=float(p('imu_max_age_s')),
        roll_damping_source=str(p('roll_damping_source')),
        roll_damping_max_std=float(p('roll_damping_max_std')))


class MeasuredState:
    """The barge's (and the load's) IMU windows, the windows' results and the drift."""

    def __init__(self, settings: MeasuredSettings, gravity_m_s2: float) -> None:
        self.settings = settings
        self.gravity_m_s2 = float(gravity_m_s2)
        self.barge = MotionWindow(3, settings.window_s)
        self.load = MotionWindow(3, settings.window_s)
        self.drift = DriftTracker(tolerance=settings.drift_tolerance,
                                  mass_tolerance=settings.load_mass_tolerance)
        self.last_barge_s: Optional[float] = None
        self.last_load_s: Optional[float] = None
        self.taken = {'barge_imu': 0, 'load_imu': 0}
        self.refused = {'barge_imu': 0, 'load_imu': 0}
        self.last_refusal = ''
        self.result: Optional[WindowResult] = None
        self.failures = 0
        self.last_failure = ''
        #: the identified roll damping ratio the response uses (source measured), or None
        self.calibrated_ratio: Optional[float] = None
        self._asked_s: Optional[float] = None
        self._key = 0
        self._pending: Optional[int] = None

    # -- inputs ------------------------------------------------------------------

    def on_imu(self, key: str, time_s: float, orientation_xyzw: Sequence[float],
               linear_acceleration: Sequence[float], topic: str) -> Optional[str]:
        """Take one IMU message (``key`` barge_imu or load_imu); return why it was refused."""
        yaw = self.settings.imu_yaw_deg if key == 'barge_imu' else self.settings.load_imu_yaw_deg
        try:
            s = read_imu(orientation_xyzw, linear_acceleration, yaw, self.gravity_m_s2, topic)
        except InputError as err:
            self.refused[key] += 1
            self.last_refusal = str(err)
            return str(err)
        window = self.barge if key == 'barge_imu' else self.load
        window.add(time_s, (s.roll_deg, s.pitch_deg, s.accel_z_m_s2))
        self.taken[key] += 1
        if key == 'barge_imu':
            self.last_barge_s = time_s
        else:
            self.last_load_s = time_s
        return None

    # -- the window's work ---------------------------------------------------------

    def request(self, time_s: float, modes: Optional[ModalResult], roll_damping_ratio: float,
                formulation: str) -> Optional[WindowRequest]:
        """Return the window's work to do now, or None (not full, not due, one running)."""
        if modes is None or self._pending is not None or not self.barge.full:
            return None
        if self._asked_s is not None and time_s - self._asked_s < self.settings.update_period_s:
            return None
        start, barge = self.barge.samples()
        load = None
        if self.last_load_s is not None and self._fresh(self.last_load_s, time_s):
            # the bins both windows hold: the two IMUs' latest samples arrive in either
            # order (DDS orders no topics), so the load's window may end (or start) a bin
            # or two off the barge's, or not be full yet when the barge's is; both are
            # cut to the bins they share
            load_start, bins = self.load.samples()
            first = int(round((start - load_start) * WINDOW_RATE_HZ))
            skip, low = max(0, -first), max(0, first)
            n = min(len(barge) - skip, len(bins) - low)
            if n >= len(barge) - MAX_LOAD_OFFSET_BINS:
                start += skip / WINDOW_RATE_HZ
                barge, load = barge[skip:skip + n], bins[low:low + n, :2]
        self._asked_s = time_s
        self._key += 1
        self._pending = self._key
        return WindowRequest(self._key, start + len(barge) / WINDOW_RATE_HZ, barge, load,
                             tuple(float(x) for x in self.settings.imu_position_m),
                             float(modes.slew_deg), float(modes.wire_length_m),
                             float(roll_damping_ratio), formulation)

    def apply(self, result: Optional[WindowResult], failure: str = '') -> None:
        """Take a window's result (None with ``failure``: it could not be worked out)."""
        self._pending = None
        if result is None:
            self.failures += 1
            self.last_failure = failure
            return
        self.result = result
        self.drift.update(result.end_s, result.duration_s, result.modes,
                          (result.load_mass_factor, result.load_mass_std))
        s = self.settings
        if (s.roll_damping_source == 'measured' and math.isfinite(result.roll_damping_ratio)
                and math.isfinite(result.roll_damping_std)
                and result.roll_damping_std < s.roll_damping_max_std):
            self.calibrated_ratio = min(max(float(result.roll_damping_ratio), 0.0),
                                        MAX_CALIBRATED_RATIO)

    def calibrated(self, assumed_ratio: float) -> float:
        """Return the roll damping ratio the response should use (the assumed, or measured)."""
        return assumed_ratio if self.calibrated_ratio is None else self.calibrated_ratio

    def alert_clause(self) -> str:
        """
        Return what the alert says of the measured motions: the drift, the calibration.

        "measured barge roll period 10.6 s, model 9.9 s: check the load and the barge's
        loading; roll damping ratio 0.056 measured from the barge" ('' neither). The node
        hands it to :meth:`fc_monitor.monitor.core.Monitor.on_model_check` after each
        window (and it is logged in ``fc_monitor: measured``, key ``alert_clause``, which
        replay applies).
        """
        parts = [drift_clause(self.drift.active())] if self.drift.active() else []
        if self.calibrated_ratio is not None:
            parts.append(f'roll damping ratio {self.calibrated_ratio:.3g} measured from the '
                         f'barge')
        return '; '.join(parts)

    def forget(self) -> None:
        """Forget the drift (the configuration or the model changed under the windows)."""
        self.drift.reset()

    # -- what it says --------------------------------------------------------------

    @property
    def spoken(self) -> bool:
        """Say whether an IMU has taken or refused a sample: its statuses are then said."""
        return self.last_barge_s is not None or any(self.refused.values())

    def _fresh(self, last_s: Optional[float], time_s: float) -> bool:
        return last_s is not None and time_s - last_s <= self.settings.imu_max_age_s

    def status(self, time_s: float, hardware_id: str, prediction=None) -> Status:
        """
        Return ``fc_monitor: measured`` (also what ``~/measured`` publishes).

        ``prediction``: the monitor's latest response prediction (a ResponsePrediction),
        whose standard deviations go beside the measured ones with the skill, measured
        over predicted std.
        """
        s = self.settings
        values = [('barge_imu_taken', str(self.taken['barge_imu'])),
                  ('barge_imu_refused', str(self.refused['barge_imu'])),
                  ('load_imu_taken', str(self.taken['load_imu'])),
                  ('load_imu_refused', str(self.refused['load_imu'])),
                  ('window_s', f'{s.window_s:g}'),
                  ('window_filled_s', f'{self.barge.span_s:.1f}'),
                  ('window_restarts', str(self.barge.restarts)),
                  ('windows_failed', str(self.failures)),
                  ('window_asked_s', '' if self._asked_s is None else f'{self._asked_s:.3f}'),
                  ('window_pending', 'true' if self._pending is not None else 'false')]
        if self.last_refusal:
            values.append(('last_refusal', self.last_refusal[:200]))
        r = self.result
        if r is not None:
            values += [('window_end_s', f'{r.end_s:.3f}')]
            values += [(f'{m.label}: period_s', f'{m.period_s:.4g} +- {m.period_std_s:.2g} '
                        f'(model {m.model_period_s:.4g})') for m in r.modes if m.identified]
            values += [(f'{m.label}: zeta', f'{m.zeta:.3g} +- {m.zeta_std:.2g}')
                       for m in r.modes if m.identified]
            if math.isfinite(r.load_mass_factor):
                values.append(('load_mass_factor',
                               f'{r.load_mass_factor:.3g} +- {r.load_mass_std:.2g}'))
            if math.isfinite(r.roll_zeta_rd):     # the cross-check by random decrement
                values.append(('barge roll: zeta_random_decrement',
                               f'{r.roll_zeta_rd:.3g} +- {r.roll_zeta_rd_std:.2g}'))
            if r.sea is not None:
                values += [('estimated_hs_m', f'{r.sea.hs_m:.3g}'),
                           ('estimated_tp_s', f'{r.sea.tp_s:.3g}'),
                           ('estimated_direction_deg', f'{r.sea.direction_deg:.0f}')]
            for name, std in sorted(r.measured_std.items()):
                values.append((f'{name}: measured_std', f'{std:.4g}'))
                if prediction is not None and name in RESPONSE_NAMES:
                    predicted = float(prediction.response(name).std)
                    values.append((f'{name}: predicted_std', f'{predicted:.4g}'))
                    if predicted > 0.0:
                        values.append((f'{name}: skill', f'{std / predicted:.3g}'))
            if math.isfinite(r.roll_damping_ratio):
                values.append(('identified_roll_damping_ratio',
                               f'{r.roll_damping_ratio:.3g} +- {r.roll_damping_std:.2g}'))
        values.append(('roll_damping_source', s.roll_damping_source))
        if self.calibrated_ratio is not None:
            values.append(('roll_damping_ratio_used', f'{self.calibrated_ratio:.3g}'))
        if r is not None:
            values.append((ALERT_CLAUSE_KEY, self.alert_clause()))
        if self.last_barge_s is None:
            return Status(Level.STALE, STATUS_MEASURED, 'Measured motions: no barge IMU yet.',
                          hardware_id, tuple(values))
        if not self._fresh(self.last_barge_s, time_s):
            return Status(Level.STALE, STATUS_MEASURED,
                          f'Measured motions: the barge IMU stopped '
                          f'{time_s - self.last_barge_s:.1f} s ago (more than '
                          f'{s.imu_max_age_s:g} s); the model is not checked.',
                          hardware_id, tuple(values))
        if r is None:
            return Status(Level.OK, STATUS_MEASURED,
                          f'Measured motions: filling the window '
                          f'({self.barge.span_s / 60.0:.1f} of {s.window_s / 60.0:g} min).',
                          hardware_id, tuple(values))
        ident = [m for m in r.modes if m.identified]
        text = ', '.join(f'{m.label} {m.period_s:.3g} s (model {m.model_period_s:.3g} s)'
                         for m in ident) or 'no mode identified'
        sea = '' if r.sea is None else (f'; sea estimated from barge motion Hs '
                                        f'{r.sea.hs_m:.2g} m, Tp {r.sea.tp_s:.3g} s from '
                                        f'{r.sea.direction_deg:.0f} deg')
        used = ('' if self.calibrated_ratio is None else
                f'; the response uses the measured roll damping ratio '
                f'{self.calibrated_ratio:.3g}')
        return Status(Level.OK, STATUS_MEASURED, f'Measured motions: {text}{sea}{used}.',
                      hardware_id, tuple(values))


def with_drift(model_status: Status, state: Optional[MeasuredState]) -> Status:
    """Return ``fc_monitor: model`` with the drift's WARN and clause, if any (else as is)."""
    if state is None:
        return model_status
    active = state.drift.active()
    if not active:
        return model_status
    clauses = drift_clause(active)
    level = model_status.level if model_status.level >= Level.WARN else Level.WARN
    values = tuple(model_status.values) + (('model_drift', clauses),)
    return replace(model_status, level=level, message=f'{model_status.message} {clauses}.',
                   values=values)
