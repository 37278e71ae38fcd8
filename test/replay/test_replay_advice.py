"""
``fc-monitor replay`` works out the advice on limits as the live node does, at once.

The reference is :func:`fc_monitor.response.limit_advice.advise_limits` worked out directly
for the configuration, heading and sea the replayed ERROR names (read back from the
decision log with ``mcap_ros2``, an independent reader); ``--no-advice`` decides the
same and says less; a failing advice does not stop the replay.
"""

import csv
import io
import json

from fc_monitor.assessment import Level
from fc_monitor.errors import SolverError
from fc_monitor.model import Configuration
from fc_monitor.monitor.inputs import read_spectrum
from fc_monitor.monitor.settings import MonitorSettings
from fc_monitor.replay import replay
from fc_monitor.replay.log_episodes import log_episodes
from fc_monitor.response import predict
from fc_monitor.response.limit_advice import advise_limits
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest

from .conftest import BAGS

DROPOUT = BAGS / 'sensor_dropout.mcap'
ADVICE = ' brings it within limits'


def _level(status):
    return status.level[0] if isinstance(status.level, bytes) else int(status.level)


def _decoded(path):
    with open(path, 'rb') as f:
        return [(c.topic, m.log_time, d) for _, c, m, d in
                make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages()]


@pytest.mark.slow
@pytest.mark.timeout(120)
def test_the_replayed_error_has_the_advice_advise_limits_gives(fc_monitor, model, tmp_path):
    out = fc_monitor('replay', DROPOUT, '--out', tmp_path / 'd.mcap', '--json')
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc['limit_advice']['worked_out'] and doc['limit_advice']['failed'] == 0
    assert doc['limit_advice']['computed'] >= 1
    log = _decoded(tmp_path / 'd.mcap')
    alerts = [(t, d) for topic, t, d in log if topic == '/fc_monitor/resonance_alert']
    assert [a.message for _, a in alerts] == [a['message'] for a in doc['alerts']]
    # the first ERROR, recomputed from what the log says it was about
    t, alert = next((t, a) for t, a in alerts if _level(a) == 2)
    values = {kv.key: kv.value for kv in alert.values}
    assert values['clearing'] == 'false'
    spectrum_msg = [d for topic, when, d in log if topic == '/wave_spectrum' and when <= t][-1]
    spectrum = read_spectrum([(d.label, d.size, d.stride) for d in spectrum_msg.layout.dim],
                             spectrum_msg.data)
    settings = MonitorSettings().response_settings()
    pred = predict(model, Configuration(slew_deg=float(values['slew_deg']),
                                        wire_length_m=float(values['wire_length_m'])),
                   spectrum, float(values['heading_deg']), settings)
    advice = advise_limits(model, pred, spectrum, settings)
    assert advice.sentence.endswith(ADVICE) and advice.sentence.startswith('wire ')
    assert f'resonates with the sea; {advice.sentence}; allowable Hs ' in alert.message
    # every ERROR that is not clearing or held by its deadband (below its limit) says its
    # advice; a WARN is within the limits
    for _, a in alerts:
        level = _level(a)
        clearing = {kv.key: kv.value for kv in a.values}.get('clearing') == 'true'
        held = a.message.startswith('ERROR held: ')
        assert (ADVICE in a.message) == (level == 2 and not clearing and not held), a.message


@pytest.mark.slow
@pytest.mark.timeout(120)
def test_no_advice_decides_the_same_and_leaves_the_clause_out(fc_monitor, tmp_path):
    runs = {}
    for name, extra in (('advice', ()), ('none', ('--no-advice',))):
        out = fc_monitor('replay', DROPOUT, *extra, '--json')
        assert out.returncode == 0, out.stderr
        runs[name] = json.loads(out.stdout)
    advised, plain = runs['advice'], runs['none']
    assert plain['limit_advice'] == {'worked_out': False, 'computed': 0, 'failed': 0}
    for key in ('decisions', 'decision_levels', 'messages_read', 'output_messages'):
        assert advised[key] == plain[key], key
    assert not [a for a in plain['alerts'] if ADVICE in a['message']]
    # the same levels in the same order; the advice clause comes before the allowable Hs
    # (its alerts may come at other times: the alert is republished at most twice a
    # second, and a sentence with advice changes where one without does not)

    def levels(alerts):
        out = []
        for a in alerts:
            if not out or out[-1] != a['level']:
                out.append(a['level'])
        return out
    assert levels(plain['alerts']) == levels(advised['alerts'])
    for a in advised['alerts']:
        if ADVICE in a['message']:
            assert '; allowable Hs ' in a['message'].split(ADVICE, 1)[1], a['message']
    assert any(ADVICE in a['message'] for a in advised['alerts'])


def test_a_failing_advice_is_noted_and_the_replay_goes_on(model):
    calls = []

    def failing(model, prediction, spectrum, settings):
        calls.append(prediction.wire_length_m)
        raise SolverError(f'the advice solve did not converge at wire '
                          f'{prediction.wire_length_m:.2f} m')

    broken = replay(DROPOUT, model, limit_advisor=failing)
    plain = replay(DROPOUT, model, advice=False)
    assert calls and broken.advice_failed == len(calls) and broken.advice_computed == 0
    assert broken.decisions == plain.decisions
    assert broken.decision_levels == plain.decision_levels
    assert [(a.t_s, a.level, a.message) for a in broken.alerts] == [
        (a.t_s, a.level, a.message) for a in plain.alerts]
    noted = [n for n in broken.notes if 'the advice on limits at ' in n]
    assert noted and 'did not converge' in noted[0] and 'the alert goes on' in noted[0]


def test_a_held_error_after_a_stale_gap_is_the_same_episode(fc_monitor, model, tmp_path):
    # sensor_dropout: ERROR from 0 s, STALE in the joint-state gap (52-65 s), the held
    # ERROR back and clearing after it, OK at 125 s: one episode, its peak before the gap
    out = fc_monitor('replay', DROPOUT, '--no-advice', '--out', tmp_path / 'd.mcap',
                     '--summary', tmp_path / 'fleet.csv')
    assert out.returncode == 0, out.stderr
    (row,) = list(csv.DictReader(io.StringIO((tmp_path / 'fleet.csv').read_text())))
    assert row['peak_level'] == 'ERROR' and 'counter-swing' in row['mode']
    assert float(row['duration_s']) == 125.0 and row['end_utc'].endswith(':02:05.000Z')
    assert float(row['utilisation']) > 1.2 and float(row['wire_length_m']) > 12.0
    assert '52.0  STALE' in out.stdout and '65.0  ERROR  Clearing' in out.stdout
    # the decision log read back gives the same episode (fc-monitor report-fleet)
    (episode,) = log_episodes(str(tmp_path / 'd.mcap'))
    row_back = episode.as_row()
    assert {k: str(v) for k, v in row_back.items() if k != 'bag'} == {
        k: v for k, v in row.items() if k != 'bag'}
    assert episode.peak.level == Level.ERROR
