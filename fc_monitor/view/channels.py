"""
The channels of the operator's view: topic, schema and what each carries.

Two carry Foxglove's own schemas (protobuf, as the SDK encodes them): the alert as a
``foxglove.Log`` and the crane as a ``foxglove.SceneUpdate``. The others are JSON with
a JSON Schema of their own (``fc_monitor.*``), one record per message, numbers in SI
units or degrees as their names say; a number that is not finite (a response without
a limit, no allowable Hs) is ``null``. docs/view.md lists them for people.
"""

from typing import Any, Dict, NamedTuple, Optional

#: the frame every entity of the scene is drawn in: the barge's (x forward, y to port,
#: z up; origin at the barge's centre of gravity CG^C, as the model file's vectors)
FRAME = 'barge'
#: the crane and the scene are drawn at most this often, ns of log time (10 Hz)
SCENE_PERIOD_NS = 100_000_000
#: the node's messages the view reads (the others it ignores at once)
KEYS = frozenset(('resonance_alert', 'natural_frequencies', 'response', 'joint_states',
                  'wave_spectrum'))

_NUMBER = {'type': 'number'}
_NUMBER_OR_NULL = {'type': ['number', 'null']}
_STRING = {'type': 'string'}


def _object(title: str, description: str, properties: Dict[str, Any]) -> Dict[str, Any]:
    return {'title': title, 'description': description, 'type': 'object',
            'properties': properties, 'required': sorted(properties)}


def _described(schema: Dict[str, Any], description: str) -> Dict[str, Any]:
    return {**schema, 'description': description}


class ViewChannel(NamedTuple):
    """One channel of the view."""

    topic: str
    schema_name: str
    encoding: str                     # 'protobuf' (a Foxglove schema) or 'json'
    what: str                         # when it is sent and what it holds, for people
    json_schema: Optional[Dict[str, Any]] = None


ALERT_STATUS_SCHEMA = _object('fc_monitor.AlertStatus', "The operator's alert", {
    'level': _described(_STRING, 'OK, WARN, ERROR or STALE'),
    'level_value': _described({'type': 'integer'}, '0 OK, 1 WARN, 2 ERROR, 3 STALE'),
    'name': _described(_STRING, 'the status name, fc_monitor: resonance'),
    'sentence': _described(_STRING, "the alert's message, as on ~/resonance_alert"),
    'advice': _described(_STRING, "what brings it within limits ('' for none)"),
    'basis': _described(_STRING, 'what the level is decided on (alert_basis)'),
    'governing_response': _described(_STRING, 'the response nearest its limit'),
    'max_utilisation': _described(_NUMBER_OR_NULL, 'its most probable maximum / limit'),
    'critical_mode': _described(_STRING, 'the label of the mode behind it'),
    'heading_deg': _described(_NUMBER_OR_NULL, 'waves from, deg relative to the bow'),
    'heading_source': _described(_STRING, 'wave_direction, the parameter, or the worst'),
    'allowable_hs_m': _described(_NUMBER_OR_NULL, 'the Hs at which it reaches its limit'),
    'hardware_id': _described(_STRING, "the model file's hardware_id"),
    'values': _described({'type': 'object', 'additionalProperties': _STRING},
                         'every key-value of the alert, as published'),
})
UTILISATION_SCHEMA = _object(
    'fc_monitor.Utilisation', 'The predicted response against its limits', {
        'responses': _described({'type': 'array', 'items': _object(
            'fc_monitor.Response', 'One predicted response', {
                'name': _STRING, 'unit': _STRING,
                'std': _described(_NUMBER, 'standard deviation, in unit'),
                'mpm': _described(_NUMBER, 'most probable maximum over duration_s, in unit'),
                'limit': _described(_NUMBER_OR_NULL, 'in unit; null: no limit'),
                'utilisation': _described(_NUMBER_OR_NULL, 'mpm / limit; null: no limit'),
            })}, 'every response, in the order of ~/response'),
        'utilisation': _described({'type': 'object', 'additionalProperties': _NUMBER},
                                  'mpm / limit by response name, the limited ones only'),
        'governing': _described(_STRING, "the response nearest its limit ('' for none)"),
        'max_utilisation': _described(_NUMBER_OR_NULL, 'its utilisation'),
        'warn_utilisation': _described(_NUMBER, 'the WARN threshold'),
        'error_utilisation': _described(_NUMBER, 'the ERROR threshold'),
    })
PERIODS_SCHEMA = _object('fc_monitor.NaturalPeriods', 'The modes of the current configuration', {
    'frequencies_rad_s': _described({'type': 'array', 'items': _NUMBER},
                                    'as on ~/natural_frequencies, ascending'),
    'periods_s': _described({'type': 'array', 'items': _NUMBER},
                            '2 pi / frequency, the slowest first'),
})
SEA_SCHEMA = _object('fc_monitor.Sea', 'The sea of the latest wave spectrum', {
    'hs_m': _described(_NUMBER, 'significant wave height, 4 sqrt(m0)'),
    'tp_s': _described(_NUMBER, 'peak period'),
    'band_low_s': _described(_NUMBER, 'the energetic band (80 % of m0): its short end'),
    'band_high_s': _described(_NUMBER, 'its long end'),
    'energy_fraction': _described(_NUMBER, "the band's share of m0"),
})
CRANE_SCHEMA = _object('fc_monitor.Crane', 'The crane as the monitor reads it', {
    'slew_deg': _described(_NUMBER, '0 = boom over the bow, 90 = over port'),
    'wire_length_m': _described(_NUMBER, "boom tip to hook (the model's default until a "
                                'hoist joint says)'),
    'heading_deg': _described(_NUMBER_OR_NULL, 'waves from, relative to the bow (the '
                              "alert's); null: none yet"),
    'heading_source': _described(_STRING, "where the heading comes from ('' none yet)"),
})

#: the channels by key; every view serves all of them
CHANNELS = {
    'alert': ViewChannel(
        '/alert', 'foxglove.Log', 'protobuf',
        'every alert the node publishes: level (OK as INFO, WARN as WARNING, ERROR, '
        'STALE as WARNING), the sentence as message, the status name as name'),
    'alert_status': ViewChannel(
        '/alert_status', 'fc_monitor.AlertStatus', 'json',
        'with every alert: its level, sentence, advice and what governs',
        ALERT_STATUS_SCHEMA),
    'utilisation': ViewChannel(
        '/utilisation', 'fc_monitor.Utilisation', 'json',
        'with the predictions (~/response), at most 10 times a second: each response with '
        'its limit and utilisation',
        UTILISATION_SCHEMA),
    'natural_periods': ViewChannel(
        '/natural_periods', 'fc_monitor.NaturalPeriods', 'json',
        'with the recomputes of the modes, at most 10 times a second', PERIODS_SCHEMA),
    'sea': ViewChannel(
        '/sea', 'fc_monitor.Sea', 'json',
        'with every wave spectrum the monitor can read: Hs, Tp, the energetic band',
        SEA_SCHEMA),
    'crane': ViewChannel(
        '/crane', 'fc_monitor.Crane', 'json',
        'slew, wire length and wave heading, at most 10 times a second',
        CRANE_SCHEMA),
    'scene': ViewChannel(
        '/scene', 'foxglove.SceneUpdate', 'protobuf',
        'barge, boom, wire and load at the current configuration, with the predicted '
        'envelope of hook and load and the waves, at most 10 times a second'),
}
