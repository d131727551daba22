"""The `--cluster ADDRESS` option of the commands whose fits can run on a Dask or Ray cluster."""

from __future__ import annotations

import contextlib
import sys

from ..learn.parallel import ENV, SCHEMES


def add_option(p) -> None:
    kinds = " or ".join(f"{s}://HOST:PORT" for s in SCHEMES)
    p.add_argument("--cluster", metavar="ADDRESS", default=None,
                   help=f"run the parallel fits on a cluster: {kinds} (default: ${ENV}, "
                   "else this machine); --jobs then defaults to every worker of the cluster")


@contextlib.contextmanager
def session(args, quiet: bool = False):
    """Connect to ``args.cluster`` (or $HSL_CLUSTER) for the block; adjusts ``args.jobs``."""
    from ..learn.parallel import cluster, cluster_jobs
    with cluster(getattr(args, "cluster", None)) as c:
        if c is not None:
            args.jobs = cluster_jobs(args.jobs, c)
            if not quiet:
                print(f"hsl: fits run on the {c.backend} cluster at {c.address}",
                      file=sys.stderr, flush=True)
        yield c
