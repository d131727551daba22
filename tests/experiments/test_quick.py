"""`hsl experiment --quick` as CI's smoke test: the real command on the real robot, end to end,
run by hsl installed from its wheel in a directory that is not the checkout."""

from __future__ import annotations

import json
import subprocess

import pytest


@pytest.mark.slow
def test_quick_pyramid_writes_results_plots_and_report(installed_hsl, tmp_path):
    def hsl(*args):
        r = subprocess.run([str(installed_hsl), *args], cwd=tmp_path, capture_output=True,
                           text=True, timeout=1200)
        assert r.returncode == 0, r.stderr
        return r

    hsl("experiment", "pyramid", "--quick", "--jobs", "2", "--out", "out", "--docs", "docs")
    docs = tmp_path / "docs"
    res = json.loads((docs / "results" / "pyramid.json").read_text())
    assert res["size_name"] == "quick" and res["command"].startswith("hsl experiment pyramid")
    tasks = [r["task"] for r in res["runs"]]
    assert tasks == ["pyramid2", "pyramid3", "pyramid4", "pyramid4"]
    for run in res["runs"]:
        for st in run["studies"]:
            assert len(st["counts"]) == 2  # QUICK.orders
            # every learned policy is run on held-out episodes, not only validated
            assert st["success"]["episodes"] == 4
    labels = [st["label"] for st in res["runs"][1]["studies"]]
    assert labels == ["hsl", "HIL-MT learner"] and "flat" in res["runs"][1]
    assert res["zero_shot"]["task"] == "pyramid5" and res["zero_shot"]["success"]["episodes"] == 4
    text = (docs / "results.md").read_text()
    assert "## 3. Pyramids" in text and "Zero-shot pyramid5" in text
    assert "Command: `hsl experiment pyramid --quick --jobs 2`" in text
    for png in ("pyramid2", "pyramid3", "pyramid4", "pyramid4_after_pyramid3"):
        assert (docs / "img" / f"{png}.png").stat().st_size > 1000
    # --report-only rebuilds the same report from the JSON, running nothing
    (docs / "results.md").unlink()
    hsl("experiment", "pyramid", "--quick", "--report-only", "--docs", "docs")
    assert (docs / "results.md").read_text() == text
    # on a Dask cluster (2 workers on loopback, reusing the recorded demonstrations) the
    # fits and the held-out episodes run on the workers and give the same results
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as lc:
        address = "dask://" + lc.scheduler_address.removeprefix("tcp://")
        hsl("experiment", "pyramid", "--quick", "--jobs", "2", "--out", "out", "--docs",
            "docs-dask", "--cluster", address)
        ran = set(lc.scheduler.task_prefixes)
    assert any("_fold" in p for p in ran) and any("_eval_chunk" in p for p in ran), ran
    there = json.loads((tmp_path / "docs-dask" / "results" / "pyramid.json").read_text())
    assert _untimed(there) == _untimed(res)


def _untimed(x):
    """Results without their timings, which differ run to run (a cluster's command has no
    CPU time of its own: its workers' is not counted)."""
    if isinstance(x, dict):
        return {k: _untimed(v) for k, v in x.items() if k not in ("seconds", "cpu_seconds")}
    if isinstance(x, list):
        return [_untimed(v) for v in x]
    return x
