"""
When the model no longer describes the barge: an identified period off the model's.

A mode drifts in a window when it is identified, its period differs from the model's
(with A(omega_n)) by more than ``tolerance`` (default 5 %), the difference is at least
:data:`SIGNIFICANCE` of its standard deviations, and that standard deviation is below
half the tolerance (a mode identified too loosely to tell a 5 % change is not judged:
the barge's heave, damped 25 % of critical, mostly is not). The WARN
comes when a mode drifts in two windows that do not overlap (the latest one and the
one counted before it, a window length or more earlier): the windows slide each
minute, and two that share most of their samples are not two observations. It clears
at the first non-overlapping window in which the mode does not drift.

The load's mass that the counter-swing periods say (a window's ``load_mass_factor``) is
judged the same way against its own tolerance (default 10 % of the configured mass):
a wrong load moves no period by 5 % on this crane, but its mass shows.

Pure: the windows' times are the input's; no clock.
"""

from dataclasses import dataclass, field
import math
from typing import Dict, Optional, Sequence, Tuple

from fc_monitor.measured.identify import IdentifiedMode

#: the default tolerance on an identified period, a fraction of the model's
DEFAULT_TOLERANCE = 0.05
#: a drift is this many standard deviations of the identified period or more
SIGNIFICANCE = 2.0
#: windows in a row (not overlapping) in which a mode drifts before the WARN
WINDOWS = 2
#: the tolerance on the load mass the counter-swing periods say, a fraction of the
#: configured mass: a 20 % heavier load moves no period by 5 % on this crane (the
#: barge's roll 0.7-1 %, the counter-swing 3-4 %), but the mass the counter-swing
#: says is within 2 % of the truth (its std 0.5-2 %: docs/measured.md)
DEFAULT_MASS_TOLERANCE = 0.10
#: the drift's label of the load mass
LOAD_MASS = 'load mass'


@dataclass(frozen=True)
class Drift:
    """A mode whose identified period has left the model's."""

    label: str
    period_s: float
    model_period_s: float
    windows: int                      # non-overlapping windows in a row it drifted in

    def clause(self) -> str:
        """Return the alert's clause: 'measured barge roll period 10.6 s, model 9.9 s: ...'."""
        return drift_clause([self])

    def periods(self) -> str:
        """Return 'barge roll period 10.6 s, model 9.9 s' (or the load mass's words)."""
        if self.label == LOAD_MASS:
            return (f'load mass {self.period_s:.2g} x configured (from the wire-load '
                    f'counter-swing periods)')
        return f'{self.label} period {self.period_s:.3g} s, model {self.model_period_s:.3g} s'


#: what a drift asks the operator to do, said once however many modes drift
DRIFT_ADVICE = "check the load and the barge's loading"


def drift_clause(drifts: Sequence['Drift']) -> str:
    """
    Return the alert's clause of the modes that drift, the advice said once ('' none).

    'measured barge roll period 10.6 s, model 9.9 s; barge pitch period 7.1 s, model
    6.5 s: check the load and the barge's loading'.
    """
    if not drifts:
        return ''
    return 'measured ' + '; '.join(d.periods() for d in drifts) + f': {DRIFT_ADVICE}'


def drifts(mode: IdentifiedMode, tolerance: float = DEFAULT_TOLERANCE) -> bool:
    """Return whether one window's identification of a mode is off the model's."""
    if not (mode.identified and math.isfinite(mode.period_s)
            and math.isfinite(mode.period_std_s) and mode.model_period_s > 0.0):
        return False
    off = abs(mode.period_s - mode.model_period_s)
    return (off > tolerance * mode.model_period_s
            and off >= SIGNIFICANCE * mode.period_std_s
            and mode.period_std_s < 0.5 * tolerance * mode.model_period_s)


@dataclass
class DriftTracker:
    """
    The drift of each mode over the windows (the monitor's state; pure).

    :meth:`update` with each window's end, length and modes; windows that overlap the
    last one counted are ignored (they share its samples).
    """

    tolerance: float = DEFAULT_TOLERANCE
    windows: int = WINDOWS
    mass_tolerance: float = DEFAULT_MASS_TOLERANCE
    _counted_end_s: Optional[float] = None
    _runs: Dict[str, int] = field(default_factory=dict)
    _last: Dict[str, IdentifiedMode] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tolerance) and 0.0 < self.tolerance < 1.0):
            raise ValueError(f'drift tolerance {self.tolerance!r} is outside 0 to 1 '
                             f"(a fraction of the model's period)")
        if not (math.isfinite(self.mass_tolerance) and 0.0 < self.mass_tolerance < 1.0):
            raise ValueError(f'load mass tolerance {self.mass_tolerance!r} is outside 0 to 1')

    def update(self, end_s: float, duration_s: float, modes: Sequence[IdentifiedMode],
               load_mass: Optional[Tuple[float, float]] = None) -> bool:
        """
        Count a window ending at ``end_s`` (input time); return whether it was counted.

        ``load_mass``: (factor, std) of the load's mass over the configured one that the
        window's counter-swing says (:func:`fc_monitor.measured.compare.load_mass_factor`),
        judged as a period is, against :attr:`mass_tolerance`; None: not identified.
        """
        start = end_s - duration_s
        if self._counted_end_s is not None:
            if end_s < self._counted_end_s:          # the input's clock stepped back
                self.reset()
            elif start < self._counted_end_s - 1e-6:
                return False
        self._counted_end_s = end_s
        judged = [(mode, self.tolerance) for mode in modes]
        if load_mass is not None and all(math.isfinite(x) for x in load_mass):
            judged.append((IdentifiedMode(LOAD_MASS, 1.0, True, float(load_mass[0]),
                                          float(load_mass[1])), self.mass_tolerance))
        else:
            judged.append((IdentifiedMode(LOAD_MASS, 1.0, False), self.mass_tolerance))
        for mode, tolerance in judged:
            if drifts(mode, tolerance):
                self._runs[mode.label] = self._runs.get(mode.label, 0) + 1
            else:
                self._runs[mode.label] = 0
            self._last[mode.label] = mode
        return True

    def reset(self) -> None:
        """Forget every window (the configuration or the model changed)."""
        self._counted_end_s = None
        self._runs.clear()
        self._last.clear()

    def active(self) -> Tuple[Drift, ...]:
        """Return the modes that drifted in the last ``windows`` counted windows."""
        out = []
        for label, run in self._runs.items():
            if run >= self.windows:
                m = self._last[label]
                out.append(Drift(label, m.period_s, m.model_period_s, run))
        return tuple(out)
