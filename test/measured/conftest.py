"""
Fixtures of the measured-motion tests: the consistent model and its synthetic truth.

:func:`record` makes the IMU windows of a "true" crane (:mod:`fc_monitor.measured.truth`)
as the node would keep them: every sample read by ``read_imu`` into a ``MotionWindow``.
The IMU is sampled at 4 Hz (the window bins at 2 Hz whatever the rate).
"""

from pathlib import Path

from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.measured import truth as T
from fc_monitor.model import load_model
from fc_monitor.model.configuration import Configuration
import pytest

REPO = Path(__file__).resolve().parent.parent.parent
CONSISTENT_FILE = REPO / 'config' / 'omae2011_consistent.yaml'
IMU_RATE_HZ = 4.0
WINDOW_S = 1200.0
BARGE_MOUNT = T.ImuMount((10.0, -5.0, 4.0), 30.0)
LOAD_MOUNT = T.ImuMount((0.0, 0.0, 5.0), 0.0)


@pytest.fixture(scope='session')
def model():
    """Return the consistent model of config/ (Capytaine data, the default model)."""
    assert CONSISTENT_FILE.is_file(), f'{CONSISTENT_FILE} is missing: `make model` writes it'
    return load_model(CONSISTENT_FILE)


def record(model, truth, slew_deg, heading_deg, hs_m, tp_s, seed, load=False,
           duration_s=WINDOW_S, start_s=0.0):
    """Return (barge bins (n, 3), load bins (n, 2) or None) of one record of the truth."""
    cfg = Configuration(slew_deg=slew_deg)
    x, a = T.simulate_coordinates(model, truth, cfg, jonswap(hs_m, tp_s), heading_deg,
                                  duration_s, IMU_RATE_HZ, seed)
    g = model.gravity_m_s2
    barge = T.imu_record(x, a, IMU_RATE_HZ, BARGE_MOUNT, g, seed + 1000, start_s=start_s)
    bins = T.window_bins(barge, BARGE_MOUNT, g, duration_s)
    if not load:
        return bins, None
    tl = T.load_imu_transform(model, truth, cfg)
    rec = T.imu_record(x, a, IMU_RATE_HZ, LOAD_MOUNT, g, seed + 2000, body='load',
                       transform=tl, start_s=start_s)
    return bins, T.window_bins(rec, LOAD_MOUNT, g, duration_s, 'load/imu')[:, :2]


def imu_messages(rec):
    """Return the sensor_msgs/Imu messages of an IMU record (no stamp: the node's clock)."""
    from fc_monitor.replay.simulate import imu_message
    return [imu_message(q, (0.0, 0.0, 0.0), f)
            for q, f in zip(rec.orientation_xyzw, rec.acceleration_m_s2)]


#: the node's /clock remapped into its graph's namespace (the peer publishes ``clock``,
#: relative): /clock is absolute, so two tests on simulated time on one DDS domain (two
#: runs of one ROS_DOMAIN_ID, or another run's graph on the same domain) read each
#: other's clocks, which step back and forth and restart the IMU windows (581 restarts
#: in one such run)
CLOCK_REMAP = ('-r', '/clock:=clock')


def clock_message(time_s):
    """Return the rosgraph_msgs/Clock of ``time_s``."""
    from rosgraph_msgs.msg import Clock
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = int(time_s), int(round((time_s % 1.0) * 1e9))
    return msg


def alert_rows(path):
    """Return the (log time ns, message) of every alert of an MCAP log (file or folder)."""
    from fc_monitor.replay.player import message_class
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message
    cls = message_class('diagnostic_msgs/msg/DiagnosticStatus')
    files = sorted(path.glob('*.mcap')) if path.is_dir() else [path]
    rows = []
    for file in files:
        with open(file, 'rb') as f:
            rows += [(m.log_time, deserialize_message(bytes(m.data), cls).message)
                     for _, channel, m in make_reader(f).iter_messages()
                     if channel.topic.endswith('fc_monitor/resonance_alert')]
    return sorted(rows)
