"""`hsl experiment NAME|all`: the papers' experiments in simulation, as JSON, plots and a report."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace
from pathlib import Path

from ..errors import UsageError, did_you_mean


def add_parser(sub) -> None:
    from ..experiments.suite import EXPERIMENTS
    from .cluster import add_option as add_cluster_option
    p = sub.add_parser("experiment",
                       description="Run experiments (" + ", ".join(EXPERIMENTS) + ", or all; "
                       "or hrl alone: the second paper's transfer with hsl train), "
                       "write raw results as JSON, plots as PNG and the report docs/results.md.")
    p.add_argument("names", nargs="*", default=["all"], metavar="NAME")
    p.add_argument("--quick", action="store_true", help="small sizes: a smoke test of minutes")
    p.add_argument("--jobs", type=int, default=2, help="parallel workers (default 2)")
    p.add_argument("--orders", type=int, metavar="N",
                   help="random orders per curve (default: the size's, 10 full, 2 quick)")
    p.add_argument("--out", default="out/experiments", metavar="DIR",
                   help="where demonstrations are recorded and reused (default out/experiments)")
    p.add_argument("--docs", default="docs", metavar="DIR",
                   help="where results/*.json, img/*.png and results.md go (default docs)")
    add_cluster_option(p)
    p.add_argument("--report-only", action="store_true",
                   help="regenerate the report from existing JSON results")
    p.add_argument("--scale", choices=["paper", "scaled"], default="paper",
                   help="hrl: the paper's protocol (5 seeds) or a stated smaller one")
    p.add_argument("--seeds", type=int, metavar="N", help="hrl: seeds per scenario")
    p.add_argument("--robot", metavar="DIR", help="hrl: the environment (a robot folder with "
                   "the fetch actions and tasks; default: the bundled fetch)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..experiments.report import write_report
    from ..experiments.suite import EXPERIMENTS, FULL, QUICK, Context, size_json
    from .cluster import session as cluster_session
    if len(args.names) == 1 and getattr(EXPERIMENTS.get(args.names[0]), "main", None):
        return EXPERIMENTS[args.names[0]].main(args)
    names = ([n for n, e in EXPERIMENTS.items() if e.main is None]
             if args.names in ([], ["all"]) else args.names)
    for n in names:
        if n not in EXPERIMENTS:
            hint = did_you_mean(n, EXPERIMENTS)
            raise UsageError(f"unknown experiment '{n}'" + (f"; {hint}" if hint else
                             f" (experiments: {', '.join(EXPERIMENTS)}, all)"))
        if EXPERIMENTS[n].main is not None:
            raise UsageError(f"experiment '{n}' runs alone: hsl experiment {n}")
    docs = Path(args.docs)
    results = docs / "results"
    results.mkdir(parents=True, exist_ok=True)
    size = QUICK if args.quick else FULL
    suffix = " --quick" if args.quick else ""
    if args.orders is not None:  # a smaller study when the full one does not fit the time
        if args.orders < 1:
            raise UsageError("--orders must be at least 1")
        size = replace(size, orders=args.orders)
        suffix += f" --orders {args.orders}"
    if not args.report_only:
        with cluster_session(args):  # learning and episodes run there
            # absolute: on a cluster, workers record episodes there from their own folder
            out = Path(args.out).resolve() / ("quick" if args.quick else "full")
            ctx = Context(out, size, args.jobs,
                          lambda s: print(f"  {s}", file=sys.stderr, flush=True))
            for n in names:
                print(f"experiment {n}{suffix} ...", file=sys.stderr, flush=True)
                t0 = time.perf_counter()
                res = EXPERIMENTS[n].run(ctx)
                res.update({"experiment": n, "title": EXPERIMENTS[n].title,
                            "command": f"hsl experiment {n}{suffix} --jobs {args.jobs}",
                            "size": size_json(size),
                            "size_name": ("quick" if args.quick else "full")
                            + (f", {size.orders} orders" if args.orders is not None else ""),
                            "seconds": round(time.perf_counter() - t0, 1)})
                (results / f"{n}.json").write_text(json.dumps(res, indent=1, sort_keys=True))
                print(f"experiment {n}: {res['seconds']} s", file=sys.stderr)
    path = write_report(results, docs, "hsl experiment all",
                        {n: e.notes for n, e in EXPERIMENTS.items()})
    print(f"wrote {path}")
    return 0

