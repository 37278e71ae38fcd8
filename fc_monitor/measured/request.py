"""
What one window's work is asked with and gives back: the monitor's side, light to import.

The live node holds these (its decisions thread asks, its window worker answers), so
this module imports no scipy and none of the identification: the worker imports that
(:mod:`fc_monitor.measured.window`), not the node, whose start (and its first log
line) it would slow by a second and some 650 modules.
"""

from dataclasses import dataclass, field
import math
from typing import Dict, Optional, Tuple

from fc_monitor.assessment.spectrum import WaveSpectrum
from fc_monitor.measured.identify import IdentifiedMode
import numpy as np


@dataclass(frozen=True)
class EstimatedSea:
    """The sea the barge's motion says."""

    hs_m: float
    tp_s: float
    direction_deg: float             # waves from, deg relative to the bow, CCW
    gamma: float
    residual: float                  # the fit's normalized misfit, 0 (perfect) to 1
    spectrum: Optional[WaveSpectrum] = None


@dataclass(frozen=True)
class WindowRequest:
    """What one window's work needs (the monitor's ask)."""

    key: int                          # the monitor's count of windows asked for
    end_s: float                      # input time of the window's last sample
    barge: np.ndarray                 # (n, 3) bins: roll deg, pitch deg, accel z m/s^2
    load: Optional[np.ndarray]        # (n, 2) bins: load tilt x, y deg, or None
    imu_position_m: Tuple[float, float, float]
    slew_deg: float
    wire_length_m: float
    roll_damping_ratio: float         # the one the response uses now
    formulation: str


@dataclass(frozen=True)
class WindowResult:
    """What one window says."""

    key: int
    end_s: float
    duration_s: float
    modes: Tuple[IdentifiedMode, ...]
    sea: Optional[EstimatedSea]
    measured_std: Dict[str, float]
    omega_rad_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    spectra: Dict[str, np.ndarray] = field(default_factory=dict)
    #: the roll damping ratio that matches the identified roll damping, and its std
    roll_damping_ratio: float = math.nan
    roll_damping_std: float = math.nan
    #: the model's roll mode damping the identification compares with
    model_roll_zeta: float = math.nan
    error: str = ''
    #: the roll mode's damping ratio by random decrement, and its std (NaN: none)
    roll_zeta_rd: float = math.nan
    roll_zeta_rd_std: float = math.nan
    #: the load's mass over the configured one that the counter-swing says, its std
    load_mass_factor: float = math.nan
    load_mass_std: float = math.nan
