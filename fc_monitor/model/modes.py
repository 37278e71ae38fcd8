"""
Natural frequencies and mode shapes: the eigenproblem C phi = omega^2 M phi.

C is not symmetric in the paper's formulation, so a general eigensolver is used
on M^-1 C (M is symmetric positive definite) in every formulation, batched over
configurations with numpy. Rigid-body modes (omega = 0: barge surge, sway and yaw without mooring,
the load's yaw) are separated by :data:`RIGID_BODY_PERIOD_S`. Each remaining
mode gets a unit-norm real shape and a label from where its kinetic energy sits.
"""

from dataclasses import dataclass
from typing import NamedTuple, Optional, Tuple

from fc_monitor.errors import SolverError
from fc_monitor.model.configuration import Configuration, Geometry, geometry
from fc_monitor.model.matrices import (ACTIVE_DOFS, DOF_NAMES, load_transform, mass_matrix,
                                       resolve_formulation, stiffness_matrix)
from fc_monitor.model.modelfile import CraneModel, FORMULATIONS  # noqa: F401 - re-exported
import numpy as np

#: A mode is rigid-body (free drift) when its period is longer than this, i.e. when
#: |omega^2| < (2 pi / RIGID_BODY_PERIOD_S)^2; omega^2 below minus that is an
#: instability. Waves carry their energy at periods of about 3 to 30 s, so nothing
#: slower matters for resonance. In the paper's formulation the zero modes come out at
#: round-off (omega^2 ~ 1e-17 (rad/s)^2 on the example), in the consistent one too
#: (a rigid yaw of the whole crane costs no energy there); the symmetric formulation
#: turns the barge's free yaw into a slightly negative omega^2 (about -3e-4 at slew
#: 180 deg, model.md: the two differ in the near-zero modes), which this floor
#: (9.9e-4) also holds. A mooring's slow-drift modes slower than 200 s count as
#: rigid-body. A threshold relative to the largest eigenvalue would not do: a stiff
#: barge would then swallow a long pendulum.
RIGID_BODY_PERIOD_S = 200.0
#: Imaginary parts of omega^2 beyond this fraction of max |omega^2| are not round-off.
IMAGINARY_TOLERANCE = 1e-8

_ACTIVE_ROWS = ACTIVE_DOFS[:, None]
_ACTIVE_NAMES = tuple(DOF_NAMES[i] for i in ACTIVE_DOFS)

#: Mode labels, indexed by the codes of :attr:`ModeBatch.label_codes`.
LABELS = (
    'barge surge', 'barge sway', 'barge heave', 'barge roll', 'barge pitch', 'barge yaw',
    'load yaw', 'load heave',
    'load pendulum, longitudinal', 'load pendulum, transverse',
    'wire-load counter-swing, longitudinal', 'wire-load counter-swing, transverse',
)


class Mode(NamedTuple):
    """One non-zero natural mode of the crane-load system."""

    omega_rad_s: float            # natural frequency, rad/s
    period_s: float               # natural period 2 pi / omega, s
    zeta: float                   # damping ratio, fraction of critical
    label: str                    # what an operator sees moving, e.g. 'barge roll'
    shape: np.ndarray             # (12,) unit norm, largest-magnitude entry positive
    dominant_dofs: Tuple[str, ...]  # coordinates holding most of the kinetic energy
    barge_energy_fraction: float  # share of the mode's kinetic energy in the barge


@dataclass(frozen=True)
class ModalResult:
    """The modes of one configuration and what entered its matrices."""

    slew_deg: float
    wire_length_m: float
    immersion_m: float
    formulation: str
    rigid_body_modes: int
    modes: Tuple[Mode, ...]       # ascending omega
    mass_matrix: np.ndarray       # (11, 11), wire twist dropped
    stiffness_matrix: np.ndarray  # (11, 11)
    inputs: dict                  # M_C, C_C, M_L, C_L11, p_C, p_W, p_L, p_LB, G_L, F_LB0

    @property
    def omega_rad_s(self) -> np.ndarray:
        """Natural frequencies of the non-zero modes, rad/s, ascending."""
        return np.array([m.omega_rad_s for m in self.modes])


@dataclass(frozen=True)
class ModeBatch:
    """
    The modes of N configurations solved together (arrays, no per-mode objects).

    k is the number of non-zero modes, the same for every configuration.
    """

    model: CraneModel
    geometry: Geometry
    formulation: str
    rigid_body_modes: int
    omega_rad_s: np.ndarray       # (N, k) ascending per configuration
    shapes: np.ndarray            # (N, k, 12) unit norm, largest entry positive
    zeta: np.ndarray              # (k,)
    label_codes: np.ndarray       # (N, k) indices into LABELS
    barge_energy_fraction: np.ndarray  # (N, k)
    mass_matrix: np.ndarray       # (N, 11, 11)
    stiffness_matrix: np.ndarray  # (N, 11, 11)

    def __len__(self) -> int:
        return self.omega_rad_s.shape[0]

    def result(self, i: int = 0) -> ModalResult:
        """Return the :class:`ModalResult` of configuration ``i``, with labelled modes."""
        geo, model = self.geometry, self.model
        m = self.mass_matrix[i]
        phi = self.shapes[i][:, ACTIVE_DOFS]                 # (k, 11)
        m_phi = phi @ m
        share = phi * m_phi / (phi * m_phi).sum(axis=1, keepdims=True)
        top = np.argsort(-share, axis=1)[:, :3]
        kept = (share[np.arange(len(top))[:, None], top] >= 0.1).tolist()
        names = [[_ACTIVE_NAMES[o] for o, keep in zip(row, keep_row) if keep]
                 for row, keep_row in zip(top.tolist(), kept)]
        omegas = self.omega_rad_s[i].tolist()
        zetas = self.zeta.tolist()
        fractions = self.barge_energy_fraction[i].tolist()
        codes = self.label_codes[i].tolist()
        shapes = self.shapes[i]
        modes = tuple(
            Mode(omega, 2.0 * np.pi / omega, zetas[j], LABELS[codes[j]], shapes[j],
                 tuple(names[j]), fractions[j])
            for j, omega in enumerate(omegas))
        cl11 = np.zeros((3, 3))
        cl11[2, 2] = geo.load_heave_stiffness_n_m[i]
        inputs = {
            'M_C': model.barge_mass_matrix, 'C_C': model.barge_stiffness_matrix,
            'M_L': geo.load_mass_matrix[i], 'C_L11': cl11,
            'p_C': geo.p_C[i], 'p_W': geo.p_W[i], 'p_L': geo.p_L[i], 'p_LB': geo.p_LB[i],
            'G_L': geo.G_L[i], 'F_LB0': geo.F_LB0[i],
        }
        return ModalResult(slew_deg=float(geo.slew_deg[i]),
                           wire_length_m=float(geo.wire_length_m[i]),
                           immersion_m=float(geo.immersion_m[i]), formulation=self.formulation,
                           rigid_body_modes=self.rigid_body_modes, modes=modes,
                           mass_matrix=m, stiffness_matrix=self.stiffness_matrix[i],
                           inputs=inputs)


def solve(model: CraneModel, configuration: Optional[Configuration] = None,
          formulation: Optional[str] = None) -> ModalResult:
    """
    Natural frequencies and labelled modes of one crane configuration.

    Parameters
    ----------
    model : CraneModel
        Barge, crane and load.
    configuration : Configuration, optional
        Slew, wire length, immersion; default slew 180 deg (boom over the stern)
        with the model's default wire length.
    formulation : {'paper', 'symmetric', 'consistent'}, optional
        The stiffness formulation (:func:`fc_monitor.model.matrices.stiffness_matrix`);
        default: the model file's (``model.formulation``).

    """
    configuration = configuration or Configuration()
    geo = geometry(model, configuration.slew_deg, configuration.wire_length_m,
                   configuration.immersion_m)
    return solve_batch(model, geo, formulation).result(0)


def solve_batch(model: CraneModel, geo: Geometry,
                formulation: Optional[str] = None) -> ModeBatch:
    """
    Solve the eigenproblem for every configuration of ``geo`` at once.

    ``formulation`` as for :func:`solve` (None: the model file's).

    Raises
    ------
    SolverError
        A configuration is statically unstable (omega^2 < 0 beyond round-off),
        has complex frequencies or matrices that are not finite, or the number
        of rigid-body modes differs across the batch.
    ValueError
        An unknown formulation.

    """
    formulation = resolve_formulation(model, formulation)
    t_l = load_transform(geo)
    mass = mass_matrix(model, geo, t_l)[:, _ACTIVE_ROWS, ACTIVE_DOFS]
    stiff = stiffness_matrix(model, geo, formulation)[:, _ACTIVE_ROWS, ACTIVE_DOFS]
    bad = ~(np.isfinite(mass).all(axis=(1, 2)) & np.isfinite(stiff).all(axis=(1, 2)))
    if bad.any():
        i = int(np.argmax(bad))
        raise SolverError(
            f'the matrices of slew {geo.slew_deg[i]:g} deg, wire {geo.wire_length_m[i]:g} m are '
            "not finite (a length or angle too far outside the model's range)")
    try:
        lam, vec = np.linalg.eig(np.linalg.solve(mass, stiff))
    except np.linalg.LinAlgError as err:
        raise SolverError(f'the eigenproblem cannot be solved: {err}') from err

    rows = np.arange(len(geo))[:, None]
    order = np.argsort(lam.real, axis=1)
    lam = lam[rows, order]
    vec = vec[rows, :, order]                 # (N, modes, coordinates), ascending omega
    n_rigid = _count_rigid_body_modes(lam, vec, geo)
    omega = np.sqrt(lam.real[:, n_rigid:])
    shapes = _real_unit_shapes(vec[:, n_rigid:, :])
    codes, barge_fraction = _labels(model, geo, t_l, shapes)
    return ModeBatch(model=model, geometry=geo, formulation=formulation,
                     rigid_body_modes=n_rigid, omega_rad_s=omega, shapes=shapes,
                     zeta=model.zeta(omega.shape[1]), label_codes=codes,
                     barge_energy_fraction=barge_fraction, mass_matrix=mass,
                     stiffness_matrix=stiff)


def accepted(model: CraneModel, geo: Geometry, formulation: Optional[str] = None) -> np.ndarray:
    """
    Return which configurations :func:`solve_batch` accepts, each on its own: (N,) bool.

    The same tests without raising: finite matrices, omega^2 real and not negative
    beyond round-off (:func:`_count_rigid_body_modes`' tolerances); the number of
    rigid-body modes may differ from one configuration to the next.
    """
    formulation = resolve_formulation(model, formulation)
    t_l = load_transform(geo)
    mass = mass_matrix(model, geo, t_l)[:, _ACTIVE_ROWS, ACTIVE_DOFS]
    stiff = stiffness_matrix(model, geo, formulation)[:, _ACTIVE_ROWS, ACTIVE_DOFS]
    ok = np.isfinite(mass).all(axis=(1, 2)) & np.isfinite(stiff).all(axis=(1, 2))
    if not ok.any():
        return ok
    lam = np.full((len(geo), mass.shape[1]), np.nan, dtype=complex)
    try:
        lam[ok] = np.linalg.eigvals(np.linalg.solve(mass[ok], stiff[ok]))
    except np.linalg.LinAlgError:
        return np.zeros(len(geo), dtype=bool)
    tol = (2.0 * np.pi / RIGID_BODY_PERIOD_S) ** 2
    scale = np.abs(lam).max(axis=1, keepdims=True)
    real = ~(np.abs(lam.imag) > np.maximum(IMAGINARY_TOLERANCE * scale, tol)).any(axis=1)
    return ok & real & ~(lam.real < -tol).any(axis=1)


def _count_rigid_body_modes(lam: np.ndarray, vec: np.ndarray, geo: Geometry) -> int:
    """
    Check sorted eigenvalues omega^2 (N, 11) and count the zero ones.

    ``vec`` (N, 11, 11) holds the eigenvectors as rows, in the same order.

    Raises SolverError for complex or negative omega^2 beyond round-off, and when
    the count differs across the batch.
    """
    tol = (2.0 * np.pi / RIGID_BODY_PERIOD_S) ** 2
    if np.iscomplexobj(lam):
        scale = np.abs(lam).max(axis=1, keepdims=True)
        complex_ = np.abs(lam.imag) > np.maximum(IMAGINARY_TOLERANCE * scale, tol)
        if complex_.any():
            i, j = np.argwhere(complex_)[0]
            raise SolverError(
                f'complex natural frequency (omega^2 = {lam[i, j]:.4g}) at slew '
                f'{geo.slew_deg[i]:g} deg, wire {geo.wire_length_m[i]:g} m: the stiffness '
                f'is not conservative enough for free vibration; try --formulation consistent')
        lam = lam.real
    if lam[:, 0].min() < -tol:
        unstable = lam < -tol
        if unstable.any():
            i, j = np.argwhere(unstable)[0]
            dof = DOF_NAMES[ACTIVE_DOFS[int(np.abs(vec[i, j]).argmax())]]
            raise SolverError(
                f'statically unstable at slew {geo.slew_deg[i]:g} deg, wire '
                f'{geo.wire_length_m[i]:g} m, immersion {geo.immersion_m[i]:.2f} m: omega^2 = '
                f'{lam[i, j]:.4g} (rad/s)^2 < 0 in a mode dominated by {dof}; the weight and '
                f'buoyancy of the load take away more stability than the system has there')
    counts = (lam <= tol).sum(axis=1)
    n_rigid = int(counts[0])
    if len(counts) > 1 and not (counts == n_rigid).all():
        j = int(np.argmax(counts != n_rigid))
        raise SolverError(
            f'the number of rigid-body modes changes across the batch ({n_rigid} at slew '
            f'{geo.slew_deg[0]:g} deg, {counts[j]} at {geo.slew_deg[j]:g} deg)')
    return n_rigid


def _real_unit_shapes(vec: np.ndarray) -> np.ndarray:
    """(N, k, 11) eigenvectors -> (N, k, 12) real, unit norm, largest entry positive."""
    n, k, _ = vec.shape
    big = vec.reshape(n * k, -1)[np.arange(n * k), np.abs(vec).argmax(axis=2).ravel()]
    v = (vec * (np.abs(big) / big).reshape(n, k, 1)).real   # largest entry real, > 0
    shapes = np.zeros(v.shape[:2] + (12,))
    shapes[:, :, ACTIVE_DOFS] = v                            # wire twist stays 0
    return shapes / np.sqrt((shapes * shapes).sum(axis=2, keepdims=True))


def _labels(model: CraneModel, geo: Geometry, t_l: np.ndarray, shapes: np.ndarray):
    """
    Label codes (N, k) and barge kinetic-energy fraction (N, k) of each mode.

    The barge's share of the kinetic energy q_C^T M^C q_C against the load's
    q_L^T M^L q_L decides between a barge mode (named after the barge
    coordinate with most energy) and a load mode. A load mode swinging mostly
    fore-aft (x, about y) is longitudinal, else transverse; wire and load turning
    the same way is the pendulum, opposite ways the counter-swing (as the two
    modes of a double pendulum).
    """
    m_c, m_l = model.barge_mass_matrix, geo.load_mass_matrix      # (6, 6), (N, 6, 6)
    q_c = shapes[:, :, 0:6]                                  # (N, k, 6)
    q_l = shapes @ t_l.transpose(0, 2, 1)                    # (N, k, 6)
    e_c = ((q_c @ m_c) * q_c).sum(axis=2)
    e_l = ((q_l @ m_l) * q_l).sum(axis=2)
    barge_fraction = e_c / (e_c + e_l)

    e = np.diagonal(m_l, axis1=1, axis2=2)[:, None, :] * q_l * q_l   # (N, k, 6) by axis
    e_long = e[..., 0] + e[..., 4]
    e_trans = e[..., 1] + e[..., 3]
    longitudinal = e_long >= e_trans
    wire = np.where(longitudinal, shapes[..., 7], shapes[..., 6])   # about y / about x
    load = np.where(longitudinal, shapes[..., 10], shapes[..., 9])
    counter = (wire * load < 0.0) & (np.abs(load) > 1e-3 * np.abs(wire))   # a point mass: no tilt
    swing_e = np.maximum(e_long, e_trans)
    codes = 8 + 2 * counter + ~longitudinal                 # the swings
    codes[e[..., 2] > swing_e] = 7                           # load heave
    codes[(e[..., 5] > swing_e) & (e[..., 5] > e[..., 2])] = 6   # load yaw
    barge = barge_fraction >= 0.5
    codes[barge] = np.argmax(np.diagonal(m_c) * q_c * q_c, axis=2)[barge]
    return codes, barge_fraction
