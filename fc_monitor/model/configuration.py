"""
Crane configuration (slew, wire length, immersion) to the paper's position vectors.

The crane's state at sea is two numbers, the slew angle and the paid-out wire
length; the position vectors p^C, p^W, p^L, p^LB and the load's weight and
initial buoyancy of OMAE2011-49303 (Fig. 1, eqs. 9-10) follow from them and the
model file. Functions take arrays of configurations (a batch) so that one code
path serves a single recompute and a sweep of thousands of angles.
"""

from dataclasses import dataclass
from typing import Optional

from fc_monitor.errors import ConfigurationError
from fc_monitor.model.added_mass import load_mass_matrices
from fc_monitor.model.modelfile import CraneModel
import numpy as np


@dataclass(frozen=True)
class Configuration:
    """
    One crane configuration, as an operator would state it.

    Attributes
    ----------
    slew_deg : float
        Slew angle of the boom, degrees; 0 = over the bow, 90 = over port.
        Any real value; it is taken modulo 360.
    wire_length_m : float or None
        Wire paid out from boom tip to hook, m; None = the model's default.
    immersion_m : float or None
        Immersed length of the load, m; None = from geometry (or the model's
        override).

    """

    slew_deg: float = 180.0
    wire_length_m: Optional[float] = None
    immersion_m: Optional[float] = None


@dataclass(frozen=True)
class Geometry:
    """
    The paper's position vectors and forces for a batch of N configurations.

    All arrays have a leading batch axis of length N; vectors are (N, 3) in the
    barge frame relative to the point named in model.md.
    """

    slew_deg: np.ndarray          # (N,) as given, not wrapped
    wire_length_m: np.ndarray     # (N,)
    immersion_m: np.ndarray       # (N,) immersed length of the load
    p_C: np.ndarray               # (N, 3) boom tip P^C relative to CG^C
    p_W: np.ndarray               # (N, 3) hook P^L relative to P^C: (0, 0, -l)
    p_L: np.ndarray               # (N, 3) hook P^L relative to CG^L
    p_LB: np.ndarray              # (N, 3) centre of buoyancy relative to CG^L
    G_L: np.ndarray               # (N, 3) load weight, N
    F_LB0: np.ndarray             # (N, 3) initial buoyancy of the load, N
    load_heave_stiffness_n_m: np.ndarray  # (N,) rho g A_WL while the load pierces the surface
    load_mass_matrix: np.ndarray  # (N, 6, 6) M^L, own + added mass at this immersion

    def __len__(self) -> int:
        return len(self.slew_deg)


def geometry(model: CraneModel, slew_deg, wire_length_m=None,
             immersion_m: Optional[float] = None) -> Geometry:
    """
    Position vectors and forces of the load for a batch of configurations.

    Parameters
    ----------
    model : CraneModel
        Barge, crane and load.
    slew_deg : array_like, shape (N,) or scalar
        Slew angles, degrees (0 = bow, 90 = port).
    wire_length_m : array_like, shape (N,), scalar or None
        Wire lengths, m; None = the model's default.
    immersion_m : float or None
        Immersed length of the load; None = the model's override if any, else
        from geometry: d = clamp(-(z_tip - l - p^L_z - L/2), 0, L) for a uniform
        pile hung from its top (model.md, "Configuration of a working crane").

    Raises
    ------
    ConfigurationError
        A slew or wire length that is not finite, a wire that is not positive or
        that would put the hook under still water, an immersion outside [0, L], or
        a load whose buoyancy reaches its weight (the wire would go slack).

    """
    slew = np.array(slew_deg, dtype=float, ndmin=1)
    if wire_length_m is None:
        wire_length_m = model.default_wire_length_m
    wire = np.array(wire_length_m, dtype=float, ndmin=1)
    if wire.shape != slew.shape:
        wire = np.broadcast_to(wire, slew.shape).copy()
    n = slew.shape[0]
    if not (np.isfinite(slew).all() and np.isfinite(wire).all()):
        _check_finite(slew, 'slew angle', 'deg')
        _check_finite(wire, 'wire length', 'm')
    if (wire <= 0.0).any():
        bad = wire[np.argmax(wire <= 0.0)]
        raise ConfigurationError(f'wire length {bad:g} m is not positive; the wire is paid '
                                 f'out from the boom tip to the hook')

    s = np.radians(slew)
    x0, y0 = model.slew_axis_m
    p_C = np.empty((n, 3))
    p_C[:, 0] = x0 + model.tip_radius_m * np.cos(s)
    p_C[:, 1] = y0 + model.tip_radius_m * np.sin(s)
    p_C[:, 2] = model.tip_height_m
    p_W = np.zeros((n, 3))
    p_W[:, 2] = -wire

    z_tip = model.cg_height_above_water_m + model.tip_height_m  # m above still water
    z_hook = z_tip - wire
    if (z_hook < 0.0).any():
        i = int(np.argmax(z_hook < 0.0))
        raise ConfigurationError(
            f'wire length {wire[i]:g} m puts the hook {-z_hook[i]:.2f} m under still water; '
            f'the model holds while the load pierces the surface or hangs clear of it '
            f'(wire length <= {z_tip:.3f} m)')

    L = model.load_length_m
    p_L = np.repeat(model.hook_offset_m[None, :], n, axis=0)
    if immersion_m is None:
        immersion_m = model.immersion_override_m
    if immersion_m is None:
        bottom = z_hook - p_L[:, 2] - L / 2.0    # z of the load's lowest point
        d = np.minimum(np.maximum(-bottom, 0.0), L)
    else:
        d_value = float(immersion_m)
        if not np.isfinite(d_value) or not 0.0 <= d_value <= L:
            raise ConfigurationError(f'immersion {immersion_m!r} m is outside 0 to {L:g} m '
                                     f'(the load length)')
        d = np.full(n, d_value)

    rho_g = model.water_density_kg_m3 * model.gravity_m_s2
    area = model.load_heave_stiffness_n_m / rho_g     # A_WL, m^2
    piercing = (d > 0.0) & (d < L)
    heave_stiffness = np.where(piercing, model.load_heave_stiffness_n_m, 0.0)

    F_LB0 = np.zeros((n, 3))
    if model.buoyancy_override_n is not None:
        F_LB0[:, 2] = model.buoyancy_override_n
    else:
        F_LB0[:, 2] = rho_g * area * d
    if model.centre_of_buoyancy_override_m is not None:
        p_LB = np.repeat(model.centre_of_buoyancy_override_m[None, :], n, axis=0)
    else:
        p_LB = np.zeros((n, 3))
        p_LB[:, 2] = -L / 2.0 + d / 2.0
    G_L = np.zeros((n, 3))
    G_L[:, 2] = -model.load_mass_kg * model.gravity_m_s2

    slack = F_LB0[:, 2] >= -G_L[:, 2]
    if slack.any():
        i = int(np.argmax(slack))
        raise ConfigurationError(
            f"the load's buoyancy {F_LB0[i, 2]:.4g} N at immersion {d[i]:.2f} m reaches its "
            f'weight {-G_L[i, 2]:.4g} N: the wire would go slack')

    return Geometry(slew_deg=slew, wire_length_m=wire, immersion_m=d, p_C=p_C,
                    p_W=p_W, p_L=p_L, p_LB=p_LB, G_L=G_L, F_LB0=F_LB0,
                    load_heave_stiffness_n_m=heave_stiffness,
                    load_mass_matrix=load_mass_matrices(model, d))


def _check_finite(values: np.ndarray, what: str, unit: str) -> None:
    bad = ~np.isfinite(values)
    if np.any(bad):
        i = int(np.argmax(bad))
        where = f' (configuration {i})' if values.size > 1 else ''
        raise ConfigurationError(
            f'{what} {float(values[i])} {unit} is not a finite number{where}')
