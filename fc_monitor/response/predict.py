"""
What a person watches, predicted for a sea: RAOs, statistics, limits, utilisation.

Every response is a linear map of the solved coordinates X (per metre of wave
amplitude), plus for the wire tension a direct term of the wave force on the load.
For a one-sided wave spectrum S(omega) the moments m_n = int omega^n |RAO|^2 S d omega
give the standard deviation sqrt(m0), the zero up-crossing period 2 pi sqrt(m0 / m2)
and the most probable maximum over a duration D (Rayleigh peaks, D / Tz of them)
sqrt(2 m0 ln(D / Tz)). Utilisation = MPM / limit; the allowable Hs of the sea's shape
is the Hs at which the largest utilisation is 1.
"""

from dataclasses import dataclass, field, replace
import difflib
import math
from typing import Any, Mapping, Optional, Sequence, Tuple

from fc_monitor.assessment.alarm import Level
from fc_monitor.assessment.spectrum import summarize, WaveSpectrum
from fc_monitor.environment import STANDARD_GRAVITY_M_S2
from fc_monitor.errors import ConfigurationError
from fc_monitor.model.configuration import Configuration, Geometry, geometry
from fc_monitor.model.matrices import ACTIVE_DOFS, DOF_NAMES, skew
from fc_monitor.model.modelfile import CraneModel
from fc_monitor.model.modes import LABELS, ModeBatch, solve_batch
from fc_monitor.response import system, waves
import numpy as np

#: Names of the responses, in the order of every array and of the JSON list.
RESPONSE_NAMES = ('barge_heave', 'barge_roll', 'barge_pitch', 'tip_x', 'tip_y', 'tip_z',
                  'hook_x', 'hook_y', 'load_tilt_x', 'load_tilt_y', 'wire_tension',
                  'wire_offlead_deg', 'wire_sidelead_deg')
#: Unit of each response (RAOs are per metre of wave amplitude).
RESPONSE_UNITS = ('m', 'deg', 'deg', 'm/s^2', 'm/s^2', 'm/s^2', 'm', 'm', 'deg', 'deg', 'kN',
                  'deg', 'deg')
#: How many responses there are (the rows of every response array).
N_RESPONSES = len(RESPONSE_NAMES)
#: The coordinates of ``dof_rao`` (the eigenproblem's 11, wire twist dropped).
DOF_ORDER = tuple(DOF_NAMES[i] for i in ACTIVE_DOFS)

_DEG = 180.0 / math.pi

#: Default operation duration, s: 3 h, the duration over which a sea state is taken
#: stationary (DNV-RP-C205 3.5.1: 3 to 6 h) and the reference period of weather-
#: restricted marine operations' statistics; a longer operation spans several sea states.
DEFAULT_DURATION_S = 3.0 * 3600.0
#: The barge's viscous roll damping added to radiation damping, fraction of its critical
#: roll damping: potential flow alone under-predicts a barge's roll damping (Chakrabarti,
#: Ocean Eng. 28, 2001), and frequency-domain tools add a linear term to a target share
#: of critical; 5 % is a low (conservative) choice for a box barge. Set it from a roll
#: decay test. Without it, Hs 1 m at Tp 10 s in beam seas rolls this barge 10 deg.
DEFAULT_ROLL_DAMPING_RATIO = 0.05
#: WARN from this utilisation (the issue's default); ERROR at 1.
WARN_UTILISATION = 0.7
#: ERROR from this utilisation: the limit itself.
ERROR_UTILISATION = 1.0


def level_of_utilisation(utilisation: float, warn: float = WARN_UTILISATION,
                         error: float = ERROR_UTILISATION) -> Level:
    """
    Return the level a utilisation calls for: the one rule of every command and the node.

    ERROR at or above ``error``, WARN at or above ``warn``, else OK (a NaN utilisation,
    nothing predicted with a limit, is OK). The node's hysteresis (deadband, off-delay)
    holds a level on top of this; ``response``, ``assess``, ``limits``, the node and
    replay all take the level of a utilisation from here.
    """
    if utilisation >= error:
        return Level.ERROR
    return Level.WARN if utilisation >= warn else Level.OK


#: Headings scanned for the worst one, deg (waves from).
WORST_HEADING_STEP_DEG = 15.0


#: Where a limit comes from (``limit_source`` in every JSON and in ``~/response``'s docs):
#: the model's default, a lift plan, a command-line ``--limit`` or a node parameter.
LIMIT_SOURCES = ('default', 'plan', 'option', 'parameter')


@dataclass(frozen=True)
class Limit:
    """
    One operational limit on a response's most probable maximum.

    ``assumed``: a default the project assumed (no certificate or procedure behind it):
    the text outputs mark it, so that nobody plans with it unawares.
    """

    name: str          # one of RESPONSE_NAMES
    value: float       # in the response's unit; for wire_tension a fraction of static
    unit: str
    reason: str
    source: str = 'default'       # one of LIMIT_SOURCES
    assumed: bool = False


#: The default limits (parameters of :class:`ResponseSettings`). Barge heave, roll and
#: pitch are reported without a limit: the crane's limits come from what hangs from it.
DEFAULT_LIMITS = (
    Limit('tip_x', 0.1 * STANDARD_GRAVITY_M_S2, 'm/s^2',
          'assumed: 0.1 g horizontal at the boom tip pulls the wire 5.7 deg off vertical; '
          'set it from the crane certificate (which usually limits the lead angles)',
          assumed=True),
    Limit('tip_y', 0.1 * STANDARD_GRAVITY_M_S2, 'm/s^2', 'assumed: as tip_x', assumed=True),
    Limit('tip_z', 0.1 * STANDARD_GRAVITY_M_S2, 'm/s^2',
          'assumed: 0.1 g vertical is a dynamic factor of 1.1 on the hook load; set it from '
          "the crane certificate's dynamic factor", assumed=True),
    Limit('hook_x', 1.0, 'm',
          'assumed: hook swing under the boom tip, 1 m positioning tolerance for guiding the '
          'pile into its frame; set it from the lift procedure', assumed=True),
    Limit('hook_y', 1.0, 'm', 'assumed: as hook_x', assumed=True),
    Limit('load_tilt_x', 2.0, 'deg',
          'assumed: load tilt from vertical, 2 deg for the pile to pass its guide; set it '
          'from the lift procedure', assumed=True),
    Limit('load_tilt_y', 2.0, 'deg', 'assumed: as load_tilt_x', assumed=True),
    Limit('wire_tension', 0.9, 'fraction of static tension',
          'slack criterion: the dynamic tension stays below 0.9 of the static tension, so '
          'the wire never goes slack (snap loads follow slack)'),
    Limit('wire_offlead_deg', 6.0, 'deg',
          "assumed: the wire's angle to the boom in the boom's vertical plane; 6 deg, no "
          "public source confirmed; set it from the crane certificate's off-lead",
          assumed=True),
    Limit('wire_sidelead_deg', 4.0, 'deg',
          "assumed: the wire's angle to the boom across the boom's plane; 4 deg (about the "
          'swing the 1 m hook limit allows on 14 m of wire), no public source confirmed; '
          "set it from the crane certificate's side-lead", assumed=True),
)

#: The largest limit each unit takes (a larger one is a unit mix-up): the wire tension's
#: is a fraction of the static tension (1: the wire goes slack).
MAX_LIMIT = {'m': 100.0, 'deg': 90.0, 'm/s^2': 100.0, 'kN': 1.0}


def limit_unit(name: str) -> str:
    """Return the unit a limit on response ``name`` is given in (wire_tension: a fraction)."""
    unit = RESPONSE_UNITS[RESPONSE_NAMES.index(name)]
    return 'fraction of static tension' if name == 'wire_tension' else unit


def check_limit(name: str, value: Any, where: str = '') -> float:
    """
    Return a limit's value, or refuse it in one sentence (the name's nearest, or the range).

    Raises
    ------
    ConfigurationError
        ``name`` is no response (the nearest named), or ``value`` is not a number in
        (0, :data:`MAX_LIMIT` of its unit].

    """
    if name not in RESPONSE_NAMES:
        near = difflib.get_close_matches(str(name), RESPONSE_NAMES, n=1, cutoff=0.5)
        hint = f'; did you mean {near[0]!r}?' if near else \
            f'; the responses are {", ".join(RESPONSE_NAMES)}'
        raise ConfigurationError(f'limit {str(name)[:64]!r}{where} is not a response{hint}')
    top = MAX_LIMIT[RESPONSE_UNITS[RESPONSE_NAMES.index(name)]]
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    number = float(value) if ok else math.nan
    if not (math.isfinite(number) and 0.0 < number <= top):
        shown = f'{value!r}'[:64]
        raise ConfigurationError(
            f'limit {name} = {shown}{where} is refused: expected a number above 0 and at '
            f'most {top:g} {limit_unit(name)}')
    return number


def with_limits(limits: Tuple[Limit, ...], values: Mapping[str, float], source: str,
                reason: str) -> Tuple[Limit, ...]:
    """
    Return ``limits`` with those of ``values`` (response name -> value) set from ``source``.

    Each value is checked (:func:`check_limit`); a response without a limit gains one.
    The order is RESPONSE_NAMES'.
    """
    by_name = {lim.name: lim for lim in limits}
    for name, value in values.items():
        by_name[name] = Limit(name, check_limit(name, value), limit_unit(name), reason,
                              source=source, assumed=False)
    return tuple(by_name[n] for n in RESPONSE_NAMES if n in by_name)


def limit_of(settings: 'ResponseSettings', name: str) -> Optional[Limit]:
    """Return the limit on response ``name`` (None: it has none)."""
    return next((lim for lim in settings.limits if lim.name == name), None)


@dataclass(frozen=True)
class ResponseSettings:
    """
    Parameters of a prediction, each with its default's reason in docs/response.md.

    Attributes
    ----------
    duration_s : float
        Duration of the operation for the most probable maximum, s (3 h).
    extra_zeta : float
        Modal damping ratio added on the undamped modes (0: only radiation, drag and roll).
    roll_damping_ratio : float
        The barge's viscous roll damping, fraction of its critical roll damping (0.05).
    limits : tuple of Limit
    drag : bool
        Linearized Morison drag of the load (True).
    drag_tolerance : float
    max_drag_iterations : int
    warn_utilisation, error_utilisation : float
        The utilisations that warn (0.7) and err (1.0): :func:`level_of_utilisation`.
    formulation : str or None
        The stiffness formulation (:data:`fc_monitor.model.FORMULATIONS`); None or '': the
        model file's.

    """

    duration_s: float = DEFAULT_DURATION_S
    extra_zeta: float = 0.0
    roll_damping_ratio: float = DEFAULT_ROLL_DAMPING_RATIO
    limits: Tuple[Limit, ...] = DEFAULT_LIMITS
    drag: bool = True
    drag_tolerance: float = system.DRAG_TOLERANCE
    max_drag_iterations: int = system.MAX_DRAG_ITERATIONS
    warn_utilisation: float = WARN_UTILISATION
    formulation: Optional[str] = None     # the stiffness formulation; None: the model file's
    error_utilisation: float = ERROR_UTILISATION

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration_s) and self.duration_s > 0.0):
            raise ConfigurationError(f'duration {self.duration_s!r} s is not a positive '
                                     f'number; give the operation duration in s')
        if not (math.isfinite(self.extra_zeta) and 0.0 <= self.extra_zeta < 1.0):
            raise ConfigurationError(f'modal damping ratio {self.extra_zeta!r} is outside '
                                     f'0 to 1 (fraction of critical)')
        if not (math.isfinite(self.roll_damping_ratio) and 0.0 <= self.roll_damping_ratio < 1.0):
            raise ConfigurationError(f'roll damping ratio {self.roll_damping_ratio!r} is outside '
                                     f"0 to 1 (fraction of the barge's critical roll damping)")


@dataclass(frozen=True)
class ResponseStats:
    """One response in one sea: its RAO and statistics against its limit."""

    name: str
    unit: str
    rao: np.ndarray                 # (n,) complex, unit per metre of wave amplitude
    std: float
    tz_s: float
    mpm: float
    limit: Optional[float]
    utilisation: Optional[float]
    limit_source: str = 'default'   # one of LIMIT_SOURCES
    limit_assumed: bool = False     # the limit is a default the project assumed


@dataclass(frozen=True)
class ResponsePrediction:
    """
    The predicted response of one configuration at one heading in one sea.

    ``solution`` holds the system (M, A, B, C, F per omega) that anyone can re-solve.
    """

    slew_deg: float
    wire_length_m: float
    immersion_m: float
    heading_deg: float
    worst_heading: bool             # True: the heading was not given, the worst was taken
    duration_s: float
    hs_m: float
    tp_s: float
    omega_rad_s: np.ndarray         # (n,)
    responses: Tuple[ResponseStats, ...]
    governing: Optional[str]        # name of the response of largest utilisation
    max_utilisation: float
    allowable_hs_m: float
    resonant_mode: Optional[str]    # label of the mode behind the governing response
    resonant_period_s: Optional[float]
    level: Level
    message: str
    static_tension_n: float
    solution: system.Solution       # N = 1
    spectrum_fraction: float        # share of the sea's m0 inside the response grid
    settings: ResponseSettings = field(default_factory=ResponseSettings)
    notes: Tuple[str, ...] = ()     # what the model lacks and how it was stood in for
    #: the share of the governing response's variance within that mode's band, and the
    #: share of the sea's energy there (it resonates from RESONANCE_BAND_ENERGY)
    resonant_share: Optional[float] = None
    resonates: bool = False
    sea_share: Optional[float] = None
    #: the sea it was predicted in, in words, for a directional sea ('' long-crested):
    #: "wind sea Hs 1.2 m Tp 8 s from 30 deg + swell Hs 0.8 m Tp 16 s from 90 deg"
    sea: str = ''

    def response(self, name: str) -> ResponseStats:
        """Return the response called ``name``."""
        return self.responses[RESPONSE_NAMES.index(name)]


def response_operators(model: CraneModel, geo: Geometry, asm: system.Assembly) -> tuple:
    """
    Return the linear maps of the responses: R = (L @ X) + r0, per configuration and omega.

    Returns
    -------
    L : ndarray, shape (N, n, R, 12), complex
        Rows in RESPONSE_NAMES order, units of RESPONSE_UNITS per unit of X.
    r0 : ndarray, shape (N, n, R), complex
        The direct term (wire tension: minus the load's vertical wave force).

    """
    omega = asm.omega_rad_s
    n_cfg, n = len(geo), len(omega)
    rows = np.zeros((n_cfg, N_RESPONSES, 12))
    rows[:, 0, 2] = 1.0
    rows[:, 1, 3] = _DEG
    rows[:, 2, 4] = _DEG
    tip = np.zeros((n_cfg, 3, 12))
    tip[:, :, 0:3] = np.eye(3)
    tip[:, :, 3:6] = -skew(geo.p_C)
    rows[:, 3:6] = tip
    hook = np.zeros((n_cfg, 3, 12))        # the hook's swing under the boom tip: the
    hook[:, :, 6:9] = -skew(geo.p_W)       # wire's rotation (absolute) times the wire
    rows[:, 6:8] = hook[:, 0:2]
    rows[:, 8, 9] = _DEG
    rows[:, 9, 10] = _DEG
    rows[:, 11:13] = lead_angle_rows(geo.slew_deg)
    op = np.repeat(rows[:, None].astype(complex), n, axis=1)
    op[:, :, 3:6] *= -(omega ** 2)[None, :, None, None]                 # accelerations
    # wire tension change = (-w^2 (m + A) z_L + C33 z_L) - F_z (the load's vertical balance)
    m_zz = asm.load_own_mass + asm.load_added_mass                       # (N, 6, 6)
    c33 = geo.load_heave_stiffness_n_m
    row_z = (-(omega ** 2)[None, :, None] * (m_zz[:, None, 2, :] @ asm.load_transform)
             + (c33[:, None] * asm.load_transform[:, 2, :])[:, None, :])
    op[:, :, 10] = row_z / 1000.0
    r0 = np.zeros((n_cfg, n, N_RESPONSES), dtype=complex)
    r0[:, :, 10] = -asm.load_force[:, :, 2] / 1000.0
    return op, r0


def lead_angle_rows(slew_deg: np.ndarray) -> np.ndarray:
    """
    Return the rows of the wire's off-lead and side-lead angles, deg per unit of X: (N, 2, 12).

    The wire hangs from the boom tip; rotated by its alpha^W relative to the barge's
    alpha^C (small angles, the wire's rotation relative to the barge), its lower end
    moves per metre of wire by d = (-(a_y), a_x), a = alpha^W - alpha^C, in barge axes.
    In the boom's axes at slew s: off-lead = d . (cos s, sin s) (in the boom's vertical
    plane, positive outward), side-lead = d . (-sin s, cos s) (across it, positive to
    port of the boom). What a crane certificate limits (API Spec 2C, EN 13852-1 call
    them off-lead and side-lead).
    """
    s = np.radians(np.asarray(slew_deg, dtype=float))
    c, n = np.cos(s), np.sin(s)
    out = np.zeros((len(s), 2, 12))
    # d_x = -(alpha^W_y - alpha^C_y), d_y = alpha^W_x - alpha^C_x
    for row, (ex, ey) in enumerate(((c, n), (-n, c))):
        out[:, row, 7] = -ex * _DEG
        out[:, row, 4] = ex * _DEG
        out[:, row, 6] = ey * _DEG
        out[:, row, 3] = -ey * _DEG
    return out


def statistics(rao: np.ndarray, omega_rad_s: np.ndarray, weights: np.ndarray,
               duration_s: float) -> tuple:
    """
    Return the standard deviation, zero up-crossing period and most probable maximum.

    Parameters
    ----------
    rao : ndarray, shape (..., n) complex
        Response amplitude operators, per metre of wave amplitude.
    omega_rad_s, weights : ndarray, shape (n,)
        Grid and S d omega on it, m^2.
    duration_s : float
        Duration of the operation, s.

    Returns
    -------
    std, tz_s, mpm : ndarray, shape (...)
        MPM = std sqrt(2 ln(D / Tz)), with D / Tz held at e^0.5 or more (MPM >= std).

    """
    p = np.abs(rao) ** 2 * weights
    return statistics_of_moments(p.sum(axis=-1), (p * omega_rad_s ** 2).sum(axis=-1),
                                 duration_s)


def statistics_of_moments(m0: np.ndarray, m2: np.ndarray, duration_s: float) -> tuple:
    """
    Return the standard deviation, Tz and MPM of response spectra of moments m0 and m2.

    :func:`statistics` from the moments (any shape): MPM = sqrt(m0) sqrt(2 ln(D / Tz)),
    D / Tz held at e^0.5 or more.
    """
    std = np.sqrt(m0)
    with np.errstate(divide='ignore', invalid='ignore'):
        tz = np.where(m2 > 0.0, 2.0 * np.pi * np.sqrt(m0 / np.where(m2 > 0.0, m2, 1.0)), np.nan)
        log_n = np.log(np.where(np.isfinite(tz) & (tz > 0.0), duration_s / tz, 1.0))
    mpm = std * np.sqrt(2.0 * np.maximum(log_n, 0.5))
    return std, tz, mpm


def configuration_grid(model: CraneModel, configuration: Configuration,
                       formulation: Optional[str]) -> tuple:
    """
    Return the geometry, modes and response grid of one configuration.

    Parameters
    ----------
    model : CraneModel
        The model.
    configuration : Configuration
        Slew [deg], wire length [m], immersion [m] (from geometry unless given).
    formulation : str or None
        Stiffness form (:data:`fc_monitor.model.FORMULATIONS`); None: the model file's.

    Returns
    -------
    geo : Geometry
        The configuration (N = 1).
    modes : ModeBatch
        Its natural frequencies and modes.
    omega_rad_s : ndarray, shape (n,)
        The response grid (:func:`fc_monitor.response.system.frequency_grid`), rad/s.

    Raises
    ------
    ConfigurationError
        A configuration the model refuses.

    """
    geo = geometry(model, configuration.slew_deg, configuration.wire_length_m,
                   configuration.immersion_m)
    modes = solve_batch(model, geo, formulation)
    return geo, modes, system.frequency_grid(model, modes.omega_rad_s[0])


def static_tension_n(geo: Geometry) -> np.ndarray:
    """Return the wire's static tension of each configuration, N: shape (N,)."""
    return -(geo.G_L[:, 2] + geo.F_LB0[:, 2])


def limit_values(settings: ResponseSettings, static_tension_n: np.ndarray) -> np.ndarray:
    """Limits in the responses' units, shape (N, N_RESPONSES); NaN where a response has none."""
    out = np.full(np.shape(static_tension_n) + (N_RESPONSES,), np.nan)
    for lim in settings.limits:
        j = RESPONSE_NAMES.index(lim.name)
        out[..., j] = lim.value * static_tension_n / 1000.0 if lim.name == 'wire_tension' \
            else lim.value
    return out


def limit_sources(settings: ResponseSettings) -> Tuple[Tuple[str, bool], ...]:
    """Return (source, assumed) of each response's limit, RESPONSE_NAMES order."""
    by_name = {lim.name: (lim.source, lim.assumed) for lim in settings.limits}
    return tuple(by_name.get(n, ('default', False)) for n in RESPONSE_NAMES)


@dataclass(frozen=True)
class Core:
    """One solved configuration at one heading: the system and its responses in one sea."""

    geo: Geometry
    modes: ModeBatch
    asm: system.Assembly
    sol: system.Solution
    rao: np.ndarray          # (n, R) responses (R = N_RESPONSES)
    weights: np.ndarray
    std: np.ndarray
    tz: np.ndarray
    mpm: np.ndarray
    limits: np.ndarray
    utilisation: np.ndarray  # (R,) NaN without a limit
    operators: np.ndarray    # (1, n, R, 12) response maps
    direct: np.ndarray       # (1, n, R)
    extra_damping: Optional[np.ndarray]  # (1, 12, 12) B_zeta or None


def solve_core(model: CraneModel, geo: Geometry, modes: ModeBatch, omega: np.ndarray,
               heading: float, spectrum: WaveSpectrum, settings: ResponseSettings,
               require_barge_excitation: bool, asm: Optional[system.Assembly] = None,
               sigma0: Optional[np.ndarray] = None) -> Core:
    """
    Solve one configuration (``geo``, N = 1) at one heading in one sea.

    ``asm`` reuses an assembly of the same configuration, heading and grid; ``sigma0``
    starts the drag iteration (see :func:`fc_monitor.response.system.solve_system`).
    """
    if asm is None:
        asm = system.assemble(model, geo, omega, heading, settings.formulation,
                              require_barge_excitation)
    weights = system.spectrum_weights(omega, spectrum)
    extra = system.extra_damping(model, geo, modes, settings.extra_zeta,
                                 settings.roll_damping_ratio)
    drag = None if settings.drag else np.zeros(asm.strips.length_m.shape + (2,))
    sol = system.solve_system(asm, weights, extra, drag, settings.drag_tolerance,
                              settings.max_drag_iterations, sigma0=sigma0)
    op, r0 = response_operators(model, geo, asm)
    rao = (np.einsum('cnrj,cnj->cnr', op, sol.dof_rao) + r0)[0]          # (n, R)
    std, tz, mpm = statistics(rao.T, omega, weights, settings.duration_s)
    limits = limit_values(settings, static_tension_n(geo)[0])
    with np.errstate(invalid='ignore'):
        util = mpm / limits
    return Core(geo, modes, asm, sol, rao, weights, std, tz, mpm, limits, util, op, r0, extra)


def predict(model: CraneModel, configuration: Configuration, spectrum: WaveSpectrum,
            heading_deg: Optional[float] = None,
            settings: ResponseSettings = ResponseSettings(),
            require_barge_excitation: bool = True,
            allowable: bool = True) -> ResponsePrediction:
    """
    Predict every response of one configuration in a sea, against its limits.

    Parameters
    ----------
    model : CraneModel
        With the barge's excitation (``barge.added_mass_by_frequency``).
    configuration : Configuration
        Slew, wire length (immersion from geometry unless given).
    spectrum : WaveSpectrum
        The sea (one-sided elevation spectrum), long-crested from ``heading_deg``.
    heading_deg : float or None
        Waves coming from, deg relative to the bow, counter-clockwise; None: the worst
        heading of a scan every 15 deg (the largest governing utilisation).
    settings : ResponseSettings
        Duration, extra damping, limits, drag iteration.
    require_barge_excitation : bool
        False lets a model without barge data run with the load's excitation only
        (tests, studies); the commands keep True.
    allowable : bool
        Compute the allowable Hs (a few more solves when the drag is on).

    Raises
    ------
    ModelFileError
        The model has no barge excitation (and it is required).
    ConfigurationError
        A heading that is not finite, a configuration the model refuses.

    """
    geo, modes, omega = configuration_grid(model, configuration, settings.formulation)
    if require_barge_excitation:
        waves.require_excitation(model)
    worst = heading_deg is None
    if worst:
        cores = [solve_core(model, geo, modes, omega, h, spectrum, settings,
                            require_barge_excitation)
                 for h in np.arange(0.0, 360.0, WORST_HEADING_STEP_DEG)]
        core = max(cores, key=lambda c: max_utilisation(c.utilisation))
    else:
        core = solve_core(model, geo, modes, omega, waves.check_heading(heading_deg),
                          spectrum, settings, require_barge_excitation)
    summary = summarize(spectrum)
    umax = max_utilisation(core.utilisation)
    hs_allow = math.inf
    if allowable and umax > 0.0:
        hs_allow = allowable_hs(core, spectrum, settings)
    inside = float(core.weights.sum()) / summary.m0
    return prediction_from_core(model, configuration, core, summary, worst, settings, hs_allow,
                                inside)


def max_utilisation(util: np.ndarray) -> float:
    """Return the largest finite utilisation (0 when no response has a limit)."""
    finite = util[np.isfinite(util)]
    return float(finite.max()) if finite.size else 0.0


#: The allowable Hs is found to this relative accuracy of the utilisation (with drag
#: the response is not linear in Hs; without it one step is exact).
ALLOWABLE_TOLERANCE = 1e-3
MAX_ALLOWABLE_STEPS = 30


def allowable_batch(prep: system.Prepared, operators: np.ndarray, direct: np.ndarray,
                    limits: np.ndarray, weights_unit: np.ndarray, settings: ResponseSettings,
                    factor0: Optional[np.ndarray] = None) -> tuple:
    """
    Return the allowable scale of M seas of given shapes: where the largest utilisation is 1.

    Parameters
    ----------
    prep : Prepared
        One configuration at one heading (N = 1).
    operators, direct : ndarray, shapes (1, n, R, 12) and (1, n, R)
        :func:`response_operators`.
    limits : ndarray, shape (R,)
        NaN for a response without a limit.
    weights_unit : ndarray, shape (M, n)
        S d omega of each sea at its reference Hs, m^2.
    settings : ResponseSettings
        Duration and drag iteration.
    factor0 : ndarray, shape (M,), optional
        First guess of the factor on Hs.

    Returns
    -------
    factor : ndarray, shape (M,)
        Factor on the reference Hs at which the largest utilisation is 1 (inf where no
        limited response responds).
    governing : ndarray of int, shape (M,)
        Index of the governing response there.
    iterations : int

    Notes
    -----
    Without drag the system is linear: one solve, factor = 1 / utilisation. With the
    linearized drag, which grows with the sea, the drag state sigma_u and the factor are
    iterated together: factor <- factor / utilisation, sigma_u relaxed towards the
    response's and scaled with the factor, until the utilisation is 1 within
    :data:`ALLOWABLE_TOLERANCE` and sigma_u within the drag tolerance.

    """
    omega = prep.asm.omega_rad_s
    m = weights_unit.shape[0]
    f = np.ones(m) if factor0 is None else np.asarray(factor0, dtype=float).copy()
    drag_on = settings.drag and prep.wet
    run = None
    if drag_on:
        run = system.DragIteration(prep, prep.wave_sigma(weights_unit * (f ** 2)[:, None]),
                                   settings.drag_tolerance, system.DRAG_RELAXATION)
    zero = np.zeros(prep.asm.strips.length_m.shape + (2,))
    limited = np.isfinite(limits)
    u = np.zeros(m)
    gov = np.zeros(m, dtype=int)
    for iterations in range(1, settings.max_drag_iterations + 1):
        weights = weights_unit * (f ** 2)[:, None]
        x = run.solve()[0] if run is not None else prep.solve(zero)[0]
        x12 = np.zeros(x.shape[:2] + (12,), dtype=complex)
        x12[:, :, ACTIVE_DOFS] = x
        rao = np.einsum('nrj,mnj->mnr', operators[0], x12) + direct[0][None]
        _, _, mpm = statistics(np.swapaxes(rao, 1, 2), omega, weights[:, None, :],
                               settings.duration_s)
        util = np.where(limited[None, :], mpm / np.where(limited, limits, 1.0)[None, :], -1.0)
        gov = np.argmax(util, axis=1)
        u = util.max(axis=1)
        if run is None:
            break
        positive = u > 0.0
        ratio = np.where(positive, 1.0 / np.where(positive, u, 1.0), 1.0)
        # the drag state and the sea's scale together: sigma_u relaxed, then scaled
        if run.settle(x, weights, np.all(np.abs(np.log(u[positive])) < ALLOWABLE_TOLERANCE),
                      ratio):
            break
        f = f * ratio
    with np.errstate(divide='ignore'):
        factor = np.where(u > 0.0, f / np.where(u > 0.0, u, 1.0), np.inf)
    return factor, gov, iterations


def allowable_hs(core: Core, spectrum: WaveSpectrum, settings: ResponseSettings) -> float:
    """
    Return the Hs of this sea's shape at which the largest utilisation is 1, m.

    Without drag, Hs / max utilisation; with the linearized drag (which makes the
    utilisation grow slower than Hs) the Hs where a fresh prediction's largest
    utilisation is 1 (:func:`allowable_batch`).
    """
    hs0 = summarize(spectrum).hs_m
    umax = max_utilisation(core.utilisation)
    if umax <= 0.0:
        return math.inf
    if not settings.drag:
        return hs0 / umax
    prep = system.prepare(core.asm, core.extra_damping)
    factor, _, _ = allowable_batch(prep, core.operators, core.direct, core.limits,
                                   core.weights[None, :], settings, np.array([1.0 / umax]))
    return float(hs0 * factor[0])


def prediction_from_core(model: CraneModel, configuration: Configuration, core: Core,
                         summary, worst: bool, settings: ResponseSettings, hs_allow: float,
                         inside: float) -> ResponsePrediction:
    """
    Return the prediction of one solved configuration: statistics, level, mode, sentence.

    Parameters
    ----------
    model : CraneModel
        The model solved (for its notes).
    configuration : Configuration
        The configuration asked for.
    core : Core
        :func:`solve_core` of that configuration at the heading taken.
    summary : SpectrumSummary
        :func:`fc_monitor.assessment.spectrum.summarize` of the sea (Hs [m], Tp [s]).
    worst : bool
        True when the heading was not given and the worst was taken.
    settings : ResponseSettings
        Duration, limits, WARN utilisation.
    hs_allow : float
        Allowable Hs of the sea's shape, m (inf: no limited response responds; NaN: not
        worked out).
    inside : float
        Share of the sea's m0 inside the response grid.

    Returns
    -------
    ResponsePrediction
        With the operator's sentence (:func:`sentence`) as its message.

    """
    responses = []
    sources = limit_sources(settings)
    for j, name in enumerate(RESPONSE_NAMES):
        lim = core.limits[j]
        util = core.utilisation[j]
        responses.append(ResponseStats(
            name=name, unit=RESPONSE_UNITS[j], rao=core.rao[:, j], std=float(core.std[j]),
            tz_s=float(core.tz[j]), mpm=float(core.mpm[j]),
            limit=None if not np.isfinite(lim) else float(lim),
            utilisation=None if not np.isfinite(util) else float(util),
            limit_source=sources[j][0], limit_assumed=sources[j][1]))
    umax = max_utilisation(core.utilisation)
    governing = None
    if np.isfinite(core.utilisation).any():
        governing = RESPONSE_NAMES[int(np.nanargmax(core.utilisation))]
    mode_label, mode_period, mode_share, sea_share = _resonant_mode(core, governing)
    level = level_of_utilisation(umax, settings.warn_utilisation, settings.error_utilisation)
    geo = core.geo
    pred = ResponsePrediction(
        slew_deg=float(geo.slew_deg[0]), wire_length_m=float(geo.wire_length_m[0]),
        immersion_m=float(geo.immersion_m[0]), heading_deg=float(core.asm.heading_deg),
        worst_heading=worst, duration_s=settings.duration_s, hs_m=summary.hs_m,
        tp_s=summary.tp_s, omega_rad_s=core.sol.omega_rad_s, responses=tuple(responses),
        governing=governing, max_utilisation=umax, allowable_hs_m=hs_allow,
        resonant_mode=mode_label, resonant_period_s=mode_period, resonant_share=mode_share,
        resonates=sea_share is not None and sea_share >= RESONANCE_BAND_ENERGY,
        sea_share=sea_share, level=level, message='',
        static_tension_n=float(static_tension_n(geo)[0]),
        solution=core.sol, spectrum_fraction=inside, settings=settings,
        notes=model_notes(model))
    return replace(pred, message=prediction_sentence(pred, level))


def model_notes(model: CraneModel) -> Tuple[str, ...]:
    """Say which masses the model does not separate into own and added mass."""
    notes = []
    if model.load_added_mass is None:
        notes.append("the load's mass matrix is a fixed total (own + added, like the paper's "
                     'Annex A): it stands in as own mass, with no added mass of its own')
    if model.barge_added_mass_by_frequency is None:
        notes.append('the barge has no frequency table: its total matrix (own + A_inf) stands '
                     'in as own mass, A(omega) = A_inf and B(omega) = 0')
    return tuple(notes)


#: A mode is named as the one behind a response when the response spectrum's peak lies
#: within this fraction of its natural frequency.
RESONANCE_BAND = 0.15


#: ... and when its modal estimate at that peak, |L phi_j| |phi_j^T F| / |k_j - omega^2 m_j
#: - i omega b_j|, is at least this share of the response there.
RESONANCE_SHARE = 0.25
#: It resonates with the sea only when the sea has at least this share of its energy
#: within RESONANCE_BAND of the mode's frequency, and is near it from the smaller one:
#: the resonance metrics' own "in" and "close to the energetic part of the sea"
#: (fc_monitor.assessment: the ERROR and WARN band energies, +-15 %).
RESONANCE_BAND_ENERGY = 0.25
NEAR_BAND_ENERGY = 0.1


def _band_share(omega: np.ndarray, density: np.ndarray, omega_n: float) -> float:
    """Return the share of ``density`` (on ``omega``) within RESONANCE_BAND of ``omega_n``."""
    total = float(np.sum(density))
    if not total > 0.0:
        return 0.0
    near = ((omega >= omega_n / (1.0 + RESONANCE_BAND))
            & (omega <= omega_n * (1.0 + RESONANCE_BAND)))
    return float(np.sum(density[near]) / total)


def _resonant_mode(core: Core, governing: Optional[str]):
    """
    Return the mode behind the governing response: (label, period, share, resonates).

    Each non-zero mode's share of the response's variance is the part of the response
    spectrum |RAO|^2 S within :data:`RESONANCE_BAND` of its frequency; a mode counts only
    when the sea excites it there: its modal-superposition estimate at its frequency (the
    response of that mode alone: shape, modal force, modal mass, stiffness and projected
    damping) is at least :data:`RESONANCE_SHARE` of the response (roll in head seas is
    never named, however near its frequency). The mode of the largest share, if it
    carries :data:`RESONANCE_SHARE` of the variance, is the one behind the response
    ("70 % of it"; of two modes in one band, the one of the larger estimate). Returns
    (label, period s, share of the response's variance, share of the sea's energy within
    the mode's band), or (None, None, None, None): driven by the waves.
    """
    nothing = None, None, None, None
    if governing is None:
        return nothing
    r = RESPONSE_NAMES.index(governing)
    density = np.abs(core.rao[:, r]) ** 2 * core.weights
    if not density.any():
        return nothing
    omega = core.sol.omega_rad_s
    omegas = core.modes.omega_rad_s[0]
    phi = core.modes.shapes[0][:, ACTIVE_DOFS]                          # (k, 11)
    best, best_modal = None, 0.0
    for j, omega_j in enumerate(omegas):
        share = _band_share(omega, density, float(omega_j))
        if share < RESONANCE_SHARE:
            continue
        i = int(np.argmin(np.abs(omega - omega_j)))
        p = phi[j]
        mass = p @ (core.sol.mass[0] + core.sol.added_mass[0, i]) @ p
        impedance = (p @ core.sol.stiffness[0] @ p - omega[i] ** 2 * mass
                     - 1j * omega[i] * (p @ core.sol.damping[0, i] @ p))
        modal = abs((core.operators[0, i, r][ACTIVE_DOFS] @ p) * (p @ core.sol.force[0, i])
                    / impedance) / max(abs(core.rao[i, r]), 1e-300)
        if modal >= RESONANCE_SHARE and modal > best_modal:
            best, best_modal = j, modal         # of two modes in one band, the one behind
    if best is None:
        return nothing
    omega_j = float(omegas[best])
    return (LABELS[int(core.modes.label_codes[0, best])], float(2.0 * np.pi / omega_j),
            _band_share(omega, density, omega_j), _band_share(omega, core.weights, omega_j))


#: What each response is called in the operator's sentence.
RESPONSE_WHAT = {
    'barge_heave': 'barge heave', 'barge_roll': 'barge roll', 'barge_pitch': 'barge pitch',
    'tip_x': 'boom tip acceleration (x)', 'tip_y': 'boom tip acceleration (y)',
    'tip_z': 'boom tip acceleration (z)', 'hook_x': 'hook swing (x)',
    'hook_y': 'hook swing (y)', 'load_tilt_x': 'load tilt about x',
    'load_tilt_y': 'load tilt about y', 'wire_tension': 'dynamic wire tension',
    'wire_offlead_deg': "wire's off-lead angle", 'wire_sidelead_deg': "wire's side-lead angle",
}


def format_value(value: float, unit: str) -> str:
    """Format a response value with its unit for a sentence: '4.1 deg', '0.31 m'."""
    return f'{value:.3g} {unit}'


#: The load tilt up to which the linear model's pendulum frequencies hold within 1 %,
#: deg: the smallest MuJoCo measured (5.4 deg, 25.7 m of wire; docs/verification.md).
LINEAR_RANGE_LOAD_TILT_DEG = 5.0


def beyond_linear_range(pred: ResponsePrediction) -> str:
    """Return the clause for a predicted load tilt beyond the linear model's range, or ''."""
    tilt = max(pred.response('load_tilt_x').mpm, pred.response('load_tilt_y').mpm)
    if not tilt > LINEAR_RANGE_LOAD_TILT_DEG:
        return ''
    return (f"the predicted load tilt {tilt:.3g} deg is beyond the linear model's range "
            f'(about {LINEAR_RANGE_LOAD_TILT_DEG:g} deg), so the figures are indicative')


def hs_text(hs_m: float) -> str:
    """
    Return an allowable Hs for a sentence, rounded down to the centimetre: never up.

    0.496 m is "0.49 m": a sea of Hs 0.50 m is beyond it, and the sentence must not say
    it is allowed.
    """
    if not math.isfinite(hs_m):
        return 'no limit'
    return f'{math.floor(hs_m * 100.0 + 1e-9) / 100.0:.2f} m'


def figure_text(pred: ResponsePrediction) -> str:
    """
    Return 'predicted hook swing (x) 0.43 m (limit 1 m)' of the governing response.

    A limit that is still the project's assumed default (no plan, option or parameter
    set it) says so, '(assumed limit 1 m)': the operator knows it is no certificate's.
    """
    r = pred.response(pred.governing)
    assumed = 'assumed ' if r.limit_assumed else ''
    return (f'predicted {RESPONSE_WHAT[r.name]} {format_value(r.mpm, r.unit)} ({assumed}limit '
            f'{format_value(r.limit, r.unit)})')


def heading_clause(pred: ResponsePrediction) -> str:
    """Return ' Waves assumed from 90 deg, the worst heading ...' when none was given."""
    if not pred.worst_heading:
        return ''
    return (f' Waves assumed from {pred.heading_deg:.0f} deg, the worst heading (no wave '
            f'direction known).')


def _within(pred: ResponsePrediction) -> str:
    hours = pred.duration_s / 3600.0
    return f'{hours:g} h' if hours >= 1.0 else f'{pred.duration_s:g} s'


def basis_text(clauses: Sequence[str] = ()) -> str:
    """
    Return '; clause; clause' of what the prediction rests on, or '' (none).

    The clauses of the measured motions (docs/measured.md): the sea estimated from the
    barge's motion, the measured roll damping, a drift of an identified period off the
    model's; each sentence of a prediction puts them before its full stop.
    """
    return ''.join(f'; {c}' for c in clauses if c)


def sentence(pred: ResponsePrediction, advice: str = '', clauses: Sequence[str] = ()) -> str:
    """
    Return the WARN or ERROR sentence: predicted figure, limit, mode, advice, allowable Hs.

    ``advice``: what brings it within limits (:func:`fc_monitor.response.limit_advice.
    advice_sentence`), '' for none; ``clauses``: what the prediction rests on
    (:func:`basis_text`). Without the heading clause (:func:`prediction_sentence` adds it).
    """
    if pred.governing is None:
        return 'No response has a limit.'
    head = figure_text(pred)
    head = f'{head[0].upper()}{head[1:]} within {_within(pred)}: {mode_clause(pred)}'
    beyond = beyond_linear_range(pred)
    if beyond:
        head += f'; {beyond}'
    if advice:
        head += f'; {advice}'
    return f'{head}; allowable Hs {hs_text(pred.allowable_hs_m)}{basis_text(clauses)}.'


def mode_clause(pred: ResponsePrediction) -> str:
    """
    Return what drives the governing response, by the share of its variance a mode carries.

    "barge roll (9.89 s, 70 % of it) resonates with the sea" when the mode lies in the
    sea's energetic band; "driven by the waves, mostly through barge roll (9.89 s, 70 % of
    it), near (or outside) the sea's energetic band" when it does not; "driven by the
    waves, no natural mode resonates" when no mode carries a quarter of it.
    """
    if pred.resonant_mode is None:
        return 'driven by the waves, no natural mode resonates'
    share = '' if pred.resonant_share is None else \
        f', {100.0 * pred.resonant_share:.0f} % of it'
    mode = f'{pred.resonant_mode} ({pred.resonant_period_s:.3g} s{share})'
    if pred.resonates:
        return f'{mode} resonates with the sea'
    where = ('near' if pred.sea_share is not None and pred.sea_share >= NEAR_BAND_ENERGY
             else 'outside')
    return f"driven by the waves, mostly through {mode}, {where} the sea's energetic band"


def prediction_sentence(pred: ResponsePrediction, level: Level, advice: str = '',
                        clauses: Sequence[str] = ()) -> str:
    """
    Return the operator's sentence of a prediction at ``level``: the same in every command.

    OK: "Within limits: predicted ... within 3 h, utilisation 0.43; allowable Hs 0.97 m.";
    WARN and ERROR: :func:`sentence` with ``advice``; then, when the heading was not
    given, which heading was assumed. ``clauses``: what the prediction rests on
    (:func:`basis_text`), before the full stop in every state.
    """
    if pred.governing is None:
        return f'No predicted response has a limit{basis_text(clauses)}.'
    if level in (Level.WARN, Level.ERROR):
        return sentence(pred, advice, clauses) + heading_clause(pred)
    hs = '' if not math.isfinite(pred.allowable_hs_m) else \
        f'; allowable Hs {hs_text(pred.allowable_hs_m)}'
    return (f'Within limits: {figure_text(pred)} within {_within(pred)}, utilisation '
            f'{pred.max_utilisation:.2f}{hs}{basis_text(clauses)}.{heading_clause(pred)}')


def clearing_sentence(pred: ResponsePrediction, level: Level, to_level: Level,
                      off_delay_s: float, clauses: Sequence[str] = ()) -> str:
    """Return the sentence of a level that falls once the off-delay has run: "Clearing"."""
    to = '' if to_level == Level.OK else f' to {to_level.name}'
    return (f'Clearing{to}: {figure_text(pred)}, utilisation {pred.max_utilisation:.2f}; '
            f'{level.name} held until it has stayed low for {off_delay_s:g} s'
            f'{basis_text(clauses)}.{heading_clause(pred)}')


def held_sentence(pred: ResponsePrediction, level: Level, warn: float, error: float,
                  deadband: float, off_delay_s: float, clauses: Sequence[str] = ()) -> str:
    """
    Return the sentence of a level held by its deadband: below its threshold, not by enough.

    "ERROR held: predicted hook swing (x) 0.969 m (limit 1 m), utilisation 0.97, within
    0.05 of the ERROR threshold 1; it clears once below 0.95 for 60 s."
    """
    threshold = error if level == Level.ERROR else warn
    return (f'{level.name} held: {figure_text(pred)}, utilisation '
            f'{pred.max_utilisation:.2f}, within {deadband:g} of the {level.name} threshold '
            f'{threshold:g}; it clears once below {threshold - deadband:.3g} for '
            f'{off_delay_s:g} s{basis_text(clauses)}.{heading_clause(pred)}')
