"""
The operational limit diagram: allowable Hs over the peak period, per heading.

For a family of JONSWAP seas (Tp 3 to 30 s, one gamma) and each heading, the Hs at
which the largest utilisation of the configuration's limits reaches 1, and the
response that governs it: the picture lift engineers plan a weather window with
(Roncetti et al., OMAE2015-42270; Guachamin Acero et al. 2016).
"""

from dataclasses import dataclass
import math
from typing import Sequence, Tuple

from fc_monitor.assessment.spectrum import jonswap, summarize
from fc_monitor.model.configuration import Configuration
from fc_monitor.model.modelfile import CraneModel
from fc_monitor.response import system, waves
from fc_monitor.response.predict import (allowable_batch, configuration_grid, limit_values,
                                         RESPONSE_NAMES, response_operators, ResponseSettings,
                                         static_tension_n)
import numpy as np

#: Peak periods of the diagram, s: every second from 3 to 30 s, the wind seas and
#: swells a crane barge works in.
DEFAULT_TP_S = tuple(float(t) for t in range(3, 31))
#: Headings when none are given, deg (waves from): head, bow quartering, beam, stern
#: quartering and following seas from port; a symmetric barge mirrors them to starboard.
DEFAULT_HEADINGS_DEG = (0.0, 45.0, 90.0, 135.0, 180.0)
#: JONSWAP peak enhancement of the diagram (the JONSWAP experiment's mean).
DEFAULT_GAMMA = 3.3


@dataclass(frozen=True)
class LimitDiagram:
    """
    Allowable Hs of one configuration over Tp, per heading.

    Attributes
    ----------
    slew_deg, wire_length_m : float
    headings_deg : ndarray, shape (h,)
        Waves coming from, deg.
    tp_s : ndarray, shape (t,)
    gamma : float
    allowable_hs_m : ndarray, shape (h, t)
        Inf where no limited response responds at all.
    governing : tuple of tuple of str, shape (h, t)
        Name of the governing response at each point.
    fraction_in_grid : ndarray, shape (t,)
        Share of each sea's m0 inside the frequencies of the hydrodynamic data; below
        about 0.95 the allowable Hs is optimistic (the energy outside is not counted).

    """

    slew_deg: float
    wire_length_m: float
    headings_deg: np.ndarray
    tp_s: np.ndarray
    gamma: float
    allowable_hs_m: np.ndarray
    governing: Tuple[Tuple[str, ...], ...]
    fraction_in_grid: np.ndarray


def limit_diagram(model: CraneModel, configuration: Configuration,
                  headings_deg: Sequence[float] = DEFAULT_HEADINGS_DEG,
                  tp_s: Sequence[float] = DEFAULT_TP_S, gamma: float = DEFAULT_GAMMA,
                  settings: ResponseSettings = ResponseSettings(),
                  require_barge_excitation: bool = True) -> LimitDiagram:
    """
    Compute the operational limit diagram of one configuration.

    Each heading is assembled once; the seas of every Tp (JONSWAP of Hs 1 m) are
    iterated together to their allowable Hs
    (:func:`fc_monitor.response.predict.allowable_batch`).

    Raises
    ------
    ModelFileError
        The model has no barge excitation (and it is required).
    ConfigurationError
        A heading that is not finite, a configuration the model refuses.

    """
    heads = np.array([waves.check_heading(h) for h in headings_deg])
    tps = np.asarray(tp_s, dtype=float)
    if require_barge_excitation:
        waves.require_excitation(model)
    geo, modes, omega = configuration_grid(model, configuration, settings.formulation)
    hs = np.full((len(heads), len(tps)), math.inf)
    names = []
    seas = [jonswap(1.0, float(tp), gamma) for tp in tps]
    weights = np.array([system.spectrum_weights(omega, sea) for sea in seas])   # (t, n)
    limits = limit_values(settings, static_tension_n(geo)[0])
    extra = system.extra_damping(model, geo, modes, settings.extra_zeta,
                                 settings.roll_damping_ratio)
    for i, h in enumerate(heads):
        asm = system.assemble(model, geo, omega, h, settings.formulation,
                              require_barge_excitation)
        op, r0 = response_operators(model, geo, asm)
        factor, gov, _ = allowable_batch(system.prepare(asm, extra), op, r0, limits, weights,
                                         settings)
        hs[i] = factor                  # the reference seas have Hs = 1 m
        names.append(tuple(RESPONSE_NAMES[g] if np.isfinite(f) else ''
                           for g, f in zip(gov, factor)))
    return LimitDiagram(slew_deg=float(geo.slew_deg[0]), wire_length_m=float(geo.wire_length_m[0]),
                        headings_deg=heads, tp_s=tps, gamma=gamma, allowable_hs_m=hs,
                        governing=tuple(names),
                        fraction_in_grid=weights.sum(axis=1) / np.array(
                            [summarize(sea).m0 for sea in seas]))
