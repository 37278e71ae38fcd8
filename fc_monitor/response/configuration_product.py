"""
The largest utilisation of every crane configuration: slew sectors x wire lengths x headings.

The advice on limits (:mod:`fc_monitor.response.limit_advice`) needs more than the
three lines through the current configuration: a combination (slew 120 deg with 18 m
of wire) that no single change reaches. This module works out the full product, 72
slew sectors x every wire length x 24 headings, in the sea of the moment, with the
advice's approximations (the load's linearized drag held at the current
configuration's, per metre by depth; the advice's common frequency grid).

How, without a solve per configuration and heading: with the drag held, a
configuration's response to a long-crested wave from any heading is linear in 9
numbers per frequency, z = (fb, c): the barge's wave force fb (6, from its table) and
the wave at the load c = phase (1, cos b, sin b) (b the direction of travel, the phase
the incident wave's at the boom tip's plan position; :mod:`fc_monitor.response.
directional`). The responses' maps A (R x 9) of a configuration and frequency give
every heading as A z(heading), and the configurations of one slew sector share z. Only
the frequencies that carry the sea are solved: those whose S d omega is at least
:data:`BAND` of the largest (a response there would need an RAO a thousand times its
value at the peak to move a utilisation by 1e-3; the test compares with the advice's
direct solves on every frequency).

The maps without a solve per configuration (:func:`_woodbury_parts`): with the boom
tip's translation in place of the barge's, the load's part of the system (masses,
stiffness, held drag, wave force) does not depend on the slew, nor does the barge's own
(mass, added mass, radiation and roll damping, hydrostatics, and the consistent
formulation's moment of the tip load). Condensing the load's five coordinates leaves,
per wire length and frequency, the tip's 3 x 3 dynamic stiffness G, and per
configuration the barge's system Z_b + T^T G T (T = [I, -[p^C]x]): a rank-3 update of
one matrix per wire length and frequency, inverted by the Woodbury identity with one
3 x 3 inverse per configuration and frequency. Every other map is a + b cos s + c sin s
and products of such in the slew s, worked out once per wire length and frequency as
harmonics of s. With K = I + G T Y T^T (degree 2 in cos s, sin s), each map is a
ratio of trigonometric polynomials, (det K direct + Lambda adj K right) / det K, of
degrees 8 and 6: the 3 x 3 algebra is done at 17 sample slews and both polynomials
interpolated to the 72 sectors by one matrix product (:func:`_rational_samples`). The
maps and the headings' products are in single precision (the parts per wire length and
frequency worked out in double, the sums over frequencies in double: utilisations
within 6e-7 relative of the double-precision update); a configuration whose
utilisation comes out within :data:`EXACT_MARGIN` of 1 at any heading is solved again
directly in double, so that which side of 1 it is on does not depend on the computer's
single-precision arithmetic (numpy's SIMD paths differ from one CPU to another). The
product is worked out block by block of frequencies (a few MB of arrays at a time). The
paper's formulation turns the tip load's moment with the slew in its yaw column only:
one more rank, a rank-4 update (A = [T^T | U], B = [G T; E^T]). Where that structure
does not hold (the symmetric formulation, whose moment turns in a row too: rank 5, not
built; a modal damping, per configuration) every configuration is solved directly, 9
right-hand sides per frequency (:func:`_sectors`).
Pure: numpy only, no files, no clock.
"""

import copy
from dataclasses import dataclass, fields, replace
from typing import Optional, Sequence

from fc_monitor.assessment.resonance_advice import default_wire_lengths
from fc_monitor.assessment.spectrum import WaveSpectrum
from fc_monitor.environment import deep_water_wavenumber
from fc_monitor.errors import ConfigurationError
from fc_monitor.model.configuration import geometry
from fc_monitor.model.matrices import (ACTIVE_DOFS, buoyancy_point, load_transform,
                                       moment_stiffness, resolve_formulation, skew,
                                       stiffness_matrix)
from fc_monitor.model.modelfile import CraneModel
from fc_monitor.model.modes import accepted, solve_batch
from fc_monitor.response import system, waves
from fc_monitor.response.predict import (limit_values, RESPONSE_NAMES, response_operators,
                                         ResponsePrediction, ResponseSettings,
                                         static_tension_n, statistics_of_moments)
import numpy as np

#: Points of the advice's common frequency grid (geometric over the grid's range).
ADVICE_POINTS = 300
#: Frequencies whose S d omega is below this share of the largest are left out.
BAND = 1e-6
#: Utilisations of the single-precision update within this of 1 are solved again in
#: double (:func:`product_utilisation`): ten times the largest relative difference
#: measured between the single- and double-precision maps (1e-5; the test holds it).
EXACT_MARGIN = 1e-4
#: Slew sectors every 5 deg, headings every 15 deg (as the three lines).
SECTOR_STEP_DEG = 5.0
HEADING_STEP_DEG = 15.0
#: Configurations assembled and solved together where they are solved directly (a few
#: slew sectors of every wire length): bounds the memory (about 0.4 MB per configuration
#: at 150 frequencies).
CHUNK_CONFIGURATIONS = 120
#: Three headings whose waves at the load span every heading's, deg.
_BASIS_DEG = (0.0, 90.0, 180.0)
_TENSION = RESPONSE_NAMES.index('wire_tension')


@dataclass(frozen=True, eq=False)
class ConfigurationProduct:
    """
    The largest utilisation of every slew sector, wire length and heading.

    Attributes
    ----------
    slews_deg : ndarray, shape (S,)
    wire_lengths_m : ndarray, shape (W,)
    headings_deg : ndarray, shape (H,)
        Waves from, deg, relative to the bow.
    utilisation : ndarray, shape (S, W, H)
        NaN where the model refuses the configuration (hook under water, slack wire,
        statically unstable).
    frequencies : int
        How many frequencies of the advice's grid carried the sea (were solved).

    """

    slews_deg: np.ndarray
    wire_lengths_m: np.ndarray
    headings_deg: np.ndarray
    utilisation: np.ndarray
    frequencies: int


def advice_grid(model: CraneModel, points: int) -> np.ndarray:
    """Return the advice's common frequency grid, rad/s: ``points`` geometric points."""
    table = model.barge_added_mass_by_frequency
    lo, hi = system.MIN_OMEGA_RAD_S, system.MAX_OMEGA_RAD_S
    if table is not None:
        lo, hi = max(lo, float(table.omega_rad_s[0])), min(hi, float(table.omega_rad_s[-1]))
    return np.geomspace(lo, hi, points)


def held_drag(prediction: ResponsePrediction) -> tuple:
    """Return the current drag per metre (x, y) against depth below the water line, increasing."""
    sol = prediction.solution
    d = prediction.immersion_m
    if d <= 0.0:
        return np.array([0.0, 1.0]), np.zeros((2, 2))
    depth = d * (1.0 - waves._GAUSS_X) / 2.0            # strips from the water line down
    order = np.argsort(depth)
    return depth[order], sol.drag_per_metre[0][order]


def product_utilisation(model: CraneModel, prediction: ResponsePrediction,
                        spectrum: WaveSpectrum, settings: ResponseSettings = ResponseSettings(),
                        omega_rad_s: Optional[np.ndarray] = None,
                        wire_lengths_m: Optional[Sequence[float]] = None,
                        slews_deg: Optional[Sequence[float]] = None,
                        headings_deg: Optional[Sequence[float]] = None,
                        require_barge_excitation: bool = True,
                        band: float = BAND,
                        exact_margin: float = EXACT_MARGIN) -> ConfigurationProduct:
    """
    Return the largest utilisation of every configuration of the product.

    Parameters
    ----------
    model : CraneModel
        Barge (with its wave excitation), crane and load.
    prediction : ResponsePrediction
        The current configuration's prediction in ``spectrum`` (its converged drag is
        held).
    spectrum : WaveSpectrum
        The sea.
    settings : ResponseSettings
        Limits, duration, extra damping.
    omega_rad_s : ndarray, optional
        The frequency grid (default: :func:`advice_grid` of the advice's points).
    wire_lengths_m, slews_deg, headings_deg : sequence of float, optional
        Default: every 1 m from 1 m to the hook at the water line; every 5 deg; every
        15 deg.
    require_barge_excitation : bool
        As :func:`fc_monitor.response.predict`.
    band : float
        Frequencies with S d omega below ``band`` times the largest are not solved
        (0: every frequency).
    exact_margin : float
        Where the update in single precision (:func:`_product_woodbury`) gives a
        utilisation within this of 1, every heading of that configuration is solved
        again directly in double precision (:func:`_sectors`), so that which side of 1 a
        configuration is on does not depend on the computer's single-precision
        arithmetic (0: none; inf: every configuration).

    Returns
    -------
    ConfigurationProduct

    """
    omega_all = advice_grid(model, ADVICE_POINTS) if omega_rad_s is None else \
        np.asarray(omega_rad_s, dtype=float)
    weights_all = system.spectrum_weights(omega_all, spectrum)
    keep = weights_all >= band * weights_all.max() if weights_all.max() > 0.0 else \
        np.ones(len(omega_all), dtype=bool)
    omega, weights = omega_all[keep], weights_all[keep]
    slews = np.arange(0.0, 360.0, SECTOR_STEP_DEG) if slews_deg is None else \
        np.asarray(slews_deg, dtype=float)
    wires = default_wire_lengths(model) if wire_lengths_m is None else \
        np.asarray(wire_lengths_m, dtype=float)
    heads = np.arange(0.0, 360.0, HEADING_STEP_DEG) if headings_deg is None else \
        np.array([waves.check_heading(h) for h in headings_deg])
    out = np.full((len(slews), len(wires), len(heads)), np.nan)
    accepted = _accepted(model, slews, wires, settings.formulation)       # (S, W)
    used = np.flatnonzero(accepted.any(axis=0))
    if used.size == 0:
        return ConfigurationProduct(slews, wires, heads, out, int(keep.sum()))
    fb = np.zeros((len(heads), len(omega), 6), dtype=complex)
    if waves.has_excitation(model):
        fb = waves.barge_excitations(model.barge_added_mass_by_frequency, heads, omega)
    load = _LoadParts(model, float(slews[0]), wires[used], omega, held_drag(prediction),
                      settings)
    fast = _product_woodbury(model, slews, load, heads, fb, weights, settings)
    if fast is not None:
        near = (np.abs(fast - 1.0) <= exact_margin).any(axis=2) & accepted[:, used]
        for i in np.flatnonzero(near.any(axis=1)):     # in double, directly: a few cells
            j = np.flatnonzero(near[i])
            fast[i, j] = _sectors(model, slews[i:i + 1], _LoadParts(
                model, float(slews[0]), load.wires[j], omega, load.drag_held, settings),
                heads, fb, weights, settings, require_barge_excitation)[0]
        out[:, used] = fast
    else:
        per_chunk = max(1, CHUNK_CONFIGURATIONS // used.size)
        for start in range(0, len(slews), per_chunk):
            part = np.arange(start, min(start + per_chunk, len(slews)))
            out[np.ix_(part, used)] = _sectors(model, slews[part], load, heads, fb, weights,
                                               settings, require_barge_excitation)
    out[~accepted] = np.nan
    return ConfigurationProduct(slews, wires, heads, out, int(keep.sum()))


def _accepted(model, slews, wires, formulation) -> np.ndarray:
    """
    Mask (S, W) of the configurations the model accepts: its geometry, then its statics.

    The geometry (hook above the sea floor, wire not slack) depends on the wire length
    only; every slew of those is then solved in one batch, bisected where refused. The
    mask does not depend on the sea: the last :data:`ACCEPTED_KEPT` are kept for the
    model object they were worked out for (the node's advice worker asks again for every
    new sea with the same model; 0.07 s of eigenvalues for the full product).
    """
    key = (id(model), formulation, slews.tobytes(), wires.tobytes())
    kept = _ACCEPTED.get(key)
    if kept is not None and kept[0] is model:
        return kept[1].copy()
    mask = _accepted_mask(model, slews, wires, formulation)
    if len(_ACCEPTED) >= ACCEPTED_KEPT:
        _ACCEPTED.pop(next(iter(_ACCEPTED)))
    _ACCEPTED[key] = (model, mask.copy())
    return mask


#: How many masks of accepted configurations :func:`_accepted` keeps.
ACCEPTED_KEPT = 8
_ACCEPTED: dict = {}


def _accepted_mask(model, slews, wires, formulation) -> np.ndarray:
    """Work out :func:`_accepted`'s mask."""
    ok = np.zeros(len(wires), dtype=bool)
    for j, w in enumerate(wires):
        try:
            geometry(model, float(slews[0]), w)
            ok[j] = True
        except ConfigurationError:
            pass
    mask = np.zeros((len(slews), len(wires)), dtype=bool)
    index = np.flatnonzero(ok)
    if index.size == 0:
        return mask
    s, w = np.meshgrid(slews, wires[index], indexing='ij')
    try:
        geo = geometry(model, s.ravel(), w.ravel())
    except ConfigurationError:          # some slew refuses a length the first accepts
        for i, slew in enumerate(slews):
            for j in index:
                try:
                    geometry(model, float(slew), wires[j])
                    mask[i, j] = True
                except ConfigurationError:
                    pass
        rows, cols = np.nonzero(mask)
        geo = geometry(model, slews[rows], wires[cols])
        mask[rows, cols] = accepted(model, geo, formulation)
        return mask
    mask[:, index] = accepted(model, geo, formulation).reshape(s.shape)
    return mask


def subset(geo, low, high):
    """Return configurations ``low:high`` of a geometry batch."""
    return replace(geo, **{f.name: getattr(geo, f.name)[low:high] for f in fields(geo)})


def _wave_at_load(model, p_c, omega, headings_deg) -> np.ndarray:
    """
    Return c = phase (1, cos b, sin b) of each heading at the tip's plan position: (K, n, 3).

    ``p_c`` (3,) one position, or (S, 3) several: then (S, n, 3, K), the layout of the
    product's inputs.
    """
    k = deep_water_wavenumber(omega, model.gravity_m_s2)
    b = np.radians(np.asarray(headings_deg, dtype=float) + 180.0)[:, None]
    if np.ndim(p_c) == 2:
        x = p_c[:, 0, None, None] * np.cos(b)[None] + p_c[:, 1, None, None] * np.sin(b)[None]
        phase = np.exp(1j * np.moveaxis(k[None, None, :] * x, 1, -1))      # (S, n, K)
        d = np.stack((np.ones_like(b[:, 0]), np.cos(b[:, 0]), np.sin(b[:, 0])))   # (3, K)
        return phase[:, :, None, :] * d
    phase = np.exp(1j * k[None, :] * (p_c[0] * np.cos(b) + p_c[1] * np.sin(b)))   # (K, n)
    ones = np.ones_like(phase.real)
    return phase[..., None] * np.stack((ones, np.cos(b) * ones, np.sin(b) * ones), axis=-1)


class _LoadParts:
    """
    What of the load does not depend on the slew: its strips, wave force and held drag.

    The load hangs under the boom tip: its wave force and the wave at its strips are
    the tip's wave phase times what depends on the wire length only, so that, per unit
    of c = phase (1, cos b, sin b), they are the same at every slew (found from three
    headings at one slew).
    """

    def __init__(self, model, slew, wires, omega, drag, settings) -> None:
        geo = geometry(model, np.full(len(wires), slew), wires)
        self.wires, self.omega, self.drag_held = wires, omega, drag
        asm = system.assemble(model, geo, omega, 0.0, settings.formulation, False)
        c3 = _wave_at_load(model, geo.p_C[0], omega, _BASIS_DEG)          # (3, n, 3)
        t_lt = np.swapaxes(asm.load_transform, 1, 2)
        forces, velocities = [], []
        for h in _BASIS_DEG:
            _, strips, load_force = system.wave_parts(model, geo, omega, h, t_lt,
                                                      asm.load_added_mass)
            forces.append(load_force)                                    # (N, n, 6)
            velocities.append(strips.velocity.reshape(len(geo), len(omega), -1))
        inv_c3 = np.linalg.inv(np.moveaxis(c3, 0, -1))                   # (n, 3, 3)
        self.load_map = np.stack(forces, axis=-1) @ inv_c3[None]        # (W, n, 6, 3)
        self.basis = np.stack(velocities, axis=-1) @ inv_c3[None]       # (W, n, 2q, 3)
        self.asm = asm
        w, n = len(wires), len(omega)
        self.map_wide = np.moveaxis(self.load_map, 2, 1).reshape(w, 6, 3 * n)
        self.basis_wide = np.moveaxis(self.basis, 2, 1).reshape(w, -1, 3 * n)
        drag_depth, drag_value = drag
        depth = -asm.strips.z_m - (-geo.immersion_m[:, None] + model.load_length_m / 2.0)
        depth = np.maximum(depth, 0.0)                    # below the water line, m
        self.drag = np.stack([np.interp(depth, drag_depth, drag_value[:, j])
                              for j in range(2)], axis=-1)               # (W, q, 2)
        self.drag_matrix = waves.strip_drag_matrices(asm.strips, self.drag)   # (W, 6, 6)

    def frequencies(self, part: slice) -> '_LoadParts':
        """Return these parts at the frequencies ``part`` of the grid (views, no copy)."""
        out = copy.copy(self)
        asm = self.asm
        out.omega = self.omega[part]
        out.asm = replace(asm, omega_rad_s=asm.omega_rad_s[part],
                          added_mass_barge=asm.added_mass_barge[part],
                          radiation_damping=asm.radiation_damping[part],
                          wave_force=asm.wave_force[:, part], load_force=asm.load_force[:, part],
                          strips=replace(asm.strips, velocity=asm.strips.velocity[:, part]))
        out.load_map, out.basis = self.load_map[:, part], self.basis[:, part]
        wide = slice(3 * part.start, 3 * part.stop)
        out.map_wide, out.basis_wide = self.map_wide[:, :, wide], self.basis_wide[:, :, wide]
        return out

    def tiled(self, name: str, count: int) -> np.ndarray:
        """Return an attribute repeated for ``count`` slews: (count W, ...)."""
        value = getattr(self, name)
        return np.broadcast_to(value[None], (count,) + value.shape).reshape(
            (count * value.shape[0],) + value.shape[1:])


def _systems(model, slews, load, settings) -> tuple:
    """
    Assemble the configurations slews x wires: geometry, assembly, system, inputs' columns.

    Returns the geometry, the assembly, the :class:`~fc_monitor.response.system.Prepared`
    system (the held drag in its matrix) and the right-hand sides of the 9 inputs
    (N, n, 11, 9): the barge's six unit forces and the load's forces per unit of c.
    """
    omega, n_s, n_w = load.omega, len(slews), len(load.wires)
    geo = geometry(model, np.repeat(slews, n_w), np.tile(load.wires, n_s))
    n_cfg, n = len(geo), len(omega)
    ref = load.asm
    t_l = load_transform(geo)
    t_lt = np.swapaxes(t_l, 1, 2)
    own_l = np.broadcast_to(ref.load_own_mass[None], (n_s,) + ref.load_own_mass.shape)
    add_l = np.broadcast_to(ref.load_added_mass[None], (n_s,) + ref.load_added_mass.shape)
    own_l = own_l.reshape((n_cfg, 6, 6))
    add_l = add_l.reshape((n_cfg, 6, 6))
    own = t_lt @ own_l @ t_l
    table = model.barge_added_mass_by_frequency
    own[:, 0:6, 0:6] += model.barge_mass_matrix if table is None else table.own_mass_matrix
    strips = waves.LoadStrips(z_m=np.tile(ref.strips.z_m, (n_s, 1)),
                              length_m=np.tile(ref.strips.length_m, (n_s, 1)),
                              velocity=np.zeros((n_cfg, 1, ref.strips.z_m.shape[1], 2),
                                                dtype=complex),
                              area_m2=ref.strips.area_m2, diameter_m=ref.strips.diameter_m)
    asm = replace(ref, own_mass=own, added_mass_load=t_lt @ add_l @ t_l,
                  stiffness=stiffness_matrix(model, geo, settings.formulation),
                  wave_force=np.zeros((n_cfg, 1, 12), dtype=complex), load_transform=t_l,
                  load_own_mass=own_l, load_added_mass=add_l,
                  load_force=np.zeros((n_cfg, 1, 6), dtype=complex), strips=strips)
    extra = t_lt @ load.tiled('drag_matrix', n_s) @ t_l
    roll = system.roll_damping(model, n_cfg, settings.roll_damping_ratio)
    if roll is not None:
        extra = extra + roll
    if settings.extra_zeta > 0.0:       # one configuration at a time: the number of
        for c in range(n_cfg):             # rigid-body modes may differ along a line
            one = subset(geo, c, c + 1)
            extra[c] += system.modal_damping(model, one, solve_batch(model, one,
                                                                     settings.formulation),
                                             settings.extra_zeta)[0]
    prep = system.prepare(asm, extra)                  # the held drag in the matrix
    dw = prep._weighted(load.tiled('drag', n_s))                          # (N, 2q)
    g = prep.strip_map                                                    # (N, 2q, 11)
    e = np.zeros((n_cfg, n, 11, 9), dtype=complex)
    e[:, :, 0:6, 0:6] = np.eye(6)             # the barge's force on its own coordinates
    t_a = t_l[:, :, ACTIVE_DOFS]                                          # (N, 6, 11)
    # one product per configuration over all frequencies (11 x 6 by 6 x 3n): a few
    # thousand of numpy's matmul calls rather than one per configuration and frequency
    load_cols = np.swapaxes(t_a, 1, 2) @ load.tiled('map_wide', n_s) + np.swapaxes(
        g * dw[:, :, None], 1, 2) @ load.tiled('basis_wide', n_s)           # (N, 11, n 3)
    e[:, :, :, 6:9] = np.moveaxis(load_cols.reshape(n_cfg, 11, n, 3), 2, 1)
    return geo, asm, prep, e


def _sectors(model, slews, load, heads, fb, weights, settings,
             require_barge_excitation) -> np.ndarray:
    """
    Return the largest utilisation of some slew sectors' wire lengths at every heading.

    Shape (S, W, H), by direct solves (one per configuration and frequency, 9
    right-hand sides): what :func:`_product_woodbury` stands in for where it applies.
    """
    omega, n_s, n_w = load.omega, len(slews), len(load.wires)
    geo, asm, prep, e = _systems(model, slews, load, settings)
    load_map = load.tiled('load_map', n_s)                                # (N, n, 6, 3)
    x = np.linalg.solve(prep.base, e)                                     # (N, n, 11, 9)
    limits = limit_values(settings, static_tension_n(geo))                # (N, R)
    rows = np.flatnonzero(np.isfinite(limits).any(axis=0))
    if rows.size == 0:
        return np.zeros((n_s, n_w, len(heads)))
    op, _ = response_operators(model, geo, asm)
    op = op[:, :, rows[:, None], ACTIVE_DOFS]                             # (N, n, R', 11)
    a = op @ x                                                            # (N, n, R', 9)
    if _TENSION in rows:                      # the tension's direct term: minus F_z
        a[:, :, int(np.flatnonzero(rows == _TENSION)[0]), 6:9] -= load_map[:, :, 2, :] / 1000.0
    r = len(rows)
    util = np.empty((n_s, n_w, len(heads)))
    lim_all = limits[:, rows].reshape(n_s, n_w, r)
    moments = np.stack((weights, weights * omega ** 2))                  # (2, n)
    for i, slew in enumerate(slews):
        z = np.concatenate((fb, _wave_at_load(model, geo.p_C[i * n_w], omega, heads)), axis=-1)
        util[i] = _heading_utilisation(a[i * n_w:(i + 1) * n_w], z, moments, lim_all[i],
                                       settings.duration_s)
    return util


def _heading_utilisation(a, z, moments, limits, duration_s) -> np.ndarray:
    """
    Return the largest utilisation of one slew sector's wire lengths at every heading.

    Shape (W, H). ``a`` (W, n, R, 9) the responses' maps, ``z`` (H, n, 9) the headings' inputs,
    ``moments`` (2, n) S d omega and omega^2 S d omega, ``limits`` (W, R). One matrix
    product per frequency (all wire lengths and responses by all headings), the
    squares in place and both moments in one product over the frequencies.
    """
    n_w, n, r = a.shape[:3]
    h = z.shape[0]
    rao = np.ascontiguousarray(np.moveaxis(a, 1, 0)).reshape(n, n_w * r, 9) @ \
        np.ascontiguousarray(np.moveaxis(z, 0, -1))                   # (n, W R, H)
    parts = rao.view(float)                                           # (n, W R, 2 H)
    np.square(parts, out=parts)
    m = (moments @ parts.reshape(n, -1)).reshape(2, n_w, r, h, 2).sum(axis=-1)
    _, _, mpm = statistics_of_moments(m[0], m[1], duration_s)          # (W, R, H)
    lim = limits[:, :, None]
    ok = np.isfinite(lim)
    return np.where(ok, mpm / np.where(ok, lim, 1.0), 0.0).max(axis=1)


#: The slews whose systems give the responses' and the tip's dependence on the slew
#: (exactly a + b cos s + c sin s), and one more that checks it, deg.
_TRIG_SLEWS_DEG = (0.0, 90.0, 180.0)
_CHECK_SLEW_DEG = 45.0
#: Round-off allowed in the checks of the structure the update relies on (relative).
_STRUCTURE_TOLERANCE = 1e-9
#: Configurations x frequencies whose responses' maps are worked out at once, then used
#: in the headings' products: 8 frequencies of 72 sectors x 39 wires (10 responses x 9
#: inputs: 4 MB a frequency); at most :data:`MAP_FREQUENCIES` (a line's frequencies: the
#: squares are summed over them in single precision, then in double).
MAP_CONFIGURATIONS = 22464
MAP_FREQUENCIES = 32
#: Responses x headings x frequencies of the sectors whose headings' products are worked
#: out in one product (each 600 kB, in cache): one sector of the full product at a time,
#: 40 of a line of one wire length.
HEADING_PRODUCTS = 131072
#: Wire lengths x frequencies whose slew-independent parts are worked out at once (then
#: their maps, in blocks of :data:`MAP_CONFIGURATIONS`): 16 frequencies of 39
#: wire lengths, each of the parts' arrays 1-2 MB (all 147 frequencies at once: 356 MB at
#: the peak); a line of one wire length in one block.
PARTS_LEADS = 640


def _mm(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return a @ b, as one matrix product where either is a single matrix."""
    if b.ndim == 2:
        return (a.reshape(-1, a.shape[-1]) @ b).reshape(a.shape[:-1] + b.shape[-1:])
    if a.ndim == 2:
        return np.swapaxes(_mm(np.swapaxes(b, -1, -2), a.T), -1, -2)
    return a @ b


def _poly_mul(p: dict, q: dict) -> dict:
    """
    Multiply two polynomials in (cos s, sin s) of matrices: {(i, j): coefficient}.

    Stacked coefficients (one matrix per wire length and frequency) are multiplied in
    one product of the terms side by side, not one per pair of terms.
    """
    out: dict = {}
    kp, kq = list(p), list(q)
    if all(v.ndim > 2 for v in p.values()) and all(v.ndim > 2 for v in q.values()) and \
            len(kp) * len(kq) > 1:
        a, c = p[kp[0]].shape[-2], q[kq[0]].shape[-1]
        both = np.concatenate([p[k] for k in kp], axis=-2) @ \
            np.concatenate([q[k] for k in kq], axis=-1)
        terms = {(k1, k2): both[..., i * a:(i + 1) * a, j * c:(j + 1) * c]
                 for i, k1 in enumerate(kp) for j, k2 in enumerate(kq)}
    elif all(v.ndim == 2 for v in q.values()) and len(kq) > 1:
        # single matrices on the right: one product per term of p with them side by side
        c = q[kq[0]].shape[-1]
        wide = np.concatenate([q[k] for k in kq], axis=-1)
        terms = {}
        for k1 in kp:
            both = _mm(p[k1], wide)
            terms.update({(k1, k2): both[..., j * c:(j + 1) * c] for j, k2 in enumerate(kq)})
    else:
        terms = {(k1, k2): _mm(p[k1], q[k2]) for k1 in kp for k2 in kq}
    for ((i1, j1), (i2, j2)), v in terms.items():
        key = (i1 + i2, j1 + j2)
        out[key] = out[key] + v if key in out else v
    return out


def _poly_block(blocks: list) -> dict:
    """Join polynomials of matrices as blocks (rows of columns); a missing term is zero."""
    keys = sorted({key for row in blocks for p in row for key in p})
    lead = np.broadcast_shapes(*(v.shape[:-2] for row in blocks for p in row
                                 for v in p.values()))
    heights = [next(iter(row[0].values())).shape[-2] for row in blocks]
    widths = [next(iter(p.values())).shape[-1] for p in blocks[0]]
    out = {}
    for key in keys:
        out[key] = np.concatenate([np.concatenate(
            [np.broadcast_to(p[key], lead + (h, w)) if key in p else
             np.zeros(lead + (h, w), dtype=complex) for p, w in zip(row, widths)], axis=-1)
            for row, h in zip(blocks, heights)], axis=-2)
    return out


#: cos^i s sin^j s as a sum of harmonics: {(i, j): {(m, kind): factor}}, kind 0 cos m s,
#: 1 sin m s (fewer terms than the monomials: 5 to degree 2, 7 to degree 3)
_HARMONICS = {(0, 0): {(0, 0): 1.0}, (1, 0): {(1, 0): 1.0}, (0, 1): {(1, 1): 1.0},
              (2, 0): {(0, 0): 0.5, (2, 0): 0.5}, (1, 1): {(2, 1): 0.5},
              (0, 2): {(0, 0): 0.5, (2, 0): -0.5},
              (3, 0): {(1, 0): 0.75, (3, 0): 0.25}, (2, 1): {(1, 1): 0.25, (3, 1): 0.25},
              (1, 2): {(1, 0): 0.25, (3, 0): -0.25}, (0, 3): {(1, 1): 0.75, (3, 1): -0.25}}


def _poly_stack(lead: tuple, *columns: dict, dtype=complex) -> tuple:
    """
    Return polynomials as harmonics of the slew side by side: (keys, (F, n, W, flat)).

    ``columns``: polynomials of matrices (n, W, rows, k_i) with the same rows, joined
    along their columns (a term one of them lacks is zero there); ``keys`` the
    harmonics (m, kind) of the coefficients' first axis. Each harmonic is summed in
    double, then stored as ``dtype``.
    """
    keys = sorted({h for c in columns for key in c for h in _HARMONICS[key]})
    shapes = [next(iter(c.values())).shape[-2:] for c in columns]
    rows, width = shapes[0][0], sum(k for _, k in shapes)
    out = np.empty((len(keys),) + lead + (rows, width), dtype=dtype)
    col = 0
    for c, (_, k) in zip(columns, shapes):
        for i, h in enumerate(keys):
            total = None
            for key, value in c.items():
                factor = _HARMONICS[key].get(h)
                if factor is not None:
                    term = value if factor == 1.0 else factor * value
                    total = term if total is None else total + term
            out[i, :, :, :, col:col + k] = 0.0 if total is None else total
        col += k
    return keys, out.reshape(out.shape[:3] + (-1,))


def _poly_basis(keys, slews_deg) -> np.ndarray:
    """Return the harmonics cos m s, sin m s at the slews: (S, F)."""
    s = np.radians(np.asarray(slews_deg, dtype=float))
    return np.stack([np.sin(m * s) if kind else np.cos(m * s) for m, kind in keys], axis=-1)


def _poly_at(basis: np.ndarray, coefficients: np.ndarray, shape: tuple) -> np.ndarray:
    """Evaluate coefficients (F, ..., flat) at the slews in one product: (S, ...) + shape."""
    flat = basis @ coefficients.reshape(len(coefficients), -1).view(basis.dtype)  # real
    return flat.view(coefficients.dtype).reshape(basis.shape[:1] + coefficients.shape[1:-1]
                                                 + shape)


def _rational_degree(rank: int) -> int:
    """
    Return the degree in the slew of the rational form's numerator a det K.

    K (rank x rank) is of degree 2, det K of 2 rank; a (degree 2) det K, and Lambda
    (3) adj K (2 rank - 2) [-B Y | g] (1): 2 rank + 2 (8 for the rank-3 update, 10 for
    the paper's rank 4).
    """
    return 2 * rank + 2


def _sample_slews(rank: int) -> np.ndarray:
    """Return the equally spaced slews that give the rational form exactly, deg."""
    count = 2 * _rational_degree(rank) + 1
    return np.arange(count) * 360.0 / count


def _interpolation(slews_deg, rank: int = 3) -> np.ndarray:
    """Return the trigonometric interpolation from the sample slews to ``slews_deg``."""
    keys = [(0, 0)] + [(m, kind) for m in range(1, _rational_degree(rank) + 1)
                       for kind in (0, 1)]
    return _poly_basis(keys, slews_deg) @ np.linalg.inv(_poly_basis(keys, _sample_slews(rank)))


#: From this many slews on, the maps come from the rational form (:func:`_rational_samples`:
#: the small algebra at the 17 or 21 sample slews), below it from the update at each slew;
#: by the update's rank.
RATIONAL_MIN_SLEWS = {rank: 2 * len(_sample_slews(rank)) for rank in (3, 4)}


def _rational_samples(parts, r, rank: int = 3) -> tuple:
    """
    Return a det K and det K at the sample slews: (17, n, W, R' 9), (17, n, W, 1).

    a = [Omega Y | A_l0] + Lambda K^-1 [-G T Y | g] = (det K [Omega Y | A_l0] + Lambda
    adj K [-G T Y | g]) / det K: numerator and denominator are trigonometric
    polynomials in the slew (degrees 8 and 6, K = I + G T Y T^T of degree 2), so that
    their values at 17 equally spaced slews give them at every slew exactly
    (:func:`_interpolation`). Single precision (the parts' harmonics summed in double):
    utilisations within 6e-7 relative of the double-precision update (the bench's model,
    JONSWAP Hs 1 m, Tp 6, 10, 16 s).
    """
    samples = _sample_slews(rank)
    at = {name: _poly_at(_poly_basis(parts[name][0], samples).astype(np.float32),
                         parts[name][1].astype(np.complex64), shape)
          for name, shape in (('direct', (r, 9)), ('lam', (r, rank)), ('gm', (rank, rank)),
                              ('update', (rank, 9)))}
    with np.errstate(all='ignore'):
        adj, det = _adjugate(at['gm'] + np.eye(rank, dtype=np.float32))
        q = at['lam'] @ (adj @ at['update'])
        q += det[..., None, None] * at['direct']
    return q.reshape(q.shape[:3] + (-1,)), det[..., None]


def _adjugate3(k: np.ndarray) -> tuple:
    """Return the adjugate (..., 3, 3) and determinant (...) of stacked 3 x 3 matrices."""
    a, b, c = k[..., 0, 0], k[..., 0, 1], k[..., 0, 2]
    d, e, f = k[..., 1, 0], k[..., 1, 1], k[..., 1, 2]
    g, h, i = k[..., 2, 0], k[..., 2, 1], k[..., 2, 2]
    out = np.empty_like(k)
    out[..., 0, 0] = e * i - f * h
    out[..., 0, 1] = c * h - b * i
    out[..., 0, 2] = b * f - c * e
    out[..., 1, 0] = f * g - d * i
    out[..., 1, 1] = a * i - c * g
    out[..., 1, 2] = c * d - a * f
    out[..., 2, 0] = d * h - e * g
    out[..., 2, 1] = b * g - a * h
    out[..., 2, 2] = a * e - b * d
    return out, a * out[..., 0, 0] + b * out[..., 1, 0] + c * out[..., 2, 0]


def _adjugate(k: np.ndarray) -> tuple:
    """Return the adjugate and determinant of stacked 3 x 3 or 4 x 4 matrices."""
    if k.shape[-1] == 3:
        return _adjugate3(k)
    adj = np.empty_like(k)
    for i in range(4):                  # the cofactors: 3 x 3 determinants of the minors
        for j in range(4):
            minor = np.delete(np.delete(k, i, axis=-2), j, axis=-1)
            adj[..., j, i] = (-1) ** (i + j) * _adjugate3(minor)[1]
    return adj, (k[..., 0, :] * adj[..., :, 0]).sum(axis=-1)


def _inverse(k: np.ndarray) -> np.ndarray:
    """Invert stacked 3 x 3 or 4 x 4 matrices by their adjugate (elementwise, no loop)."""
    adj, det = _adjugate(k)
    return adj / det[..., None, None]


def _close(a: np.ndarray, b: np.ndarray, scale: Optional[np.ndarray] = None) -> bool:
    """Return whether a and b agree to the structure's round-off, relative to b's size."""
    size = float(np.abs(b if scale is None else scale).max())
    return bool(np.abs(a - b).max() <= _STRUCTURE_TOLERANCE * max(size, 1e-300))


def _woodbury_parts(model, load, settings):
    """
    Return what of the product does not depend on the slew, or None where it does not apply.

    With the tip's translation y = x^C - [p^C]x alpha^C in place of the barge's, the
    load (its masses, stiffness, drag, wave force) does not depend on the slew; the
    barge's own system Z_b (mass, added mass, radiation and roll damping, hydrostatics,
    and the consistent formulation's moment of the tip load, the same at every slew)
    does not depend on it either. Condensing the load's five coordinates leaves, per
    wire length and frequency, the tip's dynamic stiffness G (3 x 3) and force g, and
    per configuration the barge's system Z_b + T^T G T, T = [I, -[p^C]x]: a rank-3
    update of Z_b, inverted by the Woodbury identity with one 3 x 3 matrix
    K = I + G T Z_b^-1 T^T per configuration and frequency. The responses' rows and
    T are a + b cos s + c sin s in the slew s: every map but K^-1 is a polynomial in
    (cos s, sin s) of matrices, worked out once per wire length and frequency. The
    paper's moment of the tip load, K(F, p^C), turns with the slew in its yaw column
    only (found and checked here, at four slews): its constant part stays in Z_b, the
    rest is a rank-1 term U(s) E^T, and the update is of rank 4 (``'rank'``: 3 or 4).
    """
    formulation = resolve_formulation(model, settings.formulation)
    if settings.extra_zeta > 0.0 or formulation not in ('consistent', 'paper'):
        return None
    geo, asm, prep, e = _systems(model, np.array([_TRIG_SLEWS_DEG[0]]), load, settings)
    limits = limit_values(settings, static_tension_n(geo))
    rows = np.flatnonzero(np.isfinite(limits).any(axis=0))
    if rows.size == 0:
        return None
    f = geo.G_L + geo.F_LB0

    def tip_moment(g):                  # the tip load's moment stiffness on the barge
        k = moment_stiffness(f, g.p_C)
        if formulation == 'consistent':
            k = k + moment_stiffness(-f, buoyancy_point(model, g))
        return k

    k_c = tip_moment(geo)
    # the responses' rows, the tip and its load's moment at the other slews (the load's
    # parts are the same)
    found, moments = [], []
    for slew in _TRIG_SLEWS_DEG + (_CHECK_SLEW_DEG,):
        geo_s = geometry(model, np.full(len(load.wires), slew), load.wires)
        op, _ = response_operators(model, geo_s, replace(asm, load_transform=load_transform(
            geo_s)))
        moments.append(tip_moment(geo_s))
        found.append((np.swapaxes(op[:, :, rows[:, None], ACTIVE_DOFS], 0, 1), geo_s.p_C[0]))
    # the moment a + b cos s + c sin s, turning (the paper's) in one column (the yaw's)
    k0, k90, k180, k45 = moments
    kk = {(1, 0): 0.5 * (k0 - k180), (0, 1): k90 - 0.5 * (k0 + k180)}
    c, s = np.cos(np.radians(_CHECK_SLEW_DEG)), np.sin(np.radians(_CHECK_SLEW_DEG))
    if not _close(0.5 * (k0 + k180) + c * kk[(1, 0)] + s * kk[(0, 1)], k45):
        return None
    turning = [j for j in range(3)
               if not all(_close(v[:, :, j], 0.0, k0) for v in kk.values())]
    if len(turning) > 1:                # more than a rank-1 term: not built
        return None
    turn = turning[0] if turning else None
    # a + b cos s + c sin s, checked at a fourth slew
    (op0, p0), (op90, p90), (op180, p180), (op45, p45) = found
    ops = {(0, 0): 0.5 * (op0 + op180), (1, 0): 0.5 * (op0 - op180)}
    ops[(0, 1)] = op90 - ops[(0, 0)]
    tips = {(0, 0): 0.5 * (p0 + p180), (1, 0): 0.5 * (p0 - p180)}
    tips[(0, 1)] = p90 - tips[(0, 0)]
    c, s = np.cos(np.radians(_CHECK_SLEW_DEG)), np.sin(np.radians(_CHECK_SLEW_DEG))
    if not (_close(ops[(0, 0)] + c * ops[(1, 0)] + s * ops[(0, 1)], op45)
            and _close(tips[(0, 0)] + c * tips[(1, 0)] + s * tips[(0, 1)], p45)):
        return None
    omega = load.omega
    n_w, n = len(load.wires), len(omega)
    lead = (n, n_w)                       # frequency first: blocks of it are contiguous
    table = model.barge_added_mass_by_frequency
    own = model.barge_mass_matrix if table is None else table.own_mass_matrix
    w = omega[:, None, None]
    z_b = np.broadcast_to(model.barge_stiffness_matrix - w ** 2 * own, (n, 6, 6)) \
        - w ** 2 * asm.added_mass_barge[:, 0:6, 0:6] \
        - 1j * w * asm.radiation_damping[:, 0:6, 0:6]
    roll = system.roll_damping(model, 1, settings.roll_damping_ratio)
    if roll is not None:
        z_b = z_b - 1j * w * roll[0, 0:6, 0:6]
    z_b = np.repeat(z_b[:, None], n_w, axis=1)                            # (n, W, 6, 6)
    z_b[:, :, 3:6, 3:6] += k_c[None]      # at slew 0, where the system was assembled
    # the load's part in the tip's coordinates (S^-T (Z - Z_b) S^-1): none on alpha^C
    s_inv = np.eye(11)
    s_inv[0:3, 3:6] = skew(geo.p_C[0])
    load_part = np.swapaxes(prep.base, 0, 1).copy()
    load_part[:, :, 0:6, 0:6] -= z_b
    lt = _mm(s_inv.T, _mm(load_part, s_inv))                             # (n, W, 11, 11)
    f_t = _mm(s_inv.T, np.swapaxes(e[:, :, :, 6:9], 0, 1))               # (n, W, 11, 3)
    if not (_close(lt[:, :, 3:6, :], 0.0, lt) and _close(lt[:, :, :, 3:6], 0.0, lt)
            and _close(f_t[:, :, 3:6], 0.0, f_t)):
        return None
    t, q = slice(0, 3), slice(6, 11)
    qq = np.linalg.solve(lt[:, :, q, q], np.concatenate((lt[:, :, q, t], f_t[:, :, q]),
                                                        axis=-1))        # (n, W, 5, 6)
    cond = lt[:, :, t, q] @ qq
    big_g = lt[:, :, t, t] - cond[..., 0:3]                             # (n, W, 3, 3)
    small_g = f_t[:, :, t] - cond[..., 3:6]                             # (n, W, 3, 3)
    if turn is not None:                  # the update's base: the moment's constant part
        z_b[:, :, 3:6, 3:6] -= kk[(1, 0)][None]
    y = np.linalg.inv(z_b)                                               # (n, W, 6, 6)
    tt = {}
    for key, p in tips.items():                                         # T = [I, -[p]x]
        tt[key] = np.zeros((3, 6))
        tt[key][:, 3:6] = -skew(p)
    tt[(0, 0)][:, 0:3] = np.eye(3)
    tt_t = {key: v.T for key, v in tt.items()}
    op_b = {key: v[..., 0:6] for key, v in ops.items()}
    op_q = {key: v[..., 6:11] for key, v in ops.items()}
    j_a = _poly_mul(op_q, {(0, 0): qq})                                 # [J | A_l0]
    j = {key: v[..., 0:3] for key, v in j_a.items()}
    u = _poly_mul(tt, {(0, 0): y})                                      # T Y
    # Omega Y = (op_b - J T) Y: J T with T's single matrices, then one product with Y
    omega = dict(op_b)
    for key, v in _poly_mul(j, tt).items():
        omega[key] = omega[key] - v if key in omega else -v
    omega_y = _poly_mul(omega, {(0, 0): y})
    lam = _poly_mul(omega_y, tt_t)                                      # Omega Y T^T
    gm = _poly_mul({(0, 0): big_g}, _poly_mul(u, tt_t))                 # G T Y T^T
    a_l0 = {key: v[..., 3:6].copy() for key, v in j_a.items()}          # (n, W, R', 3)
    if _TENSION in rows:                      # the tension's direct term: minus F_z
        a_l0[(0, 0)][:, :, int(np.flatnonzero(rows == _TENSION)[0])] -= \
            np.swapaxes(load.load_map[:, :, 2, :], 0, 1) / 1000.0
    # [A_b | A_l] = [Omega Y | A_l0] + Lambda K^-1 [-G T Y | g]: the update's right
    # factor, a + b cos s + c sin s
    update = {key: np.concatenate((-big_g @ v, small_g if key == (0, 0) else
                                   np.zeros_like(small_g)), axis=-1)
              for key, v in u.items()}
    if turn is not None:
        # the paper's tip-load moment, K(F, p^C) turning in column `turn`: a rank-1 term
        # U(s) E^T, U = (0, k_turn(s)) linear in cos s and sin s, E the unit vector of
        # that rotation; with it the update is of rank 4, A = [T^T | U], B = [G T; E^T]
        big_u = {}
        for key, v in kk.items():
            big_u[key] = np.zeros((n_w, 6, 1))
            big_u[key][:, 3:6, 0] = v[:, :, turn]
        y_e = y[:, :, 3 + turn:4 + turn, :]                             # E^T Y (n, W, 1, 6)
        lam = _poly_block([[lam, _poly_mul(omega_y, big_u)]])
        gm = _poly_block([[gm, _poly_mul({(0, 0): big_g}, _poly_mul(u, big_u))],
                          [_poly_mul({(0, 0): y_e}, tt_t), _poly_mul({(0, 0): y_e}, big_u)]])
        update = _poly_block([[update], [{(0, 0): np.concatenate(
            (-y_e, np.zeros(y_e.shape[:-1] + (3,))), axis=-1)}]])
    return {'rows': rows, 'limits': limits[:, rows], 'tips': tips,
            'rank': 3 if turn is None else 4,
            'update': _poly_stack(lead, update),
            'direct': _poly_stack(lead, omega_y, a_l0),
            'lam': _poly_stack(lead, lam),
            'gm': _poly_stack(lead, gm)}


def _product_woodbury(model, slews, load, heads, fb, weights, settings) -> Optional[np.ndarray]:
    """
    Return the largest utilisation of every slew sector and wire length at every heading.

    Shape (S, W, H). By :func:`_woodbury_parts` (None where it does not apply: a modal
    damping, the symmetric formulation), block by
    block of :data:`PARTS_LEADS` wire lengths x frequencies (the parts of a block, then
    its maps and headings' products: a few MB at a time, in cache): per sub-block of
    :data:`MAP_CONFIGURATIONS` configurations x frequencies, the maps of all
    configurations from those parts, then per sector (or group of
    :data:`HEADING_PRODUCTS`) the headings' products over the sub-block. The maps: from
    :data:`RATIONAL_MIN_SLEWS` slews on, their rational form (numerator and denominator
    interpolated from 17 sample slews, :func:`_rational_samples`: no 3 x 3 algebra per
    slew); below it, the update at each slew (one 3 x 3 inverse per configuration and
    frequency).
    """
    omega = load.omega
    n_s, n_w, n, n_h = len(slews), len(load.wires), len(omega), len(heads)
    moments = np.stack((weights, weights * omega ** 2))                 # (2, n)
    names = ('direct', 'lam', 'gm', 'update')
    m = bases = None
    block = max(1, PARTS_LEADS // n_w)
    sub = min(MAP_FREQUENCIES, max(1, MAP_CONFIGURATIONS // (n_s * n_w)))   # of a block of maps
    for first in range(0, n, block):
        part = slice(first, min(first + block, n))
        parts = _woodbury_parts(model, load.frequencies(part), settings)
        if parts is None:
            return None
        if m is None:                     # the same rows, tips and harmonics in every block
            rows, limits, tips, rank = parts['rows'], parts['limits'], parts['tips'], parts['rank']
            r = len(rows)
            rational = n_s >= RATIONAL_MIN_SLEWS[rank]
            eye = np.eye(rank, dtype=np.float32)
            # the maps in single precision (the parts summed in double, stored in
            # single): utilisations within 1e-5
            bases = {name: _poly_basis(parts[name][0], slews).astype(np.float32)
                     for name in names}
            interpolate = _interpolation(slews, rank).astype(np.float32)
            s_rad = np.radians(slews)[:, None]
            p_c = tips[(0, 0)] + np.cos(s_rad) * tips[(1, 0)] + np.sin(s_rad) * tips[(0, 1)]
            m = np.zeros((n_s, 2, n_w * r * n_h * 2))
            group = max(1, HEADING_PRODUCTS // (min(sub, n) * n_w * r * n_h))   # sectors at once
        if rational:
            q, det = _rational_samples(parts, r, rank)
        else:
            coefficients = {name: parts[name][1].astype(np.complex64) for name in names}
        om = omega[part]
        z = np.empty((n_s, len(om), 9, n_h), dtype=complex)            # the inputs, per sector
        z[:, :, 0:6] = np.moveaxis(fb[:, part], 0, -1)[None]
        z[:, :, 6:9] = _wave_at_load(model, p_c, om, heads)
        # as real numbers, against the maps' (re, im) pairs: [re | im] of the products
        # (a real product: a fifth faster than the complex one)
        zr = np.empty((n_s, len(om), 18, 2 * n_h), dtype=np.float32)
        zr[:, :, 0::2, :n_h], zr[:, :, 1::2, :n_h] = z.real, -z.imag
        zr[:, :, 0::2, n_h:], zr[:, :, 1::2, n_h:] = z.imag, z.real
        with np.errstate(all='ignore'):   # refused configurations: masked by the caller
            for start in range(0, len(om), sub):
                k = slice(start, min(start + sub, len(om)))
                nb = k.stop - k.start
                if rational:
                    a = _poly_at(interpolate, q[:, k], (r, 9))
                    a *= 1.0 / _poly_at(interpolate, det[:, k], (1, 1))
                else:
                    a = _poly_at(bases['direct'], coefficients['direct'][:, k], (r, 9))
                    lam = _poly_at(bases['lam'], coefficients['lam'][:, k], (r, rank))
                    inv = _inverse(_poly_at(bases['gm'], coefficients['gm'][:, k],
                                            (rank, rank)) + eye)
                    right = _poly_at(bases['update'], coefficients['update'][:, k], (rank, 9))
                    a += lam @ (inv @ right)                        # + Lambda K^-1 [-G T Y | g]
                a = a.reshape(n_s, nb, n_w * r, 9).view(np.float32)      # (re, im) pairs
                w2 = moments[:, first + k.start:first + k.stop].astype(np.float32)
                for i in range(0, n_s, group):
                    g = slice(i, min(i + group, n_s))
                    sq = a[g] @ zr[g, k]                           # (g, nb, W R', [re | im])
                    np.square(sq, out=sq)
                    m[g] += w2 @ sq.reshape(len(sq), nb, -1)
    with np.errstate(all='ignore'):
        m = m.reshape(n_s, 2, n_w, r, 2, n_h)
        m = m[..., 0, :] + m[..., 1, :]   # the squares of the real and imaginary parts
        _, _, mpm = statistics_of_moments(m[:, 0], m[:, 1], settings.duration_s)  # (S, W, R', H)
    lim = limits[None, :, :, None]
    ok = np.isfinite(lim)
    return np.where(ok, mpm / np.where(ok, lim, 1.0), 0.0).max(axis=2)


@dataclass(frozen=True)
class Combination:
    """
    The nearest safe combination of slew and wire length, at one heading.

    A rectangle of the product in which every configuration is within limits: the
    slew sectors from ``slew_range_deg[0]`` counter-clockwise to ``slew_range_deg[1]``
    (first > last through 0) with every wire length of ``wire_range_m``.

    Attributes
    ----------
    heading_deg : float
        Waves from, deg, relative to the bow (the current heading when
        ``heading_changed`` is False).
    heading_changed : bool
    slew_range_deg : (float, float)
    wire_range_m : (float, float)
    slew_deg, wire_length_m : float
        The nearest safe configuration, inside the ranges.
    steps : float
        Its distance from the current configuration: slew sectors plus wire steps.
    utilisation : float
        Its largest utilisation.

    """

    heading_deg: float
    heading_changed: bool
    slew_range_deg: tuple
    wire_range_m: tuple
    slew_deg: float
    wire_length_m: float
    steps: float
    utilisation: float


def _circular_run(mask: np.ndarray, i: int) -> tuple:
    """Return the (first, last) index of the run of True through index i, circularly."""
    n = len(mask)
    if mask.all():
        return 0, n - 1
    first = i
    while mask[(first - 1) % n]:
        first = (first - 1) % n
    last = i
    while mask[(last + 1) % n]:
        last = (last + 1) % n
    return first, last


def _run(mask: np.ndarray, j: int) -> tuple:
    """Return the (first, last) index of the run of True through index j."""
    first, last = j, j
    while first > 0 and mask[first - 1]:
        first -= 1
    while last < len(mask) - 1 and mask[last + 1]:
        last += 1
    return first, last


def nearest_combination(product: ConfigurationProduct, slew_deg: float, wire_length_m: float,
                        heading_deg: float) -> Optional[Combination]:
    """
    Return the nearest configuration within limits and the safe rectangle around it.

    Nearest: the fewest slew sectors (of the product's step) plus wire steps (of its
    spacing) from the current slew and wire, at the current heading (the product's
    heading nearest it) if any configuration there is within limits, else at the
    nearest heading that has one; equally near, the one that moves fewer of the two,
    then the lowest utilisation. The rectangle: the run of safe sectors through it at
    its wire length, then the run of wire lengths at which all of those sectors are
    safe. None when no configuration of the product is within its limits.
    """
    u = product.utilisation
    safe = np.where(np.isfinite(u), u, np.inf) < 1.0                    # (S, W, H)
    if not safe.any():
        return None
    slews, wires, heads = product.slews_deg, product.wire_lengths_m, product.headings_deg
    slew_step = 360.0 / len(slews)
    wire_step = float(np.median(np.diff(wires))) if len(wires) > 1 else 1.0
    turn = np.abs((heads - heading_deg + 180.0) % 360.0 - 180.0)
    current = int(np.argmin(turn))
    for h in sorted(range(len(heads)), key=lambda k: (turn[k] - turn[current], k)):
        ok = safe[:, :, h]
        if not ok.any():
            continue
        ds = np.abs((slews - slew_deg + 180.0) % 360.0 - 180.0) / slew_step
        dw = np.abs(wires - wire_length_m) / wire_step
        steps = ds[:, None] + dw[None, :]
        score = np.where(ok, steps, np.inf)
        best = float(score.min())
        ties = np.argwhere(score == best)
        # equally near: the one that moves fewer of slew and wire, then the lowest
        i, j = min(ties, key=lambda t: (int(ds[t[0]] >= 0.5) + int(dw[t[1]] >= 0.5),
                                        u[t[0], t[1], h], t[0], t[1]))
        s0, s1 = _circular_run(ok[:, j], int(i))
        sectors = np.arange(s0, s1 + 1) if s0 <= s1 else \
            np.concatenate((np.arange(s0, len(slews)), np.arange(0, s1 + 1)))
        w0, w1 = _run(ok[sectors].all(axis=0), int(j))
        return Combination(float(heads[h]), h != current,
                           (float(slews[s0]), float(slews[s1])),
                           (float(wires[w0]), float(wires[w1])), float(slews[i]),
                           float(wires[j]), best, float(u[i, j, h]))
    return None  # pragma: no cover (safe.any() above)
