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
    # joblib's Dask backend names a task by the calls it batches: one run each (a run is
    # called with its index, so that it is recorded as it ends)
    assert ran == {"batch_of__indexed_1_calls"}, ran
    assert _untimed(runs) == local
    assert all((tmp_path / "hrl" / f"{j.key}.policy.json").exists() for j in JOBS)


@pytest.mark.slow
def test_runs_go_to_a_ray_cluster(local, ray_head, tmp_path):
    # one Ray head per test process: a second one's token is not the driver's
    assert _untimed(_on(ray_head, tmp_path)) == local
    assert all((tmp_path / "hrl" / f"{j.key}.policy.json").exists() for j in JOBS)
    _results_come_back_as_their_jobs_end(ray_head, tmp_path)


def _results_come_back_as_their_jobs_end(ray_head, tmp_path):
    """On Ray, the first job waits for a file that the test writes only once the second job's
    result is back: streamed results finish both; results held until the last job ends would
    leave the first to give up (coreutils timeout, exit 124) before either came back."""
    import subprocess

    from hsl.learn.parallel import iter_finished, iter_jobs

    def jobs(flag):
        wait = ["timeout", "120", "sh", "-c", f"until [ -e {flag} ]; do sleep 0.05; done"]
        return [(subprocess.run, (wait,)), (subprocess.run, (["true"],))]

    with cluster(ray_head):
        got = iter_finished(jobs(tmp_path / "a"), -1)
        first = next(got)
        assert first[0] == 1 and first[1].returncode == 0
        (tmp_path / "a").touch()
        assert [(i, r.returncode) for i, r in got] == [(0, 0)]
        # in submission order, each as soon as those before it are back
        ordered = iter_jobs(jobs(tmp_path / "b")[::-1], -1)
        assert next(ordered).returncode == 0
        (tmp_path / "b").touch()
        assert [r.returncode for r in ordered] == [0]
