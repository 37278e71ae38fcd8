"""Reading bags: real rosbag2 files, bag directories, compression, unfinished files."""

from pathlib import Path
import shutil

from fc_monitor.errors import LogError
from fc_monitor.log import DecisionLog
from fc_monitor.replay import Bag, BagError, replay
from fc_monitor.replay.simulate import bag_messages
from fc_monitor.scenario import Scenario, SeaState
from mcap.writer import CompressionType, Writer
import pytest
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message

from .conftest import BAGS

SHORT = Scenario(name='short', duration_s=20.0, slew_deg=[(0.0, 90.0), (20.0, 120.0)],
                 wire_length_m=[(0.0, 12.837), (20.0, 12.837)],
                 seas=[SeaState(0.0, 2.0, 18.5)], joint_state_rate_hz=10.0,
                 spectrum_period_s=5.0,
                 extra={'start_time_ns': 1_700_000_000 * 10**9,
                        'topics': {'joint_states': '/crane/joint_states',
                                   'wave_spectrum': '/wave_spectrum'}})


@pytest.mark.slow
def test_every_real_rosbag2_file_replays_without_error(real_bags, model, tmp_path):
    for entry in real_bags:
        summary = replay(entry, model)
        assert summary.message_count == sum(summary.messages_read.values()) > 0, entry
        assert not summary.topics_used, entry            # none of them has the inputs
        assert any('none of the monitor' in n for n in summary.notes), entry
        reasons = {s.topic: s.reason for s in summary.topics_skipped}
        for topic, reason in reasons.items():
            if topic.endswith('/_service_event'):
                assert 'service events' in reason, (entry, topic, reason)
    # and a real bag merged with a scenario bag: its topics are skipped, the rest decided
    summary = replay([real_bags[0], BAGS / 'sensor_dropout.mcap'], model,
                     out=tmp_path / 'mixed.mcap')
    assert set(summary.topics_used.values()) == {'/crane/joint_states', '/wave_spectrum',
                                                 '/wave_direction'}
    assert summary.decisions > 0 and summary.notes


def test_a_path_that_is_not_a_bag_is_a_bag_error(tmp_path):
    text = tmp_path / 'notes.txt'
    text.write_text('not a bag', encoding='utf-8')
    with pytest.raises(BagError, match='is not an MCAP file'):
        Bag(text)
    with pytest.raises(BagError, match='does not exist'):
        Bag(tmp_path / 'missing.mcap')
    with pytest.raises(BagError, match='not a bag directory'):
        Bag(tmp_path)
    assert issubclass(BagError, LogError)


def _write_raw(path, compression, chunk_size=4096):
    with open(path, 'wb') as f:
        w = Writer(f, compression=compression, chunk_size=chunk_size)
        w.start(profile='ros2', library='test')
        ids = {}
        for t_ns, key, msg in bag_messages(SHORT):
            topic = SHORT.extra['topics'][key]
            if topic not in ids:
                type_name = type(msg).__module__.split('.')[0] + '/msg/' + type(msg).__name__
                schema = w.register_schema(type_name, 'ros2msg', b'')
                ids[topic] = w.register_channel(topic, 'cdr', schema)
            w.add_message(ids[topic], t_ns, serialize_message(msg), t_ns)
        w.finish()


@pytest.mark.parametrize('compression', [CompressionType.NONE, CompressionType.ZSTD,
                                         CompressionType.LZ4])
def test_chunks_of_every_compression_are_read(compression, paper_model, tmp_path):
    path = tmp_path / 'bag.mcap'
    _write_raw(path, compression)
    summary = replay(path, paper_model)          # SHORT's 18.5 s swell is on its pendulum
    assert summary.messages_read == {'/crane/joint_states': 201, '/wave_spectrum': 5}
    assert summary.decisions > 0 and summary.alerts[-1].level.name == 'ERROR'


@pytest.mark.slow
def test_a_bag_directory_of_several_files_is_read_in_log_time_order(model, tmp_path):
    folder = tmp_path / 'rotated'
    with DecisionLog(folder, max_file_bytes=40_000, flush_period_s=None) as log:
        log.add_topic('/crane/joint_states', 'sensor_msgs/msg/JointState', QoSProfile(depth=10))
        log.add_topic('/wave_spectrum', 'std_msgs/msg/Float64MultiArray')
        for t_ns, key, msg in bag_messages(SHORT):
            log.write(SHORT.extra['topics'][key], msg, t_ns)
    assert len(list(folder.glob('*.mcap'))) > 2
    bag = Bag(folder)
    times = [m.log_time_ns for m in bag.messages()]
    assert times == sorted(times) and len(times) == 206
    single = tmp_path / 'single.mcap'
    _write_raw(single, CompressionType.ZSTD)
    # (the reading is what is tested: the advice, seconds a decision in this sea where no
    # single change helps, is left out of both)
    assert replay(folder, model, advice=False).alerts == replay(single, model,
                                                                advice=False).alerts


@pytest.mark.slow
def test_an_unfinished_file_is_read_as_far_as_it_goes(model, tmp_path):
    whole = tmp_path / 'whole.mcap'
    _write_raw(whole, CompressionType.ZSTD, chunk_size=2048)
    data = whole.read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:len(data) * 2 // 3])           # the recorder was killed
    summary = replay(cut, model, advice=False)         # the reading, not the advice
    assert 0 < summary.message_count < 206
    assert len(summary.stops) == 1
    stop = summary.stops[0]
    assert stop.stopped_at_byte < stop.file_bytes == len(data) * 2 // 3
    assert stop.messages == summary.message_count
    assert any('cut.mcap is unfinished' in n and 'never finished' in n for n in summary.notes)
    assert summary.decisions > 0


def test_a_shipped_bag_copied_into_a_folder_without_metadata_is_read(model, tmp_path):
    folder = tmp_path / 'loose'
    folder.mkdir()
    shutil.copy(BAGS / 'sensor_dropout.mcap', folder / Path('x_0.mcap'))
    assert replay(folder, model, advice=False).message_count == replay(
        BAGS / 'sensor_dropout.mcap', model, advice=False).message_count
