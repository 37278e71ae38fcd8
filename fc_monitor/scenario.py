"""
Scenarios: a crane's slew and hoist and the sea over time, as the messages sensors send.

A :class:`Scenario` is a plain description (piecewise-linear slew and wire
profiles, sea states that change at given times, message rates, sensor noise);
:func:`scenario_messages` turns it into the timed joint-state and spectrum
messages a crane and a wave radar would publish. Pure: the demo player
publishes them live, ``simulate`` (with bag replay) writes them to a bag.
"""

from dataclasses import dataclass, field
import math
from typing import Iterator, NamedTuple, Optional, Sequence, Tuple

from fc_monitor.assessment import jonswap
import numpy as np


@dataclass(frozen=True)
class SeaState:
    """
    A JONSWAP sea from ``start_s`` on (until the next sea state).

    ``heading_deg``: where the waves come FROM, deg relative to the bow, counter-clockwise
    (0 head seas, 90 from port); with it a ``wave_direction`` message goes with each
    spectrum, without it none (the monitor takes its parameter or the worst heading).
    """

    start_s: float
    hs_m: float
    tp_s: float
    gamma: float = 3.3
    heading_deg: Optional[float] = None


@dataclass(frozen=True)
class Scenario:
    """What the crane and the sea do, and how the sensors report it."""

    name: str
    duration_s: float
    slew_deg: Sequence[Tuple[float, float]]         # (time s, slew deg) keyframes
    wire_length_m: Sequence[Tuple[float, float]]    # (time s, wire m) keyframes
    seas: Sequence[SeaState]
    joint_state_rate_hz: float = 10.0
    spectrum_period_s: float = 2.0
    slew_noise_deg: float = 0.0                     # standard deviation of the sensor
    wire_noise_m: float = 0.0
    seed: int = 0
    description: str = ''
    extra: dict = field(default_factory=dict)


class TimedMessage(NamedTuple):
    """One message of a scenario: when, on which input, and its fields."""

    time_s: float
    kind: str                    # 'joint_state', 'wave_spectrum' or 'wave_direction'
    names: Tuple[str, ...]       # joint names (joint_state)
    values: Tuple[float, ...]    # joint positions, N frequencies then N densities, or
    bins: int = 0                # the heading in deg (wave_direction); N (wave_spectrum)


#: The order of messages at the same time: the wave direction before its spectrum (the
#: monitor then predicts the new sea at its heading at once), both before joint states.
_KIND_ORDER = {'wave_direction': 0, 'wave_spectrum': 1, 'joint_state': 2}


def _profile(keyframes: Sequence[Tuple[float, float]], t: np.ndarray) -> np.ndarray:
    times, values = np.array(keyframes, dtype=float).T
    return np.interp(t, times, values)


def sea_at(scenario: Scenario, time_s: float) -> Optional[SeaState]:
    """Return the sea state in force at ``time_s`` (None before the first)."""
    current = None
    for sea in sorted(scenario.seas, key=lambda s: s.start_s):
        if sea.start_s <= time_s:
            current = sea
    return current


def scenario_messages(scenario: Scenario) -> Iterator[TimedMessage]:
    """
    Yield the scenario's messages in time order.

    At equal times a wave direction (when the sea has a heading) comes first, then its
    spectrum, then the joint state.
    """
    rng = np.random.default_rng(scenario.seed)
    n_joint = int(math.floor(scenario.duration_s * scenario.joint_state_rate_hz)) + 1
    t_joint = np.arange(n_joint) / scenario.joint_state_rate_hz
    slew = _profile(scenario.slew_deg, t_joint)
    wire = _profile(scenario.wire_length_m, t_joint)
    if scenario.slew_noise_deg:
        slew = slew + rng.normal(0.0, scenario.slew_noise_deg, n_joint)
    if scenario.wire_noise_m:
        wire = wire + rng.normal(0.0, scenario.wire_noise_m, n_joint)
    n_spec = int(math.floor(scenario.duration_s / scenario.spectrum_period_s)) + 1
    t_spec = np.arange(n_spec) * scenario.spectrum_period_s
    spectra = []
    for t in t_spec:
        sea = sea_at(scenario, float(t))
        if sea is not None:
            if sea.heading_deg is not None:
                spectra.append(TimedMessage(float(t), 'wave_direction', (),
                                            (float(sea.heading_deg),)))
            s = jonswap(sea.hs_m, sea.tp_s, sea.gamma)
            spectra.append(TimedMessage(float(t), 'wave_spectrum', (),
                                        tuple(s.omega_rad_s) + tuple(s.s_m2s_rad),
                                        len(s.omega_rad_s)))
    joints = [TimedMessage(float(t), 'joint_state', ('slew', 'hoist'),
                           (math.radians(a), float(w)))
              for t, a, w in zip(t_joint, slew, wire)]
    yield from sorted(spectra + joints, key=lambda m: (m.time_s, _KIND_ORDER[m.kind]))


#: The demo of ``make run``: the crane slews from port over the stern to starboard, the
#: barge head to sea; a long swell arrives during the slew and goes again.
DEMO = Scenario(
    name='swell during a slew',
    duration_s=40.0,
    slew_deg=[(0.0, 90.0), (40.0, 270.0)],
    wire_length_m=[(0.0, 12.837), (40.0, 12.837)],
    seas=[SeaState(0.0, 0.4, 3.0, heading_deg=0.0), SeaState(10.0, 2.5, 26.5, heading_deg=0.0),
          SeaState(18.0, 0.4, 3.0, heading_deg=0.0)],
    joint_state_rate_hz=10.0,
    spectrum_period_s=2.0,
    description='boom over port to over starboard in 40 s, wire 12.8 m, head seas; a 3 s '
                'wind chop (Hs 0.4 m), from 10 s to 18 s a swell of Tp 26.5 s (Hs 2.5 m) on '
                'the slow pendulum modes, then the wind chop again',
)
