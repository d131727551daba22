"""Where independent fits run: in this process, on local cores, or on a Dask or Ray cluster.

Every parallel part of learning (cross-validation folds, final fits, the orders of a curve)
goes through :func:`run_jobs`, which hands its jobs to joblib; :func:`cluster` selects the
joblib backend those jobs use.  A cluster is named by an address, ``dask://HOST:PORT`` (a
Dask scheduler) or ``ray://HOST:PORT`` (a Ray cluster's client server), given on the command
line (``--cluster``) or in the ``HSL_CLUSTER`` environment variable.  Results do not depend on
where the jobs ran: they are collected in submission order and every job is deterministic.
"""

from __future__ import annotations

import contextlib
import contextvars
import logging
import os
import sys
from dataclasses import dataclass
from typing import Callable, Iterator, Sequence

from joblib import Parallel, delayed, effective_n_jobs, parallel_config
from joblib.parallel import get_active_backend
from threadpoolctl import threadpool_limits

from ..errors import UsageError

ENV = "HSL_CLUSTER"


@dataclass(frozen=True)
class Cluster:
    """A connected cluster: its address, the joblib backend name, and how to close it."""

    address: str
    backend: str
    close: Callable[[], None]


def _dask(address: str) -> Cluster:
    try:
        from dask.distributed import Client
    except ImportError:
        raise UsageError(f"cluster {address}: Dask is not installed "
                         "(pip install 'hsl[cluster]')") from None
    try:
        client = Client("tcp://" + address.removeprefix("dask://"), timeout="10s")
    except (OSError, TimeoutError) as e:
        raise UsageError(f"cluster {address}: cannot reach the Dask scheduler ({e})") from None
    return Cluster(address, "dask", client.close)


def _ray(address: str) -> Cluster:
    try:
        import ray
        from ray.util.joblib import register_ray
    except ImportError:
        raise UsageError(f"cluster {address}: Ray is not installed "
                         "(pip install 'hsl[cluster]')") from None
    for attempt in range(3):
        # Ray Client starts a server process per connection; on a loaded head that start
        # can time out, and the next connection gets a new one.
        try:
            ray.init(address=address, logging_level=logging.ERROR, log_to_driver=False)
            break
        except (ConnectionError, OSError, TimeoutError, RuntimeError) as e:
            ray.shutdown()
            if attempt == 2:
                raise UsageError(f"cluster {address}: cannot reach the Ray cluster ({e})") \
                    from None
    register_ray()
    return Cluster(address, "ray", ray.shutdown)


# scheme -> connector; the one place that knows which cluster kinds exist
SCHEMES: dict[str, Callable[[str], Cluster]] = {"dask": _dask, "ray": _ray}


def resolve(address: str | None) -> str | None:
    """The cluster address to use: the one given, else ``$HSL_CLUSTER``, else none."""
    address = address if address is not None else os.environ.get(ENV, "")
    return address.strip() or None


@contextlib.contextmanager
def cluster(address: str | None) -> Iterator[Cluster | None]:
    """Run every :func:`run_jobs` inside the block on the cluster at ``address`` (none: local).

    A remote worker needs the same hsl importable: the jobs call into ``hsl.learn``.
    """
    address = resolve(address)
    if address is None:
        yield None
        return
    scheme, sep, rest = address.partition("://")
    if not sep or scheme not in SCHEMES or not rest:
        raise UsageError(f"cluster {address}: expected "
                         + " or ".join(f"{s}://HOST:PORT" for s in SCHEMES))
    c = SCHEMES[scheme](address)
    try:
        with parallel_config(backend=c.backend):
            yield c
    finally:
        c.close()


def cluster_jobs(jobs: int, connected: Cluster | None) -> int:
    """On a cluster, the default of one job means every worker the cluster has."""
    return -1 if connected is not None and jobs == 1 else jobs


def workers(jobs: int) -> int:
    """How many jobs run at once with ``jobs`` under the active backend."""
    return effective_n_jobs(jobs)


def iter_jobs(jobs: Sequence[tuple[Callable, tuple]], n_jobs: int) -> Iterator:
    """Results of ``(function, args)`` jobs, in submission order, whatever ran them.

    With one worker or one job nothing goes through joblib.  Results stream back as they
    finish (each as soon as those submitted before it are back).
    """
    if n_jobs == 1 or len(jobs) <= 1:
        for f, a in jobs:
            yield f(*a)
        return
    backend, _ = get_active_backend()
    if _on_ray(backend):
        yield from _in_order(_ray_finished(jobs, n_jobs))
        return
    stream = getattr(backend, "supports_return_generator", False)
    yield from Parallel(n_jobs=n_jobs, return_as="generator" if stream else "list")(
        delayed(f)(*a) for f, a in jobs)


def iter_finished(jobs: Sequence[tuple[Callable, tuple]], n_jobs: int) -> Iterator[tuple]:
    """``(index, result)`` of each job as it finishes, whatever ran it: for a caller that keeps
    every result at once, so that a round stopped part-way keeps what had finished."""
    if n_jobs == 1 or len(jobs) <= 1:
        for i, (f, a) in enumerate(jobs):
            yield i, f(*a)
        return
    backend, _ = get_active_backend()
    if _on_ray(backend):
        yield from _ray_finished(jobs, n_jobs)
    elif getattr(backend, "supports_return_generator", False):
        yield from Parallel(n_jobs=n_jobs, return_as="generator_unordered")(
            delayed(_indexed)(i, f, a) for i, (f, a) in enumerate(jobs))
    else:
        yield from enumerate(Parallel(n_jobs=n_jobs)(delayed(f)(*a) for f, a in jobs))


def _indexed(i: int, f: Callable, a: tuple) -> tuple:
    return i, f(*a)


def _in_order(finished: Iterator[tuple]) -> Iterator:
    """The results of ``(index, result)`` pairs in index order, each as soon as it can be."""
    held: dict[int, object] = {}
    nxt = 0
    for i, r in finished:
        held[i] = r
        while nxt in held:
            yield held.pop(nxt)
            nxt += 1


def _on_ray(backend) -> bool:
    ray_backend = sys.modules.get("ray.util.joblib.ray_backend")  # loaded by cluster("ray://")
    return ray_backend is not None and isinstance(backend, ray_backend.RayBackend)


def _ray_finished(jobs: Sequence[tuple[Callable, tuple]], n_jobs: int) -> Iterator[tuple]:
    """Ray's own tasks, at most as many running as joblib would run: joblib's Ray backend
    returns no generator (it refuses ``return_as="generator"``), so its results would all
    arrive once the last is done, and a stopped round would keep none."""
    import ray
    limit = max(1, effective_n_jobs(n_jobs))
    remote = {f: ray.remote(f) for f, _ in jobs}
    pending: dict = {}  # object ref -> job index
    nxt = 0
    try:
        while nxt < len(jobs) or pending:
            while nxt < len(jobs) and len(pending) < limit:
                f, a = jobs[nxt]
                pending[remote[f].remote(*a)] = nxt
                nxt += 1
            (ref,), _ = ray.wait(list(pending), num_returns=1)
            i = pending.pop(ref)
            try:
                value = ray.get(ref)
            except ray.exceptions.RayTaskError as e:  # the job's own error, as joblib raises it
                raise (e.cause if isinstance(e.cause, BaseException) else e) from None
            yield i, value
    finally:
        for ref in pending:  # stopped (an error, an interrupt): the rest need not run on
            ray.cancel(ref)


def run_jobs(jobs: Sequence[tuple[Callable, tuple]], n_jobs: int,
             tick: Callable[[int, int], None] | None = None) -> list:
    """All results of :func:`iter_jobs`, calling ``tick(done, total)`` as each arrives."""
    out: list = []
    for r in iter_jobs(jobs, n_jobs):
        out.append(r)
        if tick:
            tick(len(out), len(jobs))
    return out


# Set while a single_threaded() context holds BLAS at one thread in this thread (or task):
# nested contexts then skip setting the limit again, which cost 3 ms each (threadpoolctl
# scans the loaded libraries), more than many fits.
_LIMITED: contextvars.ContextVar[bool] = contextvars.ContextVar("hsl_blas_limited",
                                                                default=False)


@contextlib.contextmanager
def single_threaded():
    """Threaded BLAS on these small problems costs far more than it saves (50x measured on
    a busy 2-core machine); parallelism comes from running fits side by side instead.

    scikit-learn's per-call checks of arrays we built ourselves (finite, well-formed) cost
    more than the fits of small skills, so they are skipped here (its own config switches).
    """
    import sklearn  # here: the command line's other uses of this module need no scikit-learn
    with sklearn.config_context(assume_finite=True, skip_parameter_validation=True):
        if _LIMITED.get():
            yield
            return
        with threadpool_limits(1, user_api="blas"):
            token = _LIMITED.set(True)
            try:
                yield
            finally:
                _LIMITED.reset(token)
