"""
The advice the monitor has worked out or asked for, and what each is for.

Two kinds of advice complete a WARN or ERROR sentence:

- **advice on limits** (a model with wave excitation: the predicted response): which
  slew, wire length or heading brings the response within its limits. It costs 0.4-0.9 s,
  so the adapter works it out where it likes (the live node in a process of its own,
  replay at once) for a :class:`LimitAdviceKey`, and hands it back;
- **resonance advice** (a model without excitation data): which slew or wire length moves
  the resonant mode out of the sea (0.1-0.6 s), asked again at most every
  :data:`ADVICE_MIN_INTERVAL_S` at one level and after :data:`ADVICE_MAX_AGE_S`.

Both are worked out where the adapter likes (the live node in a process of its own, replay
at once), never on the way of a decision: the monitor asks with an
:class:`AdviceRequest`, :func:`work_out` gives the sentence, and the monitor takes it back
for the key it answers. Both are worked out per :class:`AdviceCell`: a 5 deg slew sector,
a metre of wire and one sea. Keys are frozen records, compared whole (the sea by its
count: one spectrum that differs in one bin is another sea).

Advice keeps up with the sea (issue 20): a wave radar gives a spectrum each second, each
one a little different, and the advice takes 0.2-1.4 s in a niced process, so advice kept
for the exact sea would be obsolete before it came. Advice worked out for one sea
**stands for** another (:func:`stands_for`) whose Hs and Tp are within
:data:`SEA_HS_RTOL` and :data:`SEA_TP_RTOL` of the advised sea's and (advice on limits)
whose predicted utilisation at the current configuration is within
:data:`UTILISATION_RTOL` of the one it was worked out for; the alert then says which sea it
was worked out for (:func:`sea_clause`). Whether advice is asked for depends only on what
was asked and when (log time), never on when an answer came: replay, which answers at
once, asks for exactly what the live node asks for.
"""

from dataclasses import dataclass, field, fields
import math
from typing import Any, Optional, Union

from fc_monitor.assessment import Level

#: Advice is worked out again only when the crane has moved to another 5 deg sector or
#: another metre of wire, the sea or the level changed, or (resonance advice) this long
#: [s] has passed: one advice costs about 0.1-0.9 s.
ADVICE_SECTOR_DEG = 5.0
ADVICE_WIRE_STEP_M = 1.0
ADVICE_MAX_AGE_S = 30.0
#: ... but not more often than this [s] of input time while the level stays the same: a
#: crane slewing fast through sectors would otherwise spend its time on advice
ADVICE_MIN_INTERVAL_S = 2.0
#: Advice worked out for one sea stands for another whose Hs [m] and peak period Tp [s]
#: differ from the advised sea's by at most these shares of it (the utilisations the
#: advice ranks scale about as Hs: a sector it says brings the response within limits is
#: then at most about 5 % over them in the current sea) ...
SEA_HS_RTOL = 0.05
SEA_TP_RTOL = 0.05
#: ... and (advice on limits) whose predicted largest utilisation at the current
#: configuration differs from the one the advice was worked out for by at most this share
#: of it: the advice's premise, how far over its limits the crane is, still holds
UTILISATION_RTOL = 0.05


@dataclass(frozen=True)
class AdviceCell:
    """
    What advice is worked out per: a slew sector, a metre of wire, one sea.

    Compared by sector, wire and the sea's count; the sea's Hs and Tp (not compared) say
    which seas the advice stands for (:func:`stands_for`) and which one it was for.
    """

    sector: int          # slew // ADVICE_SECTOR_DEG, rounded
    wire_m: int          # wire length // ADVICE_WIRE_STEP_M, rounded
    sea: int             # the monitor's count of distinct seas
    hs_m: float = field(default=math.nan, compare=False)     # the sea's Hs, m
    tp_s: float = field(default=math.nan, compare=False)     # and peak period, s

    @classmethod
    def of(cls, slew_deg: float, wire_length_m: float, sea: int, hs_m: float = math.nan,
           tp_s: float = math.nan) -> 'AdviceCell':
        """Return the cell of a configuration in a sea (of Hs ``hs_m``, Tp ``tp_s``)."""
        return cls(round((slew_deg % 360.0) / ADVICE_SECTOR_DEG),
                   round(wire_length_m / ADVICE_WIRE_STEP_M), sea, float(hs_m), float(tp_s))


@dataclass(frozen=True)
class LimitAdviceKey:
    """
    What one advice on limits answers: a cell, the heading predicted, the level.

    ``utilisation``: the predicted largest utilisation it is worked out for (not
    compared: :func:`stands_for` uses it).
    """

    cell: AdviceCell
    heading_deg: float
    level: Level
    utilisation: float = field(default=math.nan, compare=False)


@dataclass(frozen=True)
class ResonanceAdviceKey:
    """What one resonance advice answers: a cell, the thresholds, the level."""

    cell: AdviceCell
    thresholds: Any
    level: Level


AdviceKey = Union[LimitAdviceKey, ResonanceAdviceKey]
LIMITS, RESONANCE = 'limits', 'resonance'


def _within(advised: float, current: float, rtol: float) -> bool:
    """Say whether ``current`` lies within ``rtol`` of ``advised`` (both finite)."""
    return (math.isfinite(advised) and math.isfinite(current)
            and abs(current - advised) <= rtol * abs(advised))


def similar_seas(advised: AdviceCell, current: AdviceCell) -> bool:
    """Say whether advice for ``advised``'s sea stands for ``current``'s (Hs and Tp close)."""
    return advised.sea == current.sea or (
        _within(advised.hs_m, current.hs_m, SEA_HS_RTOL)
        and _within(advised.tp_s, current.tp_s, SEA_TP_RTOL))


def stands_for(advised: AdviceKey, key: AdviceKey, neighbours: bool = False) -> bool:
    """
    Say whether advice worked out for ``advised`` stands for ``key``.

    The same cell (or, with ``neighbours``, the next 5 deg sector or metre of wire), the
    same heading or thresholds and level, and the same sea or a similar one
    (:func:`similar_seas`); in another sea, advice on limits also needs a utilisation
    within :data:`UTILISATION_RTOL` of the advised one.
    """
    if type(advised) is not type(key):
        return False
    rest = [f.name for f in fields(key) if f.compare and f.name != 'cell']
    if any(getattr(advised, name) != getattr(key, name) for name in rest):
        return False
    a, b = advised.cell, key.cell
    sectors = round(360.0 / ADVICE_SECTOR_DEG)
    turned = abs(a.sector - b.sector) % sectors
    step = 1 if neighbours else 0
    if min(turned, sectors - turned) > step or abs(a.wire_m - b.wire_m) > step:
        return False
    if a.sea == b.sea:
        return True
    if not similar_seas(a, b):
        return False
    return not isinstance(key, LimitAdviceKey) or _within(
        advised.utilisation, key.utilisation, UTILISATION_RTOL)


def sea_clause(advised: AdviceCell, current: AdviceCell) -> str:
    """Return the clause that says which sea the advice was for ('' for the current one)."""
    if advised.sea == current.sea:
        return ''
    return f'advice for the sea of Hs {advised.hs_m:.2f} m, Tp {advised.tp_s:.1f} s'


@dataclass(frozen=True)
class AdviceRequest:
    """
    Advice the monitor asks for: what it answers and what :func:`work_out` needs.

    ``args``: for advice on limits (``kind`` :data:`LIMITS`) the prediction, the
    spectrum and the response settings; for resonance advice (:data:`RESONANCE`) slew
    [deg], wire length [m], spectrum, alarm thresholds, formulation and level.
    """

    key: Any
    kind: str
    args: tuple


def work_out(request: AdviceRequest, model: Any) -> str:
    """
    Return the advice sentence of a request (pure; 0.1-0.9 s of numpy).

    Raises
    ------
    fc_monitor.errors.FcMonitorError
        The advice could not be worked out (the caller notes it; the alert goes on).

    """
    if request.kind == LIMITS:
        from fc_monitor.response.limit_advice import advise_limits
        prediction, spectrum, settings = request.args
        return advise_limits(model, prediction, spectrum, settings).sentence
    from fc_monitor.assessment.resonance_advice import advise_sentence
    slew_deg, wire_length_m, spectrum, thresholds, formulation, level = request.args
    return advise_sentence(model, slew_deg, wire_length_m, spectrum, thresholds, formulation,
                           alarm_level=level) or ''


class AdviceCache:
    """
    The advice asked for and the latest received, of one kind.

    Parameters
    ----------
    max_age_s, min_interval_s : float, optional
        Ask again for a key answered more than ``max_age_s`` ago, but not within
        ``min_interval_s`` of the last ask at the same level (resonance advice); None:
        once per key.

    """

    def __init__(self, max_age_s: Optional[float] = None,
                 min_interval_s: Optional[float] = None) -> None:
        self.max_age_s = max_age_s
        self.min_interval_s = min_interval_s
        self.asked: Optional[AdviceKey] = None
        self.asked_s: Optional[float] = None
        self.key: Optional[AdviceKey] = None     # what :attr:`sentence` answers
        self.sentence = ''
        self.time_s: Optional[float] = None      # when it was taken

    def ask(self, key: Optional[AdviceKey], time_s: float = 0.0) -> bool:
        """
        Return whether advice for ``key`` is to be worked out now (and note that it is).

        Not when the last advice asked stands for ``key`` (:func:`stands_for`: the same
        cell in the same or a similar sea), answered or not, and (``max_age_s``) was asked
        at most that long ago. What was answered, and when, does not matter: the live node
        and replay (which answers at once) ask for the same advice at the same log times.
        """
        if key is None:
            return False
        if self.asked is not None and stands_for(self.asked, key) and (
                self.max_age_s is None or (
                    self.asked_s is not None and 0.0 <= time_s - self.asked_s
                    <= self.max_age_s)):
            return False                          # asked, answered or on its way
        if (self.min_interval_s is not None and self.asked is not None
                and self.asked.level == key.level and self.asked_s is not None
                and 0.0 <= time_s - self.asked_s < self.min_interval_s):
            return False                          # asked just now at this level
        self.asked, self.asked_s = key, time_s
        return True

    def take(self, key: AdviceKey, sentence: str, time_s: float = 0.0) -> None:
        """Keep the advice worked out for ``key``."""
        self.key, self.sentence, self.time_s = key, sentence, time_s

    def forget(self) -> None:
        """Work the advice out again at the next chance (the settings changed)."""
        self.asked = self.key = None
        self.sentence = ''

    def rewind(self, time_s: float) -> None:
        """Bring the times back to ``time_s``: the clock stepped back."""
        for name in ('asked_s', 'time_s'):
            value = getattr(self, name)
            if value is not None and value > time_s:
                setattr(self, name, time_s)

    def sentence_for(self, key: Optional[AdviceKey]) -> str:
        """
        Return the advice that stands for ``key``, else ''.

        The advice of the same cell, or of a neighbouring one (the next 5 deg sector or
        metre of wire), in the same heading or thresholds and level, and in the same sea or
        a similar one (:func:`stands_for`), while that of ``key`` is worked out (the live
        node's takes 0.2-1.4 s): the crane slewing into the next sector, or the radar's next
        spectrum, does not take the advice off the alert. Advice for another sea than the
        current one says which (:func:`sea_clause`).
        """
        if key is None or self.key is None or not stands_for(self.key, key, neighbours=True):
            return ''
        clause = sea_clause(self.key.cell, key.cell)
        return f'{self.sentence}; {clause}' if clause and self.sentence else self.sentence

    def stands_for(self, key: Optional[AdviceKey]) -> bool:
        """Say whether the advice received stands for ``key`` (:meth:`sentence_for`)."""
        return key is not None and self.key is not None and stands_for(self.key, key, True)
