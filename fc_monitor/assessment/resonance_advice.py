"""
Advice: where the crane would be out of resonance in the current sea.

For the sea of the moment, :func:`advise` finds the alarm level at every slew
sector at the current wire length and at a range of wire lengths at the
current slew, from one batched eigen-solve of all those configurations
(:func:`fc_monitor.model.solve_batch`) and one batched evaluation of the
metrics (:func:`~fc_monitor.assessment.metrics.mode_metric_arrays` on the
(N, k) frequencies), and writes the sentence an operator can act on:
"slew 95-160 deg or wire <= 9 m clears it".

The level of a configuration here is the one the alarm settles at if the crane
stays there: every mode graded against the WARN and ERROR thresholds *minus
their deadbands* (``mode_levels(..., holding=True)``), the limits an alarm that
is already up has to get under before it falls.  A configuration advised as
clearing the alarm therefore really lets it fall after the off-delay; one whose
metrics sit just under the rising thresholds would keep it up.

Configurations the model refuses (statically unstable, the wire slack because
the load floats, the hook under water) are left out: they are :data:`REFUSED`
in the level arrays and listed with the model's reason in
:attr:`Advice.refusals`, and the sentence says so where an advised range of
wire lengths ends at one of them ("statically unstable above 39 m").
"""

from dataclasses import dataclass
import math
from typing import NamedTuple, Optional, Sequence

from fc_monitor.assessment.alarm import AlarmThresholds, Level, mode_levels
from fc_monitor.assessment.metrics import MetricSettings, mode_metric_arrays
from fc_monitor.assessment.spectrum import summarize, WaveSpectrum
from fc_monitor.errors import AssessmentError, ConfigurationError, FcMonitorError, SolverError
from fc_monitor.model import CraneModel, geometry, ModeBatch, solve_batch
import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Level array value of a configuration the model refuses.
REFUSED = -1

#: Slew sectors: every 5 deg over the full circle.
DEFAULT_SECTOR_STEP_DEG = 5.0
#: Wire lengths: every 1 m from 1 m (the hook block close under the boom tip)
#: up to the model's geometric maximum, the hook at the still water line.
MIN_WIRE_LENGTH_M = 1.0
WIRE_LENGTH_STEP_M = 1.0
#: At most this many ranges of slew and of wire length in the sentence (nearest
#: first); the record holds every level.
MAX_RANGES = 3

# Short reasons for the sentence, by a phrase of the model's error message; the
# model's whole message is kept in Refusal.detail.
_REASONS = (
    ('statically unstable', 'statically unstable'),
    ('slack', 'wire slack'),
    ('under still water', 'hook under water'),
    ('complex natural frequency', 'no free vibration'),
)

IntArray = NDArray[np.int_]
FloatArray = NDArray[np.float64]


class Refusal(NamedTuple):
    """A configuration of the advice grid that the model refuses."""

    slew_deg: float        # slew angle, deg
    wire_length_m: float   # wire length, m
    reason: str            # short, for the sentence: 'statically unstable'
    detail: str            # the model's own message


@dataclass(frozen=True, eq=False)
class Advice:
    """
    Levels around the current configuration and what to tell the operator.

    Attributes
    ----------
    slew_deg, wire_length_m : float
        The current configuration [deg, m].
    current_level : Level
        The level the alarm settles at in the current configuration (OK, WARN
        or ERROR; thresholds minus deadbands).
    alarm_level : Level
        The level the sentence is about: the alarm's level as shown, when
        given to :func:`advise`, else ``current_level``.
    sector_slew_deg : numpy.ndarray, shape (s,)
        Slew angles of the sectors [deg], 0 to 360 (excluded) in equal steps.
    sector_levels : numpy.ndarray of int, shape (s,)
        Level at each sector at the current wire length, or :data:`REFUSED`.
    wire_lengths_m : numpy.ndarray, shape (w,)
        Wire lengths [m], ascending.
    wire_levels : numpy.ndarray of int, shape (w,)
        Level at each wire length at the current slew, or :data:`REFUSED`.
    refusals : tuple of Refusal
        Every refused configuration of the two grids, sectors first.
    sentence : str
        What would move the crane out of resonance, without a final full stop
        ("slew 95-160 deg or wire <= 9 m clears it"); for ``with_advice``.

    """

    slew_deg: float
    wire_length_m: float
    current_level: Level
    alarm_level: Level
    sector_slew_deg: FloatArray
    sector_levels: IntArray
    wire_lengths_m: FloatArray
    wire_levels: IntArray
    refusals: tuple[Refusal, ...]
    sentence: str


def default_wire_lengths(model: CraneModel) -> FloatArray:
    """
    Return the wire lengths the advice tries by default.

    Parameters
    ----------
    model : CraneModel
        The crane; its boom tip height above still water bounds the wire.

    Returns
    -------
    numpy.ndarray, shape (w,)
        Every 1 m from 1 m up to the length that puts the hook at the still
        water line (boom tip height above CG plus CG height above water), the
        longest the model's geometry admits.  Lengths the model refuses below
        that (statically unstable, wire slack) are found by solving.

    """
    longest_m = model.cg_height_above_water_m + model.tip_height_m
    count = int(math.floor((longest_m - MIN_WIRE_LENGTH_M) / WIRE_LENGTH_STEP_M + 1e-9)) + 1
    return MIN_WIRE_LENGTH_M + WIRE_LENGTH_STEP_M * np.arange(max(count, 0), dtype=np.float64)


def advise(model: CraneModel, spectrum: WaveSpectrum, slew_deg: float,
           wire_length_m: Optional[float] = None,
           thresholds: AlarmThresholds = AlarmThresholds(), *,
           settings: MetricSettings = MetricSettings(), formulation: Optional[str] = None,
           sector_step_deg: float = DEFAULT_SECTOR_STEP_DEG,
           wire_lengths_m: Optional[ArrayLike] = None,
           alarm_level: Optional[int] = None) -> Advice:
    """
    Grade every slew sector and wire length in the current sea and advise.

    All configurations (the s sectors at the current wire length, the current
    configuration, the w wire lengths at the current slew) are solved in one
    batch and their (N, k) frequencies graded in one call of the metrics.
    Where the model refuses a configuration the batch is split in halves until
    the refused ones are isolated, so a refusal costs a few small extra solves,
    not a solve per configuration.

    Parameters
    ----------
    model : CraneModel
        The crane and its load.
    spectrum : WaveSpectrum
        The current sea.
    slew_deg : float
        Current slew angle [deg] (0 = boom over the bow, 90 = over port).
    wire_length_m : float, optional
        Current wire length [m]; the model's default if omitted.
    thresholds : AlarmThresholds, optional
        The alarm's thresholds; configurations are graded with the thresholds
        minus deadbands (the level the alarm settles at).
    settings : MetricSettings, optional
        Band width and barge breadth of the metrics.
    formulation : {'paper', 'symmetric', 'consistent'}, optional
        Stiffness formulation; default: the model file's.
    sector_step_deg : float, optional
        Width of a slew sector [deg]; it must divide 360.  Default 5.
    wire_lengths_m : array_like, shape (w,), optional
        Wire lengths to try [m], strictly increasing and > 0;
        :func:`default_wire_lengths` if omitted; empty for no wire advice.
    alarm_level : int, optional
        The level the alarm shows now (the decision's OK, WARN or ERROR): the
        sentence names what would bring it lower.  Default: the level the
        alarm settles at in the current configuration.

    Returns
    -------
    Advice

    Raises
    ------
    fc_monitor.errors.AssessmentError
        For a bad sector step or wire lengths.
    fc_monitor.errors.ConfigurationError, fc_monitor.errors.SolverError
        If the model refuses the current configuration itself.

    """
    if wire_length_m is None:
        wire_length_m = model.default_wire_length_m
    for name, value in (('slew_deg', slew_deg), ('wire_length_m', wire_length_m)):
        if not math.isfinite(value):
            raise AssessmentError(f'advice: {name} must be finite, got {value!r}')
    sectors = _sector_grid(sector_step_deg)
    wires = _wire_grid(model if wire_lengths_m is None else None, wire_lengths_m)
    s, w = sectors.size, wires.size
    slews = np.concatenate((sectors, [slew_deg], np.full(w, float(slew_deg))))
    lengths = np.concatenate((np.full(s, float(wire_length_m)), [wire_length_m], wires))

    levels, errors = _levels(model, slews, lengths, spectrum, thresholds, settings, formulation)
    if s in errors:
        raise errors[s]
    sector_levels, current, wire_levels = levels[:s], Level(int(levels[s])), levels[s + 1:]
    if alarm_level is None:
        alarm_level = current
    elif alarm_level not in (Level.OK, Level.WARN, Level.ERROR):
        raise AssessmentError(f'advice: alarm_level must be OK, WARN or ERROR, got '
                              f'{alarm_level!r}')
    refusals = tuple(
        Refusal(float(slews[i]), float(lengths[i]), _reason(errors[i]), str(errors[i]))
        for i in sorted(errors))
    reasons = {i - s - 1: _reason(errors[i]) for i in errors if i > s}
    for array in (sectors, sector_levels, wires, wire_levels):
        array.setflags(write=False)
    return Advice(
        slew_deg=float(slew_deg), wire_length_m=float(wire_length_m), current_level=current,
        alarm_level=Level(alarm_level), sector_slew_deg=sectors, sector_levels=sector_levels,
        wire_lengths_m=wires,
        wire_levels=wire_levels, refusals=refusals,
        sentence=advice_sentence(alarm_level, sectors, sector_levels, float(slew_deg), wires,
                                 wire_levels, float(wire_length_m), reasons))


def advise_sentence(model: CraneModel, slew_deg: float, wire_length_m: float,
                    spectrum: WaveSpectrum, thresholds: AlarmThresholds,
                    formulation: Optional[str] = None, *,
                    alarm_level: Optional[int] = None) -> str:
    """
    Return only the sentence of :func:`advise`, in the argument order of the monitor.

    Parameters
    ----------
    model : CraneModel
        The crane and its load.
    slew_deg, wire_length_m : float
        The current configuration [deg, m].
    spectrum : WaveSpectrum
        The current sea.
    thresholds : AlarmThresholds
        The alarm's thresholds.
    formulation : {'paper', 'symmetric', 'consistent'}, optional
        Stiffness formulation; default: the model file's.
    alarm_level : int, optional
        The level the alarm shows now; see :func:`advise`.

    Returns
    -------
    str
        :attr:`Advice.sentence`.

    """
    return advise(model, spectrum, slew_deg, wire_length_m, thresholds,
                  formulation=formulation, alarm_level=alarm_level).sentence


def advice_sentence(alarm_level: int, sector_slew_deg: FloatArray, sector_levels: IntArray,
                    slew_deg: float, wire_lengths_m: FloatArray, wire_levels: IntArray,
                    wire_length_m: float, wire_refusals: Optional[dict] = None) -> str:
    """
    Write what would move the crane out of resonance, for the operator.

    Parameters
    ----------
    alarm_level : int
        The level to bring lower (OK: nothing to do).
    sector_slew_deg, sector_levels : numpy.ndarray, shape (s,)
        Sector angles [deg] (equal steps over 360 deg) and their levels.
    slew_deg : float
        Current slew [deg]: the nearest sectors come first.
    wire_lengths_m, wire_levels : numpy.ndarray, shape (w,)
        Wire lengths [m] (ascending) and their levels.
    wire_length_m : float
        Current wire length [m]: the nearest lengths come first.
    wire_refusals : dict of int to str, optional
        Short reason for each refused index of ``wire_lengths_m``.

    Returns
    -------
    str
        Without a final full stop, e.g. "slew 95-160 deg or wire <= 9 m clears
        it", "no slew sector clears it; wire 25-39 m does", "no slew sector or
        wire length clears it; wire 20-39 m lowers it to WARN (statically
        unstable above 39 m)".

    """
    if alarm_level == Level.OK:
        return 'nothing to change: the crane is clear of resonance here'
    valid = np.concatenate((sector_levels[sector_levels != REFUSED],
                            wire_levels[wire_levels != REFUSED]))
    best = int(valid.min()) if valid.size else REFUSED
    if best == REFUSED or best >= alarm_level:
        return 'no slew sector or wire length clears it'
    verb = 'clears it' if best == Level.OK else f'lowers it to {Level(best).name}'
    slew_text = _slew_text(sector_slew_deg, sector_levels == best, slew_deg)
    wire_runs = _nearest_runs(wire_levels == best, wire_lengths_m, wire_length_m)
    wire_text = _wire_text(wire_lengths_m, wire_runs)
    note = _refusal_note(wire_lengths_m, wire_levels, wire_runs, wire_refusals or {})
    if best == Level.OK and not slew_text:
        return f'no slew sector clears it; {wire_text} does{note}'
    prefix = '' if best == Level.OK else 'no slew sector or wire length clears it; '
    where = ' or '.join(text for text in (slew_text, wire_text) if text)
    return f'{prefix}{where} {verb}{note}'


def sector_ranges(sector_slew_deg: ArrayLike, selected: ArrayLike,
                  slew_deg: float) -> tuple[tuple[float, float], ...]:
    """
    Merge selected slew sectors into ranges, through 0/360, nearest first.

    Parameters
    ----------
    sector_slew_deg : array_like, shape (s,)
        Sector angles [deg], equal steps from 0 over the full circle.
    selected : array_like of bool, shape (s,)
        Which sectors to merge.
    slew_deg : float
        Current slew [deg]; ranges are ordered by their distance from it.

    Returns
    -------
    tuple of (float, float)
        (first, last) angle of each run of adjacent selected sectors, going
        counter-clockwise; a run through 0 has first > last (e.g. (300, 65)).
        Every sector selected gives one range (first sector, last sector).

    """
    angles = np.asarray(sector_slew_deg, dtype=np.float64)
    runs = _circular_runs(np.asarray(selected, dtype=bool))
    runs.sort(key=lambda run: _angular_distance(angles[run[0]], angles[run[1]], slew_deg))
    return tuple((float(angles[i]), float(angles[j])) for i, j in runs)


def _sector_grid(step_deg: float) -> FloatArray:
    if not (math.isfinite(step_deg) and 0.0 < step_deg <= 360.0):
        raise AssessmentError(
            f'advice: sector step must be in (0, 360] deg, got {step_deg!r} deg')
    count = round(360.0 / step_deg)
    if abs(count * step_deg - 360.0) > 1e-9 * 360.0:
        raise AssessmentError(
            f'advice: sector step {step_deg!r} deg does not divide 360 deg')
    return step_deg * np.arange(count, dtype=np.float64)


def _wire_grid(model: Optional[CraneModel], wire_lengths_m: Optional[ArrayLike]) -> FloatArray:
    if model is not None:
        return default_wire_lengths(model)
    wires = np.array(wire_lengths_m, dtype=np.float64, ndmin=1)
    if wires.ndim != 1:
        raise AssessmentError(
            f'advice: wire lengths must be one-dimensional, got shape {wires.shape}')
    bad = np.flatnonzero(~(np.isfinite(wires) & (wires > 0.0)))
    if bad.size:
        raise AssessmentError(
            f'advice: wire lengths must be finite and > 0, got {wires[bad[0]]!r} m at '
            f'index {bad[0]}')
    bad = np.flatnonzero(np.diff(wires) <= 0.0)
    if bad.size:
        raise AssessmentError(
            f'advice: wire lengths must be strictly increasing, got {wires[bad[0]]!r} m then '
            f'{wires[bad[0] + 1]!r} m at index {bad[0] + 1}')
    return wires


def _levels(model: CraneModel, slews: FloatArray, lengths: FloatArray,
            spectrum: WaveSpectrum, thresholds: AlarmThresholds, settings: MetricSettings,
            formulation: Optional[str]) -> tuple[IntArray, dict[int, FcMonitorError]]:
    """Return the settled level of every configuration and the refused ones' errors."""
    solved: list[tuple[int, int, ModeBatch]] = []
    errors: dict[int, FcMonitorError] = {}
    pending = [(0, slews.size)] if slews.size else []
    while pending:
        low, high = pending.pop()
        try:
            batch = solve_batch(model, geometry(model, slews[low:high], lengths[low:high]),
                                formulation)
        except (ConfigurationError, SolverError) as err:
            if high - low == 1:
                errors[low] = err
            else:
                middle = (low + high) // 2
                pending.extend(((middle, high), (low, middle)))
            continue
        solved.append((low, high, batch))

    levels = np.full(slews.size, REFUSED, dtype=np.int_)
    hs_m = summarize(spectrum).hs_m
    # Batches of different sizes can differ in their number of non-zero modes
    # (k); grade each k in one call.
    for k in sorted({batch.omega_rad_s.shape[1] for _, _, batch in solved}):
        parts = [(low, high, batch) for low, high, batch in solved
                 if batch.omega_rad_s.shape[1] == k]
        rows = np.concatenate([np.arange(low, high) for low, high, _ in parts])
        if k == 0:
            levels[rows] = int(Level.OK)
            continue
        omega = np.concatenate([batch.omega_rad_s for _, _, batch in parts])
        metrics = mode_metric_arrays(omega, parts[0][2].zeta, spectrum, settings)
        per_mode = mode_levels(metrics.effective_amplification,
                               metrics.effective_band_energy_fraction, hs_m, thresholds,
                               holding=True)
        levels[rows] = per_mode.max(axis=1)
    return levels, errors


def _reason(err: Exception) -> str:
    text = str(err)
    for phrase, reason in _REASONS:
        if phrase in text:
            return reason
    return 'refused by the model'


def true_runs(selected: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Return the (first, last) index of each run of True, in order."""
    index = np.flatnonzero(selected)
    if index.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(index) > 1)
    starts = np.concatenate(([index[0]], index[breaks + 1]))
    ends = np.concatenate((index[breaks], [index[-1]]))
    return [(int(i), int(j)) for i, j in zip(starts, ends)]


def _circular_runs(selected: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Find the runs of a circular array: a run through the end continues at the start."""
    runs = true_runs(selected)
    if len(runs) > 1 and runs[0][0] == 0 and runs[-1][1] == selected.size - 1:
        runs[0] = (runs[-1][0], runs[0][1])
        runs.pop()
    return runs


def _angular_distance(first_deg: float, last_deg: float, slew_deg: float) -> float:
    """Degrees to turn from ``slew_deg`` into the arc from first to last (counter-clockwise)."""
    if (slew_deg - first_deg) % 360.0 <= (last_deg - first_deg) % 360.0:
        return 0.0
    return min(_turn(slew_deg, first_deg), _turn(slew_deg, last_deg))


def _turn(a_deg: float, b_deg: float) -> float:
    d = (a_deg - b_deg) % 360.0
    return min(d, 360.0 - d)


def _nearest_runs(selected: NDArray[np.bool_], values: FloatArray,
                  current: float) -> list[tuple[int, int]]:
    runs = true_runs(selected)
    runs.sort(key=lambda run: max(values[run[0]] - current, current - values[run[1]], 0.0))
    return runs[:MAX_RANGES]


def _slew_text(sectors: FloatArray, selected: NDArray[np.bool_], slew_deg: float) -> str:
    if not selected.any():
        return ''
    if selected.all():
        return 'any slew'
    ranges = sector_ranges(sectors, selected, slew_deg)[:MAX_RANGES]
    return 'slew ' + ', '.join(
        f'{first:g} deg' if first == last else f'{first:g}-{last:g} deg'
        for first, last in ranges)


def _wire_text(wires: FloatArray, runs: Sequence[tuple[int, int]]) -> str:
    if not runs:
        return ''
    texts = []
    for i, j in runs:
        if i == j:
            texts.append(f'{wires[i]:g} m')
        elif i == 0:
            texts.append(f'<= {wires[j]:g} m')
        else:
            texts.append(f'{wires[i]:g}-{wires[j]:g} m')
    return 'wire ' + ', '.join(texts)


def _refusal_note(wires: FloatArray, levels: IntArray, runs: Sequence[tuple[int, int]],
                  reasons: dict) -> str:
    """Say why an advised range of wire lengths stops where it does, if the model refused."""
    notes = []
    for i, j in runs:
        if j + 1 < wires.size and levels[j + 1] == REFUSED:
            notes.append(f'{reasons.get(j + 1, "refused by the model")} above {wires[j]:g} m')
        if i > 0 and levels[i - 1] == REFUSED:
            notes.append(f'{reasons.get(i - 1, "refused by the model")} below {wires[i]:g} m')
    return f' ({"; ".join(notes)})' if notes else ''
