"""``fc-monitor sweep``: tracked modes across slew angles as JSON, CSV and a table."""

import csv
import io
import json
from pathlib import Path

from fc_monitor.model import Configuration, solve
import numpy as np
import pytest

#: the paper's example, by name: compared with paper_model
PAPER = ('--config',
         str(Path(__file__).resolve().parents[2] / 'config' / 'omae2011_barge.yaml'))


def test_json_contract_and_values(fc_monitor, paper_model):
    out = fc_monitor('sweep', *PAPER, '--slew-from', '90', '--slew-to', '180', '--step',
                     '5', '--json')
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc['slew_deg'] == list(np.arange(90.0, 181.0, 5.0))
    assert len(doc['modes']) == 7
    for mode in doc['modes']:
        assert isinstance(mode['label'], str)
        assert len(mode['omega_rad_s']) == len(doc['slew_deg'])
    at_port = np.sort([m['omega_rad_s'][0] for m in doc['modes']])
    at_stern = np.sort([m['omega_rad_s'][-1] for m in doc['modes']])
    np.testing.assert_allclose(at_port, solve(paper_model, Configuration(90.0)).omega_rad_s,
                               rtol=1e-12)
    np.testing.assert_allclose(at_stern,
                               solve(paper_model, Configuration(180.0)).omega_rad_s,
                               rtol=1e-12)


def test_descending_sweep_and_wire_length(fc_monitor):
    doc = json.loads(fc_monitor('sweep', '--slew-from', '180', '--slew-to', '170',
                                '--step', '2.5', '--wire-length', '14', '--json').stdout)
    assert doc['slew_deg'] == [180.0, 177.5, 175.0, 172.5, 170.0]
    assert doc['wire_length_m'] == 14.0


def test_csv_one_row_per_angle(fc_monitor):
    out = fc_monitor('sweep', '--step', '45', '--csv')
    assert out.returncode == 0
    rows = list(csv.reader(io.StringIO(out.stdout)))
    assert rows[0][:3] == ['slew_deg', 'wire_length_m', 'immersion_m']
    assert len(rows[0]) == 3 + 7
    assert [r[0] for r in rows[1:]] == ['0', '45', '90', '135', '180', '225', '270', '315',
                                        '360']
    assert all(float(x) > 0 for r in rows[1:] for x in r[3:])


def test_table_names_the_modes(fc_monitor):
    text = fc_monitor('sweep', '--step', '30').stdout
    assert 'mode 1: load pendulum' in text
    assert 'barge heave' in text


@pytest.mark.parametrize('args, words', [
    (['--step', '0'], '--step 0 deg must be > 0'),
    (['--step', '-5'], '--step -5 deg must be > 0'),
    (['--slew-to', 'inf'], '--slew-to inf is not a finite number'),
    (['--step', '1e-5'], 'use a larger step'),
    (['--json', '--csv'], 'not allowed with argument'),
])
def test_bad_sweeps_are_refused(fc_monitor, refused, args, words):
    refused(fc_monitor('sweep', *args), words)
