"""
Checking and reading the monitor's inputs, independent of how they arrive.

The ROS node and bag replay both hand over the fields of a message
(``sensor_msgs/JointState``: names and positions; ``std_msgs/Float64MultiArray``:
layout and data). A message that cannot be used raises :class:`InputError` with
one sentence saying what is wrong; the caller counts it and keeps its last good
state.
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence, Tuple

from fc_monitor.assessment.directional import (check_partition, DirectionalSea,
                                               MAX_DIRECTIONS, MAX_PARTITIONS,
                                               sea_of_partitions, sea_of_spectrum, SeaPartition)
from fc_monitor.assessment.forecast import Forecast, forecast_of_rows
from fc_monitor.assessment.spectrum import LAYOUT_HZ, LAYOUT_OMEGA, MAX_BINS, WaveSpectrum
from fc_monitor.errors import InputError, SpectrumError
import numpy as np


#: A crane has a few joints; a message with more is not from a crane (and is not read).
MAX_JOINTS = 256
#: A joint name or layout label longer than this is not a crane's or a spectrum's, chars.
MAX_NAME_CHARS = 256
#: A reason quotes at most this many characters of any string taken from a message.
QUOTE_CHARS = 64
#: A slew beyond this many turns either way is not a crane's slew encoder (refused);
#: within it the slew is wrapped to one turn.
MAX_SLEW_TURNS = 4


def quoted(text: object, limit: int = QUOTE_CHARS) -> str:
    """
    Return ``repr(text)`` cut to ``limit`` characters, saying how long it was.

    Every string from outside (joint names, layout labels) is quoted through this,
    so that a reason is never longer than a few hundred characters whatever arrives.
    """
    text = str(text)
    if len(text) <= limit:
        return repr(text)
    return f'{text[:limit]!r}... ({len(text)} characters)'


@dataclass(frozen=True)
class JointReading:
    """The crane configuration read from one joint-state message."""

    slew_deg: float                   # degrees, 0 = boom over the bow, 90 = over port
    wire_length_m: Optional[float]    # None when the message has no hoist joint


def read_joint_state(names: Sequence[str], positions: Sequence[float], slew_joint: str,
                     hoist_joint: str = '', min_wire_length_m: float = 0.0) -> JointReading:
    """
    Read slew (rad) and hoist (m of wire) from the fields of a joint-state message.

    Parameters
    ----------
    names, positions : sequence
        ``JointState.name`` and ``JointState.position``; other joints are ignored.
    slew_joint : str
        Name of the slew joint (required in every message).
    hoist_joint : str
        Name of the hoist joint; '' when the crane publishes none. A message
        without it leaves the wire length as it was.
    min_wire_length_m : float
        A shorter wire is refused, m (the model file's ``wire.min_length_m``).

    Returns
    -------
    JointReading

    Raises
    ------
    InputError
        An empty message, more than :data:`MAX_JOINTS` joints, a name longer than
        :data:`MAX_NAME_CHARS`, a name given twice, names and positions of
        different lengths, no slew joint, a position that is not a finite number, a
        slew beyond :data:`MAX_SLEW_TURNS` turns, or a wire shorter than
        ``min_wire_length_m``.

    """
    if len(names) == 0 and len(positions) == 0:
        raise InputError('empty joint-state message (no names, no positions)')
    if len(names) > MAX_JOINTS:
        raise InputError(f'joint-state message has {len(names)} joints, more than the '
                         f'{MAX_JOINTS} a crane has')
    if len(names) != len(positions):
        raise InputError(f'joint-state message has {len(names)} names but {len(positions)} '
                         f'positions')
    for name in names:
        if len(name) > MAX_NAME_CHARS:
            raise InputError(f'joint-state message has a joint name of {len(name)} characters '
                             f'({quoted(name, 32)}), more than {MAX_NAME_CHARS}')
    index = {name: i for i, name in enumerate(names)}
    if len(index) != len(names):
        seen: set = set()
        twice = next(n for n in names if n in seen or seen.add(n))
        raise InputError(f'joint-state message names joint {quoted(twice)} more than once')
    if slew_joint not in index:
        shown = ', '.join(quoted(n, 32) for n in list(names)[:5])
        more = f', ... ({len(names)} joints)' if len(names) > 5 else ''
        raise InputError(f'joint-state message has no slew joint {quoted(slew_joint)} '
                         f'(joints: {shown}{more})')
    slew_rad = float(positions[index[slew_joint]])
    if not math.isfinite(slew_rad):
        raise InputError(f'slew joint {quoted(slew_joint)} position {slew_rad} is not a finite '
                         f'number')
    if abs(slew_rad) > MAX_SLEW_TURNS * 2.0 * math.pi:
        raise InputError(f'slew joint {quoted(slew_joint)} position {slew_rad:.6g} rad is more '
                         f'than {MAX_SLEW_TURNS} turns ({MAX_SLEW_TURNS * 2.0 * math.pi:.4g} rad) '
                         f'either way; expected an angle in rad')
    slew_deg = math.degrees(slew_rad)     # the monitor wraps it to one turn
    wire = None
    if hoist_joint and hoist_joint in index:
        wire = float(positions[index[hoist_joint]])
        if not math.isfinite(wire) or wire <= 0.0:
            raise InputError(f'hoist joint {quoted(hoist_joint)} position {wire} m is not a '
                             f'positive finite wire length')
        if wire < min_wire_length_m:
            raise InputError(f'hoist joint {quoted(hoist_joint)} position {wire:.6g} m is '
                             f"shorter than the model's minimum wire length "
                             f'{min_wire_length_m:g} m (wire.min_length_m)')
    return JointReading(slew_deg=slew_deg, wire_length_m=wire)


def read_spectrum(dims: Sequence[Tuple[str, int, int]], data: Sequence[float],
                  source: str = 'wave_spectrum') -> WaveSpectrum:
    """
    Read a wave spectrum from the layout and data of a ``Float64MultiArray``.

    Parameters
    ----------
    dims : sequence of (label, size, stride)
        ``layout.dim``: dim[0] = ('omega_rad_s;S_m2s_rad' or 'f_hz;S_m2_hz', 2, 2N),
        dim[1] = ('bin', N, N).
    data : sequence of float
        N frequencies then N densities.
    source : str
        Where the message came from, named in errors.

    Returns
    -------
    WaveSpectrum

    Raises
    ------
    InputError
        A layout that is not the documented one, a data length that does not
        match it, more than 4096 bins, or any problem of the values (unsorted,
        negative, not finite), with the bin named.

    """
    if len(data) == 0:
        raise InputError(f'{source}: empty spectrum message')
    if len(dims) != 2:
        raise InputError(
            f'{source}: layout has {len(dims)} dimensions; expected 2: '
            f"[{LAYOUT_OMEGA!r} or {LAYOUT_HZ!r}, size 2] and ['bin', size N]")
    label, size0, _ = dims[0]
    bins = int(dims[1][1])
    if label not in (LAYOUT_OMEGA, LAYOUT_HZ):
        raise InputError(f'{source}: layout dim[0] label {quoted(label)} is not '
                         f'{LAYOUT_OMEGA!r} or {LAYOUT_HZ!r}')
    if len(dims[1][0]) > MAX_NAME_CHARS:
        raise InputError(f'{source}: layout dim[1] label has {len(dims[1][0])} characters '
                         f'({quoted(dims[1][0], 32)}), more than {MAX_NAME_CHARS}')
    if size0 != 2:
        raise InputError(f'{source}: layout dim[0] size is {size0}; expected 2 '
                         f'(frequencies and densities)')
    if bins > MAX_BINS:
        raise InputError(f'{source}: {bins} bins is more than {MAX_BINS}')
    if len(data) != 2 * bins:
        raise InputError(f'{source}: data has {len(data)} values; the layout says 2 x {bins}')
    values = np.asarray(data, dtype=float)
    try:
        return WaveSpectrum.from_layout(label, values[:bins], values[bins:], source)
    except SpectrumError as err:
        raise InputError(str(err)) from err


#: A wave direction beyond this many turns either way is not a direction (refused).
MAX_DIRECTION_TURNS = 4


def read_wave_direction(value_deg: float, topic: str = 'wave_direction') -> float:
    """
    Read a wave direction (``std_msgs/Float64`` data): the heading the waves come FROM.

    Parameters
    ----------
    value_deg : float
        Degrees relative to the bow, counter-clockwise (0 head seas, 90 from port).
    topic : str
        Named in the reason of a refusal.

    Returns
    -------
    float
        The heading wrapped to [0, 360) deg.

    Raises
    ------
    InputError
        A value that is not a finite number, or beyond :data:`MAX_DIRECTION_TURNS` turns.

    """
    try:
        value = float(value_deg)
    except (TypeError, ValueError) as err:
        raise InputError(f'{topic}: {quoted(value_deg)} is not a number of degrees') from err
    if not math.isfinite(value):
        raise InputError(f'{topic}: wave direction {value} deg is not a finite number; give '
                         f'the direction the waves come from, deg relative to the bow, '
                         f'counter-clockwise (0 head seas, 90 from port)')
    if abs(value) > MAX_DIRECTION_TURNS * 360.0:
        raise InputError(f'{topic}: wave direction {value:.6g} deg is more than '
                         f'{MAX_DIRECTION_TURNS} turns; expected a direction in deg')
    return value % 360.0


#: ``wave_partitions``: the columns of each row (dim[1].label), in order.
PARTITION_COLUMNS = 'hs_m,tp_s,gamma,from_deg,spreading_s'
#: A 2-D ``wave_spectrum``: dim[0].label of its frequencies, dim[1].label of its directions.
DIRECTIONAL_FREQUENCY_LABELS = ('omega_rad_s', 'f_hz')
DIRECTIONAL_DIRECTION_LABEL = 'from_deg'


def _table(dims: Sequence[Tuple[str, int, int]], data: Sequence[float], source: str,
           what: str, row: Tuple[str, str, str], columns: str, max_rows: int) -> np.ndarray:
    """
    Return the rows of a table message (2-D layout: rows by the ``columns`` label), checked.

    ``what``: the message's name in its sentences ('partitions'); ``row``: the row
    dimension's name, its size's letter and the rows' name in a count (('partition', 'P',
    'partitions')); at most ``max_rows``.
    """
    width = len(columns.split(','))
    if len(data) == 0:
        raise InputError(f'{source}: empty {what} message')
    if len(dims) != 2 or dims[1][0] != columns or int(dims[1][1]) != width:
        shown = ', '.join(f'{quoted(d[0], 40)} size {d[1]}' for d in list(dims)[:3])
        raise InputError(f'{source}: layout [{shown}] is not [{row[0]!r}, size {row[1]}] '
                         f'and [{columns!r}, size {width}]')
    if len(dims[0][0]) > MAX_NAME_CHARS:
        raise InputError(f'{source}: layout dim[0] label has {len(dims[0][0])} characters, '
                         f'more than {MAX_NAME_CHARS}')
    rows = int(dims[0][1])
    if not 1 <= rows <= max_rows:
        raise InputError(f'{source}: {rows} {row[2]}; expected 1 to {max_rows}')
    if len(data) != width * rows:
        raise InputError(f'{source}: data has {len(data)} values; the layout says '
                         f'{rows} x {width}')
    return np.asarray(data, dtype=float).reshape(rows, width)


def is_directional_layout(dims: Sequence[Tuple[str, int, int]]) -> bool:
    """Say whether a ``wave_spectrum`` layout is the 2-D one (frequencies x directions)."""
    return (len(dims) == 2 and dims[0][0] in DIRECTIONAL_FREQUENCY_LABELS
            and dims[1][0] == DIRECTIONAL_DIRECTION_LABEL)


def read_wave_partitions(dims: Sequence[Tuple[str, int, int]], data: Sequence[float],
                         source: str = 'wave_partitions') -> DirectionalSea:
    """
    Read sea partitions from a ``Float64MultiArray``: rows of Hs, Tp, gamma, from, spreading.

    Parameters
    ----------
    dims : sequence of (label, size, stride)
        dim[0] = (any label, e.g. 'partition', P, 5 P), dim[1] = (:data:`PARTITION_COLUMNS`,
        5, 5).
    data : sequence of float
        P rows of ``hs_m`` (m), ``tp_s`` (s), ``gamma`` (NaN: 3.3), ``from_deg`` (waves
        from, deg relative to the bow, counter-clockwise; NaN: not known), ``spreading_s``
        (cos-2s exponent; 0 or NaN: long-crested). A row of Hs 0 is an empty slot.
    source : str
        Where the message came from, named in errors.

    Raises
    ------
    InputError
        A layout that is not this one, a data length that does not match it, more than
        :data:`MAX_PARTITIONS` rows, no partition with a sea, or a partition refused
        (its row named).

    """
    values = _table(dims, data, source, 'partitions', ('partition', 'P', 'partitions'),
                    PARTITION_COLUMNS, MAX_PARTITIONS)
    partitions = []
    for i, (hs, tp, gamma, heading, spread) in enumerate(values.tolist()):
        if hs == 0.0:
            continue
        for name, value in (('hs_m', hs), ('tp_s', tp)):
            if not (math.isfinite(value) and value > 0.0):
                raise InputError(f'{source}: partition {i} {name} {value!r} is not a finite '
                                 f'number > 0')
        part = SeaPartition(float(hs), float(tp), 3.3 if math.isnan(gamma) else float(gamma),
                            float(heading), 0.0 if math.isnan(spread) else float(spread))
        try:
            partitions.append(check_partition(part, f'{source}: partition {i}'))
        except SpectrumError as err:
            raise InputError(str(err)) from err
    if not partitions:
        raise InputError(f'{source}: every partition has Hs 0: no sea to assess')
    try:
        return sea_of_partitions(partitions, source=source)
    except SpectrumError as err:
        raise InputError(str(err)) from err


def read_directional_spectrum(dims: Sequence[Tuple[str, int, int]], data: Sequence[float],
                              source: str = 'wave_spectrum') -> DirectionalSea:
    """
    Read a 2-D wave spectrum S(omega, theta) from a ``Float64MultiArray``.

    Parameters
    ----------
    dims : sequence of (label, size, stride)
        dim[0] = ('omega_rad_s' or 'f_hz', N, N M), dim[1] = ('from_deg', M, M).
    data : sequence of float
        N frequencies (rad/s or Hz, increasing), M directions (waves from, deg relative to
        the bow, counter-clockwise), then the N x M densities by frequency (row i: the M
        directions of frequency i), in m^2 s/rad per rad (omega_rad_s) or m^2/Hz per deg
        (f_hz).
    source : str
        Where the message came from, named in errors.

    Raises
    ------
    InputError
        A layout or data length that does not match, more than 4096 frequencies or
        360 directions, or any problem of the values (bin or direction named).

    """
    if len(data) == 0:
        raise InputError(f'{source}: empty spectrum message')
    label = dims[0][0]
    n, m = int(dims[0][1]), int(dims[1][1])
    if not (3 <= n <= MAX_BINS) or not (1 <= m <= MAX_DIRECTIONS):
        raise InputError(f'{source}: {n} frequencies and {m} directions; expected 3 to '
                         f'{MAX_BINS} and 1 to {MAX_DIRECTIONS}')
    if len(data) != n + m + n * m:
        raise InputError(f'{source}: data has {len(data)} values; the layout says {n} '
                         f'frequencies + {m} directions + {n} x {m} densities')
    values = np.asarray(data, dtype=float)
    frequency, heads = values[:n], values[n:n + m]
    density = values[n + m:].reshape(n, m)
    if label == 'f_hz':                 # m^2/Hz/deg -> m^2 s/rad/rad
        frequency = 2.0 * np.pi * frequency
        density = density / (2.0 * np.pi) * (180.0 / np.pi)
    try:
        return sea_of_spectrum(frequency, heads, density, source)
    except SpectrumError as err:
        raise InputError(str(err)) from err


#: ``wave_forecast``: the columns of each row (dim[1].label), in order.
FORECAST_COLUMNS = 't_unix_s,hs_m,tp_s,gamma,from_deg,spreading_s'
#: At most this many rows (partitions at times) in one ``wave_forecast`` message: 10 days
#: hourly with 16 partitions a time is 3840 (4096 rows are 192 KiB of data, within the
#: node's 256 KiB a message).
MAX_FORECAST_ROWS = 4096


def read_wave_forecast(dims: Sequence[Tuple[str, int, int]], data: Sequence[float],
                       source: str = 'wave_forecast') -> Forecast:
    """
    Read a wave forecast from a ``Float64MultiArray``: rows of time, Hs, Tp, gamma, from, s.

    Parameters
    ----------
    dims : sequence of (label, size, stride)
        dim[0] = (any label, e.g. 'row', R, 6 R), dim[1] = (:data:`FORECAST_COLUMNS`, 6, 6).
    data : sequence of float
        R rows of ``t_unix_s`` (s since the Unix epoch, UTC), ``hs_m`` (m), ``tp_s`` (s),
        ``gamma`` (NaN: 3.3), ``from_deg`` (the compass direction the waves come FROM, deg
        clockwise from true north, as the CSV of ``fc-monitor window``; NaN: not known),
        ``spreading_s`` (cos-2s exponent; NaN or 0: long-crested). The rows of one time
        are the partitions of that sea state, on consecutive rows; times increase.
    source : str
        Where the message came from, named in errors.

    Raises
    ------
    InputError
        A layout that is not this one, a data length that does not match it, more than
        :data:`MAX_FORECAST_ROWS` rows, or a row refused by the checks every forecast goes
        through (:func:`fc_monitor.assessment.forecast.forecast_of_rows`: a time that is
        not finite or goes back, Hs or Tp not above 0, a partition out of range, more than
        16 partitions a time, more than 10 days), its row named (from 0).

    """
    values = _table(dims, data, source, 'forecast', ('row', 'R', 'rows'), FORECAST_COLUMNS,
                    MAX_FORECAST_ROWS)
    parts = [(i, time_s, SeaPartition(hs, tp, 3.3 if math.isnan(gamma) else gamma, heading,
                                      0.0 if math.isnan(spread) else spread))
             for i, (time_s, hs, tp, gamma, heading, spread) in enumerate(values.tolist())]
    try:
        return forecast_of_rows(parts, source, unit='row')
    except SpectrumError as err:
        raise InputError(str(err)) from err
