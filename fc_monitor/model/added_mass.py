"""
The load's added mass as it goes into the water: M^L(d) = own + A(d).

A pile lowered into the sea gains added mass with its immersed length d. The model
file either fixes the load's total mass matrix (the paper's Annex A) or gives its
own mass and A(d) by immersion: a table interpolated linearly, or strip theory for
a vertical circular cylinder hung from its top (CG at mid-length).
"""

from fc_monitor.model.modelfile import CraneModel
import numpy as np


def strip_theory_added_mass(immersion_m, diameter_m: float, length_m: float,
                            rho_kg_m3: float) -> np.ndarray:
    """
    Return the added mass of a vertical cylinder immersed by d, about its centre of gravity.

    Parameters
    ----------
    immersion_m : array_like, shape (N,)
        Immersed length d of the cylinder, m (0 to its length).
    diameter_m : float
        Diameter D, m.
    length_m : float
        Length L, m; the centre of gravity is at mid-length, the foot at -L/2.
    rho_kg_m3 : float
        Water density.

    Returns
    -------
    ndarray, shape (N, 6, 6)
        Strip theory with the two-dimensional lateral added mass of a circle,
        m_a = rho pi D^2 / 4 per metre (C_a = 1), integrated over the immersed part
        z in [-L/2, -L/2 + d]: A11 = A22 = m_a d, A15 = -A24 = m_a int z dz,
        A44 = A55 = m_a int z^2 dz (a sideways motion x of a point at height z from a
        rotation about y is +z), and rho D^3 / 6 in heave (one side of the foot's
        disc; zero when the cylinder is clear of the water). No yaw added mass.

    """
    d = np.atleast_1d(np.asarray(immersion_m, dtype=float))
    m_a = rho_kg_m3 * np.pi * diameter_m ** 2 / 4.0
    z1 = -length_m / 2.0
    z2 = z1 + d
    first = m_a * (z2 ** 2 - z1 ** 2) / 2.0
    second = m_a * (z2 ** 3 - z1 ** 3) / 3.0
    a = np.zeros(d.shape + (6, 6))
    a[:, 0, 0] = a[:, 1, 1] = m_a * d
    a[:, 2, 2] = np.where(d > 0.0, rho_kg_m3 * diameter_m ** 3 / 6.0, 0.0)
    a[:, 0, 4] = a[:, 4, 0] = first
    a[:, 1, 3] = a[:, 3, 1] = -first
    a[:, 3, 3] = a[:, 4, 4] = second
    return a


def load_mass_matrices(model: CraneModel, immersion_m) -> np.ndarray:
    """
    Return the load's total mass matrix M^L at each immersion, shape (N, 6, 6).

    A fixed ``load.total_mass_matrix`` is the same at every immersion; with
    ``load.added_mass`` it is the own mass plus A(d) from the table or strip theory.
    """
    d = np.atleast_1d(np.asarray(immersion_m, dtype=float))
    added = model.load_added_mass
    if added is None:
        return np.broadcast_to(model.load_mass_matrix, d.shape + (6, 6))
    if added.method == 'table':
        flat = added.matrices.reshape(len(added.immersion_m), 36)
        a = np.stack([np.interp(d, added.immersion_m, flat[:, j]) for j in range(36)],
                     axis=-1).reshape(d.shape + (6, 6))
    else:
        a = strip_theory_added_mass(d, added.diameter_m, model.load_length_m,
                                    model.water_density_kg_m3)
    return added.own_mass_matrix + a
