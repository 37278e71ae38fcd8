"""Conversions between the pure core's records and ROS 2 messages."""

from typing import Any, Iterable, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from fc_monitor.assessment.spectrum import LAYOUT_OMEGA
from fc_monitor.model import ModalResult
from fc_monitor.monitor.core import Status
from fc_monitor.monitor.live_response import response_rows
from fc_monitor.response import RESPONSE_NAMES, ResponsePrediction
import numpy as np
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

#: layout labels of the outputs, for other ship systems
FREQUENCIES_LABEL = 'mode (omega_rad_s, ascending)'
SHAPES_LABELS = ('mode', 'dof (x^C, alpha^C, alpha^W, alpha^L)')
#: ``~/response``: one row per response (its name in the first label), four columns
RESPONSE_LABELS = (f'response ({",".join(RESPONSE_NAMES)})', 'stat (std,mpm,limit,utilisation)')


def float64_array(data: np.ndarray, labels: Sequence[str]) -> Float64MultiArray:
    """Return a row-major ``Float64MultiArray`` of ``data`` with one dim per label."""
    data = np.ascontiguousarray(data, dtype=float)
    msg = Float64MultiArray()
    stride = data.size
    for label, size in zip(labels, data.shape):
        msg.layout.dim.append(MultiArrayDimension(label=label, size=size, stride=stride))
        stride //= max(size, 1)
    msg.data = data.ravel().tolist()
    return msg


def frequencies_message(modes: ModalResult) -> Float64MultiArray:
    """Return ``~/natural_frequencies``: the non-zero natural frequencies, rad/s."""
    return float64_array(np.array([m.omega_rad_s for m in modes.modes]), [FREQUENCIES_LABEL])


def shapes_message(modes: ModalResult) -> Float64MultiArray:
    """Return ``~/mode_shapes``: n_modes x 12, DOF order [x^C, alpha^C, alpha^W, alpha^L]."""
    return float64_array(np.array([m.shape for m in modes.modes]), SHAPES_LABELS)


def response_message(pred: ResponsePrediction) -> Float64MultiArray:
    """
    Return ``~/response``: 13 x 4 (x 1), per response std, mpm, limit, utilisation.

    Rows in the order of the first dim's label (``RESPONSE_NAMES``), units those of
    ``RESPONSE_UNITS`` (m, deg, m/s^2, kN); limit inf, utilisation 0 for a response
    without a limit. A third dim of size 1 names the sea predicted in, in its label:
    ``sea (wind sea Hs 1.2 m Tp 8 s from 30 deg + swell ...)``, or ``sea (long-crested
    Hs 1 m, Tp 10 s, from 90 deg)``.
    """
    sea = pred.sea or (f'long-crested Hs {pred.hs_m:.3g} m, Tp {pred.tp_s:.3g} s, from '
                       f'{pred.heading_deg:.0f} deg')
    return float64_array(response_rows(pred)[:, :, None], RESPONSE_LABELS + (f'sea ({sea})',))


def status_message(status: Status) -> DiagnosticStatus:
    """Return a ``DiagnosticStatus``; the level as the byte constant rclpy uses."""
    return DiagnosticStatus(
        level=bytes([int(status.level)]), name=status.name, message=status.message,
        hardware_id=status.hardware_id,
        values=[KeyValue(key=k, value=v) for k, v in status.values])


def status_level(level: Any) -> int:
    """
    Return a ``DiagnosticStatus.level`` as an int.

    rclpy gives the byte constant (one byte), other decoders (mcap_ros2) an int.
    """
    return level[0] if isinstance(level, (bytes, bytearray)) else int(level)


def diagnostics_message(statuses: Iterable[Status], stamp) -> DiagnosticArray:
    """Return a ``DiagnosticArray`` of ``statuses`` stamped ``stamp``."""
    msg = DiagnosticArray(status=[status_message(s) for s in statuses])
    msg.header.stamp = stamp
    return msg


def spectrum_message(omega_rad_s: Sequence[float],
                     s_m2s_rad: Sequence[float]) -> Float64MultiArray:
    """Return a ``wave_spectrum`` message: N frequencies then N densities, rad/s layout."""
    n = len(omega_rad_s)
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=LAYOUT_OMEGA, size=2, stride=2 * n),
                      MultiArrayDimension(label='bin', size=n, stride=n)]
    msg.data = [float(x) for x in omega_rad_s] + [float(x) for x in s_m2s_rad]
    return msg


def layout_dims(msg: Float64MultiArray) -> Tuple[Tuple[str, int, int], ...]:
    """Return the layout of a ``Float64MultiArray`` as (label, size, stride) tuples."""
    return tuple((d.label, int(d.size), int(d.stride)) for d in msg.layout.dim)
