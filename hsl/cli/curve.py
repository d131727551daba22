"""`hsl curve PROGRAM --demos DIR`: demonstrations needed until every skill validates."""

from __future__ import annotations

import json
import math
import sys

from ..errors import UsageError


def add_parser(sub) -> None:
    from .learn import add_common
    p = sub.add_parser(
        "curve",
        description="HIL-MT's protocol: add the demonstrations in --demos one at a time, in "
        "--orders seeded random orders, until every skill validates; print the count per "
        "order, its mean, and when each skill first validated and in which data mode. Exit 0 "
        "when every order finished, 1 when some did not within the demonstrations given.")
    add_common(p)
    p.add_argument("--orders", type=int, default=10, metavar="N",
                   help="random orders to average over (default 10)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..learn import curve
    from .cluster import session as cluster_session
    from .learn import load_inputs, progress_printer
    if args.orders < 1:
        raise UsageError("--orders must be at least 1")
    program, new, past, skills = load_inputs(args)
    say = progress_printer(args, "curve")
    with cluster_session(args, args.quiet):
        res = curve(program, new, past, mode=args.mode, orders=args.orders, seed=args.seed,
                    learner=args.learner, jobs=args.jobs, folds=args.folds, skills=skills,
                    progress=say, rules=[args.rule] if args.rule else None)
    if args.json:
        print(json.dumps(to_json(res), indent=1))
    else:
        print_curve(res)
    return 1 if res.failed else 0


def _num(x: float):
    return None if isinstance(x, float) and not math.isfinite(x) else x


def to_json(res) -> dict:
    return {"mode": res.mode, "learner": res.learner, "demos": res.n_demos,
            "mean": _num(res.mean), "std": _num(res.std), "failed": res.failed,
            "skills": list(res.skills), "skipped": list(res.skipped),
            "orders": [{"count": o.count, "blockers": list(o.blockers), "order": list(o.order),
                        "first": {s: {"count": c, "mode": m} for s, (c, m) in o.first.items()}}
                       for o in res.orders],
            "per_skill": {s: {"mean_first": _num(res.skill_mean(s)),
                              "modes": res.skill_modes(s)} for s in res.skills}}


def print_curve(res) -> None:
    for i, o in enumerate(res.orders, 1):
        what = str(o.count) if o.count is not None else \
            f"not learned with all {res.n_demos} (still failing: {', '.join(o.blockers)})"
        print(f"order {i:2d}: {what}")
    done = len(res.counts)
    if done:
        print(f"demonstrations needed: {res.mean:.1f} ± {res.std:.1f} "
              f"({done} of {len(res.orders)} orders finished; {res.learner} learner, "
              f"mode {res.mode})")
    else:
        print(f"no order finished within {res.n_demos} demonstrations")
    width = max((len(s) for s in res.skills), default=5)
    print(f"\n{'SKILL'.ljust(width)}  FIRST VALIDATED (mean)  MODES")
    for s in res.skills:
        m = res.skill_mean(s)
        modes = ", ".join(f"{k} x{v}" for k, v in sorted(res.skill_modes(s).items()))
        print(f"{s.ljust(width)}  {('-' if m != m else f'{m:.1f}').ljust(22)}  {modes or '-'}")
    if res.skipped:
        print(f"(no new demonstration calls {', '.join(res.skipped)})", file=sys.stderr)
