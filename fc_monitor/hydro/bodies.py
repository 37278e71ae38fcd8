"""
Radiation coefficients of simple bodies with Capytaine: a box barge and a vertical cylinder.

Capytaine (the optional extra ``hydro``) is imported inside the functions, so
the rest of the package never needs it. Each body is meshed below the still
water line with reflection symmetry about xOz and yOz, given a lid just below
the free surface against irregular frequencies, and solved for the six
rigid-body radiation problems over a frequency grid and at infinite frequency,
rotations about the centre of the waterplane (0, 0, 0).
"""

from dataclasses import dataclass
import logging
import math
from typing import Callable, Optional

from fc_monitor.errors import HydroError
from fc_monitor.hydro.readers import CAPYTAINE_DOFS, hydro_data_from_dataset
from fc_monitor.hydro.retardation import HydroData
import numpy as np

#: what to tell a user without the extra
INSTALL_HINT = 'the hydro commands need Capytaine and xarray: pip install .[hydro]'

#: callback(done, total) after each frequency
Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class SolveSettings:
    """
    Mesh and frequency grid of one Capytaine run.

    Attributes
    ----------
    omega_max_rad_s : float
        Largest finite frequency, rad/s.
    n_omega : int
        Number of finite frequencies, evenly spaced from omega_max / n_omega.
    panel_size_m : float
        Target panel edge, m.
    rho_kg_m3 : float
        Water density, kg/m^3.
    gravity_m_s2 : float
        g, m/s^2.

    """

    omega_max_rad_s: float
    n_omega: int
    panel_size_m: float
    rho_kg_m3: float = 1025.0
    gravity_m_s2: float = 9.81

    @property
    def omega_rad_s(self) -> np.ndarray:
        """Return the finite frequencies of the grid, rad/s."""
        return np.linspace(self.omega_max_rad_s / self.n_omega, self.omega_max_rad_s,
                           self.n_omega)


def default_settings(draught_m: float, size_m: float, rho_kg_m3: float = 1025.0,
                     gravity_m_s2: float = 9.81) -> SolveSettings:
    """
    Choose a grid for a body of the given draught and horizontal size.

    omega_max = sqrt(g / T): there k T = 1 and the damping of heave, roll and
    pitch has fallen to a few percent of its peak (e^(-2 k T)), so the fitted
    tail carries little; 20 frequencies (t_c = 20 pi / omega_max); panels of
    a sixth of the shortest wavelength, but not more than about 600 panels on
    the widest face.
    """
    if not (draught_m > 0 and size_m > 0):
        raise HydroError(f'draught {draught_m} m and size {size_m} m must be positive')
    w_max = math.sqrt(gravity_m_s2 / draught_m)
    wavelength = 2.0 * math.pi * gravity_m_s2 / w_max ** 2
    panel = max(wavelength / 6.0, size_m / 40.0)
    return SolveSettings(w_max, 20, panel, rho_kg_m3, gravity_m_s2)


def _capytaine():
    try:
        import capytaine as cpt
        import xarray  # noqa: F401 - Capytaine's datasets
    except ImportError as err:
        raise HydroError(INSTALL_HINT) from err
    logging.getLogger('capytaine').setLevel(logging.ERROR)
    return cpt


def _even(n: float) -> int:
    return max(2, 2 * int(math.ceil(n / 2.0)))


def box_barge_mesh(length_m: float, breadth_m: float, draught_m: float, panel_size_m: float):
    """
    Return the Capytaine hull (no deck) and lid meshes of a box barge.

    Parameters
    ----------
    length_m : float
        Length L along x, m.
    breadth_m : float
        Breadth B along y, m.
    draught_m : float
        Draught T, m.
    panel_size_m : float
        Target panel edge, m.

    Returns
    -------
    tuple
        (hull mesh, lid mesh), both symmetric about xOz and yOz.

    """
    for name, v in (('length', length_m), ('breadth', breadth_m), ('draught', draught_m),
                    ('panel size', panel_size_m)):
        if not (math.isfinite(v) and v > 0):
            raise HydroError(f'box {name} {v!r} m must be a positive number')
    cpt = _capytaine()
    res = (_even(length_m / panel_size_m), _even(breadth_m / panel_size_m),
           max(1, int(math.ceil(draught_m / panel_size_m))))
    hull = cpt.mesh_parallelepiped(size=(length_m, breadth_m, draught_m),
                                   center=(0.0, 0.0, -draught_m / 2.0), resolution=res,
                                   missing_sides={'top'}, reflection_symmetry=True,
                                   name='box barge')
    return hull, hull.generate_lid(z=-0.01 * draught_m)


def vertical_cylinder_mesh(diameter_m: float, immersed_length_m: float, panel_size_m: float):
    """
    Return the Capytaine hull and lid meshes of a vertical cylinder piercing the surface.

    Parameters
    ----------
    diameter_m : float
        Diameter D, m.
    immersed_length_m : float
        Immersed length d (bottom at z = -d), m.
    panel_size_m : float
        Target panel edge, m.

    Returns
    -------
    tuple
        (hull mesh: wall and bottom disk, lid mesh).

    """
    for name, v in (('diameter', diameter_m), ('immersed length', immersed_length_m),
                    ('panel size', panel_size_m)):
        if not (math.isfinite(v) and v > 0):
            raise HydroError(f'cylinder {name} {v!r} m must be a positive number')
    cpt = _capytaine()
    r = diameter_m / 2.0
    n_theta = max(16, 4 * int(math.ceil(math.pi * diameter_m / panel_size_m / 4.0)))
    n_z = max(2, int(math.ceil(immersed_length_m / panel_size_m)))
    n_r = max(2, int(math.ceil(r / panel_size_m)))
    full = cpt.mesh_vertical_cylinder(length=2.0 * immersed_length_m, radius=r,
                                      center=(0.0, 0.0, 0.0), resolution=(n_r, n_theta, 2 * n_z),
                                      reflection_symmetry=True, name='vertical cylinder')
    hull = full.immersed_part()
    return hull, hull.generate_lid(z=-0.01 * immersed_length_m)


def solve_radiation(hull, lid, settings: SolveSettings, name: str = 'body',
                    progress: Optional[Progress] = None) -> HydroData:
    """
    Solve the six radiation problems at every frequency of the grid and at omega = inf.

    Parameters
    ----------
    hull : capytaine mesh
        Wetted surface (below z = 0).
    lid : capytaine mesh
        Interior free-surface lid (irregular-frequency removal).
    settings : SolveSettings
        Frequencies and water.
    name : str
        Name of the body in messages.
    progress : callable, optional
        Called as ``progress(done, total)`` after each frequency.

    Returns
    -------
    HydroData
        About (0, 0, 0), the centre of the waterplane; ``added_mass_inf`` is
        Capytaine's direct infinite-frequency solution.

    """
    cpt = _capytaine()
    body = cpt.FloatingBody(mesh=hull, lid_mesh=lid, name=name,
                            dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)))
    solver = cpt.BEMSolver()
    omegas = list(settings.omega_rad_s) + [np.inf]
    results = []
    for k, omega in enumerate(omegas):
        problems = [cpt.RadiationProblem(body=body, radiating_dof=dof, omega=float(omega),
                                         rho=settings.rho_kg_m3, g=settings.gravity_m_s2,
                                         water_depth=np.inf)
                    for dof in CAPYTAINE_DOFS]
        results += solver.solve_all(problems, progress_bar=False)
        if progress is not None:
            progress(k + 1, len(omegas))
    ds = cpt.assemble_dataset(results, hydrostatics=False)
    return hydro_data_from_dataset(ds, source=f'capytaine ({name})')


def box_barge(length_m: float, breadth_m: float, draught_m: float,
              settings: Optional[SolveSettings] = None,
              progress: Optional[Progress] = None) -> HydroData:
    """
    Return Capytaine's radiation coefficients of a box barge (see :func:`solve_radiation`).

    Parameters
    ----------
    length_m : float
        Length, m.
    breadth_m : float
        Breadth, m.
    draught_m : float
        Draught, m.
    settings : SolveSettings, optional
        Grid and mesh (default :func:`default_settings`).
    progress : callable, optional
        ``progress(done, total)`` after each frequency.

    Returns
    -------
    HydroData
        About the centre of the waterplane.

    """
    settings = settings or default_settings(draught_m, max(length_m, breadth_m))
    hull, lid = box_barge_mesh(length_m, breadth_m, draught_m, settings.panel_size_m)
    return solve_radiation(hull, lid, settings, 'box barge', progress)


def vertical_cylinder(diameter_m: float, immersed_length_m: float,
                      settings: Optional[SolveSettings] = None,
                      progress: Optional[Progress] = None) -> HydroData:
    """
    Return Capytaine's radiation coefficients of a surface-piercing vertical cylinder.

    Parameters
    ----------
    diameter_m : float
        Diameter, m.
    immersed_length_m : float
        Immersed length, m.
    settings : SolveSettings, optional
        Grid and mesh (default :func:`default_settings` with the smaller of
        immersed length and diameter as draught, panels of at most D / 4).
    progress : callable, optional
        ``progress(done, total)`` after each frequency.

    Returns
    -------
    HydroData
        About the centre of the waterplane.

    """
    if settings is None:
        settings = default_settings(min(immersed_length_m, diameter_m), immersed_length_m)
        settings = SolveSettings(settings.omega_max_rad_s, settings.n_omega,
                                 min(settings.panel_size_m, diameter_m / 4.0),
                                 settings.rho_kg_m3, settings.gravity_m_s2)
    hull, lid = vertical_cylinder_mesh(diameter_m, immersed_length_m, settings.panel_size_m)
    return solve_radiation(hull, lid, settings, 'vertical cylinder', progress)
