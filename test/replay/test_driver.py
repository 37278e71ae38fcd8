"""The replay driver: deterministic, the live log format, the live topic names."""

from fc_monitor.errors import ConfigurationError, LogError
from fc_monitor.log import DecisionLog
from fc_monitor.monitor.settings import (BY_NAME, MonitorSettings, read_params_file,
                                         settings_from_values)
from fc_monitor.replay import choose_topics, replay, TopicRecord
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest
from rclpy.qos import QoSProfile
from rosbags.highlevel import AnyReader

from .conftest import BAGS, decoded_log, log_messages, REPO

DROPOUT = BAGS / 'sensor_dropout.mcap'


@pytest.mark.slow
def test_two_replays_write_identical_decision_logs(model, tmp_path):
    a = replay(DROPOUT, model, out=tmp_path / 'a.mcap')
    b = replay(DROPOUT, model, out=tmp_path / 'b')          # a bag directory this time
    first, second = decoded_log(tmp_path / 'a.mcap'), decoded_log(tmp_path / 'b')
    assert len(first) == a.output_messages == b.output_messages > 0
    for i, (x, y) in enumerate(zip(first, second)):
        assert x == y, f'message {i} differs: {x[:4]} vs {y[:4]}'
    assert a.alerts == b.alerts and a.decisions == b.decisions


@pytest.mark.slow
def test_the_log_has_the_live_topics_and_rosbag2_readers_read_it(model, tmp_path):
    out = tmp_path / 'decisions.mcap'
    summary = replay(DROPOUT, model, out=out)
    types = {t: s for t, s, *_ in log_messages(out)}
    assert types == {
        '/crane/joint_states': 'sensor_msgs/msg/JointState',
        '/wave_spectrum': 'std_msgs/msg/Float64MultiArray',
        '/wave_direction': 'std_msgs/msg/Float64',
        '/fc_monitor/natural_frequencies': 'std_msgs/msg/Float64MultiArray',
        '/fc_monitor/mode_shapes': 'std_msgs/msg/Float64MultiArray',
        '/fc_monitor/response': 'std_msgs/msg/Float64MultiArray',
        '/fc_monitor/resonance_alert': 'diagnostic_msgs/msg/DiagnosticStatus',
        '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray'}
    with open(out, 'rb') as f:
        decoded = [(c.topic, m.log_time, d) for _, c, m, d in
                   make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages()]
    alerts = [(t, d) for topic, t, d in decoded if topic.endswith('resonance_alert')]
    assert [(a.message, a.time_ns) for a in summary.alerts] == [
        (d.message, t) for t, d in alerts]
    # inputs logged as recorded: same bytes, same log times
    inputs = [m for m in log_messages(out)
              if m[0] in ('/crane/joint_states', '/wave_spectrum', '/wave_direction')]
    assert [m[2] for m in inputs] == [m[2] for m in log_messages(DROPOUT)]
    assert [m[4] for m in inputs] == [m[4] for m in log_messages(DROPOUT)]
    # a diagnostics array every tick (1 s of bag time) and on every change
    diag_times = sorted({t for topic, t, _ in decoded if topic == '/diagnostics'})
    assert len(diag_times) >= 100
    with AnyReader([out]) as reader:
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
        assert qos['/fc_monitor/natural_frequencies'][0].durability.name == 'TRANSIENT_LOCAL'
        assert sum(1 for _ in reader.messages()) == summary.output_messages


def test_outputs_go_to_the_namespace_of_the_inputs(model, tmp_path):
    bag = tmp_path / 'ns.mcap'
    with DecisionLog(bag, single_file=True, flush_period_s=None) as log:
        for topic, type_name in (('/crane1/crane/joint_states', 'sensor_msgs/msg/JointState'),
                                 ('/crane1/wave_spectrum', 'std_msgs/msg/Float64MultiArray'),
                                 ('/crane1/wave_direction', 'std_msgs/msg/Float64')):
            log.add_topic(topic, type_name, QoSProfile(depth=10))
        for topic, _, t, _, data in log_messages(DROPOUT)[:200]:
            log.write('/crane1' + topic, data, t)
    out = tmp_path / 'out.mcap'
    summary = replay(bag, model, out=out)
    topics = {t for t, *_ in log_messages(out)}
    assert '/crane1/fc_monitor/resonance_alert' in topics and '/diagnostics' in topics
    assert 'on /crane1/crane/joint_states' in summary.alerts[0].message


def test_topics_are_chosen_by_name_and_type_and_the_rest_say_why():
    def rec(name, type_name, encoding='cdr'):
        return TopicRecord(name, type_name, encoding, 'ros2msg', '', '')
    topics = {t.name: t for t in (
        rec('/crane/joint_states', 'sensor_msgs/msg/JointState'),
        rec('/joint_states', 'sensor_msgs/msg/JointState'),
        rec('/wave_spectrum', 'std_msgs/msg/String'),
        rec('/fc_monitor/resonance_alert', 'diagnostic_msgs/msg/DiagnosticStatus'),
        rec('/srv/_service_event', 'example_interfaces/srv/AddTwoInts_Event'))}
    used, skipped = choose_topics(topics)
    assert used == {'joint_states': '/crane/joint_states'}
    why = {s.topic: s.reason for s in skipped}
    assert 'not the std_msgs/msg/Float64MultiArray input' in why['/wave_spectrum']
    assert '--slew-topic' in why['/joint_states']
    assert 'output of the monitor' in why['/fc_monitor/resonance_alert']
    assert 'service events' in why['/srv/_service_event']
    used, _ = choose_topics(topics, joint_state_topic='joint_states')
    assert used == {'joint_states': '/joint_states'}


def test_the_node_parameter_file_sets_the_replay_settings(tmp_path):
    values = read_params_file(REPO / 'config' / 'fc_monitor.yaml').values
    settings = settings_from_values({k: v for k, v in values.items() if BY_NAME[k].setting})
    assert settings == MonitorSettings()                  # the file holds the defaults
    changed = settings_from_values({'joint_state_max_age_s': 5.0, 'min_hs_m': 0.5,
                                    'slew_joint': 'turret', 'roll_damping_ratio': 0.1})
    assert changed.roll_damping_ratio == 0.1
    assert changed.response_settings().roll_damping_ratio == 0.1
    assert changed.thresholds.configuration_max_age_s == 5.0
    assert changed.thresholds.min_hs_m == 0.5 and changed.slew_joint == 'turret'


def test_the_single_file_decision_log_is_one_rosbag2_file(tmp_path):
    path = tmp_path / 'sub' / 'one.mcap'
    with DecisionLog(path, single_file=True, max_file_bytes=1, flush_period_s=None) as log:
        log.add_topic('/wave_spectrum', 'std_msgs/msg/Float64MultiArray')
        for topic, _, t, _, data in log_messages(DROPOUT):
            if topic == '/wave_spectrum':
                log.write(topic, data, t)
        assert log.paths == [path]
    assert sorted(p.name for p in path.parent.iterdir()) == ['one.mcap']   # no metadata.yaml
    with AnyReader([path]) as reader:
        assert [c.topic for c in reader.connections] == ['/wave_spectrum']
        assert sum(1 for _ in reader.messages()) == 15
    with open(path, 'rb') as f:
        meta = [m for m in make_reader(f).iter_metadata() if m.name == 'rosbag2']
    assert len(meta) == 2 and 'message_count: 15' in meta[-1].metadata['serialized_metadata']
    with pytest.raises(LogError, match='exists already'):
        DecisionLog(path, single_file=True)


def _logged_formulations(path):
    """Return the formulations the model status of a decision log names."""
    return {kv.value for topic, _, _, _, msg in decoded_log(path) if topic == '/diagnostics'
            for status in msg.status if status.name == 'fc_monitor: model'
            for kv in status.values if kv.key == 'formulation'}


def test_the_replay_uses_the_model_files_formulation_unless_told_otherwise(model, tmp_path):
    assert MonitorSettings().formulation == ''              # the node's default: the file's
    assert model.formulation == 'consistent'
    replay(DROPOUT, model, out=tmp_path / 'own.mcap', advice=False)
    assert _logged_formulations(tmp_path / 'own.mcap') == {'consistent'}
    paper = settings_from_values({'formulation': 'paper'})
    replay(DROPOUT, model, paper, out=tmp_path / 'paper.mcap', advice=False)
    assert _logged_formulations(tmp_path / 'paper.mcap') == {'paper'}
    with pytest.raises(ConfigurationError, match="parameter formulation = 'exact' is refused: "
                                                 "expected a string one of '', 'paper'"):
        settings_from_values({'formulation': 'exact'})


def test_replay_takes_the_lifts_limits_over_the_params_file(model, tmp_path):
    """Replay takes --plan and --limit as plan_file and limits.NAME, over the params file."""
    bag = BAGS / 'roll_sea_slew.mcap'
    plan = tmp_path / 'plan.yaml'
    plan.write_text('name: p\nlimits: {load_tilt_x: 10.0, load_tilt_y: 10.0}\n',
                    encoding='utf-8')
    params = tmp_path / 'params.yaml'
    params.write_text('fc_monitor:\n  ros__parameters:\n    limits:\n      load_tilt_x: 1.0\n',
                      encoding='utf-8')
    default = replay(bag, model, advice=False).as_dict()['alerts']
    assert any('load tilt about x' in a['message'] for a in default)
    lifted = replay(bag, model, advice=False, params_file=params,
                    node_parameters={'plan_file': str(plan),
                                     'limits.load_tilt_x': 10.0}).as_dict()['alerts']
    assert not any('load tilt about x' in a['message'] for a in lifted)   # 10 deg, not 1
    assert lifted != default


def test_a_response_message_is_read_back_by_its_row_names():
    """A log written before the lead angles (11 rows) reads back with NaN for them."""
    import math

    from fc_monitor.replay.log_series import response_utilisation
    from fc_monitor.response import RESPONSE_NAMES
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension
    old = RESPONSE_NAMES[:11]
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=f'response ({",".join(old)})', size=11,
                                          stride=44),
                      MultiArrayDimension(label='stat (std,mpm,limit,utilisation)', size=4,
                                          stride=4)]
    msg.data = [float(i) for i in range(44)]
    row = response_utilisation(msg)
    assert row[:11] == [float(4 * i + 3) for i in range(11)]
    assert all(math.isnan(u) for u in row[11:]) and len(row) == len(RESPONSE_NAMES)
    msg.data = msg.data[:40]
    assert response_utilisation(msg) is None
