"""The one MCAP reader (fc_monitor.log.reader): a log folder as every command reads it."""

from fc_monitor.log import DecisionLog, recover
from fc_monitor.log.reader import Bag, recovered_name
from fc_monitor.replay.log_series import read_decisions
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout


def _frequencies(i):
    return Float64MultiArray(
        layout=MultiArrayLayout(dim=[MultiArrayDimension(label='mode', size=2, stride=2)]),
        data=[0.3 + 1e-3 * i, 0.72])


def _log(folder, n=400):
    """Write a log folder of ``n`` natural-frequency messages, 0.1 s apart, small chunks."""
    with DecisionLog(folder, flush_period_s=None, chunk_bytes=2048,
                     custom_data={'model': 'test model'}) as log:
        log.add_topic('/fc_monitor/natural_frequencies', 'std_msgs/msg/Float64MultiArray')
        for i in range(n):
            log.write('/fc_monitor/natural_frequencies', _frequencies(i),
                      1_000_000_000_000 + i * 100_000_000)
        return log.paths


def _times(path):
    return [m.log_time_ns for m in Bag(path).messages()]


def test_a_folder_reads_the_recovered_copy_in_place_of_the_damaged_file(tmp_path):
    folder = tmp_path / 'run'
    (mcap,) = _log(folder)
    whole = _times(folder)
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) // 2])                 # the writer killed half-way
    cut = Bag(folder)
    half = [m.log_time_ns for m in cut.messages()]
    assert 0 < len(half) < len(whole) and half == whole[:len(half)]
    (stop,) = cut.stops
    assert stop.note.startswith(f'{mcap.name} is unfinished: read {len(half)} messages up '
                                f'to byte {stop.stopped_at_byte} of {len(data) // 2} (')
    assert cut.custom_data['model'] == 'test model'         # the record written at the open

    done = recover(mcap)
    assert done.output == recovered_name(mcap) == folder / f'{mcap.stem}.recovered.mcap'
    again = Bag(folder)                                     # metadata.yaml names NAME.mcap
    assert [f.path for f in again.files] == [done.output]
    assert [m.log_time_ns for m in again.messages()] == half and not again.stops
    (folder / 'metadata.yaml').unlink()                     # without it: by name, once
    assert _times(folder) == half
    series = read_decisions(str(folder))
    assert series.modes_time_s.size == len(half) and series.unfinished == ()
    assert series.model == 'test model'


def test_the_report_reads_an_unfinished_log_as_far_as_it_goes(tmp_path):
    folder = tmp_path / 'run'
    (mcap,) = _log(folder)
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) // 3])
    series = read_decisions(str(folder))
    assert 0 < series.modes_time_s.size < 400
    (note,) = series.unfinished
    assert note.startswith(f'{mcap.name} is unfinished: read {series.modes_time_s.size} ')
    assert f'fc-monitor recover {mcap} writes a finished copy' in note


def test_a_compressed_file_is_recovered_under_the_name_the_reader_looks_for(tmp_path):
    name = tmp_path / 'run_0.mcap.zstd'
    assert recovered_name(name) == tmp_path / 'run_0.recovered.mcap'
    assert recovered_name(tmp_path / 'run_0.mcap') == tmp_path / 'run_0.recovered.mcap'
