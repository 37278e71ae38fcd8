"""Fixtures of the replay tests: the shipped scenarios, the real rosbag2 files, log readers."""

import importlib.util
from pathlib import Path
import sys

from fc_monitor.model import load_model
from mcap.reader import make_reader
import pytest

REPO = Path(__file__).resolve().parents[2]
BAGS = REPO / 'bags'
#: bags written by rosbag2 itself; CI has shared/ beside the clone
REAL_BAGS = Path(__file__).resolve().parents[2].parent / 'shared' / 'reference' / 'real_bags'


def _load_ros_graph():
    """Load test/ros/conftest.py (the node process and its peer) under a name of its own."""
    name = 'fc_monitor_test_ros_graph'
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, REPO / 'test' / 'ros' / 'conftest.py')
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


ros_graph = _load_ros_graph()
graph = ros_graph.graph


def real_bag_entries():
    """Return every file and directory under the real-bag folder (empty when it is absent)."""
    if not REAL_BAGS.is_dir():
        return []
    return sorted(p for p in REAL_BAGS.iterdir() if p.suffix == '.mcap' or p.is_dir())


@pytest.fixture(scope='session')
def real_bags():
    """Return the real rosbag2 bags; fail (not skip) when they are missing."""
    entries = real_bag_entries()
    if not entries:
        pytest.fail(f'the real rosbag2 bags are missing: expected them in '
                    f'shared/reference/real_bags beside the repository ({REAL_BAGS})')
    return entries


@pytest.fixture(scope='session')
def model():
    """Return the default model, config/omae2011_consistent.yaml: the goldens' model."""
    return load_model()


def forecast_message(first_s):
    """Return config/forecast_example.csv as a wave_forecast message starting at ``first_s``."""
    from fc_monitor.cli.forecast import read_forecast_csv
    from fc_monitor.monitor.inputs import FORECAST_COLUMNS
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension
    f = read_forecast_csv(str(REPO / 'config' / 'forecast_example.csv'))
    shift = first_s - f.states[0].time_s
    rows = [(s.time_s + shift, p.hs_m, p.tp_s, p.gamma, p.from_deg, p.spreading_s)
            for s in f.states for p in s.partitions]
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label='row', size=len(rows), stride=6 * len(rows)),
                      MultiArrayDimension(label=FORECAST_COLUMNS, size=6, stride=6)]
    msg.data = [float(x) for row in rows for x in row]
    return msg


def decoded_log(path):
    """
    Return [(topic, schema, log time, publish time, message)] of a log, messages decoded.

    Decoded, not raw: rclpy's serializer leaves its CDR padding bytes uninitialised, so
    the same message can serialize to different bytes; the fields are what is compared.
    """
    from fc_monitor.replay.player import message_class
    from rclpy.serialization import deserialize_message
    return [(topic, schema, t, pt, deserialize_message(data, message_class(schema)))
            for topic, schema, t, pt, data in log_messages(path)]


def log_messages(path):
    """Return [(topic, schema, log time, publish time, data)] of a log, file order."""
    files = sorted(Path(path).glob('*.mcap')) if Path(path).is_dir() else [Path(path)]
    out = []
    for file in files:
        with open(file, 'rb') as f:
            reader = make_reader(f)
            for schema, channel, m in reader.iter_messages(log_time_order=False):
                out.append((channel.topic, schema.name, m.log_time, m.publish_time,
                            bytes(m.data)))
    return out
