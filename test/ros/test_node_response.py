"""The live node with the consistent model: the predicted response drives the alert."""

from pathlib import Path

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment import jonswap
from fc_monitor.model import Configuration, load_model
from fc_monitor.response import predict, RESPONSE_NAMES
import numpy as np
import pytest

CONSISTENT_FILE = Path(__file__).resolve().parents[2] / 'config' / 'omae2011_consistent.yaml'
SWELL = jonswap(1.0, 26.0, 3.3)
#: the node publishes the core's prediction (fc_monitor.response.predict) for the same
#: inputs: the same code on the same machine, equal to round-off (float64 over DDS)
SAME_RTOL = 1e-12

pytestmark = pytest.mark.timeout(120)


@pytest.fixture(scope='module')
def consistent():
    """Load the consistent model, as the node does."""
    return load_model(CONSISTENT_FILE)


def test_the_alert_is_the_predicted_response_and_response_is_published(graph, consistent):
    # integers for double parameters, as a params file writes them
    _, peer = graph(model_file=str(CONSISTENT_FILE), wave_heading_deg=0, error_utilisation=1,
                    off_delay_s=2)

    def publish():
        peer.joint_state(0.0, 30.0)
        peer.spectrum(SWELL)

    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR
                           and peer.responses, 30.0, publish=publish)
    ref = predict(consistent, Configuration(0.0, 30.0), SWELL, 0.0)
    alert = peer.alerts[-1]
    assert alert.message == ref.message
    values = {kv.key: kv.value for kv in alert.values}
    assert values['alert_basis'] == 'predicted response utilisation'
    assert values['heading_source'] == 'parameter wave_heading_deg'
    assert values['critical_mode_label'] == ref.resonant_mode
    msg = peer.responses[-1]
    assert [d.label for d in msg.layout.dim] == [
        f'response ({",".join(RESPONSE_NAMES)})', 'stat (std,mpm,limit,utilisation)',
        f'sea (long-crested Hs {ref.hs_m:.3g} m, Tp {ref.tp_s:.3g} s, from 0 deg)']
    assert [d.size for d in msg.layout.dim] == [len(RESPONSE_NAMES), 4, 1]
    rows = np.array(msg.data).reshape(len(RESPONSE_NAMES), 4)
    np.testing.assert_allclose(rows[:, 0], [r.std for r in ref.responses], rtol=SAME_RTOL)
    np.testing.assert_allclose(rows[:, 1], [r.mpm for r in ref.responses], rtol=SAME_RTOL)
    assert rows[0, 2] == np.inf and rows[0, 3] == 0.0              # barge heave: no limit
    governing = RESPONSE_NAMES.index(ref.governing)
    assert rows[6, 2] == 1.0                                      # hook_x: the default 1 m
    assert rows[governing, 3] == pytest.approx(ref.max_utilisation, rel=SAME_RTOL)
    count = len(peer.responses)
    peer.subscribe()                                           # latched: a late joiner
    assert peer.spin_until(lambda: len(peer.responses) > count, 10.0)
    assert peer.spin_until(lambda: peer.values('fc_monitor: model').get('alert_basis')
                           == 'predicted response utilisation', 10.0)
    # the advice on limits, worked out off the executor, is said when it arrives
    from fc_monitor.response.limit_advice import advise_limits
    advice = advise_limits(consistent, ref, SWELL).sentence
    # (one sea: every spectrum message is a new sea, whose advice is asked anew)
    assert peer.spin_until(lambda: f'; {advice}; allowable Hs' in peer.alerts[-1].message,
                           20.0, publish=lambda: peer.joint_state(0.0, 30.0))
    # the operator's sentence of the issue: predicted figure, limit, mode, what brings it
    # within limits, allowable Hs
    from fc_monitor.response.predict import sentence
    assert peer.alerts[-1].message == sentence(ref, advice) == (
        'Predicted hook swing (x) 2.27 m (assumed limit 1 m) within 3 h: driven by the waves, '
        'mostly through wire-load counter-swing, longitudinal (7.97 s, 94 % of it), outside '
        "the sea's energetic band; wire 6-26 m brings it within limits; allowable Hs 0.42 m.")


def test_a_wave_direction_is_taken_and_a_bad_one_refused_with_its_reason(graph, consistent):
    _, peer = graph(model_file=str(CONSISTENT_FILE))

    def publish():
        peer.joint_state(0.0, 20.0)
        peer.spectrum(SWELL)

    assert peer.spin_until(lambda: peer.responses, 30.0, publish=publish)
    # the formulation parameter left empty: the model file's (formulation: consistent)
    assert peer.spin_until(lambda: peer.values('fc_monitor: model').get('formulation')
                           == 'consistent', 10.0)
    # no heading given: the worst, and the alert says so
    assert peer.alerts[-1].message.endswith('the worst heading (no wave direction known).')
    peer.spin_until(lambda: peer.values('fc_monitor: inputs').get('heading_source')
                    == 'worst heading', 10.0)
    assert peer.spin_until(
        lambda: 'not a finite number' in peer.values('fc_monitor: inputs').get(
            'wave_direction_last_rejection', ''), 20.0,
        publish=lambda: peer.wave_direction(float('nan')))
    inputs = peer.status('fc_monitor: inputs')
    assert inputs.level == DiagnosticStatus.WARN
    assert 'wave direction nan deg is not a finite number' in inputs.message
    assert peer.values('fc_monitor: inputs')['heading_source'] == 'worst heading'  # kept
    assert peer.spin_until(
        lambda: peer.values('fc_monitor: inputs').get('heading_deg') == '0', 20.0,
        publish=lambda: peer.wave_direction(360.0))
    assert peer.spin_until(lambda: {kv.key: kv.value for kv in peer.alerts[-1].values}.get(
        'heading_source', '').endswith('wave_direction'), 20.0)
    ref = predict(consistent, Configuration(0.0, 20.0), SWELL, 0.0)
    rows = np.array(peer.responses[-1].data).reshape(len(RESPONSE_NAMES), 4)
    # (roll, sway and their kin in head seas on the centreline are round-off, 1e-17)
    # (not to round-off: the node predicted this sea at the worst heading first and
    # warm-starts the drag linearization from there, the same fixed point within 3e-6)
    np.testing.assert_allclose(rows[:, 1], [r.mpm for r in ref.responses], rtol=1e-5,
                               atol=1e-12)


def test_the_response_parameters_are_checked_at_run_time(graph):
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    _, peer = graph(model_file=str(CONSISTENT_FILE))
    client = AsyncParameterClient(peer.node, 'fc_monitor')
    assert client.wait_for_services(10.0)
    for values, why in (({'warn_utilisation': 1.5}, 'is above error_utilisation'),
                        ({'wave_heading_deg': float('inf')}, 'wave_heading_deg = inf is '
                         'refused: expected a number of deg from -1440 to 1440, or NaN'),
                        ({'wave_heading_deg': 1e9}, 'wave_heading_deg = 1000000000 is'),
                        ({'utilisation_deadband': 0.8}, 'below warn_utilisation')):
        future = client.set_parameters([Parameter(k, value=v) for k, v in values.items()])
        assert peer.spin_until(future.done, 10.0)
        result, = future.result().results
        assert not result.successful and why in result.reason
    future = client.set_parameters([Parameter('warn_utilisation', value=1)])   # an integer
    assert peer.spin_until(future.done, 10.0)
    assert future.result().results[0].successful


def test_partitions_and_the_lifts_limits_through_the_node(graph, consistent, tmp_path):
    """A wind sea and a swell in one message; a plan file and a limit set at run time."""
    from fc_monitor.monitor.inputs import PARTITION_COLUMNS
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension
    plan = tmp_path / 'plan.yaml'
    plan.write_text('name: p\nlimits: {wire_sidelead_deg: 20.0}\n', encoding='utf-8')
    _, peer = graph(model_file=str(CONSISTENT_FILE), plan_file=str(plan))
    partitions = peer.node.create_publisher(Float64MultiArray, 'wave_partitions', 10)
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label='partition', size=2, stride=10),
                      MultiArrayDimension(label=PARTITION_COLUMNS, size=5, stride=5)]
    msg.data = [1.2, 8.0, 3.3, 30.0, 4.0, 0.8, 16.0, 3.3, 90.0, 0.0]
    sea = ('wind sea Hs 1.2 m Tp 8 s from 30 deg spread s=4 + swell Hs 0.8 m Tp 16 s from '
           '90 deg')

    def publish():
        peer.joint_state(90.0, 20.0)
        partitions.publish(msg)

    assert peer.spin_until(lambda: peer.responses and peer.responses[-1].layout.dim[2].label
                           == f'sea ({sea})', 30.0, publish=publish)
    rows = np.array(peer.responses[-1].data).reshape(len(RESPONSE_NAMES), 4)
    side = RESPONSE_NAMES.index('wire_sidelead_deg')
    hook = RESPONSE_NAMES.index('hook_x')
    assert rows[side, 2] == 20.0 and rows[hook, 2] == 1.0          # the plan's, the default
    assert {kv.key: kv.value for kv in peer.alerts[-1].values}['sea'] == sea
    assert peer.spin_until(lambda: peer.values('fc_monitor: inputs').get(
        'wave_partitions_received', '0') != '0', 10.0)
    client = AsyncParameterClient(peer.node, 'fc_monitor')
    assert client.wait_for_services(10.0)
    future = client.set_parameters([Parameter('limits.hook_x', value=5.0)])
    assert peer.spin_until(future.done, 10.0)
    assert future.result().results[0].successful
    assert peer.spin_until(lambda: np.array(peer.responses[-1].data).reshape(
        len(RESPONSE_NAMES), 4)[hook, 2] == 5.0, 20.0,
        publish=lambda: peer.joint_state(90.0, 20.0))
    future = client.set_parameters([Parameter('plan_file', value=str(plan) + '.gone')])
    assert peer.spin_until(future.done, 10.0)
    result, = future.result().results
    assert not result.successful and 'does not exist' in result.reason
