"""
Plausibility checks of a model file that do not make it unusable, only suspect.

A load's total mass matrix is its own mass plus its added mass (model.md): it
cannot be below the load's own mass in any translation, nor its tilt inertia
below that of a uniform rod of the load's length, m L^2 / 12 (a pile's mass
sits along its length; a real load is at least that spread). The paper's
Annex A pile matrix is below both (docs/hydrodynamics.md): a model with it
puts the pendulum modes at 0.34 rad/s instead of about 0.24 rad/s. Such a
file still loads (it reproduces the paper's tables); these checks say so.

Pure: no I/O, no printing.
"""

from dataclasses import dataclass
from typing import Optional, Tuple

from fc_monitor.errors import ConfigurationError
from fc_monitor.model.added_mass import load_mass_matrices
from fc_monitor.model.configuration import geometry
from fc_monitor.model.modelfile import CraneModel
import numpy as np

#: relative margin below the bound that still passes (the file's rounding)
MARGIN = 1e-6
_ENTRIES = ((0, 'surge'), (1, 'sway'), (2, 'heave'), (3, 'roll'), (4, 'pitch'))


@dataclass(frozen=True)
class MassFinding:
    """
    One diagonal entry of the load's total mass matrix below its physical bound.

    Attributes
    ----------
    index : int
        Diagonal entry (0-based, DOF order surge ... yaw).
    dof : str
        Its DOF name.
    value : float
        The entry, kg or kg m^2.
    bound : float
        The bound it is below, same unit.
    unit : str
        'kg' or 'kg m^2'.

    """

    index: int
    dof: str
    value: float
    bound: float
    unit: str


def load_mass_findings(model: CraneModel,
                       immersion_m: Optional[float] = None) -> Tuple[MassFinding, ...]:
    """
    Return the entries of the load's total mass matrix below own mass or m L^2 / 12.

    Parameters
    ----------
    model : CraneModel
        The model.
    immersion_m : float, optional
        Immersion of the load; None: that of the model's default configuration
        (its default wire length), or none at all where that configuration is
        refused.

    Returns
    -------
    tuple of MassFinding
        Empty when the matrix is plausible.

    """
    m = model.load_mass_kg
    rod = m * model.load_length_m ** 2 / 12.0
    total = _total_at(model, immersion_m)
    out = []
    for i, dof in _ENTRIES:
        bound, unit = (m, 'kg') if i < 3 else (rod, 'kg m^2')
        if total[i, i] < bound * (1.0 - MARGIN):
            out.append(MassFinding(i, dof, float(total[i, i]), float(bound), unit))
    return tuple(out)


def load_mass_warning(model: CraneModel, immersion_m: Optional[float] = None) -> str:
    """
    Return one sentence naming the implausible entries, or '' when there are none.

    Example: "load.total_mass_matrix [0][0] 8.3e+04 kg, [1][1] 8.3e+04 kg, [2][2]
    4.5e+04 kg below the load's own mass 2.031e+05 kg; [3][3] 1.1e+08 kg m^2,
    [4][4] 1.1e+08 kg m^2 below the uniform-rod tilt inertia m L^2/12 =
    1.693e+08 kg m^2: it cannot be own + added mass, so the load's modes come out
    too fast".
    """
    findings = load_mass_findings(model, immersion_m)
    if not findings:
        return ''
    key = ('load.total_mass_matrix' if model.load_added_mass is None
           else 'load total mass matrix (own + added)')
    parts = []
    for translation, what in ((True, "the load's own mass"),
                              (False, 'the uniform-rod tilt inertia m L^2/12 =')):
        group = [f for f in findings if (f.index < 3) == translation]
        if group:
            entries = ', '.join(f'[{f.index}][{f.index}] {f.value:.3g} {f.unit}' for f in group)
            parts.append(f'{entries} below {what} {group[0].bound:.4g} {group[0].unit}')
    return (f'{key} {"; ".join(parts)}: it cannot be own + added mass, so the load\'s '
            f'modes come out too fast')


def _total_at(model: CraneModel, immersion_m: Optional[float]) -> np.ndarray:
    if model.load_added_mass is None:
        return model.load_mass_matrix
    if immersion_m is None:
        try:
            immersion_m = float(geometry(model, 180.0).immersion_m[0])
        except ConfigurationError:
            immersion_m = 0.0
    return load_mass_matrices(model, immersion_m)[0]
