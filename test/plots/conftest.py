"""Decision logs for the report tests: written with DecisionLog and the node's real types."""

from types import SimpleNamespace

from builtin_interfaces.msg import Time
from fc_monitor.log import DecisionLog
from fc_monitor.model import load_model
from fc_monitor.monitor.core import Monitor
from fc_monitor.ros import messages
from fc_monitor.ros.outputs import diagnostics, INPUTS, OUTPUTS, update_messages
from fc_monitor.scenario import DEMO, scenario_messages
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

#: log time of the first message, ns since the epoch (2023-11-14 22:13:20 UTC)
T0_NS = 1_700_000_000_000_000_000


def topic_names(namespace=''):
    """Return the node's topics resolved in ``namespace`` for node name fc_monitor."""
    ns = namespace.rstrip('/')
    names = {key: f'{ns}/{t.name}' for key, t in INPUTS.items()}
    for key, t in OUTPUTS.items():
        names[key] = t.name if t.name.startswith('/') else f'{ns}/fc_monitor/{t.name[2:]}'
    return names


def add_topics(log, names):
    """Declare every topic of the node on ``log``, with its type and QoS."""
    for key, topic in {**INPUTS, **OUTPUTS}.items():
        log.add_topic(names[key], topic.type_name, topic.qos)


def joint_state_message(names, positions):
    """Return a JointState (velocity and effort filled, as the log tests explain)."""
    zeros = [0.0] * len(positions)
    return JointState(name=list(names), position=[float(p) for p in positions],
                      velocity=zeros, effort=zeros)


def spectrum_message(omega, density, label='omega_rad_s;S_m2s_rad'):
    """Return a wave_spectrum message in the documented layout."""
    n = len(omega)
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=label, size=2, stride=2 * n),
                      MultiArrayDimension(label='bin', size=n, stride=n)]
    msg.data = [float(x) for x in list(omega) + list(density)]
    return msg


def simulate(folder, scenario=DEMO, namespace='', advisor=None, tick_s=1.0):
    """
    Run the monitor core over a scenario as the node would, writing its decision log.

    Every input is logged at its scenario time, then what the monitor publishes
    for it; a tick (staleness, /diagnostics) every ``tick_s``. Return the folder.
    """
    model = load_model(None)
    monitor = Monitor(model, advisor=advisor)
    names = topic_names(namespace)

    def publish(log, update, time_s, with_diagnostics=True):
        sec, nsec = divmod(T0_NS + round(time_s * 1e9), 1_000_000_000)
        stamp = Time(sec=sec, nanosec=nsec)
        for key, msg in update_messages(monitor, update, stamp, with_diagnostics):
            log.write(names[key], msg, T0_NS + round(time_s * 1e9))

    with DecisionLog(folder, flush_period_s=None,
                     custom_data={'model': model.name}) as log:
        add_topics(log, names)
        # the node's first words: the alert (STALE, waiting for inputs) and /diagnostics
        log.write(names['resonance_alert'], messages.status_message(monitor.alert(0.0)), T0_NS)
        log.write(names['diagnostics'], diagnostics(monitor, 0.0, Time(sec=T0_NS // 10**9)),
                  T0_NS)
        next_tick = tick_s
        for m in scenario_messages(scenario):
            while next_tick <= m.time_s:
                publish(log, monitor.tick(next_tick), next_tick)
                next_tick += tick_s
            t_ns = T0_NS + round(m.time_s * 1e9)
            if m.kind == 'joint_state':
                log.write(names['joint_states'], joint_state_message(m.names, m.values), t_ns)
                update = monitor.on_joint_state(m.time_s, m.names, m.values)
            elif m.kind == 'wave_direction':
                log.write(names['wave_direction'], Float64(data=m.values[0]), t_ns)
                update = monitor.on_wave_direction(m.time_s, m.values[0])
            else:
                n = m.bins
                log.write(names['wave_spectrum'],
                          spectrum_message(m.values[:n], m.values[n:]), t_ns)
                update = monitor.on_spectrum(m.time_s, [('omega_rad_s;S_m2s_rad', 2, 2 * n),
                                                        ('bin', n, n)], m.values)
            publish(log, update, m.time_s)
    return folder


@pytest.fixture(scope='session')
def demo_log(tmp_path_factory):
    """Return the decision log of the DEMO scenario (no advice: quicker)."""
    return simulate(tmp_path_factory.mktemp('demo') / 'demo_run')


@pytest.fixture(scope='session')
def logkit():
    """Return the helpers above (topic names, messages, T0_NS) as one namespace."""
    return SimpleNamespace(T0_NS=T0_NS, topic_names=topic_names, add_topics=add_topics,
                           joint_state_message=joint_state_message,
                           spectrum_message=spectrum_message, simulate=simulate)
