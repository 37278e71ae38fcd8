"""
The model beside the measurement: its modes as the channels see them, spectra, skill.

- :func:`model_references`: each mode the channels see, with its frequency with the
  barge's A(omega_n) (the period the barge shows, not the A_inf one the eigenproblem
  gives: 3 % apart in roll on the consistent model) and its shape on the channels;
- :func:`model_damping`: the damping ratio the response applies per mode (radiation at
  the mode's frequency plus the viscous roll damping), and how much of it one unit of
  ``roll_damping_ratio`` makes: what turns an identified roll damping into the
  parameter (:func:`calibrated_roll_damping`);
- :func:`measured_spectra`: Welch spectra and standard deviations of the channels;
- :func:`predicted_spectra`: the same from the predicted response's RAOs in the sea.
"""

from dataclasses import dataclass
import math
from typing import Dict, Optional, Sequence, Tuple

from fc_monitor.measured.channels import WINDOW_RATE_HZ
from fc_monitor.model.configuration import Configuration, geometry
from fc_monitor.model.frequency_dependent import frequency_dependent_modes
from fc_monitor.model.matrices import ACTIVE_DOFS
from fc_monitor.model.modelfile import CraneModel
from fc_monitor.model.modes import ModalResult, solve_batch
from fc_monitor.response import RESPONSE_NAMES, ResponsePrediction
from fc_monitor.response import system, waves
import numpy as np
import scipy.signal

#: the modes each IMU's channels see, by label
BARGE_MODES = ('barge roll', 'barge heave', 'barge pitch')
LOAD_MODES = ('load pendulum, longitudinal', 'load pendulum, transverse',
              'wire-load counter-swing, longitudinal', 'wire-load counter-swing, transverse')
#: the coordinate (of 12) and the unit factor of each channel
CHANNEL_DOFS = {'barge_roll': (3, 180.0 / math.pi), 'barge_pitch': (4, 180.0 / math.pi),
                'barge_heave': (2, 1.0), 'load_tilt_x': (9, 180.0 / math.pi),
                'load_tilt_y': (10, 180.0 / math.pi)}
#: Welch segments, s: 16 cycles of a 10 s roll in each, 0.004 Hz bins
WELCH_SEGMENT_S = 256.0


@dataclass(frozen=True)
class Reference:
    """A mode of the model as the channels see it."""

    label: str
    omega_rad_s: float            # with A(omega_n)
    omega_inf_rad_s: float        # with A_inf (the monitor's modes)
    shape: np.ndarray             # (m,) on the channels, in their units


def model_references(model: CraneModel, modes: ModalResult, channels: Sequence[str],
                     formulation: Optional[str] = None) -> Tuple[Reference, ...]:
    """
    Return the modes of ``modes`` the channels see, with A(omega_n) where the model has it.

    A barge mode needs the barge channels, a load mode the load's.
    """
    wanted = BARGE_MODES + (LOAD_MODES if 'load_tilt_x' in channels else ())
    cfg = Configuration(slew_deg=modes.slew_deg, wire_length_m=modes.wire_length_m)
    if model.barge_added_mass_by_frequency is not None:
        wet = {m.label: m.omega_rad_s for m in frequency_dependent_modes(
            model, cfg, formulation or modes.formulation, modes)}
    else:
        wet = {}
    out = []
    for mode in modes.modes:
        if mode.label not in wanted:
            continue
        shape = np.array([mode.shape[CHANNEL_DOFS[c][0]] * CHANNEL_DOFS[c][1]
                          for c in channels])
        out.append(Reference(mode.label, wet.get(mode.label, mode.omega_rad_s),
                             mode.omega_rad_s, shape))
    return tuple(out)


def model_damping(model: CraneModel, configuration: Configuration, roll_damping_ratio: float,
                  wet_omega: Optional[Dict[str, float]] = None,
                  formulation: Optional[str] = None) -> Tuple[Dict[str, float],
                                                              Dict[str, float]]:
    """
    Return the model's damping ratio per mode label, and per unit of roll damping ratio.

    zeta_j = phi_j^T (B(omega_j) + B_roll) phi_j / (2 omega_j m_j) on the A_inf shape,
    at the frequency with A(omega_n) when ``wet_omega`` gives it (label -> rad/s), the
    modal mass then m_j = k_j / omega_j^2 (the stiffness is the same): the ratio the
    barge shows, as :func:`fc_monitor.response.system.modal_damping_ratios` gives it at
    A_inf. Linear in the roll damping ratio: zeta = zeta_radiation + ratio x per unit.
    Empty without the barge's radiation damping. The load's drag comes on top in a sea.
    """
    table = model.barge_added_mass_by_frequency
    if table is None or table.damping is None:
        return {}, {}
    geo = geometry(model, configuration.slew_deg, configuration.wire_length_m)
    batch = solve_batch(model, geo, formulation)
    result = batch.result(0)
    roll_unit = system.roll_damping(model, 1, 1.0)[0]
    total, unit = {}, {}
    for mode in result.modes:
        phi = mode.shape
        w_inf = mode.omega_rad_s
        w = (wet_omega or {}).get(mode.label, w_inf)
        b = np.zeros((12, 12))
        b[0:6, 0:6] = waves.interp_rows(table.omega_rad_s, table.damping,
                                        np.array([w]))[0]
        m_inf = float(phi[ACTIVE_DOFS] @ result.mass_matrix @ phi[ACTIVE_DOFS])
        m_wet = m_inf * (w_inf / w) ** 2
        total[mode.label] = float(phi @ (b + roll_damping_ratio * roll_unit) @ phi
                                  / (2.0 * w * m_wet))
        unit[mode.label] = float(phi @ roll_unit @ phi / (2.0 * w * m_wet))
    return total, unit


def calibrated_roll_damping(identified_zeta: float, model_zeta: float,
                            assumed_ratio: float, per_unit: float) -> float:
    """
    Return the roll damping ratio that makes the model's roll mode damping the identified.

    ``model_zeta`` is the model's roll mode damping at ``assumed_ratio``; ``per_unit`` its
    change per unit of the ratio. The result is held to 0 or more.
    """
    if not per_unit > 0.0:
        return assumed_ratio
    return max(0.0, assumed_ratio + (identified_zeta - model_zeta) / per_unit)


def measured_spectra(channels: Dict[str, np.ndarray], rate_hz: float = WINDOW_RATE_HZ,
                     segment_s: float = WELCH_SEGMENT_S) -> tuple:
    """
    Return Welch's spectra of the channels: omega rad/s (k,), {name: S (k,)}, {name: std}.

    One-sided, per rad/s, in the channels' units squared; the standard deviation is that
    of the detrended record.
    """
    n = min(len(v) for v in channels.values())
    nper = int(min(n, round(segment_s * rate_hz)))
    spectra, stds = {}, {}
    omega = np.zeros(0)
    for name, values in channels.items():
        f, p = scipy.signal.welch(values[:n], fs=rate_hz, nperseg=nper, detrend='linear')
        omega = 2.0 * math.pi * f
        spectra[name] = p / (2.0 * math.pi)
        stds[name] = float(np.std(scipy.signal.detrend(values[:n])))
    return omega, spectra, stds


def predicted_std(prediction: ResponsePrediction, names: Sequence[str]) -> Dict[str, float]:
    """Return the predicted standard deviation of each named response (deg, m)."""
    return {n: float(prediction.responses[RESPONSE_NAMES.index(n)].std) for n in names
            if n in RESPONSE_NAMES}


def predicted_spectra(prediction: ResponsePrediction, spectrum, names: Sequence[str],
                      omega_rad_s: np.ndarray) -> Dict[str, np.ndarray]:
    """Return |RAO|^2 S on ``omega_rad_s`` for each named response of a prediction."""
    w = prediction.omega_rad_s
    s = np.interp(w, spectrum.omega_rad_s, spectrum.s_m2s_rad, left=0.0, right=0.0)
    out = {}
    for name in names:
        r = prediction.responses[RESPONSE_NAMES.index(name)]
        out[name] = np.interp(omega_rad_s, w, np.abs(r.rao) ** 2 * s, left=0.0, right=0.0)
    return out


#: the modes whose periods say the load's mass: the wire-load counter-swing (the waves
#: excite it, SSI-cov identifies it within 0.5 %; a 20 % heavier load moves it 3-4 %)
MASS_MODES = ('wire-load counter-swing, longitudinal', 'wire-load counter-swing, transverse')
#: the load mass ratio the sensitivity of each period is taken at (a finite difference)
MASS_STEP = 1.2


def with_load_mass(model: CraneModel, factor: float) -> CraneModel:
    """Return ``model`` with its load ``factor`` times as heavy (its own mass matrix too)."""
    from dataclasses import replace
    added = model.load_added_mass
    if added is not None:
        added = replace(added, own_mass_matrix=added.own_mass_matrix * factor)
    return replace(model, load_mass_kg=float(model.load_mass_kg * factor),
                   load_mass_matrix=model.load_mass_matrix * factor, load_added_mass=added)


def load_mass_factor(model: CraneModel, modes: ModalResult, identified: Sequence,
                     formulation: Optional[str] = None) -> Optional[Tuple[float, float]]:
    """
    Return the load's mass over the configured one that the counter-swing periods say.

    Each period T_j of :data:`MASS_MODES` moves with the load mass m as
    d ln T_j = s_j d ln m, s_j taken from the model at m and :data:`MASS_STEP` m (about
    -0.2 on the consistent model: a heavier load, a shorter period); each identified
    period gives ln(m / m_model) = ln(T_j / T_j,model) / s_j, their mean weighted by the
    inverse of their variances (std of ln T_j over s_j) is the estimate. The counter-swing's period
    also moves with the wire length and the hook's mass: the factor is the load mass
    that would explain the periods, not a weighing.

    Returns
    -------
    (factor, std) or None
        None when no counter-swing mode is identified with a finite uncertainty.

    """
    from fc_monitor.model.modes import solve
    cfg = Configuration(slew_deg=modes.slew_deg, wire_length_m=modes.wire_length_m)
    heavy = {m.label: m.omega_rad_s for m in solve(with_load_mass(model, MASS_STEP), cfg,
                                                   formulation or modes.formulation).modes}
    base = {m.label: m.omega_rad_s for m in modes.modes}
    num = den = 0.0
    for m in identified:
        if m.label not in MASS_MODES or not (m.identified and math.isfinite(m.period_std_s)
                                             and m.period_std_s > 0.0):
            continue
        if m.label not in heavy or m.label not in base:
            continue
        s = math.log(base[m.label] / heavy[m.label]) / math.log(MASS_STEP)
        if not abs(s) > 0.02:            # the period hardly moves with the mass
            continue
        value = math.log(m.period_s / m.model_period_s) / s
        var = (m.period_std_s / m.period_s / s) ** 2
        num += value / var
        den += 1.0 / var
    if den <= 0.0:
        return None
    return math.exp(num / den), math.exp(num / den) * math.sqrt(1.0 / den)
