"""The HIL-MT paper's protocol (Table III) on the authors' own real-robot demonstrations:
``hsl experiment hilmt_real --data DATA_DIR``.

DATA_DIR is the ``data/`` folder of the authors' repository (BerkeleyAutomation/HIL-MT):
``dishes/ClearTable``, ``dishes/SetTable`` and ``pyramid/Pyramid*``; the traces are never
committed.  They are imported with ``hsl import hilmt`` (into a temporary folder) and every row
runs ``hsl.learn.curve``: new demonstrations added one at a time in seeded random orders until
every skill validates.

Cost (2 shared cores): the rows that do not validate with every demonstration cost most, Set
Table's joint rows above all (about 20 minutes each); the whole default run took about 90
minutes of row time (the sum of the rows' ``wall_time``).  ``--set only=...`` runs some rows,
e.g. to spread them over machines (every row depends only on its own settings), and
``--set keep=true`` keeps the stored rows it does not redo.
"""

from __future__ import annotations

import hashlib
import math
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..bundled import sketch
from ..check import check_file
from ..demos.format import load_set
from ..demos.hilmt import import_traces
from ..errors import DataError, UsageError
from ..learn import curve, learn
from ..learn.rules import RULES
from ..learn.learners import LEARNERS
from . import prose
from .base import Context, Result
from .papers import HILMT_NAMED, hilmt_cell
from .store import Store

SKETCHES = {"enum": "dishes.hsl", "numeric": "dishes_numeric.hsl", "pyramid": "pyramid.hsl"}
@dataclass(frozen=True)
class Row:
    name: str
    sketch: str  # key of SKETCHES
    new: str  # task of the new demonstrations
    past: tuple[str, ...] = ()
    mode: str = "auto"
    learner: str = "hsl"

    @property
    def key(self) -> str:
        return f"{self.name} [{self.sketch}, {self.learner}]"


def experiments(learners: list[str], variants: list[str]) -> list[Row]:
    out = []
    for learner in learners:
        # The authors' learner reads categories as plain numbers whatever the sketch says.
        for v in (variants if learner == "hsl" else ["numeric"]):
            out.append(Row("clear_table", v, "clear_table", learner=learner))
            for mode in ("past", "new", "joint", "auto"):
                out.append(Row(f"set_table/{mode}", v, "set_table", ("clear_table",),
                                      mode, learner))
        out += [
            Row("pyramid2", "pyramid", "pyramid2", learner=learner),
            Row("pyramid3", "pyramid", "pyramid3", learner=learner),
            Row("pyramid4", "pyramid", "pyramid4", learner=learner),
            Row("pyramid4/after pyramid3", "pyramid", "pyramid4", ("pyramid3",), "auto",
                       learner),
            Row("pyramid5/zero-shot", "pyramid", "pyramid5",
                       ("pyramid1", "pyramid2", "pyramid3", "pyramid4"), "past", learner),
        ]
    return out


def import_all(data: Path, work: Path) -> dict[str, dict[str, list]]:
    """Demonstrations per sketch variant and task, imported through `hsl import hilmt`."""
    sets: dict[str, dict[str, list]] = {}
    for variant, file in SKETCHES.items():
        src = data / ("pyramid" if variant == "pyramid" else "dishes")
        program = check_file(sketch(f"hilmt/{file}"))
        results = import_traces([src], work / variant, program)
        bad = [r for r in results if r.status == "failed"]
        if bad:
            raise DataError("\n".join(r.message for r in bad))
        by_task: dict[str, list] = {}
        for d in load_set(work / variant, expect=program.signatures):
            by_task.setdefault(d.header.task, []).append(d)
        sets[variant] = by_task
    return sets


def run_row(e: Row, sets, orders: int, seed: int, jobs: int) -> dict:
    program = check_file(sketch(f"hilmt/{SKETCHES[e.sketch]}"))
    new = sets[e.sketch].get(e.new, [])
    past = [d for t in e.past for d in sets[e.sketch].get(t, [])]
    t0 = time.perf_counter()
    # Every row is judged under every rule from the same fits, the learner's own rule first
    # (the row's main count): hsl's default against the paper's, and the authors' learner
    # under the rule it did not have, to ask whether it would have changed their numbers.
    own = LEARNERS[e.learner].rule
    rules = (own, *(r for r in RULES if r != own))
    c = curve(program, new, past, mode=e.mode, orders=orders, seed=seed, learner=e.learner,
              jobs=jobs, rules=rules)
    blockers = sorted({b for o in c.orders for b in o.blockers})
    reasons = {}
    if blockers:  # why, with every demonstration: one learn() of just those skills
        res = learn(program, new, past, mode=e.mode, learner=e.learner, jobs=jobs, seed=seed,
                    skills=blockers)
        reasons = {s: res.reports[s].reason for s in blockers if s in res.reports}
    wall = time.perf_counter() - t0
    return {
        "experiment": e.name, "sketch": SKETCHES[e.sketch], "learner": e.learner,
        "mode": e.mode, "new_task": e.new, "past_tasks": list(e.past), "new_demos": len(new),
        "past_demos": len(past), "orders": orders, "seed": seed,
        "counts": [o.count for o in c.orders], "mean": _num(c.mean), "std": _num(c.std),
        "failed": c.failed,
        "skills": {s: {"mean_first": _num(c.skill_mean(s)), "modes": c.skill_modes(s),
                       "never": sum(1 for o in c.orders if o.first[s][0] is None)}
                   for s in c.skills},
        "blockers": blockers, "reasons": reasons,
        "skipped": list(c.skipped), "wall_time": round(wall, 1), "rule": c.rule,
        "by_rule": {r: {"counts": [o.count for o in c.under(r).orders],
                        "mean": _num(c.under(r).mean), "std": _num(c.under(r).std)}
                    for r in c.by_rule},
    }


def _num(x: float) -> float | None:
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else round(x, 3)


def _cell(r: dict) -> str:
    n, done = r["orders"], n_ok(r)
    if done == 0:
        why = "; ".join(f"{b}: {r.get('reasons', {}).get(b) or 'not validated'}"
                        for b in r["blockers"]) or "?"
        return f"not learned with all {r['new_demos']} ({why})"
    text = f"{r['mean']:.1f} ± {r['std']:.1f}"
    return text if done == n else f"{text}; {n - done} of {n} orders not learned with all"


def _rule_cell(r: dict, rule: str) -> str:
    """The row's count under ``rule`` (judged in the same run), "–" if it was not."""
    if r.get("rule", "pooled") == rule:
        return _cell(r)
    other = r.get("by_rule", {}).get(rule)
    if other is None:
        return "–"
    n = len(other["counts"])
    done = sum(1 for c in other["counts"] if c is not None)
    if done == 0:
        return f"not learned with all {r['new_demos']}"
    text = f"{other['mean']:.1f} ± {other['std']:.1f}"
    return text if done == n else f"{text}; {n - done} of {n} orders not learned with all"


def n_ok(r: dict) -> int:
    return sum(1 for c in r["counts"] if c is not None)


TITLE = "HIL-MT's real-robot demonstrations (the paper's own data)"


def _digests(results: list[dict]) -> str:
    seen = sorted({r["digest"] for r in results})
    if len(seen) <= 1:
        return f"`{seen[0] if seen else 'none'}`"
    return ", ".join(f"`{d}` for " + ", ".join(
        f"{r['experiment']} [{r['sketch']}, {r['learner']}]" for r in results
        if r["digest"] == d) for d in seen)


def _paper(r: dict) -> str:
    return hilmt_cell(r["new_task"], "+".join(r["past_tasks"]) or None, r["mode"])


def _table(res: RealResult) -> list[str]:
    lines = [
        "| experiment | sketch | learner | new demos | orders | demonstrations needed, "
        "determined | demonstrations needed, pooled | paper |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in res.results:
        cells = [_rule_cell(r, rule) for rule in ("determined", "pooled")]
        lines.append(f"| {r['experiment']} | {r['sketch']} | {r['learner']} | {r['new_demos']} "
                     f"| {r['orders']} | {cells[0]} | {cells[1]} | {_paper(r)} |")
    auto = [r for r in res.results if r["experiment"] == "set_table/auto"]
    if auto:
        lines += ["", "Per-skill data mode chosen in Set Table after Clear Table (orders "
                  "choosing it; mean count at which the skill first validated):", ""]
        for r in auto:
            parts = []
            for s, v in r["skills"].items():
                modes = ", ".join(f"{m} {k}" for m, k in sorted(v["modes"].items())) or "never"
                first = f"{v['mean_first']:.1f}" if v["mean_first"] is not None else "–"
                parts.append(f"{s}: {modes} (at {first})")
            lines.append(f"- {r['sketch']}, {r['learner']}: " + "; ".join(parts))
    return lines


def facts(res: RealResult) -> dict:
    """The rows by "experiment|sketch|learner", each with its count under each rule."""
    rows = {}
    for r in res.results:
        rows[f"{r['experiment']}|{r['sketch']}|{r['learner']}"] = {
            **r, **{f"{rule}_mean": v["mean"] for rule, v in r.get("by_rule", {}).items()},
            **{f"{rule}_std": v["std"] for rule, v in r.get("by_rule", {}).items()},
            "done": n_ok(r), "counts_text": ", ".join("never" if c is None else str(c)
                                                      for c in r["counts"])}
    return {"rows": rows, "digests": _digests(res.results)}


def section(res: RealResult) -> str:
    f = facts(res)
    fields = {"r": res.to_json(), "f": f, "paper": HILMT_NAMED}
    size = res.size_name.split(",")[0]
    intro = prose.render("hilmt_real_intro", fields, size)
    notes = prose.render("hilmt_real", fields, size)
    return "\n".join([intro, "", *_table(res), "", notes])


def _row_key(r: dict) -> tuple:
    return r["experiment"], r["sketch"], r["learner"]


def _merged(kept: list[dict], new: list[dict]) -> list[dict]:
    """``kept`` with the rows ``new`` redid replaced in place, then the other new rows."""
    fresh = {_row_key(r): r for r in new}
    out = [fresh.pop(_row_key(r), r) for r in kept]
    return out + [r for r in new if _row_key(r) in fresh]


def learner_digest() -> str:
    """Which version of hsl.learn produced the numbers (it changes while hsl is built)."""
    from .. import learn as package
    h = hashlib.sha256()
    for f in sorted(Path(package.__file__).parent.glob("*.py")):
        h.update(f.name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:12]


# ----------------------------------------------------------------------------- experiment

@dataclass(frozen=True)
class RealSize:
    orders: int  # random orders per row (hsl's learner)
    hilmt_orders: int  # ... and the authors' learner's (slower: it folds by step)
    seed: int
    learners: tuple[str, ...] = ("hsl", "hilmt")
    variants: tuple[str, ...] = ("numeric", "enum")  # dishes sketch variants for hsl
    only: tuple[str, ...] = ()  # rows by experiment name (none: every row)
    keep: bool = False  # keep the stored rows this run does not redo


@dataclass(kw_only=True)
class RealResult(Result):
    orders: int
    hilmt_orders: int
    seed: int
    traces: dict[str, int]  # imported traces: dishes, distinct pyramid traces
    learner_digest: str  # hsl.learn's sources when the newest rows ran
    results: list[dict]  # one row each (run_row), each with the digest it ran with


@dataclass(frozen=True)
class RealTraces:
    """The study as an experiment (the :class:`~.base.Experiment` shape); it needs the
    authors' data folder (``hsl experiment hilmt_real --data DIR``)."""

    name: str = "hilmt_real"
    title: str = TITLE
    sizes: dict = field(default_factory=lambda: {
        "full": RealSize(20, 5, 0),
        "quick": RealSize(2, 2, 0, ("hsl",), ("numeric",), ("clear_table", "pyramid3"))})
    result: type = RealResult
    alone: bool = True

    def run(self, ctx: Context, size: RealSize) -> RealResult:
        data = ctx.data
        if data is None:
            raise UsageError("experiment hilmt_real needs the authors' traces: the data/ "
                             "folder of BerkeleyAutomation/HIL-MT", option="data")
        if not (data / "dishes").is_dir() or not (data / "pyramid").is_dir():
            raise UsageError(f"{data}: expected the authors' data/ folder (dishes/, "
                             "pyramid/)", option="data")
        todo = experiments(list(size.learners), list(size.variants))
        if size.only:
            todo = [e for e in todo if e.name in size.only]
        digest = learner_digest()
        kept = []
        if size.keep and ctx.results is not None and Store(ctx.results).has(self.name):
            kept = Store(ctx.results).load(self.name, RealResult).results
        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory() as tmp:
            sets = import_all(data, Path(tmp))
            counts = {"dishes": sum(len(v) for v in sets["numeric"].values()),
                      "pyramid": sum(len(v) for v in sets["pyramid"].values())}
            rows = []
            for e in todo:
                ctx.log(f"{e.key}: ...")
                orders = size.orders if e.learner == "hsl" else size.hilmt_orders
                r = run_row(e, sets, orders, size.seed, ctx.jobs)
                r["digest"] = digest
                ctx.log(f"{e.key}: {_cell(r)} ({r['wall_time']} s)")
                rows.append(r)
        return RealResult(experiment=self.name, title=self.title, command="", size_name="",
                          seconds=round(time.perf_counter() - t0), orders=size.orders,
                          hilmt_orders=size.hilmt_orders, seed=size.seed, traces=counts,
                          learner_digest=digest, results=_merged(kept, rows))

    def figures(self, result: RealResult, img: Path) -> list[str]:
        return []

    def section(self, result: RealResult) -> str:
        return section(result)
