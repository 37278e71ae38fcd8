"""
IMU samples to motion channels, and the bounded window of them the monitor keeps.

A barge IMU (sensor_msgs/Imu: orientation in a level frame, angular velocity and
specific force in its own axes) at a stated point P of the hull, its x axis ``yaw_deg``
from the bow, gives the barge's roll and pitch (the orientation turned back into the
barge's axes, Euler z-y-x) and the vertical acceleration at P (the specific force turned
into the level frame, less gravity). A load IMU gives the load's tilts about the barge's
x and y axes. Samples are averaged into bins of 1 / :data:`WINDOW_RATE_HZ` of input time
(so the window holds at most rate x window samples whatever the IMU's rate), and the
heave of the barge's CG is worked out of a whole window at once
(:func:`heave_from_acceleration`: band-limited double integration, lever arms of roll
and pitch taken off).
"""

from collections import deque
from dataclasses import dataclass
import math
from typing import Deque, Dict, Optional, Sequence, Tuple

from fc_monitor.errors import InputError
import numpy as np

#: the window's sample rate, Hz: the modes of interest lie below 0.3 Hz (3.7 s)
WINDOW_RATE_HZ = 2.0
#: heave is integrated from acceleration within these periods, s
HEAVE_BAND_S = (3.0, 30.0)
#: channels of a window, in order; units deg, deg, m/s^2 (heave acceleration at the
#: IMU's point), deg, deg
BARGE_CHANNELS = ('barge_roll', 'barge_pitch', 'barge_accel_z')
LOAD_CHANNELS = ('load_tilt_x', 'load_tilt_y')
#: an orientation quaternion whose norm is off by more than this is not a rotation
QUATERNION_TOLERANCE = 0.05
#: the most a barge or load tilts and accelerates in waves, deg and m/s^2: beyond it a
#: sample is refused (a sensor in another convention, or broken)
MAX_TILT_DEG = 30.0
MAX_ACCELERATION_M_S2 = 50.0
#: a gap of more bins than this in the window's samples restarts the window
MAX_GAP_BINS = 4


@dataclass(frozen=True)
class ImuSample:
    """One IMU message's motion: the body's roll and pitch, and the vertical acceleration."""

    roll_deg: float
    pitch_deg: float
    accel_z_m_s2: float           # at the IMU's point, gravity taken off, level frame


def read_imu(orientation_xyzw: Sequence[float], linear_acceleration: Sequence[float],
             yaw_deg: float, gravity_m_s2: float, topic: str) -> ImuSample:
    """
    Read a sensor_msgs/Imu's orientation and specific force (raises InputError, the reason).

    ``yaw_deg``: the IMU's x axis from the body's x axis, counter-clockwise.

    Plain floats, not numpy: the node reads every IMU message on its decisions thread,
    and numpy's overhead on 4-vectors made this 5-10 times slower.
    """
    try:
        q = [float(v) for v in orientation_xyzw]
        f = [float(v) for v in linear_acceleration]
    except (TypeError, ValueError):
        q = f = []
    if len(q) != 4 or len(f) != 3:
        raise InputError(f'{topic}: an IMU message needs a quaternion and a 3-vector')
    if not all(math.isfinite(v) for v in q + f):
        raise InputError(f'{topic}: the orientation or acceleration is not finite')
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if abs(norm - 1.0) > QUATERNION_TOLERANCE:
        raise InputError(f'{topic}: the orientation quaternion has norm {norm:.3g}, not 1 '
                         f'(no orientation: this monitor needs one)')
    x, y, z, w = (v / norm for v in q)
    # the last row of the rotation matrix R of the IMU in the level frame (Hamilton,
    # x y z w): the level frame's z in the IMU's axes
    r20, r21, r22 = 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    # the last row of R_body = R Rz^T, Rz^T = [[c, s, 0], [-s, c, 0], [0, 0, 1]]
    b20, b21 = r20 * c - r21 * s, r20 * s + r21 * c
    pitch = -math.asin(max(-1.0, min(1.0, b20)))
    roll = math.atan2(b21, r22)
    accel_z = r20 * f[0] + r21 * f[1] + r22 * f[2] - gravity_m_s2
    sample = ImuSample(math.degrees(roll), math.degrees(pitch), accel_z)
    if max(abs(sample.roll_deg), abs(sample.pitch_deg)) > MAX_TILT_DEG:
        tilt = max(abs(sample.roll_deg), abs(sample.pitch_deg))
        raise InputError(f'{topic}: a tilt of {tilt:.3g}'
                         f' deg is beyond the {MAX_TILT_DEG:g} deg a hull or load tilts in '
                         f'waves (check the IMU frame parameters)')
    if abs(accel_z) > MAX_ACCELERATION_M_S2:
        raise InputError(f'{topic}: a vertical acceleration of {accel_z:.3g} m/s^2 less '
                         f'gravity is not a motion in waves (acceleration in g, not m/s^2?)')
    return sample


class MotionWindow:
    """
    The latest window of one IMU's channels, binned at :data:`WINDOW_RATE_HZ` of input time.

    Bounded: at most ``window_s x WINDOW_RATE_HZ`` bins are kept. A gap of more than
    :data:`MAX_GAP_BINS` bins (the IMU stopped) or a clock that steps back restarts it.
    """

    def __init__(self, n_channels: int, window_s: float) -> None:
        self.n_channels = n_channels
        self.window_s = float(window_s)
        self.capacity = int(round(window_s * WINDOW_RATE_HZ))
        self._bins: Deque[Tuple[int, np.ndarray]] = deque(maxlen=self.capacity)
        self._open: Optional[int] = None
        # the open bin's sum: plain floats (numpy's overhead on 3-vectors cost more than
        # the sum, once per IMU message)
        self._sum = [0.0] * n_channels
        self._count = 0
        self.restarts = 0

    def resize(self, window_s: float) -> None:
        """Keep a window of ``window_s`` from now on (the newest bins kept)."""
        bins = list(self._bins)
        self.window_s = float(window_s)
        self.capacity = int(round(window_s * WINDOW_RATE_HZ))
        self._bins = deque(bins[-self.capacity:], maxlen=self.capacity)

    def add(self, time_s: float, values: Sequence[float]) -> None:
        """Add a sample received at ``time_s``."""
        index = int(math.floor(time_s * WINDOW_RATE_HZ))
        if self._open is not None and index != self._open:
            if index < self._open:                      # the clock stepped back
                self.clear()
            else:
                self._close()
        if self._open is None and self._bins:
            last = self._bins[-1][0]
            if index <= last or index - last > MAX_GAP_BINS:   # back, or the IMU stopped
                self.clear()
        if self._open is None:
            self._open = index
        self._sum = [a + float(b) for a, b in zip(self._sum, values)]
        self._count += 1

    def clear(self) -> None:
        """Forget every sample (a restart)."""
        if self._bins or self._count:
            self.restarts += 1
        self._bins.clear()
        self._open, self._count = None, 0
        self._sum = [0.0] * self.n_channels

    def flush(self) -> None:
        """Close the open bin (the end of a record: its samples are all in)."""
        self._close()

    def _close(self) -> None:
        if self._count:
            self._bins.append((self._open, np.array(self._sum) / self._count))
        self._open, self._count = None, 0
        self._sum = [0.0] * self.n_channels

    @property
    def span_s(self) -> float:
        """Return the time the closed bins cover, s."""
        if not self._bins:
            return 0.0
        return (self._bins[-1][0] - self._bins[0][0] + 1) / WINDOW_RATE_HZ

    @property
    def full(self) -> bool:
        """Whether the window covers its length."""
        return self.span_s >= self.window_s - 1.0 / WINDOW_RATE_HZ

    def samples(self) -> Tuple[float, np.ndarray]:
        """
        Return (time of the first bin s, (n, channels) samples) with short gaps filled.

        Bins missing within the window (fewer than :data:`MAX_GAP_BINS` in a row) are
        interpolated linearly between their neighbours.
        """
        if not self._bins:
            return 0.0, np.zeros((0, self.n_channels))
        index = np.array([i for i, _ in self._bins])
        values = np.array([v for _, v in self._bins])
        full = np.arange(index[0], index[-1] + 1)
        out = np.empty((len(full), self.n_channels))
        for j in range(self.n_channels):
            out[:, j] = np.interp(full, index, values[:, j])
        return index[0] / WINDOW_RATE_HZ, out


def heave_from_acceleration(accel_z: np.ndarray, roll_deg: np.ndarray, pitch_deg: np.ndarray,
                            position_m: Sequence[float], rate_hz: float = WINDOW_RATE_HZ,
                            band_s: Tuple[float, float] = HEAVE_BAND_S) -> np.ndarray:
    """
    Return the heave of the barge's CG, m, from the vertical acceleration at the IMU's point.

    z_CG = z_P - y_P roll + x_P pitch (small angles), so in the frequency domain
    a_CG = a_P + omega^2 (y_P roll - x_P pitch), and z_CG = -a_CG / omega^2 within
    ``band_s`` (periods, s), zero outside: double integration blows up the drift of an
    accelerometer at long periods, so no heave slower than the band is given.
    """
    n = len(accel_z)
    if n < 4:
        return np.zeros(n)
    omega = 2.0 * math.pi * np.fft.rfftfreq(n, 1.0 / rate_hz)
    px, py = float(position_m[0]), float(position_m[1])
    a = np.fft.rfft(accel_z - np.mean(accel_z))
    roll = np.fft.rfft(np.radians(roll_deg - np.mean(roll_deg)))
    pitch = np.fft.rfft(np.radians(pitch_deg - np.mean(pitch_deg)))
    a_cg = a + omega ** 2 * (py * roll - px * pitch)
    lo, hi = 2.0 * math.pi / band_s[1], 2.0 * math.pi / band_s[0]
    inside = (omega >= lo) & (omega <= hi)
    z = np.zeros_like(a_cg)
    z[inside] = -a_cg[inside] / omega[inside] ** 2
    return np.fft.irfft(z, n)


def window_channels(barge: np.ndarray, load: Optional[np.ndarray],
                    position_m: Sequence[float]) -> Dict[str, np.ndarray]:
    """
    Return a window's channels by name: barge roll, pitch [deg], heave [m], load tilts [deg].

    ``barge``: (n, 3) bins of :data:`BARGE_CHANNELS`; ``load``: (n, 2) of
    :data:`LOAD_CHANNELS` over the same bins, or None.
    """
    out = {'barge_roll': barge[:, 0], 'barge_pitch': barge[:, 1],
           'barge_heave': heave_from_acceleration(barge[:, 2], barge[:, 0], barge[:, 1],
                                                  position_m)}
    if load is not None:
        out['load_tilt_x'] = load[:, 0]
        out['load_tilt_y'] = load[:, 1]
    return out
