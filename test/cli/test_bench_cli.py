"""
``fc-monitor bench`` runs and reports its figures.

Their values are not checked here: speed is measured by benchmarks, never by timed
tests.
"""

import json
import math

import pytest


@pytest.mark.slow
def test_quick_bench_reports_ratios(fc_monitor):
    out = fc_monitor('bench', '--quick', '--json', timeout=300)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    rec, swp = doc['recompute'], doc['sweep']
    assert rec['median_s'] > 0 and rec['bare_eig_median_s'] > 0
    assert rec['ratio_to_bare_eig'] == rec['ratio_to_bare_eig']          # not NaN
    assert swp['angles'] == 3600 and swp['per_configuration_s'] > 0
    assert doc['machine']['cpus'] >= 1
    assert doc['quick'] is True
    spread = doc['response']['directional']
    assert spread['directions'] == 126 and spread['spreading_s'] == 4.0
    assert spread['median_s'] > 0 and spread['long_crested_median_s'] > 0
    assert spread['ratio_to_long_crested'] == spread['ratio_to_long_crested']    # not NaN


@pytest.mark.dds
@pytest.mark.slow
@pytest.mark.timeout(180)
def test_quick_node_bench_reports_latencies(fc_monitor):
    out = fc_monitor('bench', '--node', '--quick', '--json', timeout=170)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    for name in ('latency_50hz', 'keep_up_1khz'):
        for kind in ('echo', 'node'):
            figures = doc[name][kind]
            assert figures['sent'] > 0 and figures['matched'] > 0
            assert figures['p99_ms'] >= figures['p50_ms'] > 0
            assert figures['rss_mib'] > 0
    assert doc['p99_overhead_ms'] == doc['p99_overhead_ms']                 # not NaN
    # the node without and with its operator's view, a client reading it, one stalled
    assert doc['view_missing'] == ''
    view = doc['view_50hz']
    assert set(view) == {'node', 'node_view', 'node_view_stalled'}
    assert all(view[k]['matched'] > 0 and view[k]['p99_ms'] >= view[k]['p50_ms'] > 0
               for k in view)
    assert view['node_view']['view_messages_received'][0] > 0
    assert doc['node_view_p99_cost_ms'] == doc['node_view_p99_cost_ms']     # not NaN


@pytest.mark.dds
@pytest.mark.slow
@pytest.mark.timeout(180)
def test_quick_node_trace_joins_every_step_of_the_node_and_the_echo(fc_monitor):
    # the stamps are taken by wrappers around the node's methods: a renamed method would
    # leave a step unstamped and nothing joined
    from fc_monitor.benchmarks.node_trace import ECHO_STEPS, STEPS
    out = fc_monitor('bench', '--node', '--trace', '--quick', '--json', timeout=170)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    for kind, steps in (('echo', ECHO_STEPS), ('node', STEPS)):
        x = doc[kind]
        assert x['matched'] > 0 and x['joined'] >= 0.9 * x['matched'], x
        assert set(steps) <= set(x['steps'])
        assert x['total_p99_ms'] >= x['total_p50_ms'] > 0
        # the stamped steps add up to the bench's own latency (the same two clocks)
        assert x['total_p50_ms'] == pytest.approx(x['p50_ms'], rel=0.2)
    assert doc['node']['publish_ms']['natural_frequencies']['n'] > 0


def test_a_trace_without_node_is_one_sentence(fc_monitor, refused):
    refused(fc_monitor('bench', '--trace'), '--trace goes with --node')


@pytest.mark.dds
@pytest.mark.slow
@pytest.mark.timeout(180)
def test_quick_soak_bench_reports_per_window_figures_and_a_verdict(fc_monitor):
    # with the node's wave heading set, as a crane that knows where the waves come from
    # (the worst-heading path of the node is tested through test/ros/test_node_response.py)
    out = fc_monitor('bench', '--soak', '--quick', '--wave-heading', '0', '--json',
                     timeout=170)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc['quick'] is True and len(doc['windows']) == 6
    assert doc['wave_heading_deg'] == 0.0
    for w in doc['windows']:
        assert w['joint_states'] > 0 and w['frequencies'] > 0 and w['matched'] > 0
        assert w['p99_ms'] >= w['p50_ms'] > 0
        assert w['rss_mib'] > 0 and w['cpu_share'] > 0 and w['decisions'] > 0
        # the node's decisions thread keeps up: the longest wait of an input, from its
        # inputs status (a tick's max, so never 0 while joint states flow)
        assert 0.0 < w['decision_lag_ms'] < 1000.0, w
    assert doc['totals']['spectra'] > 0 and doc['totals']['alerts'] > 0
    assert isinstance(doc['pass'], bool) and doc['reasons']


def test_a_soak_wave_heading_that_is_not_a_number_is_one_sentence(fc_monitor, refused):
    refused(fc_monitor('bench', '--soak', '--quick', '--wave-heading', 'nan'),
            '--wave-heading nan')


@pytest.mark.timeout(300)
def test_quick_window_bench_reports_its_figures_and_baselines(fc_monitor):
    out = fc_monitor('bench', '--window', '--quick', '--json', timeout=290)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    # quick: 2 days every hour (the bench itself: 10 days, 241 times)
    assert doc['forecast_times'] == 49 and doc['partitions'] == 2 and doc['steps'] == 5
    assert doc['median_s'] > 0 and doc['advice_median_s'] > 0
    assert doc['direct_solve_median_s'] > 0 and doc['direct_pairs'] == 49 * doc[
        'configurations']
    assert doc['best']['headings'] == 24 and doc['best']['seconds'] > 0


def test_the_soak_verdict_of_a_jittering_stream_says_its_latency_is_not_measured():
    from fc_monitor.benchmarks.soak import _verdict
    windows = [{'window': k, 'rss_mib': 100.0, 'p99_ms': math.nan, 'matched': 0,
                'decision_lag_ms': 300.0, 'sea_to_alert_ms': 400.0, 'spectra': 1}
               for k in range(6)]
    verdict = _verdict(windows)
    assert verdict['pass'] is True and verdict['goal_met'] is True, verdict
    assert any('not measured' in r for r in verdict['reasons'])
    assert not any('GROWS' in r for r in verdict['reasons'])
    windows[-1] = {**windows[-1], 'rss_mib': 150.0}          # memory still counts
    assert _verdict(windows)['pass'] is False


def test_the_trace_joins_each_output_to_the_stamps_of_its_joint_state():
    from fc_monitor.benchmarks.node_trace import breakdown, STEPS
    slews = [0.0, 0.5, 1.0]
    # the same slew twice (the bench cycles its slews): each output joins the record
    # whose callback lies between its joint state's publishing and its receipt
    records = [{'position': s, 'received': 10.0 * k + 1e-4, 'callback': 10.0 * k + 2e-4,
                'taken': 10.0 * k + 3e-4, 'read': 10.0 * k + 4e-4, 'logged': 10.0 * k + 5e-4,
                'decided': 10.0 * k + 9e-4, 'built': 10.0 * k + 10e-4,
                'published': 10.0 * k + 11e-4, 'publish_natural_frequencies': 2e-4}
               for k, s in enumerate([0.5, 1.0, 0.5])]
    pairs = [(10.0 * k, 10.0 * k + 13e-4, i) for k, i in enumerate([1, 2, 1])]
    b = breakdown('node', pairs, records + [{'position': None, 'callback': 0.0}], slews)
    assert b['joined'] == 3
    assert b['total_p50_ms'] == pytest.approx(1.3)
    expected = dict(zip(STEPS, (0.1, 0.1, 0.1, 0.1, 0.1, 0.4, 0.1, 0.1, 0.2)))
    for step, ms in expected.items():
        assert b['steps'][step]['p50_ms'] == pytest.approx(ms), step
    assert b['steps']['out']['p50_ms'] == pytest.approx(0.3)
    assert b['publish_ms']['natural_frequencies']['p50_ms'] == pytest.approx(0.2)
    # an output whose joint state has no record joins nothing
    assert breakdown('node', [(100.0, 101.0, 0)], records, slews)['joined'] == 0
