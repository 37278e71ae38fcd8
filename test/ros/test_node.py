"""
The live node on a real rclpy graph: frequencies, alerts, bad input, staleness.

The node is an adapter around the core (:class:`fc_monitor.monitor.core.Monitor`): what
it publishes is compared with what the core returns for the same inputs, to round-off;
the physics (the paper's Tables 1 and 2) is checked on the core itself
(test/model/test_modes.py, test/monitor/test_core.py).
"""

import math
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticStatus
from fc_monitor.assessment import jonswap
from fc_monitor.assessment.resonance_advice import advise_sentence
from fc_monitor.model import load_model
from fc_monitor.monitor.core import Monitor
import numpy as np
import pytest

from .conftest import PAPER_MODEL_FILE

PENDULUM_OMEGA = 0.3418            # rad/s, the slow longitudinal pendulum at slew 180
SWELL = jonswap(2.0, 2 * math.pi / PENDULUM_OMEGA, 3.3)
CALM = jonswap(0.1, 6.0, 3.3)      # below the 0.25 m minimum: never alarms
#: what the node publishes is the core's result: the same code on the same machine, so
#: equal to round-off (the numbers cross DDS as float64)
SAME_RTOL = 1e-12

pytestmark = pytest.mark.timeout(120)


@pytest.fixture(scope='module')
def core():
    """Return a function: the core's monitor after the joint states the peer publishes."""
    model = load_model(PAPER_MODEL_FILE)

    def monitor_after(*slews_deg, sea=None):
        monitor = Monitor(model, advisor=advise_sentence)     # the node's advisor
        for i, slew_deg in enumerate(slews_deg):
            # the peer's joint_state(): slew (rad), hoist 12.837 m, luff 0.3 (not used)
            monitor.on_joint_state(float(i), ['slew', 'hoist', 'luff'],
                                   [math.radians(slew_deg), 12.837, 0.3])
        if sea is not None:
            n = len(sea.omega_rad_s)
            monitor.on_spectrum(float(len(slews_deg)), [('omega_rad_s;S_m2s_rad', 2, 2 * n),
                                                        ('bin', n, n)],
                                list(sea.omega_rad_s) + list(sea.s_m2s_rad))
        return monitor
    return monitor_after


def _assert_publishes_the_cores_modes(peer, modes):
    np.testing.assert_allclose(peer.frequencies[-1], modes.omega_rad_s, rtol=SAME_RTOL)
    shape = peer.shapes[-1]
    assert [d.size for d in shape.layout.dim] == [len(modes.modes), 12]
    np.testing.assert_allclose(np.reshape(shape.data, (len(modes.modes), 12)),
                               [m.shape for m in modes.modes], rtol=SAME_RTOL, atol=1e-15)


def test_before_any_input_it_says_what_it_waits_for(graph):
    _, peer = graph()
    alert = peer.alerts[-1]
    assert alert.level == DiagnosticStatus.STALE
    assert f'Waiting for crane joint states on {peer.namespace}/crane/joint_states' in (
        alert.message)
    assert f'a wave spectrum on {peer.namespace}/wave_spectrum' in alert.message


def test_slew_180_then_90_publishes_the_cores_modes(graph, core):
    _, peer = graph()
    assert peer.spin_until(lambda: peer.frequencies and peer.shapes,
                           publish=lambda: peer.joint_state(180.0))
    _assert_publishes_the_cores_modes(peer, core(180.0).modes)
    port = core(180.0, 90.0).modes
    assert peer.spin_until(
        lambda: len(peer.shapes) >= 2 and abs(peer.frequencies[-1][0] - port.omega_rad_s[0])
        < 1e-9, publish=lambda: peer.joint_state(90.0))
    _assert_publishes_the_cores_modes(peer, port)


def test_a_late_subscriber_gets_the_current_frequencies(graph, core):
    _, peer = graph()
    assert peer.spin_until(lambda: peer.frequencies, publish=lambda: peer.joint_state(180.0))
    count = len(peer.frequencies)
    peer.subscribe()                          # a system that starts later
    assert peer.spin_until(lambda: len(peer.frequencies) > count, 10.0)
    np.testing.assert_allclose(peer.frequencies[-1], core(180.0).modes.omega_rad_s,
                               rtol=SAME_RTOL)


def test_within_the_deadband_nothing_is_recomputed(graph):
    _, peer = graph()
    assert peer.spin_until(lambda: peer.frequencies, publish=lambda: peer.joint_state(180.0))
    peer.spin_for(1.0, publish=lambda: peer.joint_state(180.3, 12.87))   # < 0.5 deg, 0.05 m
    assert len(peer.frequencies) == 1
    assert peer.spin_until(lambda: len(peer.frequencies) == 2,
                           publish=lambda: peer.joint_state(181.0))


def test_a_resonant_swell_raises_the_alert_and_a_calm_sea_clears_it(graph, core):
    _, peer = graph(off_delay_s=2.0)

    def publish():
        peer.joint_state(180.0)
        peer.spectrum(sea)

    sea = SWELL
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR,
                           publish=publish)
    alert = peer.alerts[-1]
    # the core's alert for the same crane and sea, word for word
    assert alert.message == core(180.0, sea=SWELL).alert(2.0).message
    assert 'load pendulum' in alert.message and 'Resonance' in alert.message
    values = {kv.key: kv.value for kv in alert.values}
    assert values['level'] == 'ERROR' and 'pendulum' in values['critical_mode_label']
    # the paper's model has no wave excitation: the resonance metrics drive the alert, and
    # the alert and `fc_monitor: model` say so; no response is predicted or published
    basis = 'resonance metrics (the model file has no wave excitation data)'
    assert values['alert_basis'] == basis
    assert peer.spin_until(lambda: peer.values('fc_monitor: model').get('alert_basis')
                           == basis, 10.0)
    assert 'alerts on resonance metrics (the model file has no wave excitation data)' in \
        peer.status('fc_monitor: model').message
    assert not peer.responses
    sea = CALM
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.OK,
                           timeout_s=20.0, publish=publish)
    assert 'Sea too small' in peer.alerts[-1].message


BAD_JOINT_STATES = [
    (['slew'], [float('nan')], 'is not a finite number'),
    (['slew'], [float('inf')], 'is not a finite number'),
    (['hoist'], [12.0], "no slew joint 'slew'"),
    (['slew', 'hoist'], [1.0], '2 names but 1 positions'),
    ([], [], 'empty joint-state message'),
]


def rejected(peer) -> int:
    """Return the node's count of refused joint states (0 before its first inputs status)."""
    return int(peer.values('fc_monitor: inputs').get('joint_states_rejected', 0))


def test_bad_joint_states_are_counted_and_the_last_good_state_kept(graph):
    _, peer = graph()

    def inputs_ok():
        s = peer.status('fc_monitor: inputs')
        return s is not None and s.level == DiagnosticStatus.OK
    assert peer.spin_until(inputs_ok,
                           publish=lambda: (peer.joint_state(90.0), peer.spectrum(CALM)))
    good = list(peer.frequencies[-1])
    for names, positions, reason in BAD_JOINT_STATES:
        # each bad message read (not replaced by the good one behind it before the
        # decisions thread took it: conflated, never read) and refused, one more
        before = rejected(peer)

        def seen(reason=reason, before=before):
            s = peer.status('fc_monitor: inputs')
            return s is not None and reason in s.message and rejected(peer) > before

        def publish(names=names, positions=positions):
            peer.raw_joint_state(names, positions)
            peer.joint_state(90.0)            # the crane's good messages go on
        assert peer.spin_until(seen, publish=publish), reason
        status = peer.status('fc_monitor: inputs')
        assert status.level == DiagnosticStatus.WARN, status.message
    assert rejected(peer) >= len(BAD_JOINT_STATES)
    assert peer.frequencies[-1] == good
    assert len(peer.frequencies) == 1         # bad messages never recomputed anything


OMEGA = 'omega_rad_s;S_m2s_rad'
BAD_SPECTRA = [
    # (layout dims, data, what the inputs status must say)
    ([(OMEGA, 2, 6), ('bin', 3, 3)], [0.5, 0.4, 0.6, 1.0, 1.0, 1.0], 'not strictly increasing'),
    ([(OMEGA, 2, 6), ('bin', 3, 3)], [0.3, 0.4, 0.5, 1.0, -1.0, 1.0],
     'S must be >= 0, got S[1] = -1.0'),
    ([('m', 2, 6)], [0.3, 0.4, 0.5, 1.0, 1.0, 1.0], 'layout has 1 dimensions'),
    ([('rad', 2, 6), ('bin', 3, 3)], [0.3, 0.4, 0.5, 1.0, 1.0, 1.0], "label 'rad'"),
    ([(OMEGA, 2, 10000), ('bin', 5000, 5000)],
     list(np.linspace(0.1, 5.0, 5000)) + [0.1] * 5000, '5000 bins'),
    ([], [], 'empty spectrum message'),
]


def test_bad_spectra_are_counted_and_the_last_good_sea_kept(graph):
    _, peer = graph()

    def publish_good():
        peer.joint_state(180.0)
        peer.spectrum(SWELL)

    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR,
                           publish=publish_good)
    for dims, data, reason in BAD_SPECTRA:

        def seen(reason=reason):
            s = peer.status('fc_monitor: inputs')
            return s is not None and reason in s.message

        def publish_bad(dims=dims, data=data):
            peer.joint_state(180.0)
            peer.spectrum(dims=dims, data=data)
        assert peer.spin_until(seen, publish=publish_bad), reason
    # the swell is still what the monitor assesses against: it keeps alerting
    assert peer.alerts[-1].level == DiagnosticStatus.ERROR
    resonance = peer.status('fc_monitor: resonance')
    assert resonance.level == DiagnosticStatus.ERROR


def test_stale_joint_states_turn_the_alert_stale_and_say_which(graph):
    _, peer = graph(joint_state_max_age_s=1.0)
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR,
                           publish=lambda: (peer.joint_state(180.0), peer.spectrum(SWELL)))
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.STALE, 10.0)
    assert 'crane joint states' in peer.alerts[-1].message
    assert peer.spin_until(
        lambda: peer.status('fc_monitor: inputs').level == DiagnosticStatus.STALE, 5.0)
    assert 'Joint states' in peer.status('fc_monitor: inputs').message
    # and it recovers without a restart
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR,
                           publish=lambda: peer.joint_state(180.0))


def test_diagnostics_name_hardware_and_group_by_prefix(graph):
    _, peer = graph()
    assert peer.spin_until(lambda: peer.status('fc_monitor: model') is not None)
    names = {s.name for a in peer.diagnostics for s in a.status}
    # the advice (of resonance here: the paper's model has no excitation data) is
    # worked out in a process of its own, with a status of its own
    assert names == {'fc_monitor: resonance', 'fc_monitor: inputs', 'fc_monitor: model',
                     'fc_monitor: log', 'fc_monitor: advice'}
    assert all(s.hardware_id == 'mali-ston-crane-barge'
               for a in peer.diagnostics for s in a.status)
    assert all(isinstance(s.level, bytes) for a in peer.diagnostics for s in a.status)
    # the formulation parameter left empty: the paper's file says formulation: paper
    assert peer.values('fc_monitor: model')['formulation'] == 'paper'


def test_the_decisions_run_on_a_thread_of_their_own_and_say_how_they_keep_up(graph):
    node, peer = graph()
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR,
                           publish=lambda: (peer.joint_state(180.0), peer.spectrum(SWELL)))
    # the executor publishes the frequencies; the alert comes from the decisions thread
    threads = {p.read_text().strip() for p in Path(f'/proc/{node.pid}/task').glob('*/comm')}
    assert 'fc_monitor_deci' in threads, threads               # comm: 15 characters
    assert peer.spin_until(lambda: 'decision_lag_max_s' in peer.values('fc_monitor: inputs'))
    values = peer.values('fc_monitor: inputs')
    assert values['decisions_dropped'] == '0' and values['decision_errors'] == '0', values
    assert 0 <= int(values['decisions_pending']) < 100
    assert 0.0 <= float(values['decision_lag_max_s']) < 1.0
    assert peer.status('fc_monitor: inputs').level == DiagnosticStatus.OK


def test_sigterm_ends_the_node_cleanly(graph):
    node, _ = graph()
    assert node.stop(signal_name('SIGTERM')) == 0, node.output()


def signal_name(name):
    """Return the signal called ``name``."""
    import signal
    return getattr(signal, name)


def _set_parameters(peer, **values):
    """Set parameters of the node through its service; return the results."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    client = AsyncParameterClient(peer.node, 'fc_monitor')
    assert client.wait_for_services(10.0)
    future = client.set_parameters([Parameter(k, value=v) for k, v in values.items()])
    assert peer.spin_until(future.done, 10.0)
    return future.result().results


def test_thresholds_change_at_run_time_and_bad_values_are_refused(graph):
    _, peer = graph()
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.ERROR,
                           publish=lambda: (peer.joint_state(180.0), peer.spectrum(SWELL)))
    # WARN above ERROR: refused, with the reason
    result, = _set_parameters(peer, warn_amplification=50.0)
    assert not result.successful
    assert 'warn_amplification = 50.0 is above error_amplification = 5.0' in result.reason
    # out of the declared range: refused by the descriptor
    result, = _set_parameters(peer, min_hs_m=-1.0)
    assert not result.successful and 'min_hs_m' in result.reason
    # an integer for a double: taken as the double it means
    result, = _set_parameters(peer, off_delay_s=5)
    assert result.successful, result.reason
    # read-only
    result, = _set_parameters(peer, model_file='other.yaml')
    assert not result.successful
    # raising Hs's floor above this sea's 2 m turns the alert OK without a restart
    results = _set_parameters(peer, off_delay_s=0.5, min_hs_m=3.0)
    assert all(r.successful for r in results), [r.reason for r in results]
    assert peer.spin_until(lambda: peer.alerts[-1].level == DiagnosticStatus.OK,
                           publish=lambda: (peer.joint_state(180.0), peer.spectrum(SWELL)))
