"""The workers beside the node (``AdviceProcess``), without ROS: when one starts."""

import os
import threading
from types import SimpleNamespace

from fc_monitor.ros.advice_process import AdviceProcess
import pytest


@pytest.mark.timeout(120)
def test_a_worker_not_started_now_starts_at_its_first_request(paper_model):
    # the measured motions' worker: no interpreter beside a node whose IMUs never spoke
    finished = threading.Event()
    workers = AdviceProcess(paper_model, notify=finished.set, task=str, start_now=False)
    try:
        assert workers.pid is None and workers._pool is None
        status = workers.status('crane')
        assert 'not started: nothing asked yet' in status.message, status.message
        workers.submit(SimpleNamespace(key=1))          # str(request) in the worker
        assert finished.wait(60.0)
        assert workers.take() == [(1, 'namespace(key=1)', '')]
        assert workers.pid not in (None, os.getpid())
        assert f'process {workers.pid}' in workers.status('crane').message
        workers.start()                                 # started: nothing more
        assert workers.restarts == 0
    finally:
        workers.close()
