"""Benchmarks run by ``fc-monitor bench``: figures for BENCHMARKS.md, never timed tests."""

import os


def loopback_only() -> None:
    """Keep DDS discovery of this process (and the ones it starts) on this machine."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_STATIC_PEERS', None)
