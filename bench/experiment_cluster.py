"""Benchmark: `hsl experiment pyramid --quick` locally, on a Dask cluster and on a Ray cluster.

Each run starts from an empty folder (it records its own demonstrations, learns, evaluates)
and the results JSON of every cluster run must equal the local one, timings aside.

    python bench/experiment_cluster.py                  # local --jobs 2, dask, ray
    python bench/experiment_cluster.py --only dask      # local and dask

The clusters are started as a user would on one machine, on 127.0.0.1 only: `dask scheduler`
with `dask worker --nworkers 2 --nthreads 1`, and `ray start --head --num-cpus 2` (token
authentication, reached through Ray Client).  hsl itself connects through `--cluster`.
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

BIN = Path(sys.executable).parent
TIMINGS = {"seconds", "wall_time", "fit_seconds", "time"}


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait(port: int, procs, what: str, limit: float = 180) -> None:
    deadline = time.monotonic() + limit
    while True:
        for p in procs:
            if p.poll() is not None:
                raise SystemExit(f"{what} exited with {p.returncode}")
        try:
            socket.create_connection(("127.0.0.1", port), 1).close()
            return
        except OSError:
            if time.monotonic() > deadline:
                raise SystemExit(f"{what} did not start within {limit:.0f} s") from None
            time.sleep(0.5)


def _stop(procs) -> None:
    for p in procs:
        p.terminate()
    for p in procs:
        try:
            p.wait(60)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, 9)


@contextmanager
def dask_cluster(tmp: Path):
    port = _port()
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL,
             "start_new_session": True, "cwd": tmp}
    sched = subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1",
                              "--port", str(port), "--no-dashboard"], **quiet)
    procs = [sched]
    try:
        _wait(port, procs, "dask scheduler")
        procs.append(subprocess.Popen(
            [str(BIN / "dask"), "worker", f"tcp://127.0.0.1:{port}", "--nworkers", "2",
             "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard"], **quiet))
        from dask.distributed import Client
        with Client(f"tcp://127.0.0.1:{port}", timeout="60s") as c:
            c.wait_for_workers(2, timeout=120)
        yield f"dask://127.0.0.1:{port}", {}
    finally:
        _stop(procs)


@contextmanager
def ray_cluster(tmp: Path):
    token = tmp / "ray-token"
    token.write_text(secrets.token_hex(32))
    env = {**os.environ, "RAY_AUTH_TOKEN_PATH": str(token), "RAY_USAGE_STATS_ENABLED": "0",
           "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0"}
    client = _port()
    temp = Path("/tmp") / f"hsl-ray-{secrets.token_hex(4)}"  # short: Ray's socket paths
    head = subprocess.Popen(
        [str(BIN / "ray"), "start", "--head", "--block", "--node-ip-address=127.0.0.1",
         f"--port={_port()}", f"--ray-client-server-port={client}", "--num-cpus=2",
         "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={temp}"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True, env=env)
    try:
        _wait(client, [head], "ray start")
        yield f"ray://127.0.0.1:{client}", env
    finally:
        _stop([head])
        shutil.rmtree(temp, ignore_errors=True)


def experiment(tmp: Path, name: str, cluster: str | None = None, env=None) -> tuple[float, dict]:
    run = tmp / name
    cmd = [str(BIN / "hsl"), "experiment", "pyramid", "--quick", "--jobs", "2",
           "--out", str(run / "out"), "--docs", str(run / "docs")]
    cmd += ["--cluster", cluster] if cluster else []
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, env=env or None)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"{name}: hsl experiment failed:\n{r.stderr[-2000:]}")
    return wall, json.loads((run / "docs" / "results" / "pyramid.json").read_text())


def untimed(x):
    """The results without their timings (which differ run to run)."""
    if isinstance(x, dict):
        return {k: untimed(v) for k, v in x.items() if k not in TIMINGS}
    if isinstance(x, list):
        return [untimed(v) for v in x]
    return x


def summary(res: dict) -> str:
    counts = [st["counts"] for run in res["runs"] for st in run["studies"]]
    rates = [st["success"]["successes"] for run in res["runs"] for st in run["studies"]]
    return f"counts {counts} successes {rates}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=["dask", "ray"], help="one cluster kind only")
    args = ap.parse_args(argv)
    kinds = {"dask": dask_cluster, "ray": ray_cluster}
    same = True
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        wall, local = experiment(tmp, "local")
        print(f"local --jobs 2:  {wall:6.1f} s  {summary(local)}", flush=True)
        for kind, start in kinds.items():
            if args.only and kind != args.only:
                continue
            t0 = time.perf_counter()
            with start(tmp) as (address, env):
                up = time.perf_counter() - t0
                wall, res = experiment(tmp, kind, address, env)
            equal = untimed(res) == untimed(local)
            same &= equal
            print(f"{kind} 2 workers: {wall:6.1f} s  {summary(res)}  "
                  f"(cluster start {up:.1f} s, not included) "
                  + ("results equal the local run's" if equal else "RESULTS DIFFER"),
                  flush=True)
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
