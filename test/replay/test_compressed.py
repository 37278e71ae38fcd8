"""Every bag rosbag2 writes: file and message zstd compression, SQLite refused, real bags."""

from pathlib import Path
import shutil

from fc_monitor.replay import Bag, BagError, replay
from fc_monitor.scenario import Scenario, SeaState
from mcap.reader import make_reader
from mcap.writer import Writer
import pytest
import yaml
import zstandard

from .bag_forms import FORMS, serialized, write_bag, write_sqlite_bag
from .conftest import decoded_log

#: 40 s: a swell the heave mode answers, JointState at 20 Hz (several MCAP chunks)
SCENARIO = Scenario(name='forms', duration_s=40.0, slew_deg=[(0.0, 90.0), (40.0, 92.0)],
                    wire_length_m=[(0.0, 12.837), (40.0, 12.837)],
                    seas=[SeaState(0.0, 2.0, 18.5)], joint_state_rate_hz=20.0,
                    spectrum_period_s=5.0, slew_noise_deg=0.02, seed=3,
                    extra={'start_time_ns': 1_760_000_000 * 10**9,
                           'topics': {'joint_states': '/crane/joint_states',
                                      'wave_spectrum': '/wave_spectrum'}})


@pytest.fixture(scope='module')
def forms(tmp_path_factory):
    """Return form -> the scenario written by rosbags in that form (a bag folder)."""
    root = tmp_path_factory.mktemp('forms')
    messages = serialized(SCENARIO)
    return {form: write_bag(root / form, SCENARIO, form, messages=messages) for form in FORMS}


@pytest.fixture(scope='module')
def plain_replay(forms, model, tmp_path_factory):
    """Return the replay of the uncompressed bag and its decision log."""
    out = tmp_path_factory.mktemp('plain') / 'plain.mcap'
    # (every replay here leaves the advice out: the reading is what is tested, and the
    # advice, where no single change helps this sea, works out every configuration)
    return replay(forms['none'], model, out=out, advice=False), decoded_log(out)


def _messages(bag):
    return [(m.log_time_ns, m.topic, m.publish_time_ns, bytes(m.data)) for m in bag.messages()]


def test_rosbags_wrote_what_rosbag2_writes(forms):
    meta = {form: yaml.safe_load((path / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information'] for form, path in forms.items()}
    assert meta['file']['compression_mode'] == 'file'
    assert meta['file']['relative_file_paths'] == ['file.mcap.zstd']
    assert (forms['file'] / 'file.mcap.zstd').read_bytes()[:4] == b'\x28\xb5\x2f\xfd'
    assert meta['message']['compression_mode'] == 'message'
    assert meta['message']['compression_format'] == 'zstd'
    with open(forms['message'] / 'message.mcap', 'rb') as f:
        datas = [m.data for _, _, m in make_reader(f).iter_messages()]
    assert datas and all(d[:4] == b'\x28\xb5\x2f\xfd' for d in datas)


@pytest.mark.parametrize('form', ['file', 'message', 'storage'])
def test_every_form_gives_the_same_messages_and_decisions(
        forms, form, model, tmp_path, plain_replay):
    plain = Bag(forms['none'])
    bag = Bag(forms[form])
    assert bag.topics == plain.topics
    assert _messages(bag) == _messages(plain)          # the CDR, decompressed
    expected, expected_log = plain_replay
    summary = replay(forms[form], model, out=tmp_path / 'form.mcap', advice=False)
    assert summary.messages_read == expected.messages_read
    assert summary.decisions == expected.decisions > 0
    assert summary.alerts == expected.alerts and summary.alerts[-1].level.name != 'OK'
    assert not summary.undecodable
    assert decoded_log(tmp_path / 'form.mcap') == expected_log
    doc = summary.as_dict()['compression']
    if form == 'file':
        assert doc == {'files': ['file.mcap.zstd'], 'messages': 0}
        assert any('compression mode file' in n for n in summary.notes)
    elif form == 'message':
        assert doc == {'files': [], 'messages': summary.message_count}
        assert any('compression mode message' in n for n in summary.notes)
    else:
        assert doc == {'files': [], 'messages': 0}


def test_a_lone_mcap_zstd_file_is_read_without_its_metadata(forms, tmp_path):
    lone = tmp_path / 'x.mcap.zstd'
    shutil.copy(forms['file'] / 'file.mcap.zstd', lone)
    assert _messages(Bag(lone)) == _messages(Bag(forms['none']))
    loose = tmp_path / 'loose'                       # a folder of them without metadata.yaml
    loose.mkdir()
    shutil.copy(lone, loose / 'y_0.mcap.zstd')
    assert len(_messages(Bag(loose))) == len(_messages(Bag(forms['none'])))
    message = tmp_path / 'm.mcap'                    # message mode, without metadata.yaml
    shutil.copy(forms['message'] / 'message.mcap', message)
    assert _messages(Bag(message)) == _messages(Bag(forms['none']))


def test_a_compressed_file_cut_short_is_read_as_far_as_it_goes(forms, model, tmp_path):
    small_chunks = tmp_path / 'chunks.mcap'
    _rewrite(forms['none'] / 'none.mcap', small_chunks, lambda i, data: data, chunk_size=16384)
    plain = small_chunks.read_bytes()
    cut = tmp_path / 'cut.mcap.zstd'                  # the recorder died while compressing
    cut.write_bytes(zstandard.ZstdCompressor().compress(plain[:len(plain) * 2 // 3]))
    summary = replay(cut, model, advice=False)
    whole = replay(small_chunks, model, advice=False)
    assert 0 < summary.message_count < whole.message_count
    (stop,) = summary.stops
    assert stop.compression == 'zstd' and stop.messages == summary.message_count
    assert stop.stopped_at_byte <= len(plain) * 2 // 3
    assert any('cut.mcap.zstd is unfinished' in n and 'decompressed data' in n
               for n in summary.notes)


def test_sqlite_bags_are_refused_with_how_to_convert_them(tmp_path):
    folder = write_sqlite_bag(tmp_path / 'lift', SCENARIO)
    (db3,) = folder.glob('*.db3')
    for path in (folder, db3):
        with pytest.raises(BagError, match='SQLite') as err:
            Bag(path)
        assert 'ros2 bag convert' in str(err.value) and 'storage_id: mcap' in str(err.value)
    (folder / 'metadata.yaml').unlink()                # a folder of .db3 files only
    with pytest.raises(BagError, match='ros2 bag convert'):
        Bag(folder)


def test_a_compression_format_rosbag2_does_not_ship_is_refused(forms, tmp_path):
    copy = tmp_path / 'lz4'
    shutil.copytree(forms['file'], copy)
    meta = copy / 'metadata.yaml'
    meta.write_text(meta.read_text().replace('compression_format: zstd',
                                             'compression_format: lz4'))
    with pytest.raises(BagError, match="compression_format 'lz4' is not read"):
        Bag(copy)


def test_a_damaged_message_frame_is_undecodable_and_the_rest_replays(
        forms, model, tmp_path, plain_replay):
    source = forms['message'] / 'message.mcap'
    damaged = tmp_path / 'damaged.mcap'
    _rewrite(source, damaged, lambda i, data: data[:12] if i == 30 else data)
    summary = replay(damaged, model, advice=False)
    assert summary.undecodable == {'/crane/joint_states': 1}
    assert summary.message_count == plain_replay[0].message_count


# --- the real rosbag2 files, compressed as rosbag2 compresses -------------------------

def _rewrite(source: Path, target: Path, change, chunk_size: int = 1 << 20) -> None:
    """Copy an MCAP file record by record, message data passed through ``change(i, data)``."""
    with open(source, 'rb') as f, open(target, 'wb') as out:
        reader = make_reader(f)
        header = reader.get_header()
        writer = Writer(out, chunk_size=chunk_size)
        writer.start(profile=header.profile, library=header.library)
        summary = reader.get_summary()
        schemas = {i: writer.register_schema(s.name, s.encoding, s.data)
                   for i, s in summary.schemas.items()}
        channels = {i: writer.register_channel(c.topic, c.message_encoding,
                                               schemas.get(c.schema_id, 0), dict(c.metadata))
                    for i, c in summary.channels.items()}
        for i, (_, channel, m) in enumerate(reader.iter_messages(log_time_order=False)):
            writer.add_message(channels[channel.id], m.log_time, change(i, m.data),
                               m.publish_time, m.sequence)
        writer.finish()


def _file_compressed(entry: Path, target: Path) -> Path:
    """Compress a real bag as rosbag2's file mode does: each file whole, metadata.yaml says so."""
    if entry.is_file():
        target = target.with_name(entry.name + '.zstd')
        target.write_bytes(zstandard.ZstdCompressor().compress(entry.read_bytes()))
        return target
    shutil.copytree(entry, target)
    target.chmod(0o755)
    meta = yaml.safe_load((target / 'metadata.yaml').read_text())
    info = meta['rosbag2_bagfile_information']
    names = []
    for name in info['relative_file_paths']:
        data = (target / name).read_bytes()
        (target / name).chmod(0o644)
        (target / name).unlink()
        (target / (name + '.zstd')).write_bytes(zstandard.ZstdCompressor().compress(data))
        names.append(name + '.zstd')
    info['relative_file_paths'] = names
    info['compression_mode'], info['compression_format'] = 'FILE', 'zstd'   # as rosbag2 does
    (target / 'metadata.yaml').chmod(0o644)
    (target / 'metadata.yaml').write_text(yaml.safe_dump(meta))
    return target


def test_real_rosbag2_bags_compressed_both_ways_read_as_the_originals(real_bags, tmp_path):
    for entry in real_bags:
        original = Bag(entry)
        expected = _messages(original)
        assert expected, entry
        by_file = Bag(_file_compressed(entry, tmp_path / ('f_' + entry.name)))
        assert by_file.topics == original.topics, entry
        assert _messages(by_file) == expected, entry
        assert by_file.compression['files'], entry
        files = [entry] if entry.is_file() else sorted(entry.glob('*.mcap'))
        for file in files:
            target = tmp_path / ('m_' + file.name)
            _rewrite(file, target, lambda i, data: zstandard.ZstdCompressor().compress(data))
            by_message = Bag(target)
            assert by_message.topics == Bag(file).topics, file
            assert _messages(by_message) == _messages(Bag(file)), file
            assert by_message.compression['messages'] == len(_messages(Bag(file))), file


def test_one_pass_reading_keeps_the_log_time_order_of_the_seeking_reader(forms, tmp_path):
    """Chunks that start out of file order fall back to mcap's seeking reader."""
    from mcap.reader import SeekingReader
    source = forms['none'] / 'none.mcap'
    with open(source, 'rb') as f:
        reader = make_reader(f)
        messages = [(c.topic, m.log_time, bytes(m.data)) for _, c, m in reader.iter_messages()]
    for name, order in (('forward', messages), ('shuffled', messages[400:] + messages[:400])):
        path = tmp_path / f'{name}.mcap'
        with open(path, 'wb') as out:
            writer = Writer(out, chunk_size=8192)
            writer.start(profile='ros2', library='test')
            schema = writer.register_schema('sensor_msgs/msg/JointState', 'ros2msg', b'')
            topics = sorted({t for t, _, _ in messages})
            ids = {t: writer.register_channel(t, 'cdr', schema) for t in topics}
            for topic, t, data in order:
                writer.add_message(ids[topic], t, data, t)
            writer.finish()
        with open(path, 'rb') as f:
            expected = [(c.topic, m.log_time, bytes(m.data)) for _, c, m in
                        SeekingReader(f).iter_messages(log_time_order=True)]
        bag = Bag(path)
        assert bag.files[0].ordered_chunks == (name == 'forward')
        assert [(m.topic, m.log_time_ns, m.data) for m in bag.messages()] == expected
