"""
The predicted response in the live monitor: fast enough for a joint-state callback.

:func:`live_prediction` predicts every response of the current configuration in the
current sea (:mod:`fc_monitor.response`) at a given heading, or at the worst one, and
keeps what the next call reuses. Cost per recompute (docs/ros.md, BENCHMARKS.md):

- the drag linearization starts from the last solution's ``sigma_u`` (a neighbouring
  configuration or sea): one or two iterations instead of five;
- the worst heading is found by a full scan of every 15 deg only when the sea changes
  (a new spectrum) or at the first prediction, each heading with the drag held at the
  last solution and all of them in one solve (:func:`held_utilisations`: they share the
  system matrix); a joint-state recompute re-solves only the worst heading found and one
  rival (held drag): in turn its mirror about the barge's centreline (360 deg -
  heading), the neighbour 15 deg to port, the one to starboard; and moves to the rival
  when it became worse;
- only the governing heading's drag is iterated to convergence, and only its
  allowable Hs is computed (about 10 ms: the caller may pass the one of a neighbouring
  configuration instead; the monitor works it out again per 5 deg of slew, 1 m of
  wire, new sea or heading, and not below half the WARN utilisation).

Pure: no clock, no threads, no I/O.
"""

from dataclasses import dataclass
import math
from typing import Optional

from fc_monitor.assessment.directional import DirectionalSea
from fc_monitor.assessment.spectrum import summarize, WaveSpectrum
from fc_monitor.model.configuration import Configuration
from fc_monitor.model.matrices import ACTIVE_DOFS
from fc_monitor.model.modelfile import CraneModel
from fc_monitor.response import check_heading, ResponsePrediction, ResponseSettings, system
from fc_monitor.response.directional import (directional_core, prediction_of, SCAN_FINALISTS,
                                             worst_heading)
from fc_monitor.response.predict import (allowable_hs, configuration_grid, limit_values,
                                         max_utilisation, prediction_from_core,
                                         response_operators, solve_core, statistics,
                                         WORST_HEADING_STEP_DEG)
import numpy as np

#: The rival of the last worst heading re-solved on a joint-state recompute, in turn: its
#: mirror about the barge's centreline (360 deg - heading: beam seas from port and
#: starboard tie at slew 0 and 180, and the boom moving off the centreline decides
#: between them), then the neighbour one scan step to port, then to starboard.
RIVALS = ('mirror', 1.0, -1.0)
#: The headings of the worst-heading scan, deg (waves from): those of ``predict``.
SCAN_HEADINGS_DEG = tuple(float(h) for h in np.arange(0.0, 360.0, WORST_HEADING_STEP_DEG))
#: Utilisations this close (relative) are a tie: the first such candidate is the worst.
#: Mirror headings of a symmetric configuration (slew 0 or 180) tie but for their last
#: bits, which another CPU's SIMD path or BLAS threads change: the worst heading, and the
#: sentence that names it, must not flip with them
TIE_RTOL = 1e-9


def worst_index(utilisations) -> int:
    """Return the index of the largest utilisation, the first of those within a tie."""
    u = np.asarray(utilisations, dtype=float)
    return int(np.argmax(u >= np.max(u) * (1.0 - TIE_RTOL)))


@dataclass(frozen=True)
class LiveState:
    """What the next prediction reuses: the last drag state and worst heading."""

    sigma_u: Optional[np.ndarray] = None      # (1, q, 2) converged drag state, m/s
    worst_heading_deg: Optional[float] = None
    scans: int = 0                            # full worst-heading scans so far
    side: int = 0                             # the rival checked next: RIVALS[side]


def live_prediction(model: CraneModel, configuration: Configuration, spectrum: WaveSpectrum,
                    heading_deg: Optional[float], settings: ResponseSettings,
                    state: LiveState = LiveState(), full_scan: bool = False,
                    allowable_from: float = 0.0,
                    allowable_hs_m: Optional[float] = None) -> tuple:
    """
    Predict the responses of one configuration, reusing the last solution.

    Parameters
    ----------
    model : CraneModel
        With the barge's wave excitation.
    configuration : Configuration
        Slew [deg] and wire length [m].
    spectrum : WaveSpectrum
        The sea, long-crested.
    heading_deg : float or None
        Waves from, deg relative to the bow, counter-clockwise; None: the worst heading.
    settings : ResponseSettings
        Duration, limits, drag, WARN utilisation.
    state : LiveState
        From the previous call (``LiveState()`` at start).
    full_scan : bool
        Scan every heading for the worst one (a new sea); otherwise only the last worst
        heading and one neighbour are re-solved.
    allowable_from : float
        The allowable Hs (about 10 ms with the drag iteration) is computed only when the
        largest utilisation is at least this; NaN below it.
    allowable_hs_m : float, optional
        Use this allowable Hs (the caller's of a neighbouring configuration in the same
        sea) instead of working it out, unless it contradicts this configuration's
        utilisation (at or above 1 with the sea's Hs below it, or the reverse).

    Returns
    -------
    prediction : ResponsePrediction
        As :func:`fc_monitor.response.predict` gives it (worst_heading True when the
        heading was not given).
    state : LiveState

    Raises
    ------
    ConfigurationError
        A heading that is not finite, a configuration the model refuses.

    """
    if isinstance(spectrum, DirectionalSea):
        return _live_directional(model, configuration, spectrum, heading_deg, settings, state,
                                 full_scan, allowable_from, allowable_hs_m)
    geo, modes, omega = configuration_grid(model, configuration, settings.formulation)
    sigma0 = state.sigma_u                # a fixed number of strips: always the shape
    worst = heading_deg is None
    scans, side = state.scans, state.side % len(RIVALS)
    if worst:
        candidates = SCAN_HEADINGS_DEG
        if not full_scan and state.worst_heading_deg is not None and sigma0 is not None:
            h = state.worst_heading_deg
            rival = (360.0 - h) % 360.0 if RIVALS[side] == 'mirror' else \
                (h + RIVALS[side] * WORST_HEADING_STEP_DEG) % 360.0
            candidates = (h,) if rival == h else (h, rival)
            side = (side + 1) % len(RIVALS)
        else:
            scans += 1
        if len(candidates) > 1 and sigma0 is None:
            # no drag state yet: converge it once at the first candidate
            sigma0 = solve_core(model, geo, modes, omega, candidates[0], spectrum, settings,
                                True).sol.sigma_u
        utils = held_utilisations(model, geo, modes, omega, candidates, spectrum, settings,
                                  sigma0)
        heading = float(candidates[worst_index(utils)])
    else:
        heading = check_heading(heading_deg, 'wave heading')
    core = solve_core(model, geo, modes, omega, heading, spectrum, settings, True,
                      sigma0=sigma0)
    summary = summarize(spectrum)
    umax = max_utilisation(core.utilisation)
    hs_allow = math.nan
    if umax <= 0.0:
        hs_allow = math.inf
    elif allowable_hs_m is not None and (umax >= 1.0) == (summary.hs_m >= allowable_hs_m):
        hs_allow = float(allowable_hs_m)      # (not one that contradicts this utilisation)
    elif umax >= allowable_from:
        hs_allow = allowable_hs(core, spectrum, settings)
    inside = float(core.weights.sum()) / summary.m0
    pred = prediction_from_core(model, configuration, core, summary, worst, settings, hs_allow,
                                inside)
    return pred, LiveState(sigma_u=core.sol.sigma_u,
                           worst_heading_deg=heading if worst else state.worst_heading_deg,
                           scans=scans, side=side)


def _live_directional(model: CraneModel, configuration: Configuration, sea: DirectionalSea,
                      heading_deg: Optional[float], settings: ResponseSettings,
                      state: LiveState, full_scan: bool, allowable_from: float,
                      allowable_hs_m: Optional[float]) -> tuple:
    """
    :func:`live_prediction` in a directional sea (partitions, a 2-D spectrum).

    Components of unknown direction are placed at ``heading_deg`` or, without one, at the
    worst heading: scanned (drag held, the two worst solved in full) when the sea is new,
    else the last worst heading is kept (no rival is re-solved).
    """
    geo, modes, omega = configuration_grid(model, configuration, settings.formulation)
    worst = not sea.all_known and heading_deg is None
    scans, heading = state.scans, state.worst_heading_deg
    if sea.all_known:
        placed = sea
    elif not worst:
        placed = sea.at_heading(check_heading(heading_deg, 'wave heading'))
    else:
        if full_scan or heading is None:
            scans += 1
            candidates = worst_heading(model, geo, modes, omega, sea, settings,
                                       state.sigma_u)[:SCAN_FINALISTS]
            heading = candidates[worst_index([max_utilisation(directional_core(
                model, geo, modes, omega, sea.at_heading(h), settings,
                state.sigma_u).core.utilisation) for h in candidates])]
        placed = sea.at_heading(heading)
    solved = directional_core(model, geo, modes, omega, placed, settings, state.sigma_u)
    umax = max_utilisation(solved.core.utilisation)
    hs = summarize(sea.omnidirectional()).hs_m
    allowable: object = False
    if umax <= 0.0:
        allowable = False
    elif allowable_hs_m is not None and (umax >= 1.0) == (hs >= allowable_hs_m):
        allowable = float(allowable_hs_m)
    elif umax >= allowable_from:
        allowable = True
    pred = prediction_of(model, configuration, sea, solved, worst, settings, allowable)
    return pred, LiveState(sigma_u=solved.sigma,
                           worst_heading_deg=heading if worst else state.worst_heading_deg,
                           scans=scans, side=state.side)


def held_utilisations(model: CraneModel, geo, modes, omega_rad_s: np.ndarray,
                      headings_deg, spectrum: WaveSpectrum, settings: ResponseSettings,
                      sigma0: Optional[np.ndarray]) -> np.ndarray:
    """
    Return the largest utilisation of one configuration at each heading, drag held: (K,).

    What ``max_utilisation(solve_core(model, geo, modes, omega_rad_s, h, spectrum,
    replace(settings, max_drag_iterations=1), True, sigma0=sigma0).utilisation)`` gives
    for each heading h (the worst-heading scan), in one solve: the headings share the
    system matrix and differ in the wave force only
    (:func:`fc_monitor.response.system.solve_held`).

    Parameters
    ----------
    model : CraneModel
        With the barge's wave excitation.
    geo : Geometry
        One configuration.
    modes : ModeBatch
        Its modes (for a modal damping ratio).
    omega_rad_s : ndarray, shape (n,)
        The response grid, rad/s.
    headings_deg : sequence of float, length K
        Waves from, deg.
    spectrum : WaveSpectrum
        The sea, long-crested.
    settings : ResponseSettings
        Duration, limits, drag, modal damping (the drag iteration's own limit is not
        used: one step, as the scan of :func:`live_prediction` holds it).
    sigma0 : ndarray, shape (1, q, 2), optional
        The held drag state, m/s.

    """
    headings = [check_heading(h, 'wave heading') for h in headings_deg]
    asm = system.assemble(model, geo, omega_rad_s, headings[0], settings.formulation, True)
    extra = system.extra_damping(model, geo, modes, settings.extra_zeta,
                                 settings.roll_damping_ratio)
    prep = system.prepare(asm, extra)
    k = len(headings)                  # the wave on the configuration at every heading
    force, strips, load_force = system.wave_parts(
        model, geo, omega_rad_s, np.array(headings), np.swapaxes(asm.load_transform, 1, 2),
        asm.load_added_mass)
    n = len(omega_rad_s)
    forces = force[:, :, ACTIVE_DOFS]
    velocities = strips.velocity.reshape(k, n, -1)
    weights = system.spectrum_weights(omega_rad_s, spectrum)
    x = system.solve_held(prep, forces, velocities, weights, sigma0, settings.drag,
                          settings.drag_tolerance)                       # (K, n, 11)
    x12 = np.zeros(x.shape[:2] + (12,), dtype=complex)
    x12[:, :, ACTIVE_DOFS] = x
    op, r0 = response_operators(model, geo, asm)                        # (1, n, 11, 12)
    direct = np.repeat(r0, k, axis=0)
    direct[:, :, 10] = -load_force[:, :, 2] / 1000.0
    rao = (op[0] @ x12[..., None])[..., 0] + direct                      # (K, n, 11)
    _, _, mpm = statistics(np.swapaxes(rao, 1, 2), omega_rad_s, weights, settings.duration_s)
    static = -(geo.G_L[0, 2] + geo.F_LB0[0, 2])
    with np.errstate(invalid='ignore'):
        util = mpm / limit_values(settings, np.array(static))[None]
    return np.array([max_utilisation(u) for u in util])


def response_rows(pred: ResponsePrediction) -> np.ndarray:
    """
    Return the ``~/response`` rows: (std, mpm, limit, utilisation) per response.

    Returns
    -------
    ndarray, shape (N_RESPONSES, 4)
        In ``RESPONSE_NAMES`` order and units; a response without a limit has limit
        inf and utilisation 0 (MPM / inf: never NaN, so that equal messages compare equal).

    """
    return np.array([[r.std, r.mpm, math.inf if r.limit is None else r.limit,
                      0.0 if r.utilisation is None else r.utilisation]
                     for r in pred.responses])
