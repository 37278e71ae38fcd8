"""
A "true" crane that may differ from the model, and the IMU records it gives.

The truth is the same linear frequency-domain system the response predicts
(:mod:`fc_monitor.response.system`: own and added mass A(omega), radiation damping
B(omega), the barge's viscous roll damping, the load's drag linearized in the sea,
the stiffness of the configuration), built for another load mass, roll damping or wire
length (:class:`Truth`). Its motions are a Gaussian record: the sea is a sum of wave
components on the lines omega_k = k 2 pi / T of a record of length T, each with a
complex Gaussian amplitude (E|c_k|^2 = 2 S(omega_k) d omega, so that the record is a
sample of the stationary Gaussian sea, with the periodogram's chi-square scatter), and
the coordinates are X_k = Z(omega_k)^-1 F(omega_k) c_k with the system matrix
Z = C - omega^2 (M + A) - i omega B and the wave force F interpolated from the response
grid to every line (smooth functions of omega; the resonant peaks come from the exact
solve at each line). On top, an optional broadband horizontal force on the load (wind
gusts) excites the modes the waves do not reach (the pendulum at 25-30 s). The sum is
taken with one inverse FFT: the exact steady-state response of the linear system on
every line (test/response/test_time_domain.py checks that this frequency-domain system,
stepped in time, gives the predicted statistics; the truth is its own checker only in
that it is the same linear system with other parameters: no nonlinearity, no
short-crested sea).

An IMU at a stated point of the hull (or of the load) gets the kinematics of small
rotations: orientation R = Rz(yaw) Ry(pitch) Rx(roll) of the body, angular velocity
alpha', and the specific force R^T (a_P + g e_z) at the point P, a_P = x'' - [p]x alpha''.

Pure: numpy and scipy, no clock.
"""

from dataclasses import dataclass, replace
import math
from typing import Optional

from fc_monitor.assessment.spectrum import WaveSpectrum
from fc_monitor.errors import ConfigurationError
from fc_monitor.measured.channels import MotionWindow, read_imu
from fc_monitor.model.configuration import Configuration, geometry
from fc_monitor.model.matrices import ACTIVE_DOFS, load_transform, skew
from fc_monitor.model.modelfile import CraneModel
from fc_monitor.response import ResponseSettings
from fc_monitor.response.predict import configuration_grid, solve_core
import numpy as np

#: the band the gust force on the load covers, rad/s (periods 1.6 to 125 s)
GUST_BAND_RAD_S = (0.05, 4.0)


@dataclass(frozen=True)
class Truth:
    """
    How the true crane differs from the model (None: as the model says).

    Attributes
    ----------
    load_mass_kg : float or None
        The load's true mass, kg (its own mass matrix scaled with it).
    roll_damping_ratio : float or None
        The barge's true viscous roll damping, fraction of critical.
    wire_length_m : float or None
        The true wire length, m (the crane's hoist sensor may say another).
    load_gust_force_n : float
        Standard deviation of a broadband horizontal force on the load (each of x and y,
        flat over :data:`GUST_BAND_RAD_S`), N: wind gusts, the crane's own motion.

    """

    load_mass_kg: Optional[float] = None
    roll_damping_ratio: Optional[float] = None
    wire_length_m: Optional[float] = None
    load_gust_force_n: float = 0.0

    def __post_init__(self) -> None:
        checks = (('load_mass_kg', self.load_mass_kg, 0.0, math.inf),
                  ('roll_damping_ratio', self.roll_damping_ratio, 0.0, 0.9),
                  ('wire_length_m', self.wire_length_m, 0.0, math.inf))
        for name, value, low, high in checks:
            if value is not None and not (math.isfinite(value) and low < value <= high
                                          or (name == 'roll_damping_ratio' and value == 0)):
                raise ConfigurationError(f'truth {name} = {value!r} is outside {low:g} to '
                                         f'{high:g}')
        if not (math.isfinite(self.load_gust_force_n) and self.load_gust_force_n >= 0.0):
            raise ConfigurationError(f'truth load_gust_force_n = {self.load_gust_force_n!r} '
                                     f'is not a force >= 0 N')


@dataclass(frozen=True)
class ImuMount:
    """Where an IMU sits: its point relative to the body's CG (body axes), its yaw there."""

    position_m: tuple = (0.0, 0.0, 0.0)
    yaw_deg: float = 0.0          # the IMU's x axis from the body's x axis, CCW


@dataclass(frozen=True)
class ImuNoise:
    """White sensor noise, standard deviations (per sample)."""

    orientation_deg: float = 0.005
    angular_velocity_deg_s: float = 0.01
    acceleration_m_s2: float = 0.005


@dataclass(frozen=True)
class ImuRecord:
    """The IMU samples of one record: times and the fields of sensor_msgs/Imu."""

    time_s: np.ndarray                 # (T,)
    orientation_xyzw: np.ndarray       # (T, 4) quaternion of the IMU in the level frame
    angular_velocity_rad_s: np.ndarray  # (T, 3) in the IMU's axes
    acceleration_m_s2: np.ndarray      # (T, 3) specific force in the IMU's axes
    coordinates: np.ndarray            # (T, 12) the true coordinates (m, rad)


def true_model(model: CraneModel, truth: Truth) -> CraneModel:
    """Return ``model`` with the true load mass (its own mass matrix scaled with it)."""
    if truth.load_mass_kg is None or truth.load_mass_kg == model.load_mass_kg:
        return model
    f = truth.load_mass_kg / model.load_mass_kg
    added = model.load_added_mass
    if added is not None:
        added = replace(added, own_mass_matrix=added.own_mass_matrix * f)
    return replace(model, load_mass_kg=float(truth.load_mass_kg),
                   load_mass_matrix=model.load_mass_matrix * f, load_added_mass=added)


def true_configuration(configuration: Configuration, truth: Truth) -> Configuration:
    """Return the configuration the true crane is in (its true wire length)."""
    if truth.wire_length_m is None:
        return configuration
    return Configuration(slew_deg=configuration.slew_deg, wire_length_m=truth.wire_length_m)


def true_settings(settings: ResponseSettings, truth: Truth) -> ResponseSettings:
    """Return the response settings of the true crane (its true roll damping)."""
    if truth.roll_damping_ratio is None:
        return settings
    return replace(settings, roll_damping_ratio=float(truth.roll_damping_ratio))


def simulate_coordinates(model: CraneModel, truth: Truth, configuration: Configuration,
                         sea: WaveSpectrum, heading_deg: float, duration_s: float,
                         rate_hz: float, seed: int,
                         settings: ResponseSettings = ResponseSettings()) -> tuple:
    """
    Return a Gaussian record of the true crane's coordinates in a long-crested sea.

    Parameters
    ----------
    model : CraneModel
        The model the truth differs from (with the barge's wave excitation).
    truth : Truth
        How the true crane differs.
    configuration : Configuration
        Slew [deg] and wire length [m] the crane reports.
    sea : WaveSpectrum
        The sea.
    heading_deg : float
        Where the waves come from, deg relative to the bow, CCW.
    duration_s, rate_hz : float
        Record length [s] and sample rate [Hz]; the record is periodic in ``duration_s``.
    seed : int
        Of the random amplitudes.
    settings : ResponseSettings
        The response's settings (drag, roll damping unless the truth gives one).

    Returns
    -------
    x, a : ndarray, shape (T, 12)
        Coordinates (m, rad) and their second derivatives, T = duration x rate.

    """
    if not (duration_s > 0.0 and rate_hz > 0.0):
        raise ConfigurationError(f'a record of {duration_s!r} s at {rate_hz!r} Hz')
    tm = true_model(model, truth)
    cfg = true_configuration(configuration, truth)
    ts = true_settings(settings, truth)
    geo, modes, omega = configuration_grid(tm, cfg, ts.formulation)
    core = solve_core(tm, geo, modes, omega, heading_deg, sea, ts, True)
    sol = core.sol
    n_samples = int(round(duration_s * rate_hz))
    d_omega = 2.0 * math.pi / duration_s
    top = min(omega[-1], math.pi * rate_hz * 0.999)
    k = np.arange(max(1, int(math.ceil(omega[0] / d_omega))), int(top / d_omega) + 1)
    w = k * d_omega
    rng = np.random.default_rng(seed)

    def on_lines(values: np.ndarray) -> np.ndarray:
        """Interpolate (n, ...) values on the response grid to the lines: (L, ...)."""
        flat = values.reshape(len(omega), -1)
        out = np.empty((len(w), flat.shape[1]), dtype=flat.dtype)
        for j in range(flat.shape[1]):
            if np.iscomplexobj(flat):
                out[:, j] = (np.interp(w, omega, flat[:, j].real)
                             + 1j * np.interp(w, omega, flat[:, j].imag))
            else:
                out[:, j] = np.interp(w, omega, flat[:, j])
        return out.reshape((len(w),) + values.shape[1:])

    mass = sol.mass[0][None] + on_lines(sol.added_mass[0])               # (L, 11, 11)
    damping = on_lines(sol.damping[0])
    z = (sol.stiffness[0][None] - (w ** 2)[:, None, None] * mass
         - 1j * w[:, None, None] * damping)
    amp = _amplitudes(sea, w, d_omega, rng)
    rhs = on_lines(sol.force[0]) * amp[:, None]                           # (L, 11)
    if truth.load_gust_force_n > 0.0:
        lo, hi = GUST_BAND_RAD_S
        density = truth.load_gust_force_n ** 2 / (hi - lo)               # N^2 s/rad
        inside = (w >= lo) & (w <= hi)
        gust = np.zeros((len(w), 6), dtype=complex)
        gust[:, 0:2] = (np.sqrt(density * d_omega) * inside)[:, None] * (
            rng.standard_normal((len(w), 2)) + 1j * rng.standard_normal((len(w), 2)))
        t_l = load_transform(geo)[0]                                      # (6, 12)
        rhs = rhs + (gust @ t_l)[:, ACTIVE_DOFS]
    x11 = np.linalg.solve(z, rhs[..., None])[..., 0]                     # (L, 11)
    coef = np.zeros((len(w), 12), dtype=complex)
    coef[:, ACTIVE_DOFS] = x11
    x = _synthesize(coef, k, n_samples)
    a = _synthesize(-(w ** 2)[:, None] * coef, k, n_samples)
    return x, a


def _amplitudes(sea: WaveSpectrum, w: np.ndarray, d_omega: float,
                rng: np.random.Generator) -> np.ndarray:
    """Return the complex wave amplitudes of the lines (the record's first draws)."""
    s = np.interp(w, sea.omega_rad_s, sea.s_m2s_rad, left=0.0, right=0.0)
    return np.sqrt(s * d_omega) * (rng.standard_normal(len(w))
                                   + 1j * rng.standard_normal(len(w)))


def realized_sea(model: CraneModel, truth: Truth, configuration: Configuration,
                 sea: WaveSpectrum, duration_s: float, rate_hz: float, seed: int,
                 settings: ResponseSettings = ResponseSettings()) -> tuple:
    """
    Return (Hs m, Tp s) of the sea a record of :func:`simulate_coordinates` holds.

    The record's own sea: 4 sqrt(m0) of its lines' amplitudes (a 20 min record of a
    sea of Hs 1 m holds one of 0.9 to 1.1 m), Tp the period of its spectrum smoothed
    over 9 lines' peak. What a wave buoy beside the barge would have measured.
    """
    tm = true_model(model, truth)
    cfg = true_configuration(configuration, truth)
    _, _, omega = configuration_grid(tm, cfg, true_settings(settings, truth).formulation)
    d_omega = 2.0 * math.pi / duration_s
    top = min(omega[-1], math.pi * rate_hz * 0.999)
    k = np.arange(max(1, int(math.ceil(omega[0] / d_omega))), int(top / d_omega) + 1)
    w = k * d_omega
    power = np.abs(_amplitudes(sea, w, d_omega, np.random.default_rng(seed))) ** 2 / 2.0
    smooth = np.convolve(power, np.ones(9) / 9.0, mode='same')
    return 4.0 * math.sqrt(float(power.sum())), 2.0 * math.pi / float(w[np.argmax(smooth)])


def _synthesize(coefficients: np.ndarray, k_lines: np.ndarray, n_samples: int) -> np.ndarray:
    """Re{sum_k c_k exp(-i omega_k t)} on t = 0, dt, ...: (n_samples, ...)."""
    spec = np.zeros((n_samples,) + coefficients.shape[1:], dtype=complex)
    keep = k_lines < n_samples // 2
    spec[k_lines[keep]] = np.conj(coefficients[keep])
    return (np.fft.ifft(spec, axis=0) * n_samples).real


def imu_record(x: np.ndarray, a: np.ndarray, rate_hz: float, mount: ImuMount,
               gravity_m_s2: float, seed: int, noise: ImuNoise = ImuNoise(),
               body: str = 'barge', transform: Optional[np.ndarray] = None,
               start_s: float = 0.0) -> ImuRecord:
    """
    Return what an IMU on the barge (or the load) measures of a record of coordinates.

    Parameters
    ----------
    x, a : ndarray, shape (T, 12)
        Coordinates and accelerations (:func:`simulate_coordinates`).
    rate_hz : float
        Sample rate, Hz.
    mount : ImuMount
        Its point relative to the body's CG, body axes [m], and its yaw there [deg].
    gravity_m_s2 : float
        The model's gravity.
    seed : int
        Of the sensor noise.
    noise : ImuNoise
        The sensor's white noise.
    body : {'barge', 'load'}
        Which body it is on.
    transform : ndarray, shape (6, 12), optional
        T_L of the load (:func:`load_imu_transform`); needed on the load.
    start_s : float
        Time of the first sample, s.

    """
    if body == 'barge':
        q, qdd = x[:, 0:6], a[:, 0:6]
    else:
        q, qdd = x @ transform.T, a @ transform.T
    # imported here: scipy.spatial is a third of a second that every command reading a
    # bag would pay at its start (fc_monitor.replay imports this module)
    from scipy.spatial.transform import Rotation
    p = np.asarray(mount.position_m, dtype=float)
    accel = qdd[:, 0:3] - qdd[:, 3:6] @ skew(p).T           # a_P = x'' + alpha'' x p
    angles = q[:, 3:6]
    body_rot = Rotation.from_euler('ZYX', angles[:, ::-1])   # yaw, pitch, roll
    mount_rot = Rotation.from_euler('z', mount.yaw_deg, degrees=True)
    imu_rot = body_rot * mount_rot
    specific = accel + np.array([0.0, 0.0, gravity_m_s2])
    f_imu = imu_rot.inv().apply(specific)
    rate = np.gradient(angles, 1.0 / rate_hz, axis=0)
    omega_imu = mount_rot.inv().apply(rate)
    rng = np.random.default_rng(seed)
    n = len(x)
    tilt = Rotation.from_rotvec(rng.standard_normal((n, 3))
                                * math.radians(noise.orientation_deg))
    orientation = (tilt * imu_rot).as_quat()
    omega_imu = omega_imu + rng.standard_normal((n, 3)) * math.radians(
        noise.angular_velocity_deg_s)
    f_imu = f_imu + rng.standard_normal((n, 3)) * noise.acceleration_m_s2
    time_s = start_s + np.arange(n) / rate_hz
    return ImuRecord(time_s, orientation, omega_imu, f_imu, x)


def load_imu_transform(model: CraneModel, truth: Truth, configuration: Configuration,
                       formulation: Optional[str] = None) -> np.ndarray:
    """Return T_L (6, 12) of the true crane: the load's motions from the coordinates."""
    tm = true_model(model, truth)
    cfg = true_configuration(configuration, truth)
    geo = geometry(tm, cfg.slew_deg, cfg.wire_length_m)
    return load_transform(geo)[0]


def window_bins(record: ImuRecord, mount: ImuMount, gravity_m_s2: float, window_s: float,
                topic: str = 'barge/imu') -> np.ndarray:
    """
    Return the window's bins of a record as the monitor keeps them: (n, 3) roll, pitch, a_z.

    Every sample goes through :func:`~fc_monitor.measured.channels.read_imu` and a
    :class:`~fc_monitor.measured.channels.MotionWindow` of ``window_s``, as the node's.
    """
    window = MotionWindow(3, window_s)
    for t, q, f in zip(record.time_s, record.orientation_xyzw, record.acceleration_m_s2):
        sample = read_imu(q, f, mount.yaw_deg, gravity_m_s2, topic)
        window.add(float(t), (sample.roll_deg, sample.pitch_deg, sample.accel_z_m_s2))
    window.flush()
    return window.samples()[1]
