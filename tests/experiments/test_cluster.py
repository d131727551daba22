"""A study's training runs go one task each to the cluster the command opened: two tiny runs
(the toy cart's Reach, a few episodes) on a local Dask cluster and a local Ray head (loopback),
with every worker (--jobs 1 on a cluster), give the results a run in this process gives."""

from __future__ import annotations

from dataclasses import replace

import pytest

from hsl.experiments import hrl
from hsl.experiments.base import Context
from hsl.learn.parallel import cluster, cluster_jobs

TINY = dict(episodes=4, batch=16, updates=2, warmup=8, test_every=2, test_episodes=2)
JOBS = [hrl.Job("scratch", "toy_reach.hsl", "reach", seed, **TINY) for seed in (0, 1)]


def _untimed(runs):
    return [(r.kind, r.task, r.seed, r.episodes, [replace(h, wall=0.0) for h in r.history])
            for r in runs]


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    pytest.importorskip("jax")
    ctx = Context(tmp_path_factory.mktemp("local"), 1)
    return _untimed(hrl.Runs(ctx).all(JOBS))


def _on(address, tmp_path) -> list:
    with cluster(address) as c:
        ctx = Context(tmp_path.resolve(), cluster_jobs(1, c))
        assert ctx.jobs == -1  # --jobs 1 on a cluster: every worker, not this process
        return hrl.Runs(ctx).all(JOBS)


@pytest.mark.slow
def test_runs_go_to_a_dask_cluster_one_task_each(local, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as lc:
        runs = _on("dask://" + lc.scheduler_address.removeprefix("tcp://"), tmp_path)
        ran = set(lc.scheduler.task_prefixes)
    # joblib's Dask backend names a task by the calls it batches: one run each
    assert "batch_of_train_1_calls" in ran, ran
    assert _untimed(runs) == local
    assert all((tmp_path / "hrl" / f"{j.key}.policy.json").exists() for j in JOBS)


@pytest.mark.slow
def test_runs_go_to_a_ray_cluster(local, ray_head, tmp_path):
    assert _untimed(_on(ray_head, tmp_path)) == local
    assert all((tmp_path / "hrl" / f"{j.key}.policy.json").exists() for j in JOBS)
