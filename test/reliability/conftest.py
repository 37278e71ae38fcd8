"""
Shared by the reliability tests: hypothesis's cache out of the tree, the ROS graph.

The node process and its peer are those of ``test/ros/conftest.py`` (loaded from its
file: the tests are imported with ``--import-mode=importlib``, so conftest modules
are not importable by name).
"""

import importlib.util
import os
from pathlib import Path
import resource
import signal
import subprocess
import sys
import tempfile

from hypothesis.configuration import set_hypothesis_home_dir
import pytest

# hypothesis writes a cache (``.hypothesis``, in the working directory by default) as
# soon as it collects a test: keep it in the system's temporary folder instead; the
# tests use no example database (``database=None``)
set_hypothesis_home_dir(Path(tempfile.gettempdir()) / f'fc_monitor_hypothesis_{os.getuid()}')


def _load_ros_conftest():
    path = Path(__file__).resolve().parents[1] / 'ros' / 'conftest.py'
    spec = importlib.util.spec_from_file_location('fc_monitor_test_ros_graph', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


ros_graph = _load_ros_conftest()


class _Node(ros_graph.NodeProcess):
    """The node process of ``test/ros/conftest.py``, optionally with a file-size limit."""

    def __init__(self, domain_id, namespace, parameters, folder, file_size_limit=None):
        folder.mkdir(parents=True, exist_ok=True)
        if file_size_limit is None:
            super().__init__(domain_id, namespace, parameters, folder)
            return
        args = [sys.executable, '-m', 'fc_monitor.ros.node', '--ros-args',
                '-r', f'__ns:={namespace}']
        for key, value in {'model_file': str(ros_graph.PAPER_MODEL_FILE),
                           **parameters}.items():
            args += ['-p', f'{key}:={value}']
        self.log = open(folder / 'node.log', 'w+', encoding='utf-8')
        env = {**os.environ, 'ROS_DOMAIN_ID': str(domain_id), 'PYTHONUNBUFFERED': '1',
               'ROS_HOME': str(folder / 'ros_home')}

        def limit_file_size():
            # a write past the limit fails with EFBIG instead of killing with SIGXFSZ
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (file_size_limit, file_size_limit))

        self.process = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT,
                                        env=env, preexec_fn=limit_file_size)


@pytest.fixture()
def node_graph(tmp_path):
    """Return a function that starts a node and its peer; both are stopped afterwards."""
    started = []

    def run(folder=None, file_size_limit=None, **parameters):
        domain, namespace = ros_graph.next_graph()
        node = _Node(domain, namespace, parameters, folder or tmp_path, file_size_limit)
        peer = ros_graph.Peer(domain, namespace)
        started.append((node, peer))
        assert peer.spin_until(lambda: peer.alerts, 30.0), (
            'the node did not come up:\n' + node.output())
        return node, peer

    yield run
    for node, peer in started:
        peer.close()
        node.stop()
