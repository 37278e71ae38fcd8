"""The DDS domains of the test graphs: each ``pytest -n`` worker has a share of its own."""

import os

from fc_monitor.ros import harness


def test_the_graphs_of_a_worker_stay_in_its_share_of_the_domains(monkeypatch):
    monkeypatch.setenv('ROS_DOMAIN_ID', '51')
    monkeypatch.setenv(harness.DOMAIN_SPAN_ENV, '50')
    domains = {harness.next_graph()[0] for _ in range(200)}
    # every domain of the share but its first (the worker's own ROS_DOMAIN_ID, which
    # commands started without a graph use), and none outside it
    assert domains == set(range(52, 101))


def test_without_a_share_the_graphs_step_through_every_domain(monkeypatch):
    monkeypatch.setenv('ROS_DOMAIN_ID', '30')
    monkeypatch.delenv(harness.DOMAIN_SPAN_ENV, raising=False)
    domains = {harness.next_graph()[0] for _ in range(300)}
    assert domains == set(range(1, harness.DOMAINS + 1))


def test_the_workers_shares_do_not_overlap():
    for workers in (1, 2, 3, 4):
        shares = []
        for k in range(workers):
            first, span = harness.worker_domains(f'gw{k}', workers)
            shares.append(set(range(first, first + span)))
        assert all(len(share) > 1 for share in shares)
        assert len(set().union(*shares)) == sum(len(share) for share in shares)
        assert min(min(share) for share in shares) >= 1
        assert max(max(share) for share in shares) <= harness.DOMAINS


def test_this_worker_has_its_share(worker_id):
    """test/conftest.py gives this process the share of its worker (``pytest -n``)."""
    if worker_id == 'master':                   # not under pytest -n: the whole range
        assert harness.DOMAIN_SPAN_ENV not in os.environ
        return
    first, span = harness.worker_domains(worker_id, int(os.environ['PYTEST_XDIST_WORKER_COUNT']))
    assert os.environ['ROS_DOMAIN_ID'] == str(first)
    assert os.environ[harness.DOMAIN_SPAN_ENV] == str(span)
