"""
The coupled frequency-domain response of barge, wire and load in waves (pure numpy).

From the model's matrices, the barge's hydrodynamic data (A(omega), B(omega), wave
excitation over headings) and the load's strip theory, the response amplitude operators
of what a person watches (barge motions, boom tip accelerations, hook swing, load
tilt, dynamic wire tension), their statistics in a sea, and their utilisation of
operational limits. Method and conventions: docs/response.md.
"""

from fc_monitor.response.predict import (DEFAULT_DURATION_S, DEFAULT_LIMITS, DOF_ORDER, Limit,
                                         predict, RESPONSE_NAMES, RESPONSE_UNITS,
                                         ResponsePrediction, ResponseSettings, ResponseStats)
from fc_monitor.response.waves import check_heading, has_excitation, require_excitation

__all__ = [
    'DEFAULT_DURATION_S', 'DEFAULT_LIMITS', 'DOF_ORDER', 'Limit', 'RESPONSE_NAMES',
    'RESPONSE_UNITS', 'ResponsePrediction', 'ResponseSettings', 'ResponseStats',
    'check_heading', 'has_excitation', 'predict', 'require_excitation',
]
