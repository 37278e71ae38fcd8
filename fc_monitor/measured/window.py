"""
One window's work: the measured motions against the model, the modes, the sea.

The monitor asks for it (a :class:`WindowRequest`, each minute of input time once the
window is full) and the adapter works it out where it likes (the live node in a process
of its own, replay at once) with :func:`work_out_window`, then hands the
:class:`WindowResult` back: the same pattern as the advice
(:mod:`fc_monitor.monitor.advice_cache`), so that replay decides as the live node did.

The order of the work:

1. the sea from the barge's cross-spectra with the model's RAOs
   (:func:`fc_monitor.measured.sea.estimate_sea`);
2. each barge mode (roll, pitch, heave: the waves excite them) fitted on its channel's
   periodogram against the model's response in that sea with the mode's resonance free
   (:func:`fc_monitor.measured.identify.fit_mode`); :data:`PASSES` more than 1 would
   estimate the sea again with the RAOs so corrected, and the modes in it (joint
   estimation by alternation; on synthetic truth it scattered Hs more, so one pass);
3. the load's modes: the counter-swing (3.5-4 s) by SSI-cov on every channel
   (:func:`fc_monitor.measured.identify.identify`), the pendulum (25-30 s: what excites
   it is wind and the crane, hardly the waves) by the same fit as the barge's modes on
   the load tilt it shows most, against a flat forcing;
4. the roll damping ratio that makes the model's roll damping the identified one;
5. the roll damping again by random decrement of the roll whitened by the sea
   (:func:`fc_monitor.measured.identify.random_decrement_mode`): a second estimate
   beside the fit's, reported, not used by the calibration (docs/measured.md);
6. the load's mass the counter-swing periods say, over the configured one
   (:func:`fc_monitor.measured.compare.load_mass_factor`): what the drift of a wrong
   load is judged on.

Pure: no clock, no I/O; about 0.3-0.4 s of numpy for a 20 min window. What depends only
on the model and the configuration (the modes, their references and damping, the
transfer table: a quarter of a window's cost) is kept for the latest
:data:`SHARED_CONFIGURATIONS` configurations: a crane holds its configuration for many
windows, each a minute apart.
"""

from collections import OrderedDict
import math
from typing import Any, Dict, Optional, Tuple

from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.measured.channels import window_channels, WINDOW_RATE_HZ
from fc_monitor.measured.compare import (calibrated_roll_damping, load_mass_factor,
                                         measured_spectra, model_damping, model_references)
from fc_monitor.measured.identify import (fit_mode, IdentifiedMode, identify, modal_factor,
                                          periodogram, random_decrement_mode)
from fc_monitor.measured.request import WindowRequest, WindowResult
from fc_monitor.measured.sea import (cross_spectra, estimate_sea, SEA_CHANNELS, Transfer,
                                     transfer)
from fc_monitor.model.configuration import Configuration
from fc_monitor.model.modelfile import CraneModel
from fc_monitor.model.modes import solve
from fc_monitor.response import system
import numpy as np

#: the channel each barge mode is fitted on
MODE_CHANNELS = {'barge roll': 'barge_roll', 'barge pitch': 'barge_pitch',
                 'barge heave': 'barge_heave'}
#: passes of the sea-and-modes alternation (a second, with the RAOs corrected by the
#: modes fitted, scattered Hs more on synthetic truth: 0.69 to 1.27 m for 1 m, against
#: 0.80 to 1.06 m with one)
PASSES = 1
#: load modes slower than this (rad/s: periods above 12.6 s, the pendulum) are fitted on
#: the periodogram of their channel (SSI-cov's lags of 30 s see too few of their cycles)
SLOW_RAD_S = 0.5
#: the least damping ratio a pendulum fit starts from (the model's is near 0 in calm water)
PENDULUM_ZETA = 0.01
#: the configurations whose modes, references, damping and transfer table are kept
SHARED_CONFIGURATIONS = 4
_SHARED: 'OrderedDict[tuple, tuple]' = OrderedDict()


def _configuration_work(model: CraneModel, cfg: Configuration, names: Tuple[str, ...],
                        roll_damping_ratio: float, formulation: Optional[str]) -> Tuple[Any, ...]:
    """
    Return (modes, references, zeta_model, per_unit, grid, table) of a configuration.

    Kept for the latest :data:`SHARED_CONFIGURATIONS` (the model held with it: an id
    is not reused while its object lives); grid and table None without the barge's
    radiation damping. The same numbers as working them out again: nothing here reads
    the window's samples.
    """
    key = (id(model), cfg.slew_deg, cfg.wire_length_m, names, roll_damping_ratio, formulation)
    hit = _SHARED.get(key)
    if hit is not None and hit[0] is model:
        _SHARED.move_to_end(key)
        return hit[1:]
    modes = solve(model, cfg, formulation)
    refs = model_references(model, modes, names, formulation)
    wet = {ref.label: ref.omega_rad_s for ref in refs}
    zeta_model, per_unit = model_damping(model, cfg, roll_damping_ratio, wet, formulation)
    grid = table = None
    if zeta_model:
        grid = system.frequency_grid(model, np.array([ref.omega_rad_s for ref in refs]))
        table = transfer(model, cfg, grid, roll_damping_ratio, SEA_CHANNELS,
                         formulation=formulation)
    _SHARED[key] = (model, modes, refs, zeta_model, per_unit, grid, table)
    while len(_SHARED) > SHARED_CONFIGURATIONS:
        _SHARED.popitem(last=False)
    return modes, refs, zeta_model, per_unit, grid, table


def transfer_at(table: Transfer, heading_deg: float) -> np.ndarray:
    """Return the transfer functions at a heading, linear between the table's: (n, m)."""
    step = float(table.headings_deg[1] - table.headings_deg[0])
    x = (heading_deg % 360.0) / step
    i = int(math.floor(x)) % len(table.headings_deg)
    f = x - math.floor(x)
    return (1.0 - f) * table.h[i] + f * table.h[(i + 1) % len(table.headings_deg)]


def _pendulum(ref, channels: Dict[str, np.ndarray], zeta_model: float) -> IdentifiedMode:
    """Fit a pendulum mode on the load tilt channel its shape shows most."""
    names = [c for c in ('load_tilt_x', 'load_tilt_y') if c in channels]
    period_model = 2.0 * math.pi / ref.omega_rad_s
    if not names:
        return IdentifiedMode(ref.label, period_model, False)
    index = {c: i for i, c in enumerate(channels)}
    c = max(names, key=lambda n: abs(ref.shape[index[n]]))
    w, power = periodogram(channels[c], WINDOW_RATE_HZ)
    fit = fit_mode(w, power, np.ones_like(w), ref.omega_rad_s, max(zeta_model, PENDULUM_ZETA))
    if fit is None:
        return IdentifiedMode(ref.label, period_model, False)
    wn, zeta, sw, sz = fit
    return IdentifiedMode(ref.label, period_model, True, 2.0 * math.pi / wn,
                          2.0 * math.pi * sw / wn ** 2, zeta, sz, math.nan, 0)


def _roll_random_decrement(ref, values: np.ndarray, table: Transfer, grid: np.ndarray,
                           sea, zeta_model: float) -> Optional[tuple]:
    """
    Return the roll's (omega_n, zeta, stds) by random decrement of the sea-whitened roll.

    The forcing on the record's lines is the model's roll response in the estimated sea
    with the model's roll resonance taken off: |H D_model|^2 S
    (:func:`fc_monitor.measured.identify.random_decrement`).
    """
    n = len(values)
    w = 2.0 * math.pi * np.fft.rfftfreq(n, 1.0 / WINDOW_RATE_HZ)[1:]
    h = transfer_at(table, sea.direction_deg)[:, SEA_CHANNELS.index('barge_roll')]
    hc = np.interp(w, grid, h.real) + 1j * np.interp(w, grid, h.imag)
    wr = ref.omega_rad_s
    d_model = wr ** 2 - w ** 2 - 2j * zeta_model * wr * w
    forcing = np.abs(hc * d_model) ** 2 * jonswap(1.0, sea.tp_s, sea.gamma, w).s_m2s_rad
    return random_decrement_mode(values, WINDOW_RATE_HZ, wr, forcing)


def work_out_window(request: WindowRequest, model: CraneModel) -> WindowResult:
    """
    Return what a window of measured motions says of the model and the sea (pure).

    Raises
    ------
    fc_monitor.errors.FcMonitorError
        The configuration cannot be solved (the caller notes it; the monitor goes on).

    """
    r = request
    channels = window_channels(r.barge, r.load, r.imu_position_m)
    names = tuple(channels)
    duration = len(r.barge) / WINDOW_RATE_HZ
    cfg = Configuration(slew_deg=r.slew_deg, wire_length_m=r.wire_length_m)
    modes, refs, zeta_model, per_unit, grid, table = _configuration_work(
        model, cfg, names, r.roll_damping_ratio, r.formulation or None)
    omega_spec, spectra, stds = measured_spectra(channels)
    barge_refs = [ref for ref in refs if ref.label in MODE_CHANNELS]
    fitted: Dict[str, tuple] = {}
    sea = None
    rd = None
    if zeta_model:                          # the barge's radiation damping and excitation
        om, phi = cross_spectra(channels, SEA_CHANNELS)
        lines = {c: periodogram(channels[c], WINDOW_RATE_HZ) for c in set(MODE_CHANNELS.values())}

        def correction(w: np.ndarray) -> np.ndarray:
            out = np.ones((len(w), len(SEA_CHANNELS)), dtype=complex)
            for ref in barge_refs:
                if ref.label in fitted:
                    j = SEA_CHANNELS.index(MODE_CHANNELS[ref.label])
                    wn, zeta = fitted[ref.label][:2]
                    out[:, j] *= modal_factor(w, ref.omega_rad_s, zeta_model[ref.label],
                                              wn, zeta)
            return out

        for _ in range(PASSES):
            sea = estimate_sea(om, phi, table, correction if fitted else None)
            if sea.hs_m <= 0.0:
                break
            h = transfer_at(table, sea.direction_deg)
            new = {}
            for ref in barge_refs:
                c = MODE_CHANNELS[ref.label]
                w, power = lines[c]
                j = SEA_CHANNELS.index(c)
                hc = (np.interp(w, grid, h[:, j].real) + 1j * np.interp(w, grid, h[:, j].imag))
                model_power = np.abs(hc) ** 2 * jonswap(1.0, sea.tp_s, sea.gamma,
                                                        w).s_m2s_rad
                others = [o for o in barge_refs if o is not ref and o.label in fitted
                          and MODE_CHANNELS[o.label] == c]
                for o in others:
                    model_power = model_power * np.abs(modal_factor(
                        w, o.omega_rad_s, zeta_model[o.label], *fitted[o.label][:2])) ** 2
                fit = fit_mode(w, power, model_power, ref.omega_rad_s, zeta_model[ref.label])
                if fit is not None:
                    new[ref.label] = fit
            fitted = new
        if sea is not None and sea.hs_m <= 0.0:
            sea = None
        roll = [ref for ref in barge_refs if ref.label == 'barge roll']
        if sea is not None and roll and 'barge roll' in zeta_model:
            rd = _roll_random_decrement(roll[0], channels['barge_roll'], table, grid, sea,
                                        zeta_model['barge roll'])
    out = []
    for ref in refs:
        if ref.label in MODE_CHANNELS:
            period_model = 2.0 * math.pi / ref.omega_rad_s
            if ref.label in fitted:
                wn, zeta, sw, sz = fitted[ref.label]
                out.append(IdentifiedMode(ref.label, period_model, True, 2.0 * math.pi / wn,
                                          2.0 * math.pi * sw / wn ** 2, zeta, sz, math.nan,
                                          0))
            else:
                out.append(IdentifiedMode(ref.label, period_model, False))
    load_refs = [ref for ref in refs if ref.label not in MODE_CHANNELS]
    if load_refs:
        y = np.column_stack([channels[c] for c in names])
        fast = [ref for ref in load_refs if ref.omega_rad_s >= SLOW_RAD_S]
        slow = [ref for ref in load_refs if ref.omega_rad_s < SLOW_RAD_S]
        if fast:
            out += list(identify(y, WINDOW_RATE_HZ, [(ref.label, ref.omega_rad_s, ref.shape)
                                                     for ref in fast]))
        for ref in slow:   # the pendulum (25-30 s): its channel's periodogram, flat forcing
            out.append(_pendulum(ref, channels, zeta_model.get(ref.label, 0.0)))
    ratio, ratio_std, roll_zeta = math.nan, math.nan, zeta_model.get('barge roll', math.nan)
    if 'barge roll' in fitted and per_unit.get('barge roll', 0.0) > 0.0:
        zeta_id, zeta_std = fitted['barge roll'][1], fitted['barge roll'][3]
        ratio = calibrated_roll_damping(zeta_id, roll_zeta, r.roll_damping_ratio,
                                        per_unit['barge roll'])
        ratio_std = zeta_std / per_unit['barge roll']
    order = {ref.label: i for i, ref in enumerate(refs)}
    out.sort(key=lambda m: order[m.label])
    mass = load_mass_factor(model, modes, out, r.formulation or None)
    mass_factor, mass_std = (math.nan, math.nan) if mass is None else mass
    rd_zeta, rd_std = (math.nan, math.nan) if rd is None else (rd[1], rd[3])
    return WindowResult(r.key, r.end_s, duration, tuple(out), sea, stds, omega_spec, spectra,
                        ratio, ratio_std, roll_zeta, roll_zeta_rd=rd_zeta,
                        roll_zeta_rd_std=rd_std, load_mass_factor=mass_factor,
                        load_mass_std=mass_std)
