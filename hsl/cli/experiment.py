"""`hsl experiment NAME|all`: the papers' experiments in simulation, as JSON, plots and a report.

The only place that parses an experiment's arguments, prints, and opens a cluster: the
experiments themselves (hsl.experiments) take a context and a size and return results.
"""

from __future__ import annotations

import dataclasses
import sys
import time
import typing
from pathlib import Path

from ..errors import UsageError, did_you_mean


def add_parser(sub) -> None:
    from ..experiments.registry import EXPERIMENTS
    from .cluster import add_option as add_cluster_option
    p = sub.add_parser("experiment",
                       description="Run experiments (" + ", ".join(EXPERIMENTS) + "; all: "
                       "every one that does not run alone), write raw results as JSON, plots "
                       "as PNG and the report docs/results.md.")
    p.add_argument("names", nargs="*", default=["all"], metavar="NAME")
    p.add_argument("--size", metavar="NAME", help="how much each experiment does (default: "
                   "the size docs/results.md was made with, scaled where the papers' "
                   "protocol did not fit two cores' time; full or paper: the papers' "
                   "protocol; quick)")
    p.add_argument("--quick", action="store_true", help="--size quick: a smoke test of minutes")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                   help="change one field of the size (a stated smaller study), e.g. "
                   "--set orders=5; named in the results")
    p.add_argument("--orders", type=int, metavar="N", help="--set orders=N")
    p.add_argument("--seeds", type=int, metavar="N", help="--set seeds=N")
    p.add_argument("--jobs", type=int, default=1,
                   help="parallel tasks (default 1: in this process; on a cluster, every "
                   "worker); -1: every core")
    p.add_argument("--runs", metavar="NAME[,NAME]",
                   help="rerun only these of the experiment's named runs (fetch: its tasks), "
                   "taking the others from its stored results of the same size; named in the "
                   "results. Without it every run runs; either way a run whose record "
                   "(results/NAME/SIZE/RUN.json) has the same settings and code is reused, "
                   "so a stopped study resumes")
    p.add_argument("--out", default="out/experiments", metavar="DIR",
                   help="working folder: recorded demonstrations, trained policies (default "
                   "out/experiments)")
    p.add_argument("--docs", default="docs", metavar="DIR",
                   help="where results/*.json, img/*.png and results.md go (default docs)")
    p.add_argument("--data", metavar="DIR", help="the input an experiment needs (hilmt_real: "
                   "the data/ folder of the authors' traces)")
    p.add_argument("--robot", metavar="DIR", help="hrl: the environment (a robot folder with "
                   "the fetch actions and tasks; default: the bundled fetch)")
    add_cluster_option(p)
    p.add_argument("--report-only", action="store_true",
                   help="regenerate the report from the stored JSON results, running nothing")
    p.add_argument("--progress", action="store_true",
                   help="hrl: list what the study of this size has recorded so far (per run: "
                   "recorded, training (being trained or stopped part-way: how far its checkpoint "
                   "is), to run, or a record of other settings or code and why), what "
                   "that cost and an estimate of what remains; runs nothing")
    p.add_argument("--json", action="store_true", help="--progress as JSON")
    p.add_argument("--partial-report", action="store_true",
                   help="hrl: --progress, and store the result made of the recorded runs "
                   "(replacing results/NAME.json) and rewrite the report from it: what is "
                   "complete is shown, the rest marked not recorded yet")
    p.set_defaults(func=run)


def _names(args, experiments) -> list[str]:
    if args.names in ([], ["all"]):
        return [n for n, e in experiments.items() if not e.alone]
    for n in args.names:
        if n not in experiments:
            hint = did_you_mean(n, experiments)
            raise UsageError(f"unknown experiment '{n}'" + (f"; {hint}" if hint else
                             f" (experiments: {', '.join(experiments)}, all)"))
    return list(args.names)


def _runs(args, names: list[str], experiments) -> frozenset[str] | None:
    """The runs ``--runs`` names (None: every run), for one experiment with named runs."""
    if args.runs is None:
        return None
    if args.report_only:
        raise UsageError("--runs chooses runs to rerun; --report-only runs nothing")
    only = frozenset(r for r in args.runs.split(",") if r)
    if not only:
        raise UsageError("--runs: expected the names of runs, e.g. --runs push,push_gap")
    if len(names) != 1 or not getattr(experiments[names[0]], "runs", ()):
        named = [n for n, e in experiments.items() if getattr(e, "runs", ())]
        raise UsageError(f"--runs: name one experiment whose runs are named "
                         f"({', '.join(named)})")
    return only


def _changes(args) -> list[tuple[str, str]]:
    out = [tuple(s.split("=", 1)) for s in args.set]
    bad = [s for s, kv in zip(args.set, out) if len(kv) != 2 or not kv[0]]
    if bad:
        raise UsageError(f"--set {bad[0]}: expected FIELD=VALUE, e.g. --set orders=5")
    for flag in ("orders", "seeds"):
        if getattr(args, flag) is not None:
            out.append((flag, str(getattr(args, flag))))
    return out


def _value(name: str, tp, text: str):
    """``text`` as a value of a size field of type ``tp``."""
    try:
        if tp is bool:
            if text.lower() not in ("true", "false"):
                raise ValueError
            return text.lower() == "true"
        if typing.get_origin(tp) is tuple:
            item = typing.get_args(tp)[0] if typing.get_args(tp) else str
            return tuple(_value(name, item, v) for v in text.split(",") if v)
        return tp(text)
    except ValueError:
        kind = {bool: "true or false", int: "an integer", float: "a number"}.get(tp, str(tp))
        raise UsageError(f"--set {name}={text}: expected {kind}") from None


def sized(e, args) -> tuple[str, object, str, str]:
    """The experiment's size for this command line: (its name, the size, how the command
    line says it, how the results name it)."""
    name = "quick" if args.quick else args.size or next(iter(e.sizes))
    if name not in e.sizes:
        raise UsageError(f"--size {name}: experiment {e.name} has sizes "
                         f"{', '.join(e.sizes)}")
    size, said = e.sizes[name], (" --quick" if args.quick else
                                 f" --size {name}" if args.size else "")
    label = name
    hints = typing.get_type_hints(type(size))
    for field, text in _changes(args):
        if field not in hints:
            raise UsageError(f"--set {field}: experiment {e.name}'s size has no {field} "
                             f"(fields: {', '.join(hints)})")
        value = _value(field, hints[field], text)
        if isinstance(value, int) and not isinstance(value, bool) and value < 1 \
                and field in ("orders", "seeds"):
            raise UsageError(f"--{field} must be at least 1")
        if value == getattr(size, field):  # the size already has it: no change to name
            continue
        size = dataclasses.replace(size, **{field: value})
        short = field in ("orders", "seeds")
        said += f" --{field} {text}" if short else f" --set {field}={text}"
        label += f", {text} {field}" if short else f", {field}={text}"
    return name, size, said, label


def _cpu(local: bool) -> float | None:
    """User + system CPU seconds of this process and its finished children so far (None:
    the work runs on a cluster).  Joblib's worker processes are stopped first, so that their
    time is counted: the next parallel task starts new ones."""
    if not local:
        return None
    import resource

    from joblib.externals.loky import get_reusable_executor
    get_reusable_executor().shutdown(wait=True)
    me, children = (resource.getrusage(who) for who in (resource.RUSAGE_SELF,
                                                         resource.RUSAGE_CHILDREN))
    return me.ru_utime + me.ru_stime + children.ru_utime + children.ru_stime


def run(args) -> int:
    from ..experiments import report
    from ..experiments.base import Context
    from ..experiments.registry import EXPERIMENTS
    from ..experiments.store import Store
    from ..learn.parallel import cluster_jobs
    from .cluster import session as cluster_session
    names = _names(args, EXPERIMENTS)
    only = _runs(args, names, EXPERIMENTS)
    docs = Path(args.docs)
    store = Store(docs / "results")
    plans = {n: sized(EXPERIMENTS[n], args) for n in names}
    if args.progress or args.partial_report or args.json:
        return _progress(args, names, plans, store)
    if args.report_only:
        for n in names:  # a named experiment's result must be there (and readable)
            if args.names != ["all"]:
                store.load(n, EXPERIMENTS[n].result)
    else:
        with cluster_session(args) as c:  # the experiments' parallel tasks run there
            jobs = cluster_jobs(args.jobs, c) if c is not None else args.jobs
            for n in names:
                e = EXPERIMENTS[n]
                size_name, size, said, label = plans[n]
                # absolute: on a cluster, workers write into it from their own folder
                ctx = Context(Path(args.out).resolve() / size_name, jobs,
                              lambda s: print(f"  {s}", file=sys.stderr, flush=True),
                              data=Path(args.data) if args.data else None,
                              robot_dir=args.robot, results=store.folder, size_name=size_name,
                              runs=only)
                print(f"experiment {n}{said} ...", file=sys.stderr, flush=True)
                t0, cpu0 = time.perf_counter(), _cpu(c is None)
                res = e.run(ctx, size)
                cpu = _cpu(c is None)
                data = " --data DATA_DIR" if args.data else ""
                data += f" --runs {','.join(sorted(only))}" if only else ""
                res = dataclasses.replace(
                    res, command=f"hsl experiment {n}{said}{data} --jobs {args.jobs}",
                    size_name=label,
                    seconds=round(time.perf_counter() - t0, 1),
                    cpu_seconds=None if cpu is None or cpu0 is None else round(cpu - cpu0, 1))
                store.save(n, res)
                print(f"experiment {n}: {res.seconds} s" + (
                    f", {res.cpu_seconds} s of CPU" if res.cpu_seconds is not None else ""),
                    file=sys.stderr)
    path = report.write(store, EXPERIMENTS.values(), docs)
    print(f"wrote {path}")
    return 0


def _progress(args, names: list[str], plans: dict, store) -> int:
    """--progress / --partial-report: an experiment's recorded runs, read and reported."""
    import json

    from ..experiments import report
    from ..experiments.base import Context, Recorded, encode
    from ..experiments.registry import EXPERIMENTS
    if not (args.progress or args.partial_report):
        raise UsageError("--json prints --progress as JSON: add --progress")
    if args.report_only:
        raise UsageError("--progress reads the run records; --report-only the stored "
                         "results: use one")
    e = EXPERIMENTS[names[0]] if len(names) == 1 else None
    if not isinstance(e, Recorded):  # the others are made only to say which ones are
        recorded = [n for n, x in EXPERIMENTS.items() if isinstance(x, Recorded)]
        raise UsageError(f"--progress: name one experiment whose runs are recorded one by "
                         f"one ({', '.join(recorded)})")
    n = names[0]
    size_name, size, said, label = plans[n]
    ctx = Context(Path(args.out).resolve() / size_name, args.jobs, robot_dir=args.robot,
                  results=store.folder, size_name=size_name)
    prog, res = e.progress(ctx, size)
    print(json.dumps(encode(prog), indent=1) if args.json else prog.text())
    if args.partial_report:
        cmd = f"hsl experiment {n}{said}"
        cpu = [e.cpu_seconds for e in prog.runs if e.state == "recorded"]
        res = dataclasses.replace(  # its time: what the recorded runs took, one core each
            res, command=cmd, size_name=label, seconds=prog.recorded_seconds,
            cpu_seconds=round(sum(cpu), 1) if cpu and None not in cpu else None,
            ran_as=f"a study under way, {prog.recorded} of its {len(prog.runs)} runs "
            f"recorded so far (the time above is theirs), read from their records by "
            f"`{cmd} --partial-report`")
        store.save(n, res)
        path = report.write(store, EXPERIMENTS.values(), Path(args.docs))
        print(f"wrote {path}", file=sys.stderr)
    return 0
