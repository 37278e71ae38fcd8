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
a metre of wire and one sea. Keys are frozen records, compared whole.
"""

from dataclasses import dataclass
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


@dataclass(frozen=True)
class AdviceCell:
    """What advice is worked out per: a slew sector, a metre of wire, one sea."""

    sector: int          # slew // ADVICE_SECTOR_DEG, rounded
    wire_m: int          # wire length // ADVICE_WIRE_STEP_M, rounded
    sea: int             # the monitor's count of distinct seas

    @classmethod
    def of(cls, slew_deg: float, wire_length_m: float, sea: int) -> 'AdviceCell':
        """Return the cell of a configuration in a sea."""
        return cls(round((slew_deg % 360.0) / ADVICE_SECTOR_DEG),
                   round(wire_length_m / ADVICE_WIRE_STEP_M), sea)


@dataclass(frozen=True)
class LimitAdviceKey:
    """What one advice on limits answers: a cell, the heading predicted, the level."""

    cell: AdviceCell
    heading_deg: float
    level: Level


@dataclass(frozen=True)
class ResonanceAdviceKey:
    """What one resonance advice answers: a cell, the thresholds, the level."""

    cell: AdviceCell
    thresholds: Any
    level: Level


AdviceKey = Union[LimitAdviceKey, ResonanceAdviceKey]
LIMITS, RESONANCE = 'limits', 'resonance'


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
        """Return whether advice for ``key`` is to be worked out now (and note that it is)."""
        if key is None:
            return False
        answered = key == self.key
        if answered and (self.max_age_s is None or (
                self.time_s is not None and 0.0 <= time_s - self.time_s <= self.max_age_s)):
            return False                          # answered, and still fresh
        if key == self.asked and (not answered or self.asked_s > self.time_s):
            return False                          # asked, not answered yet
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
        Return the advice that answers ``key``, else ''.

        The advice of a neighbouring cell (the next 5 deg sector or metre of wire) in the
        same sea, heading or thresholds and level stands while that of ``key`` is worked
        out (the live node's takes 0.1-0.9 s): the crane slewing into the next sector does
        not take the advice off the alert and put it back half a second later.
        """
        if key is None or self.key is None or type(key) is not type(self.key):
            return ''
        if key == self.key:
            return self.sentence
        a, b = key.cell, self.key.cell
        rest_a = {k: v for k, v in vars(key).items() if k != 'cell'}
        rest_b = {k: v for k, v in vars(self.key).items() if k != 'cell'}
        sectors = round(360.0 / ADVICE_SECTOR_DEG)
        turned = abs(a.sector - b.sector) % sectors
        near = (a.sea == b.sea and min(turned, sectors - turned) <= 1
                and abs(a.wire_m - b.wire_m) <= 1)
        return self.sentence if near and rest_a == rest_b else ''
