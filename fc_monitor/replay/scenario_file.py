"""
Scenario description files: YAML that :func:`load_scenario` turns into a Scenario.

A file says what the crane and the sea do and how the sensors report it::

    name: swell on the pendulum
    description: a long swell arrives while the load hangs over port
    duration_s: 300
    start_time_utc: '2024-06-01T08:00:00Z'     # log time of t = 0 (optional)
    joint_state_rate_hz: 10                    # message rates
    spectrum_period_s: 10
    slew_noise_deg: 0.02                       # sensor noise (standard deviations)
    wire_noise_m: 0.002
    seed: 1
    slew_deg: [[0, 90], [300, 90]]             # (time s, value) keyframes, linear between
    wire_length_m: [[0, 12.837], [300, 12.837]]
    seas:                                      # JONSWAP sea states, each until the next
      - {start_s: 0, hs_m: 1.5, tp_s: 5.0, gamma: 3.3, heading_deg: 0}
    joint_state_gaps: [[100, 110]]             # (from s, to s): the crane sends nothing
    topics: {joint_states: /crane/joint_states, wave_spectrum: /wave_spectrum,
             wave_direction: /wave_direction}  # (the last only when seas have a heading)
    truth: {load_mass_kg: 60000}               # issue 24: a true crane that differs from
    imu: {rate_hz: 4, barge_position_m: [10, -5, 4], barge_yaw_deg: 30, load: true}
    #                                            the model, and the IMUs it gives

With ``truth:`` (any of :data:`TRUTH_KEYS`, ``{}``: the model itself) the bag also holds
the ``sensor_msgs/Imu`` of the barge (``/barge/imu``) and, with ``imu: {load: true}``, of
the load (``/load/imu``) of that true crane (:mod:`fc_monitor.measured.truth`), one
Gaussian record per sea state; the seas need a heading, and the crane one configuration
(the truth is a linear system of one configuration).

Every error names the file, the key, the value and what was expected.
"""

import datetime
import math
from pathlib import Path
from typing import Any, Dict, List, Tuple, Union

from fc_monitor.assessment.sea_state import check_sea_state
from fc_monitor.errors import ConfigurationError, FcMonitorError, SpectrumError
from fc_monitor.measured.truth import Truth
from fc_monitor.scenario import Scenario, SeaState
import yaml

#: default log time of t = 0 of a simulated bag
DEFAULT_START_UTC = '2024-06-01T08:00:00Z'
DEFAULT_TOPICS = {'joint_states': '/crane/joint_states', 'wave_spectrum': '/wave_spectrum'}
#: the topics a file may name (wave_direction: recorded when the seas have a heading)
TOPIC_KEYS = ('joint_states', 'wave_spectrum', 'wave_direction', 'barge_imu', 'load_imu')
DEFAULT_DIRECTION_TOPIC = '/wave_direction'
#: the IMUs' topics (with ``truth:``; the load's with ``imu: {load: true}``)
DEFAULT_IMU_TOPICS = {'barge_imu': '/barge/imu', 'load_imu': '/load/imu'}
#: what ``truth:`` may say of the true crane (:class:`fc_monitor.measured.truth.Truth`)
TRUTH_KEYS = ('load_mass_kg', 'roll_damping_ratio', 'wire_length_m', 'load_gust_force_n')
#: what ``imu:`` may say of the IMUs, and its defaults
IMU_DEFAULTS = {'rate_hz': 4.0, 'barge_position_m': (0.0, 0.0, 0.0), 'barge_yaw_deg': 0.0,
                'load': False, 'load_position_m': (0.0, 0.0, 0.0)}
#: the IMU samples a scenario may hold (each is a message of some 350 bytes)
MAX_IMU_SAMPLES = 1_000_000

_REQUIRED = ('name', 'duration_s', 'slew_deg', 'wire_length_m', 'seas')
_OPTIONAL = ('description', 'start_time_utc', 'joint_state_rate_hz', 'spectrum_period_s',
             'slew_noise_deg', 'wire_noise_m', 'seed', 'joint_state_gaps', 'topics',
             'truth', 'imu')
_SEA_KEYS = ('start_s', 'hs_m', 'tp_s', 'gamma', 'heading_deg')
#: A sea's heading (waves from, deg relative to the bow, counter-clockwise) lies within
#: one turn either way.
MAX_HEADING_DEG = 360.0


class ScenarioError(FcMonitorError, ValueError):
    """A scenario file that is missing, is not YAML, or holds a bad value."""


def _number(where: str, value: Any, low: float = -math.inf, *, positive: bool = False,
            integer: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f'{where} is {value!r}; expected a number')
    if not math.isfinite(value):
        raise ScenarioError(f'{where} is {value!r}; expected a finite number')
    if integer and not isinstance(value, int):
        raise ScenarioError(f'{where} is {value!r}; expected a whole number')
    if positive and not value > 0:
        raise ScenarioError(f'{where} is {value!r}; expected a number > 0')
    if value < low:
        raise ScenarioError(f'{where} is {value!r}; expected a number >= {low:g}')
    return value


def _pairs(where: str, value: Any, duration_s: float) -> List[Tuple[float, float]]:
    if not isinstance(value, list) or not value:
        raise ScenarioError(f'{where} is {value!r}; expected a list of [time s, value] pairs')
    pairs = []
    for i, item in enumerate(value):
        if not isinstance(item, list) or len(item) != 2:
            raise ScenarioError(f'{where}[{i}] is {item!r}; expected [time s, value]')
        t = _number(f'{where}[{i}] time', item[0], 0.0)
        pairs.append((float(t), float(_number(f'{where}[{i}] value', item[1]))))
    for i in range(1, len(pairs)):
        if not pairs[i][0] > pairs[i - 1][0]:
            raise ScenarioError(f'{where}: times must increase ({pairs[i - 1][0]:g} s then '
                                f'{pairs[i][0]:g} s at entry {i})')
    if pairs[0][0] > duration_s:
        raise ScenarioError(f'{where} starts at {pairs[0][0]:g} s, after the end of the '
                            f'scenario ({duration_s:g} s)')
    return pairs


def scenario_from_dict(data: Any, source: str = 'scenario') -> Scenario:
    """
    Validate a parsed scenario file and build a :class:`~fc_monitor.scenario.Scenario`.

    Parameters
    ----------
    data
        The parsed YAML (nested dicts and lists).
    source
        Where it came from, named in errors.

    Returns
    -------
    Scenario
        With ``extra`` holding ``start_time_ns``, ``joint_state_gaps`` and ``topics``.

    Raises
    ------
    ScenarioError
        A missing or unknown key or a bad value, with the key named.

    """
    if not isinstance(data, dict):
        raise ScenarioError(f'{source}: a scenario file is a mapping of keys '
                            f'({", ".join(_REQUIRED)}, ...), not {type(data).__name__}')
    missing = [k for k in _REQUIRED if k not in data]
    if missing:
        raise ScenarioError(f'{source}: missing key {missing[0]!r} (required: '
                            f'{", ".join(_REQUIRED)})')
    unknown = sorted(k for k in data if k not in _REQUIRED + _OPTIONAL)
    if unknown:
        raise ScenarioError(f'{source}: unknown key {unknown[0]!r} (known: '
                            f'{", ".join(_REQUIRED + _OPTIONAL)})')
    name = data['name']
    if not isinstance(name, str) or not name.strip():
        raise ScenarioError(f'{source}: name is {name!r}; expected a non-empty string')
    duration = float(_number(f'{source}: duration_s', data['duration_s'], positive=True))
    seas = data['seas']
    if not isinstance(seas, list) or not seas:
        raise ScenarioError(f'{source}: seas is {seas!r}; expected a list of sea states '
                            f'({", ".join(_SEA_KEYS)})')
    sea_states = []
    for i, sea in enumerate(seas):
        where = f'{source}: seas[{i}]'
        if not isinstance(sea, dict):
            raise ScenarioError(f'{where} is {sea!r}; expected a mapping with '
                                f'{", ".join(_SEA_KEYS)}')
        bad = sorted(set(sea) - set(_SEA_KEYS))
        if bad:
            raise ScenarioError(f'{where}: unknown key {bad[0]!r} (known: '
                                f'{", ".join(_SEA_KEYS)})')
        for key in ('start_s', 'hs_m', 'tp_s'):
            if key not in sea:
                raise ScenarioError(f'{where}: missing key {key!r}')
        gamma = float(_number(f'{where}.gamma', sea.get('gamma', 3.3)))
        if not 1.0 <= gamma <= 7.0:
            raise ScenarioError(f'{where}.gamma is {gamma:g}; expected 1 to 7')
        heading = sea.get('heading_deg')
        if heading is not None:
            heading = float(_number(f'{where}.heading_deg', heading))
            if abs(heading) > MAX_HEADING_DEG:
                raise ScenarioError(f'{where}.heading_deg is {heading:g}; expected -360 to '
                                    '360 deg (waves from, relative to the bow, '
                                    'counter-clockwise: 0 head seas, 90 from port)')
        state = SeaState(
            start_s=float(_number(f'{where}.start_s', sea['start_s'], 0.0)),
            hs_m=float(_number(f'{where}.hs_m', sea['hs_m'], positive=True)),
            tp_s=float(_number(f'{where}.tp_s', sea['tp_s'], positive=True)), gamma=gamma,
            heading_deg=heading)
        try:
            check_sea_state(state.hs_m, state.tp_s, state.gamma,
                            (f'{where}.hs_m', f'{where}.tp_s', f'{where}.gamma'))
        except SpectrumError as err:
            raise ScenarioError(str(err)) from err
        sea_states.append(state)
    with_heading = [s.heading_deg is not None for s in sea_states]
    if any(with_heading) and not all(with_heading):
        i = with_heading.index(False)
        j = with_heading.index(True)
        raise ScenarioError(f'{source}: seas[{i}] has no heading_deg while seas[{j}] has one; '
                            'give every sea state a heading or none (the monitor keeps the '
                            'last wave direction it received)')
    gaps = []
    for i, gap in enumerate(data.get('joint_state_gaps') or []):
        if not isinstance(gap, list) or len(gap) != 2:
            raise ScenarioError(f'{source}: joint_state_gaps[{i}] is {gap!r}; expected '
                                f'[from s, to s]')
        a = float(_number(f'{source}: joint_state_gaps[{i}] from', gap[0], 0.0))
        b = float(_number(f'{source}: joint_state_gaps[{i}] to', gap[1], 0.0))
        if not b > a:
            raise ScenarioError(f'{source}: joint_state_gaps[{i}] ends ({b:g} s) before it '
                                f'starts ({a:g} s)')
        gaps.append((a, b))
    topics = dict(DEFAULT_TOPICS)
    given = data.get('topics') or {}
    if not isinstance(given, dict) or set(given) - set(TOPIC_KEYS):
        raise ScenarioError(f'{source}: topics is {given!r}; expected a mapping with '
                            f'{", ".join(TOPIC_KEYS)}')
    for key, topic in given.items():
        if not isinstance(topic, str) or not topic.startswith('/') or ' ' in topic:
            raise ScenarioError(f'{source}: topics.{key} is {topic!r}; expected an absolute '
                                'topic name')
        topics[key] = topic
    if any(with_heading):
        topics.setdefault('wave_direction', DEFAULT_DIRECTION_TOPIC)
    else:
        topics.pop('wave_direction', None)      # nothing is published on it
    start = data.get('start_time_utc', DEFAULT_START_UTC)
    try:
        when = datetime.datetime.fromisoformat(str(start).replace('Z', '+00:00'))
        if when.tzinfo is None:
            when = when.replace(tzinfo=datetime.timezone.utc)
    except ValueError:
        raise ScenarioError(f'{source}: start_time_utc is {start!r}; expected an ISO 8601 '
                            "time such as '2024-06-01T08:00:00Z'") from None
    epoch = datetime.datetime(1970, 1, 1, tzinfo=datetime.timezone.utc)
    start_ns = (when - epoch) // datetime.timedelta(microseconds=1) * 1000
    if start_ns < 0:
        raise ScenarioError(f'{source}: start_time_utc {start!r} is before 1970')
    truth, imu = _truth_and_imu(data, source, duration, sea_states)
    if truth is None:
        for key in DEFAULT_IMU_TOPICS:
            topics.pop(key, None)
    else:
        topics.setdefault('barge_imu', DEFAULT_IMU_TOPICS['barge_imu'])
        if imu['load']:
            topics.setdefault('load_imu', DEFAULT_IMU_TOPICS['load_imu'])
        else:
            topics.pop('load_imu', None)
    description = data.get('description', '')
    if not isinstance(description, str):
        raise ScenarioError(f'{source}: description is {description!r}; expected a string')
    return Scenario(
        name=name.strip(), duration_s=duration,
        slew_deg=_pairs(f'{source}: slew_deg', data['slew_deg'], duration),
        wire_length_m=_pairs(f'{source}: wire_length_m', data['wire_length_m'], duration),
        seas=sea_states,
        joint_state_rate_hz=float(_number(f'{source}: joint_state_rate_hz',
                                          data.get('joint_state_rate_hz', 10.0),
                                          positive=True)),
        spectrum_period_s=float(_number(f'{source}: spectrum_period_s',
                                        data.get('spectrum_period_s', 2.0), positive=True)),
        slew_noise_deg=float(_number(f'{source}: slew_noise_deg',
                                     data.get('slew_noise_deg', 0.0), 0.0)),
        wire_noise_m=float(_number(f'{source}: wire_noise_m', data.get('wire_noise_m', 0.0),
                                   0.0)),
        seed=int(_number(f'{source}: seed', data.get('seed', 0), 0, integer=True)),
        description=description.strip(),
        extra={'start_time_ns': start_ns, 'joint_state_gaps': tuple(gaps), 'topics': topics,
               **({} if truth is None else {'truth': truth, 'imu': imu})})


def _truth_and_imu(data: Dict[str, Any], source: str, duration_s: float,
                   seas: List[SeaState]) -> Tuple[Any, Dict[str, Any]]:
    """Return the ``truth:`` (a Truth, or None without it) and the ``imu:`` settings."""
    if 'truth' not in data:
        if 'imu' in data:
            raise ScenarioError(f'{source}: imu is given without truth; the IMUs measure a '
                                'true crane (truth: {} for the model itself)')
        return None, {}
    given = data['truth'] if data['truth'] is not None else {}
    if not isinstance(given, dict) or set(given) - set(TRUTH_KEYS):
        raise ScenarioError(f'{source}: truth is {given!r}; expected a mapping with '
                            f'{", ".join(TRUTH_KEYS)} (any of them)')
    values = {k: float(_number(f'{source}: truth.{k}', v)) for k, v in given.items()}
    try:
        truth = Truth(**values)
    except ConfigurationError as err:
        raise ScenarioError(f'{source}: {err}') from None
    imu = dict(IMU_DEFAULTS)
    given = data.get('imu') or {}
    if not isinstance(given, dict) or set(given) - set(IMU_DEFAULTS):
        raise ScenarioError(f'{source}: imu is {given!r}; expected a mapping with '
                            f'{", ".join(IMU_DEFAULTS)}')
    for key, value in given.items():
        where = f'{source}: imu.{key}'
        if key == 'load':
            if not isinstance(value, bool):
                raise ScenarioError(f'{where} is {value!r}; expected true or false')
            imu[key] = value
        elif key.endswith('_position_m'):
            if not isinstance(value, list) or len(value) != 3:
                raise ScenarioError(f'{where} is {value!r}; expected [x, y, z] in m from '
                                    "the body's centre of gravity")
            imu[key] = tuple(float(_number(where, v)) for v in value)
        else:
            imu[key] = float(_number(where, value, positive=key == 'rate_hz'))
    if not imu['rate_hz'] <= 100.0:
        raise ScenarioError(f'{source}: imu.rate_hz is {imu["rate_hz"]:g}; expected at most '
                            '100 Hz')
    if duration_s * imu['rate_hz'] > MAX_IMU_SAMPLES:
        raise ScenarioError(f'{source}: {duration_s:g} s of IMU at {imu["rate_hz"]:g} Hz is '
                            f'more than {MAX_IMU_SAMPLES} samples')
    if any(sea.heading_deg is None for sea in seas):
        raise ScenarioError(f'{source}: truth needs a heading_deg for every sea state (the '
                            'true crane is driven by waves from a direction)')
    for key in ('slew_deg', 'wire_length_m'):
        values = {v for _, v in _pairs(f'{source}: {key}', data[key], duration_s)}
        if len(values) > 1:
            raise ScenarioError(f'{source}: with truth, {key} must hold one value (the true '
                                f'crane is simulated in one configuration), not '
                                f'{min(values):g} to {max(values):g}')
    return truth, imu


def load_scenario(path: Union[str, Path]) -> Scenario:
    """Read and validate a scenario file (YAML); see the module for its keys."""
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as err:
        raise ScenarioError(f'{path}: cannot read the scenario file '
                            f'({err.strerror or err})') from err
    try:
        data: Dict[str, Any] = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark else ''
        raise ScenarioError(f'{path}: not valid YAML{where}') from err
    return scenario_from_dict(data, source=str(path))
