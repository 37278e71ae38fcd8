"""
Advice on the limits: which slew sectors, wire lengths and headings bring the lift within limits.

For the sea of the moment and the current configuration, the largest utilisation of
the limits at every slew sector (current wire, current heading), every wire length
(current slew and heading) and every heading (current slew and wire), and, when the
current configuration is over its limits and none of those brings it within them, of
every combination of them
(:mod:`fc_monitor.response.configuration_product`: 72 sectors x every wire length x 24
headings); and the sentence an operator can act on: "wire <= 9 m or slew 95-160 deg
brings it within limits", "slew 120-140 deg with wire 16-20 m brings it within limits
(no slew, wire length or heading on its own does)". Pure and batched: the configurations
of the wire line are assembled and solved together (one numpy solve of all their
frequencies), the slew and heading lines are products of one wire length
(:func:`~fc_monitor.response.configuration_product.product_utilisation` on the whole grid),
cheap enough to run beside the node (it must run off the node's executor thread; wiring it
is the node's business).

Approximations, each stated in docs/response.md:

- the linearized drag is held at the current configuration's (per metre, by depth
  below the water line; zero where the current load is dry), not iterated per
  configuration;
- one common frequency grid for all configurations: :data:`ADVICE_POINTS` geometric
  points (about 1.5 % spacing) instead of each configuration's refinement at its
  own natural frequencies.
"""

from dataclasses import dataclass, replace
from typing import Optional, Sequence

from fc_monitor.assessment.resonance_advice import default_wire_lengths, sector_ranges, true_runs
from fc_monitor.assessment.spectrum import WaveSpectrum
from fc_monitor.errors import ConfigurationError
from fc_monitor.model.configuration import geometry
from fc_monitor.model.modelfile import CraneModel
from fc_monitor.model.modes import accepted, solve_batch
from fc_monitor.response import system, waves
from fc_monitor.response.configuration_product import (
    advice_grid, ADVICE_POINTS, Combination, ConfigurationProduct, held_drag,
    nearest_combination, product_utilisation, subset)
from fc_monitor.response.predict import (limit_values, response_operators,
                                         ResponsePrediction, ResponseSettings,
                                         static_tension_n, statistics)
import numpy as np

#: Configurations solved together in one batch of a line: bounds the memory (a batch
#: holds about 1.2 MB per configuration at 300 frequencies) and keeps it in cache; the
#: results do not depend on it.
ADVICE_CHUNK = 16
#: Slew sectors every 5 deg, headings every 15 deg.
SECTOR_STEP_DEG = 5.0
HEADING_STEP_DEG = 15.0
#: At most this many ranges per quantity in the sentence (nearest first).
MAX_RANGES = 2


@dataclass(frozen=True)
class LimitAdvice:
    """
    Largest utilisation along the three lines through the current configuration.

    NaN marks a configuration the model refuses (hook under water, slack wire,
    statically unstable).

    Attributes
    ----------
    slew_deg, wire_length_m, heading_deg : float
        The current configuration and heading (waves from, deg).
    utilisation : float
        The current configuration's largest utilisation on the advice's grid.
    sector_slew_deg, sector_utilisation : ndarray, shape (72,)
    wire_lengths_m, wire_utilisation : ndarray, shape (w,)
    headings_deg, heading_utilisation : ndarray, shape (24,)
    sentence : str
        What brings it within limits, or '' when it is within them already.
    product : ConfigurationProduct or None
        Every combination of slew sector, wire length and heading (headings from the
        current one in 15 deg steps); None when the current configuration is within
        its limits, a single change brings it within them, or it was not asked for.
    combination : Combination or None
        The nearest safe combination in the product; None when there is no product or
        nothing in it is within limits.

    """

    slew_deg: float
    wire_length_m: float
    heading_deg: float
    utilisation: float
    sector_slew_deg: np.ndarray
    sector_utilisation: np.ndarray
    wire_lengths_m: np.ndarray
    wire_utilisation: np.ndarray
    headings_deg: np.ndarray
    heading_utilisation: np.ndarray
    sentence: str
    product: Optional[ConfigurationProduct] = None
    combination: Optional[Combination] = None


def advise_limits(model: CraneModel, prediction: ResponsePrediction, spectrum: WaveSpectrum,
                  settings: ResponseSettings = ResponseSettings(),
                  wire_lengths_m: Optional[Sequence[float]] = None,
                  require_barge_excitation: bool = True,
                  combinations: bool = True) -> LimitAdvice:
    """
    Find the slew sectors, wire lengths and headings that bring the utilisation below 1.

    Parameters
    ----------
    model : CraneModel
        Barge (with its wave excitation), crane and load.
    prediction : ResponsePrediction
        The current configuration's prediction in ``spectrum`` (its heading and its
        converged drag are used).
    spectrum : WaveSpectrum
        The sea.
    settings : ResponseSettings
        Limits, duration, extra damping (the drag is held, see the module).
    wire_lengths_m : sequence of float, optional
        Default: every 1 m from 1 m to the hook at the water line.
    require_barge_excitation : bool
        As :func:`fc_monitor.response.predict`.
    combinations : bool
        Work out the full product (and the nearest safe combination) when the current
        configuration is over its limits and no single change (slew, wire length or
        heading) brings it within them: 0.7-0.9 s of numpy, where the lines take 0.15-0.25 s.

    Returns
    -------
    LimitAdvice

    """
    omega = advice_grid(model, ADVICE_POINTS)
    weights = system.spectrum_weights(omega, spectrum)
    drag_depth, drag_value = held_drag(prediction)

    sectors = np.arange(0.0, 360.0, SECTOR_STEP_DEG)
    wires = default_wire_lengths(model) if wire_lengths_m is None else \
        np.asarray(wire_lengths_m, dtype=float)
    headings = np.arange(0.0, 360.0, HEADING_STEP_DEG)
    slew, wire, heading = prediction.slew_deg, prediction.wire_length_m, prediction.heading_deg

    def line(slews, lengths, head):
        return _utilisation(model, slews, lengths, head, omega, weights, drag_depth,
                            drag_value, settings, require_barge_excitation)

    def through(slews, lengths, heads):
        return product_utilisation(model, prediction, spectrum, settings, omega, lengths,
                                   slews, heads, require_barge_excitation,
                                   band=0.0).utilisation

    current = float(line(np.array([slew]), np.array([wire]), heading)[0])
    wire_u = line(np.full_like(wires, slew), wires, heading)
    # the slew and heading lines as products of one wire length: every slew's system
    # from one wire length's parts, every heading from one solve (the whole grid)
    sector_u = through(sectors, [wire], [heading])[:, 0, 0]
    heading_u = through([slew], [wire], headings)[0, 0]
    product = combination = None
    single = any((u < 1.0).any() for u in (sector_u, wire_u, heading_u))
    if combinations and current >= 1.0 and not single:
        product = product_utilisation(
            model, prediction, spectrum, settings, omega, wires, sectors,
            (heading + headings) % 360.0, require_barge_excitation)
        combination = nearest_combination(product, slew, wire, heading)
    advice = LimitAdvice(slew_deg=slew, wire_length_m=wire, heading_deg=heading,
                         utilisation=current, sector_slew_deg=sectors,
                         sector_utilisation=sector_u, wire_lengths_m=wires,
                         wire_utilisation=wire_u, headings_deg=headings,
                         heading_utilisation=heading_u, sentence='', product=product,
                         combination=combination)
    return replace(advice, sentence=advice_sentence(advice))


def line_utilisation(model: CraneModel, prediction: ResponsePrediction, spectrum: WaveSpectrum,
                     slews_deg: np.ndarray, wire_lengths_m: np.ndarray,
                     settings: ResponseSettings = ResponseSettings()) -> np.ndarray:
    """
    Return the largest utilisation of configurations at the prediction's heading: (N,).

    As the advice computes its lines (drag held at ``prediction``'s, common grid); NaN
    where the model refuses a configuration.
    """
    omega = advice_grid(model, ADVICE_POINTS)
    depth, value = held_drag(prediction)
    return _utilisation(model, np.asarray(slews_deg, dtype=float),
                        np.asarray(wire_lengths_m, dtype=float), prediction.heading_deg, omega,
                        system.spectrum_weights(omega, spectrum), depth, value, settings, True)


def _utilisation(model, slews, lengths, heading, omega, weights, drag_depth, drag_value,
                 settings, require_barge_excitation) -> np.ndarray:
    """Largest utilisation of each configuration of a line, NaN where refused: (N,)."""
    out = np.full(len(slews), np.nan)
    ok = np.zeros(len(slews), dtype=bool)
    for i, (s, w) in enumerate(zip(slews, lengths)):
        try:
            geometry(model, s, w)
            ok[i] = True
        except ConfigurationError:
            pass
    index = np.flatnonzero(ok)
    if index.size == 0:
        return out
    geo = geometry(model, slews[index], lengths[index])
    stable = accepted(model, geo, settings.formulation)
    index = index[stable]
    if index.size == 0:
        return out
    for start in range(0, index.size, ADVICE_CHUNK):
        part = index[start:start + ADVICE_CHUNK]
        out[part] = _chunk_utilisation(model, slews[part], lengths[part], heading, omega,
                                       weights, drag_depth, drag_value, settings,
                                       require_barge_excitation)
    return out


def _chunk_utilisation(model, slews, lengths, heading, omega, weights, drag_depth, drag_value,
                       settings, require_barge_excitation) -> np.ndarray:
    """Largest utilisation of accepted configurations, solved together: (N,)."""
    geo = geometry(model, slews, lengths)
    asm = system.assemble(model, geo, omega, heading, settings.formulation,
                          require_barge_excitation)
    depth = -asm.strips.z_m - (-geo.immersion_m[:, None] + model.load_length_m / 2.0)
    depth = np.maximum(depth, 0.0)                    # below the water line, m
    b = np.stack([np.interp(depth, drag_depth, drag_value[:, j]) for j in range(2)], axis=-1)
    t_l = asm.load_transform
    extra = np.swapaxes(t_l, 1, 2) @ waves.strip_drag_matrices(asm.strips, b) @ t_l
    roll = system.roll_damping(model, len(geo), settings.roll_damping_ratio)
    if roll is not None:
        extra = extra + roll
    if settings.extra_zeta > 0.0:       # one configuration at a time: the number of
        for c in range(len(geo)):          # rigid-body modes may differ along a line
            one = subset(geo, c, c + 1)
            extra[c] += system.modal_damping(model, one, solve_batch(model, one,
                                                                     settings.formulation),
                                             settings.extra_zeta)[0]
    prep = system.prepare(asm, extra)                  # the held drag in the matrix
    x, _, _ = prep.solve(b, damping_in_base=True)
    x12 = np.zeros(x.shape[:2] + (12,), dtype=complex)
    x12[:, :, [i for i in range(12) if i != 8]] = x
    op, r0 = response_operators(model, geo, asm)
    rao = np.einsum('cnrj,cnj->crn', op, x12) + np.swapaxes(r0, 1, 2)
    _, _, mpm = statistics(rao, omega, weights, settings.duration_s)
    limits = limit_values(settings, static_tension_n(geo))
    util = np.where(np.isfinite(limits), mpm / np.where(np.isfinite(limits), limits, 1.0), 0.0)
    return util.max(axis=1)


def advice_sentence(advice: LimitAdvice) -> str:
    """
    Say what brings the utilisation below 1, nearest changes first.

    '' when the current configuration is within its limits. The single changes (wire,
    slew, heading) first; then the nearest safe combination of slew and wire when it
    needs both (:func:`combination_text`); 'no slew, wire length or heading on its own
    brings it within limits' when no single change does and there is no product, and
    that nothing in the crane's range does when the product has nothing safe.
    """
    if advice.utilisation < 1.0:
        return ''
    parts = []
    wires = advice.wire_lengths_m
    runs = true_runs(advice.wire_utilisation < 1.0)
    runs.sort(key=lambda r: max(wires[r[0]] - advice.wire_length_m,
                                advice.wire_length_m - wires[r[1]], 0.0))
    texts = []
    for i, j in runs[:MAX_RANGES]:
        if i == j:
            texts.append(f'{wires[i]:g} m')
        elif i == 0:
            texts.append(f'<= {wires[j]:g} m')
        elif j == len(wires) - 1:
            texts.append(f'>= {wires[i]:g} m')
        else:
            texts.append(f'{wires[i]:g}-{wires[j]:g} m')
    if texts:
        parts.append('wire ' + ' or '.join(texts))
    for name, every, values, util, current in (
            ('slew', 'any slew', advice.sector_slew_deg, advice.sector_utilisation,
             advice.slew_deg),
            ('waves from', 'waves from any heading', advice.headings_deg,
             advice.heading_utilisation, advice.heading_deg)):
        selected = util < 1.0
        excluded = sector_ranges(values, ~selected, current)
        if selected.all():
            parts.append(every)
        elif len(excluded) == 1 and 2 * selected.sum() > selected.size:
            # most of the circle: say the part that is not ("waves from any heading but
            # 0 deg", not "waves from 15-345 deg")
            a, b = excluded[0]
            parts.append(f'{every} but ' + (f'{a:g} deg' if a == b else f'{a:g}-{b:g} deg'))
        elif selected.any():
            ranges = sector_ranges(values, selected, current)[:MAX_RANGES]
            parts.append(f'{name} ' + ' or '.join(
                f'{a:g} deg' if a == b else f'{a:g}-{b:g} deg' for a, b in ranges))
    combo = advice.combination
    if parts:
        if combo is not None and _both_change(advice, combo) and not combo.heading_changed:
            parts.append(combination_text(combo))
        return ' or '.join(parts) + ' brings it within limits'
    if combo is not None:
        return (f'{combination_text(combo)} brings it within limits (no slew, wire length '
                f'or heading on its own does)')
    if advice.product is not None:
        product = advice.product
        accepted = np.isfinite(product.utilisation).any(axis=(0, 2))
        span = product.wire_lengths_m[accepted] if accepted.any() else product.wire_lengths_m
        return (f'no slew, wire length ({span.min():g}-{span.max():g} m) or heading, alone or '
                f'together, brings it within limits')
    return 'no slew, wire length or heading on its own brings it within limits'


def _both_change(advice: LimitAdvice, combo: Combination) -> bool:
    """Say whether the combination leaves neither the current slew sector nor wire length."""
    a, b = combo.slew_range_deg
    slew = advice.slew_deg % 360.0
    step = 360.0 / len(advice.sector_slew_deg)
    inside = (a - step / 2.0 <= slew <= b + step / 2.0) if a <= b else \
        (slew >= a - step / 2.0 or slew <= b + step / 2.0)
    low, high = combo.wire_range_m
    return not inside and not (low - 0.5 <= advice.wire_length_m <= high + 0.5)


def combination_text(combo: Combination) -> str:
    """Say a combination: 'slew 120-140 deg with wire 16-20 m' (' and waves from 60 deg')."""
    a, b = combo.slew_range_deg
    slew = f'{a:g} deg' if a == b else f'{a:g}-{b:g} deg'
    low, high = combo.wire_range_m
    wire = f'{low:g} m' if low == high else f'{low:g}-{high:g} m'
    text = f'slew {slew} with wire {wire}'
    if combo.heading_changed:
        text = f'{text} and waves from {combo.heading_deg:g} deg'
    return text
