"""
What one message of the node becomes on the operator's view: pure functions.

Each function takes a message as the node publishes or receives it (an rclpy message,
or the same message decoded from a decision log by ``mcap_ros2``: only its fields
are read) and returns the record of a channel of :mod:`fc_monitor.view.channels`, a
``dict`` that JSON holds as it is. A message the monitor would refuse gives ``None``.
"""

import math
from typing import Any, Dict, List, Optional, Tuple

from fc_monitor.assessment import Level, summarize
from fc_monitor.assessment.spectrum import energetic_band, ENERGETIC_FRACTION
from fc_monitor.errors import FcMonitorError
from fc_monitor.monitor.inputs import read_joint_state, read_spectrum
from fc_monitor.response import RESPONSE_NAMES, RESPONSE_UNITS

#: the foxglove.Log level of each alert level (a Log has no STALE: a warning)
LOG_LEVELS = {Level.OK: 'INFO', Level.WARN: 'WARNING', Level.ERROR: 'ERROR',
              Level.STALE: 'WARNING'}
#: how every advice on limits ends (fc_monitor.response.limit_advice.advice_sentence)
ADVICE_END = 'brings it within limits'


def finite(value: Any) -> Optional[float]:
    """Return ``value`` as a float, or None when it is not a finite number (JSON's null)."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def level_of(value: Any) -> Level:
    """Return a ``DiagnosticStatus.level`` (bytes in rclpy, int from a log) as a Level."""
    number = value[0] if isinstance(value, (bytes, bytearray)) else int(value)
    return Level(number)


def advice_of(sentence: str, values: Dict[str, str]) -> str:
    """
    Return the advice of an alert: what brings it within limits, '' for none.

    The resonance alert carries it as the key-value ``advice``; the alert on the
    predicted response says it in its sentence only, as the clause that ends with
    :data:`ADVICE_END` ("...; wire 6-26 m brings it within limits; allowable Hs ...").
    """
    if values.get('advice'):
        return values['advice']
    for clause in sentence.rstrip('.').split('; '):
        if clause.endswith(ADVICE_END):
            return clause
    return ''


def alert_records(msg: Any) -> Tuple[Dict[str, Any], Dict[str, Any]]:
    """
    Return the ``/alert`` (foxglove.Log fields) and ``/alert_status`` records of an alert.

    Parameters
    ----------
    msg : diagnostic_msgs/DiagnosticStatus
        ``~/resonance_alert``.

    """
    level = level_of(msg.level)
    values = {str(kv.key): str(kv.value) for kv in msg.values}
    sentence = str(msg.message)
    log = {'level': LOG_LEVELS[level], 'message': sentence, 'name': str(msg.name)}
    status = {
        'level': level.name, 'level_value': int(level), 'name': str(msg.name),
        'sentence': sentence, 'advice': advice_of(sentence, values),
        'basis': values.get('alert_basis', ''),
        'governing_response': values.get('governing_response', ''),
        'max_utilisation': finite(values.get('max_utilisation')),
        'critical_mode': values.get('critical_mode_label', ''),
        'heading_deg': finite(values.get('heading_deg')),
        'heading_source': values.get('heading_source', ''),
        'allowable_hs_m': finite(values.get('allowable_hs_m')),
        'hardware_id': str(msg.hardware_id), 'values': values,
    }
    return log, status


def response_rows(msg: Any) -> Optional[List[Tuple[float, float, float, float]]]:
    """Return the (std, mpm, limit, utilisation) rows of ``~/response``; None if malformed."""
    data = [float(x) for x in msg.data]
    n = len(RESPONSE_NAMES)
    if len(data) != 4 * n:
        return None
    return [tuple(data[4 * i:4 * i + 4]) for i in range(n)]


def utilisation_record(msg: Any, warn_utilisation: float,
                       error_utilisation: float) -> Optional[Dict[str, Any]]:
    """
    Return the ``/utilisation`` record of a ``~/response`` message.

    ``warn_utilisation``, ``error_utilisation``: the node's thresholds, shown beside.
    A response without a limit has ``limit`` and ``utilisation`` null.
    """
    rows = response_rows(msg)
    if rows is None:
        return None
    responses = []
    limited = {}
    for name, unit, (std, mpm, limit, utilisation) in zip(RESPONSE_NAMES, RESPONSE_UNITS, rows):
        has_limit = math.isfinite(limit)
        responses.append({'name': name, 'unit': unit, 'std': std, 'mpm': mpm,
                          'limit': limit if has_limit else None,
                          'utilisation': utilisation if has_limit else None})
        if has_limit:
            limited[name] = utilisation
    governing = max(limited, key=limited.get) if limited else ''
    return {'responses': responses, 'utilisation': limited, 'governing': governing,
            'max_utilisation': limited[governing] if governing else None,
            'warn_utilisation': float(warn_utilisation),
            'error_utilisation': float(error_utilisation)}


def periods_record(msg: Any) -> Dict[str, Any]:
    """Return the ``/natural_periods`` record of ``~/natural_frequencies``."""
    omega = [float(w) for w in msg.data]
    return {'frequencies_rad_s': omega,
            'periods_s': [2.0 * math.pi / w if w > 0.0 else None for w in omega]}


def sea_record(msg: Any, topic: str = 'wave_spectrum') -> Optional[Dict[str, Any]]:
    """Return the ``/sea`` record of a wave spectrum; None for one the monitor refuses."""
    dims = [(str(d.label), int(d.size), int(d.stride)) for d in msg.layout.dim]
    try:
        spectrum = read_spectrum(dims, list(msg.data), topic)
        summary = summarize(spectrum)
    except (FcMonitorError, ValueError):
        return None
    low, high = energetic_band(spectrum)
    return {'hs_m': summary.hs_m, 'tp_s': summary.tp_s,
            'band_low_s': 2.0 * math.pi / high, 'band_high_s': 2.0 * math.pi / low,
            'energy_fraction': ENERGETIC_FRACTION}


def crane_reading(msg: Any, slew_joint: str, hoist_joint: str
                  ) -> Optional[Tuple[float, Optional[float]]]:
    """
    Return (slew deg in [0, 360), wire m or None) of a joint state; None if refused.

    Read as the monitor reads it (:func:`fc_monitor.monitor.inputs.read_joint_state`).
    """
    try:
        reading = read_joint_state(list(msg.name), list(msg.position), slew_joint, hoist_joint)
    except (FcMonitorError, ValueError, TypeError):
        return None
    return reading.slew_deg % 360.0, reading.wire_length_m
