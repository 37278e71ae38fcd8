"""The view's records of the node's messages, and the scene: pure functions."""

import json
import math

from fc_monitor.assessment import jonswap, Level, summarize
from fc_monitor.assessment.spectrum import energetic_band
from fc_monitor.model import Configuration, geometry, load_model
from fc_monitor.monitor.core import Status
from fc_monitor.response import predict, RESPONSE_NAMES
from fc_monitor.response.limit_advice import advice_sentence, advise_limits
from fc_monitor.ros import messages
from fc_monitor.view import records
from fc_monitor.view.channels import CHANNELS
from fc_monitor.view.scene import envelope_of, hull_of, load_diameter_m, scene_record
from fc_monitor.view.sdk import json_bytes
import numpy as np
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

SWELL = jonswap(1.0, 26.0, 3.3)
#: the operator's sentence of docs/ros.md (slew 0, 30 m of wire, head seas, Hs 1 m, Tp 26 s)
SENTENCE = ('Predicted hook swing (x) 2.26 m (assumed limit 1 m) within 3 h: wire-load '
            'counter-swing, '
            'longitudinal (period 7.97 s) resonates with the sea; wire 6-26 m brings it within '
            'limits; allowable Hs 0.43 m.')


@pytest.fixture(scope='module')
def consistent():
    return load_model()


@pytest.fixture(scope='module')
def prediction(consistent):
    return predict(consistent, Configuration(0.0, 30.0), SWELL, 0.0)


def alert(level=Level.ERROR, message=SENTENCE, values=()):
    return messages.status_message(Status(level, 'fc_monitor: resonance', message, 'hw',
                                          tuple(values)))


def test_the_alert_keeps_its_sentence_level_and_values_and_says_its_advice():
    values = (('heading_deg', '0'), ('heading_source', 'parameter wave_heading_deg'),
              ('max_utilisation', '2.26'), ('allowable_hs_m', 'inf'),
              ('governing_response', 'hook_x'), ('critical_mode_label', 'wire-load'))
    log, status = records.alert_records(alert(values=values))
    assert log == {'level': 'ERROR', 'message': SENTENCE, 'name': 'fc_monitor: resonance'}
    assert status['sentence'] == SENTENCE and status['level'] == 'ERROR'
    assert status['level_value'] == 2
    assert status['advice'] == 'wire 6-26 m brings it within limits'
    assert status['values'] == dict(values)
    assert status['heading_deg'] == 0.0 and status['max_utilisation'] == 2.26
    assert status['allowable_hs_m'] is None               # inf: JSON has no infinity
    # a level from a log (mcap_ros2 gives an int, rclpy bytes) reads the same
    assert records.level_of(2) == records.level_of(b'\x02') == Level.ERROR
    for level, name in ((Level.OK, 'INFO'), (Level.WARN, 'WARNING'), (Level.STALE, 'WARNING')):
        assert records.alert_records(alert(level))[0]['level'] == name


def test_the_advice_is_the_resonance_alerts_key_or_the_clause_the_advisor_ends_so(
        consistent, prediction):
    assert records.advice_of('WARN: ... rotate.', {'advice': 'slew to 120 deg'}) == \
        'slew to 120 deg'
    assert records.advice_of('Within limits: ... utilisation 0.50.', {}) == ''
    # the clause is what fc_monitor.response.limit_advice writes
    said = advice_sentence(advise_limits(consistent, prediction, SWELL))
    assert said.endswith(records.ADVICE_END)
    from fc_monitor.response.predict import sentence
    assert records.advice_of(sentence(prediction, said), {}) == said


def test_utilisation_is_each_row_of_the_response_with_no_limit_as_null(prediction):
    record = records.utilisation_record(messages.response_message(prediction), 0.7, 1.0)
    assert [r['name'] for r in record['responses']] == list(RESPONSE_NAMES)
    for r, ref in zip(record['responses'], prediction.responses):
        assert (r['std'], r['mpm']) == (ref.std, ref.mpm)
        if ref.limit is None or not math.isfinite(ref.limit):
            assert r['limit'] is None and r['utilisation'] is None
        else:
            assert r['limit'] == ref.limit
            assert r['utilisation'] == pytest.approx(ref.utilisation, rel=1e-12)
    assert record['governing'] == prediction.governing
    assert record['max_utilisation'] == pytest.approx(prediction.max_utilisation, rel=1e-12)
    assert set(record['utilisation']) == {r.name for r in prediction.responses
                                          if r.utilisation is not None}
    json.loads(json_bytes(record))                         # valid JSON: no NaN, no inf
    assert records.utilisation_record(Float64MultiArray(data=[1.0] * 43), 0.7, 1.0) is None


def test_periods_sea_and_crane_are_read_as_the_monitor_reads_them():
    record = records.periods_record(Float64MultiArray(data=[0.25, 0.5, 2.0]))
    assert record == {'frequencies_rad_s': [0.25, 0.5, 2.0],
                      'periods_s': [2 * math.pi / 0.25, 2 * math.pi / 0.5, math.pi]}
    sea = records.sea_record(messages.spectrum_message(SWELL.omega_rad_s, SWELL.s_m2s_rad))
    low, high = energetic_band(SWELL)
    assert sea == {'hs_m': summarize(SWELL).hs_m, 'tp_s': summarize(SWELL).tp_s,
                   'band_low_s': 2 * math.pi / high, 'band_high_s': 2 * math.pi / low,
                   'energy_fraction': 0.8}
    assert records.sea_record(messages.spectrum_message([1.0, 0.5], [1.0, 1.0])) is None
    state = JointState(name=['luff', 'slew', 'hoist'], position=[0.3, -math.pi / 2, 12.5])
    assert records.crane_reading(state, 'slew', 'hoist') == (270.0, 12.5)
    assert records.crane_reading(JointState(name=['slew'], position=[0.1]), 'slew', 'hoist') \
        == (pytest.approx(math.degrees(0.1)), None)
    assert records.crane_reading(JointState(name=['slew'], position=[math.nan]), 'slew',
                                 'hoist') is None


def test_every_json_record_fits_its_schema_names():
    # each JSON channel's schema names exactly the keys of its record
    keys = {
        'alert_status': set(records.alert_records(alert())[1]),
        'natural_periods': set(records.periods_record(Float64MultiArray(data=[1.0]))),
        'sea': set(records.sea_record(messages.spectrum_message(SWELL.omega_rad_s,
                                                                SWELL.s_m2s_rad))),
    }
    for key, names in keys.items():
        schema = CHANNELS[key].json_schema
        assert set(schema['properties']) == names == set(schema['required']), key


def test_the_hull_is_the_models_waterplane(consistent):
    # the consistent model's box is 78.5 x 31 x 2 m; the sketch's rule gives it within 1.5 %
    hull = hull_of(consistent)
    assert hull.length_m == pytest.approx(78.5, rel=0.015)
    assert hull.breadth_m == pytest.approx(31.0, rel=0.015)
    assert hull.draught_m == pytest.approx(2.0, rel=0.03)
    assert hull.length_m * hull.breadth_m == pytest.approx(
        consistent.barge_stiffness_matrix[2, 2] / (1025.0 * 9.81), rel=1e-12)
    assert load_diameter_m(consistent) == pytest.approx(2.0, rel=1e-5)   # the pile's 2 m


def test_the_scene_stands_where_the_model_puts_the_crane(consistent, prediction):
    rows = [tuple(r) for r in np.array(messages.response_message(prediction).data).reshape(
        len(RESPONSE_NAMES), 4)]
    # tip and hook where the model's configuration rule puts them, at any slew and wire
    for slew, wire in ((0.0, 5.0), (30.0, 20.0), (135.0, 40.0), (290.0, 12.837)):
        drawn = scene_record(consistent, hull_of(consistent), slew, wire)
        ids = {e['id']: e for e in drawn['entities']}
        geo = geometry(consistent, slew, wire)
        tip, hook = ids['wire']['lines'][0]['points']
        assert [tip[k] for k in 'xyz'] == pytest.approx(list(geo.p_C[0]), abs=1e-12)
        assert [hook[k] for k in 'xyz'] == pytest.approx(
            list(geo.p_C[0] + geo.p_W[0]), abs=1e-12)
    scene = scene_record(consistent, hull_of(consistent), 30.0, 20.0, Level.WARN, rows, 90.0)
    by_id = {e['id']: e for e in scene['entities']}
    geo = geometry(consistent, 30.0, 20.0)
    tip = by_id['boom']['lines'][0]['points'][1]
    assert [tip[k] for k in 'xyz'] == pytest.approx(list(geo.p_C[0]), abs=1e-12)
    hook = by_id['wire']['lines'][0]['points'][1]
    load = by_id['load']['cylinders'][0]
    assert load['size']['z'] == consistent.load_length_m
    assert load['pose']['position']['z'] == pytest.approx(hook['z'] - geo.p_L[0][2], abs=1e-12)
    env = envelope_of(rows, consistent.load_length_m / 2 + geo.p_L[0][2])
    points = by_id['load_envelope']['lines'][0]['points']
    assert max(p['x'] for p in points) - hook['x'] == pytest.approx(env.bottom_x_m, abs=1e-9)
    assert env.bottom_x_m >= env.hook_x_m and env.bottom_y_m >= env.hook_y_m
    # waves from port (90 deg) travel to starboard: the arrow points along -y
    arrow = by_id['waves']['arrows'][0]
    q = arrow['pose']['orientation']
    yaw = 2 * math.atan2(q['z'], q['w'])
    assert (math.cos(yaw), math.sin(yaw)) == pytest.approx((0.0, -1.0), abs=1e-12)
    assert arrow['pose']['position']['y'] > 0
    # the hook under water is a configuration the model refuses: nothing drawn
    assert scene_record(consistent, hull_of(consistent), 0.0, 500.0) is None
    # JSON of the scene is the shape of foxglove.SceneUpdate, and valid
    json.loads(json_bytes(scene))
    assert {'deletions', 'entities'} == set(scene)
