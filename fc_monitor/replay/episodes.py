"""
Alert episodes: what a lift engineer sorts to find the near misses of a fleet's bags.

An episode is one stretch of time the operator's alert stood at WARN or ERROR: it
starts with the first such decision and ends with the first decision back at OK, or
is still open at the end of the bag.  A STALE alert (an input missing: it says nothing
about the response) interrupts it.  When the alert comes back as the same alarm held
by its off-delay (a ``clearing`` decision: the condition is gone, the level is not),
the episode goes on to the decision back at OK, the STALE gap inside it: a held alarm
is not a new near miss, and its figures (the sea and crane after the gap, below the
limits) are not an episode's peak.  When it comes back at OK, or alerting afresh (not
clearing), the episode ended where the STALE began; a fresh alert starts a new one.
Its peak is the decision of the highest level, and among those the one with the
highest predicted utilisation (where the monitor predicts the response) or else the
highest effective amplification of the critical mode; the sea, the crane and the mode
are read at the peak.

Everything here is pure: decisions in (as their ``diagnostic_msgs/KeyValue`` pairs,
the form the live node, the replay and the decision log share), episodes out.
"""

import csv
from dataclasses import dataclass
import datetime
import io
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from fc_monitor.assessment import Level
from fc_monitor.assessment.decision import key_value_number

#: the columns of the fleet summary (CSV and ``--json``), in order
COLUMNS = ('bag', 'start_utc', 'end_utc', 'duration_s', 'peak_utc', 'peak_level', 'mode',
           'hs_m', 'tp_s', 'heading_deg', 'slew_deg', 'wire_length_m', 'utilisation')
#: key-value names of the wave heading and the predicted utilisation, first found is used
#: (the frequency-domain response puts them in the decision when the model has the data)
HEADING_KEYS = ('heading_deg', 'wave_heading_deg', 'wave_direction_deg')
UTILISATION_KEYS = ('utilisation', 'max_utilisation', 'predicted_utilisation')
_ALERTING = (Level.WARN, Level.ERROR)
_NS = 1_000_000_000


def _first(values: Mapping[str, str], keys: Sequence[str]) -> Optional[float]:
    for key in keys:
        if key in values:
            return key_value_number(values[key])
    return None


@dataclass(frozen=True)
class DecisionPoint:
    """
    One decision, as much of it as an episode keeps.

    Attributes
    ----------
    time_ns : int
        Log time of the decision, ns since the epoch.
    level : Level
    mode : str
        Label of the mode behind a WARN or ERROR ('' for none).
    hs_m, tp_s : float or None
        Significant wave height [m] and peak period [s] of the sea assessed.
    heading_deg : float or None
        Wave heading, waves coming from, from the bow counter-clockwise [deg]; None
        when the decision has none.
    slew_deg, wire_length_m : float or None
        The crane's configuration [deg], [m].
    utilisation : float or None
        Predicted response over its limit (the governing one); None without a
        predicted response.
    strength : float
        What orders decisions of one level: the utilisation, else the critical
        mode's effective amplification (0 when neither).
    clearing : bool
        A WARN or ERROR only held by the off-delay (key ``clearing``).

    """

    time_ns: int
    level: Level
    mode: str
    hs_m: Optional[float]
    tp_s: Optional[float]
    heading_deg: Optional[float]
    slew_deg: Optional[float]
    wire_length_m: Optional[float]
    utilisation: Optional[float]
    strength: float
    clearing: bool = False

    @classmethod
    def from_key_values(cls, time_ns: int, pairs: Iterable[Tuple[str, str]],
                        level: Optional[Level] = None) -> 'DecisionPoint':
        """
        Return the point of a decision's key-value pairs (``Decision.key_values``).

        Parameters
        ----------
        time_ns
            Log time, ns since the epoch.
        pairs
            ``(key, value)`` strings: ``level``, ``slew_deg``, ``wire_length_m``,
            ``hs_m``, ``tp_s``, ``critical_mode``, ``critical_mode_label``,
            ``mode_<i>_effective_amplification``, ``clearing`` and, where present, a
            heading and a utilisation (:data:`HEADING_KEYS`, :data:`UTILISATION_KEYS`).
        level
            The level, when not in the pairs (or to override them).

        """
        values = dict(pairs)
        if level is None:
            name = values.get('level', 'OK')
            level = Level[name] if name in Level.__members__ else Level.OK
        utilisation = _first(values, UTILISATION_KEYS)
        critical = values.get('critical_mode', 'none')
        amplification = key_value_number(values.get(f'mode_{critical}_effective_amplification'))
        strength = utilisation if utilisation is not None else (amplification or 0.0)
        return cls(time_ns=int(time_ns), level=Level(level),
                   mode=values.get('critical_mode_label', ''),
                   hs_m=key_value_number(values.get('hs_m')),
                   tp_s=key_value_number(values.get('tp_s')),
                   heading_deg=_first(values, HEADING_KEYS),
                   slew_deg=key_value_number(values.get('slew_deg')),
                   wire_length_m=key_value_number(values.get('wire_length_m')),
                   utilisation=utilisation, strength=strength,
                   clearing=values.get('clearing') == 'true')


@dataclass(frozen=True)
class Episode:
    """
    One alert episode of one bag.

    Attributes
    ----------
    bag : str
        The recording (its path as given).
    start_ns, end_ns : int, int or None
        First decision at WARN or ERROR; first one after it back at OK, or the STALE
        that interrupted it for good (None: still alerting when the bag ends), ns
        since the epoch.
    last_ns : int
        Last log time of the episode (``end_ns``, or the bag's last message).
    peak : DecisionPoint
        The decision the sea, crane and mode are read at.

    """

    bag: str
    start_ns: int
    end_ns: Optional[int]
    last_ns: int
    peak: DecisionPoint

    @property
    def duration_s(self) -> float:
        """Return how long the alert stood [s] (to the bag's end for an open episode)."""
        return (self.last_ns - self.start_ns) * 1e-9

    def as_row(self) -> Dict[str, Any]:
        """Return the episode as the fleet summary's row (:data:`COLUMNS`, plain data)."""
        p = self.peak
        return {'bag': self.bag, 'start_utc': utc(self.start_ns),
                'end_utc': '' if self.end_ns is None else utc(self.end_ns),
                'duration_s': round(self.duration_s, 3), 'peak_utc': utc(p.time_ns),
                'peak_level': p.level.name, 'mode': p.mode, 'hs_m': _round(p.hs_m, 3),
                'tp_s': _round(p.tp_s, 2), 'heading_deg': _round(p.heading_deg, 1),
                'slew_deg': _round(p.slew_deg, 2), 'wire_length_m': _round(p.wire_length_m, 3),
                'utilisation': _round(p.utilisation, 3)}


def _round(value: Optional[float], digits: int) -> Optional[float]:
    return None if value is None else round(value, digits)


def utc(time_ns: int) -> str:
    """Return a log time as ISO 8601 UTC to the millisecond (``2026-12-15T08:01:58.123Z``)."""
    seconds, ns = divmod(int(time_ns), _NS)
    moment = datetime.datetime.fromtimestamp(seconds, datetime.timezone.utc)
    return moment.strftime('%Y-%m-%dT%H:%M:%S') + f'.{ns // 1_000_000:03d}Z'


def _stronger(a: DecisionPoint, b: DecisionPoint) -> bool:
    """Return True when ``a`` is a higher peak than ``b`` (level, then strength)."""
    return (int(a.level), a.strength) > (int(b.level), b.strength)


class EpisodeTracker:
    """
    Episodes of one bag, decision by decision (a fold: no time of its own, no I/O).

    Parameters
    ----------
    bag
        The recording's name in the rows.

    """

    def __init__(self, bag: str) -> None:
        self.bag = bag
        self._done: List[Episode] = []
        self._start: Optional[int] = None
        self._peak: Optional[DecisionPoint] = None
        self._stale_ns: Optional[int] = None     # a STALE interrupted the episode here

    @property
    def in_episode(self) -> bool:
        """Return True while an episode is under way (its points must all be added)."""
        return self._start is not None

    def add(self, point: DecisionPoint) -> None:
        """Take the next decision (in log-time order)."""
        if self._stale_ns is not None:           # the episode under way was interrupted
            if point.level == Level.STALE:
                return
            if point.level in _ALERTING and point.clearing:
                self._stale_ns = None            # the same alarm, held: it goes on
            else:                                # back at OK, or a fresh alert
                self._close(self._stale_ns, self._stale_ns)
        if point.level in _ALERTING:
            if self._start is None:
                self._start, self._peak = point.time_ns, point
            elif _stronger(point, self._peak):
                self._peak = point
        elif self._start is not None:
            if point.level == Level.STALE:
                self._stale_ns = point.time_ns
            else:
                self._close(point.time_ns, point.time_ns)

    def _close(self, end_ns: Optional[int], last_ns: int) -> None:
        self._done.append(Episode(self.bag, self._start, end_ns, last_ns, self._peak))
        self._start, self._peak, self._stale_ns = None, None, None

    def finish(self, last_ns: Optional[int]) -> Tuple[Episode, ...]:
        """Return every episode; one still open ends (``end_ns`` None) at ``last_ns``."""
        if self._stale_ns is not None:           # interrupted, and the bag ended so
            self._close(self._stale_ns, self._stale_ns)
        if self._start is not None:
            self._close(None, max(self._start, last_ns if last_ns is not None else 0))
        return tuple(self._done)


def episodes(points: Iterable[DecisionPoint], bag: str,
             last_ns: Optional[int] = None) -> Tuple[Episode, ...]:
    """
    Return the alert episodes of one bag's decisions.

    Parameters
    ----------
    points
        The bag's decisions, in log-time order.
    bag
        The bag's name in the rows.
    last_ns
        The bag's last log time, ns (where an episode still open ends); default:
        the last point's.

    """
    tracker = EpisodeTracker(bag)
    last = None
    for point in points:
        tracker.add(point)
        last = point.time_ns
    return tracker.finish(last_ns if last_ns is not None else last)


def summary_rows(replays: Iterable[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """Return the fleet summary: every episode row of the replays, in their order."""
    return [dict(row) for r in replays for row in r.get('episodes', ())]


def summary_csv(rows: Iterable[Mapping[str, Any]]) -> str:
    """Return the rows as CSV text with a header line (:data:`COLUMNS`; None is empty)."""
    text = io.StringIO()
    writer = csv.writer(text, lineterminator='\n')
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow(['' if row.get(c) is None else row.get(c) for c in COLUMNS])
    return text.getvalue()
