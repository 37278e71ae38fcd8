"""``fc-monitor demo`` (``make run``): node, played scenario and alerts, on loopback."""

import pytest


@pytest.mark.timeout(120)
def test_demo_shows_the_swell_alert_and_its_clearing(fc_monitor, tmp_path):
    out = fc_monitor('demo', '--rate', '4', '--log-dir', tmp_path / 'logs', timeout=100)
    assert out.returncode == 0, out.stdout + out.stderr
    lines = out.stdout.splitlines()
    levels = [line.split()[5] for line in lines if ' s  slew ' in line]
    assert levels[0] == 'STALE'                          # waiting for the crane and the sea
    assert 'ERROR' in levels
    assert levels[-1] == 'OK'                            # the swell went, the alert cleared
    error = next(line for line in lines if ' ERROR ' in line)
    assert 'load pendulum' in error and 'wave peak period 26.6 s' in error
    assert any('Clearing' in line for line in lines)
    runs = list((tmp_path / 'logs').glob('fc_monitor_*'))
    assert len(runs) == 1 and (runs[0] / 'metadata.yaml').is_file()
    assert f'Decision log: {runs[0]}' in out.stdout
