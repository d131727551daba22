"""Why a skill's held-out choices are wrong: a lack of demonstrations, or a boundary its model
family cannot draw.

"Needs more demonstrations" is the right advice only while more of them lower the errors.  A
skill choosing between two operations by the sign of a velocity, say, may keep getting the
few steps nearest the boundary wrong however many demonstrations it has: the family (or the
inputs it sees) cannot draw that boundary.  :func:`diagnose` tells the two apart from

* the curve: the same cross-validation on the first half of the demonstrations; when the
  wrong steps did not become fewer with twice the data, more data is not what is missing;
* where the wrong steps are: when most of them have one real input within a narrow band
  (together a fifth of its range at most), they sit on a boundary, not scattered through unseen situations;

and lists the wrong held-out steps (demonstration, line, inputs, expected and predicted) for
``hsl learn -v`` and ``--json``.  It refits the folds of the mode that was chosen, for skills
that did not validate only, so a learning run that validates pays nothing for it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..modelspec import FAMILIES
from .data import Problem
from .features import Layout, SkillData
from .skillmodel import make_model
from .validate import plan, single_threaded

# Most wrong steps within this share of an input's range (in a few intervals): on a boundary.
BAND = 0.2
CLUSTERED = 0.8  # "most": this share of them
MAX_BANDS = 3  # in at most this many intervals (a boundary drawn in the wrong place: two)
# The wrong steps "did not become fewer" when twice the demonstrations leave at least this
# share of them (a lack of data would have removed most).
STUCK = 0.75
SHOWN = 20  # wrong steps listed in full


@dataclass(frozen=True)
class WrongStep:
    """A held-out step whose operation the model predicted wrongly."""

    demo: str
    line: int  # the step's line in its file
    cnt: int
    inputs: dict  # input name -> value (reals in SI, enums and prev as names)
    expected: str
    predicted: str

    def to_json(self) -> dict:
        return {"demo": self.demo, "line": self.line, "cnt": self.cnt, "inputs": self.inputs,
                "expected": self.expected, "predicted": self.predicted}

    def text(self) -> str:
        inputs = ", ".join(f"{k}={_show(v)}" for k, v in self.inputs.items())
        return (f"{self.demo}:{self.line} (step {self.cnt}; {inputs}): expected "
                f"{self.expected}, predicted {self.predicted}")


@dataclass(frozen=True)
class Band:
    """Where most wrong steps are: ``share`` of them have ``column`` within ``intervals``."""

    column: str
    intervals: tuple[tuple[float, float], ...]
    share: float  # of the wrong steps
    width: float  # the intervals' total width / the column's range

    def text(self) -> str:
        return " or ".join(f"{_show(lo)}..{_show(hi)}" for lo, hi in self.intervals)


@dataclass(frozen=True)
class Diagnosis:
    verdict: str  # "boundary" | "stuck" (more data did not help) | "data" (it did, or unknown)
    advice: str
    wrong: tuple[WrongStep, ...]
    steps: int  # held-out steps scored
    curve: tuple[tuple[int, int, int], ...]  # (demonstrations, wrong steps, held-out steps)
    band: Band | None = None

    def to_json(self) -> dict:
        band = None if self.band is None else {
            "input": self.band.column, "intervals": [list(i) for i in self.band.intervals],
            "share": round(self.band.share, 3), "width": round(self.band.width, 4)}
        return {"verdict": self.verdict, "advice": self.advice,
                "curve": [{"demos": d, "wrong": w, "steps": n} for d, w, n in self.curve],
                "band": band, "wrong_steps": [w.to_json() for w in self.wrong]}

    def reason(self, reason: str) -> str:
        """A skill report's reason with its "needs more demonstrations" replaced by the
        advice: the evidence that more would help, or what would help instead."""
        head, found, tail = reason.partition(": needs more demonstrations")
        if found:
            return f"{head}: {self.advice}{tail}"
        return reason if self.verdict == "data" else f"{reason}; {self.advice}"


def diagnose(p: Problem, mode: str | None, *, learner: str = "hsl", folds: int = 20,
             seed: int = 0) -> Diagnosis | None:
    """The wrong held-out choices of ``p`` in ``mode`` and what would help; None when its
    choices are all right (or the mode has no cross-validation to look at)."""
    if mode not in ("new", "joint"):
        return None
    full = _wrong_steps(p, mode, learner, folds, seed)
    if not full or not full[0]:
        return None
    wrong, n = full
    groups = np.unique(p.new.group)
    curve = []
    if len(groups) >= 4:
        half = _wrong_steps(p.subset(groups[:len(groups) // 2]), mode, learner, folds, seed)
        if half:
            curve.append((len(groups) // 2, len(half[0]), half[1]))
    curve.append((len(groups), len(wrong), n))
    band = _band(p.layout, wrong, _rows(p, mode))
    stuck = len(curve) == 2 and curve[1][1] >= STUCK * curve[0][1]
    verdict = "boundary" if stuck and band else "stuck" if stuck else "data"
    return Diagnosis(verdict, _advice(p, verdict, curve, band), tuple(wrong), n, tuple(curve),
                     band)


def _wrong_steps(p: Problem, mode: str, learner: str, folds: int, seed: int):
    """(wrong steps, held-out steps) over the folds of ``mode``, or None without folds."""
    pairs = plan(p, mode, folds, learner, seed)
    if not isinstance(pairs, list):
        return None
    out, n = [], 0
    with single_threaded():
        for train, test in pairs:
            model = make_model(p.spec, p.layout, learner, p.tol, folds, seed).fit(train)
            ops = np.asarray(model.predict_ops(test.X))
            n += test.n
            for i in np.nonzero(ops != test.op)[0]:
                out.append(_step(p, test, int(i), int(ops[i])))
    return out, n


def _step(p: Problem, data: SkillData, i: int, predicted: int) -> WrongStep:
    lay = p.layout
    return WrongStep(p.name(int(data.group[i])), int(data.line[i]),
                     int(round(data.X[i, lay.cnt_col])), _inputs(lay, data.X[i]),
                     lay.op_name(int(data.op[i])), lay.op_name(predicted))


def _inputs(lay: Layout, x: np.ndarray) -> dict:
    """A feature row as the step's inputs: arguments, counter, previous callee, its returns."""
    out: dict = {}
    prev = next((c.split("=", 1)[1] for j, c in enumerate(lay.columns)
                 if c.startswith("prev=") and x[j] == 1), "none")
    for j, c in enumerate(lay.columns):
        if c.startswith("prev="):
            continue
        owner = c.split(".", 1)[0] if "." in c and lay.encoding == "onehot" else None
        if owner is not None and owner != prev:
            continue  # another callee's returns: zero, not an input of this step
        if "=" in c:
            if x[j] == 1:
                name, _, member = c.partition("=")
                out[name] = member
            continue
        out[c] = int(x[j]) if j == lay.cnt_col else float(x[j])
    out["prev"] = prev
    return out


def _rows(p: Problem, mode: str) -> np.ndarray:
    """Every feature row of the mode's data: the ranges the bands are measured against."""
    return p.new.X if mode == "new" else np.vstack([p.past.X, p.new.X])


def _band(lay: Layout, wrong: list[WrongStep], X: np.ndarray) -> Band | None:
    """The real input whose values hold most wrong steps in the fewest, narrowest intervals
    (at most MAX_BANDS, together at most BAND of its range), if there is one."""
    if len(wrong) < 2:
        return None
    best = None
    for j, c in enumerate(lay.columns):
        if "=" in c or j == lay.cnt_col:
            continue
        values = np.sort([w.inputs[c] for w in wrong if isinstance(w.inputs.get(c), float)])
        owner = c.split(".", 1)[0] if "." in c else None
        seen = X[:, j] if owner is None else X[X[:, lay.columns.index(f"prev={owner}")] == 1, j]
        if len(values) < 2 or not seen.size:
            continue
        lo_all, hi_all = np.percentile(seen, [2.5, 97.5])
        span = float(hi_all - lo_all)
        if span > 0:
            band = _intervals(c, values, span, len(wrong))
            if band is not None and (best is None or band.width < best.width):
                best = band
    return best


def _intervals(column: str, values: np.ndarray, span: float, n_wrong: int) -> Band | None:
    # neighbours closer than a fiftieth of the range belong to one interval
    cuts = np.nonzero(np.diff(values) > span / 50)[0] + 1
    groups = sorted(np.split(values, cuts), key=len, reverse=True)
    kept, covered = [], 0
    for g in groups:
        if covered >= CLUSTERED * n_wrong:
            break
        kept.append(g)
        covered += len(g)
    width = sum(float(g[-1] - g[0]) for g in kept) / span
    if covered < CLUSTERED * n_wrong or len(kept) > MAX_BANDS or width > BAND:
        return None
    intervals = tuple(sorted((float(g[0]), float(g[-1])) for g in kept))
    return Band(column, intervals, covered / n_wrong, width)


def _advice(p: Problem, verdict: str, curve, band: Band | None) -> str:
    if verdict == "data":
        if len(curve) == 2:
            return (f"needs more demonstrations (the wrong steps became fewer with more: "
                    f"{curve[0][1]} with {curve[0][0]}, {curve[1][1]} with {curve[1][0]})")
        return "needs more demonstrations"
    (dh, wh, nh), (d, w, n) = curve
    seen = (f"more demonstrations did not help: {wh} of {nh} held-out steps wrong with {dh} "
            f"of them, {w} of {n} with {d}")
    others = ", ".join(f"'model {f}'" for f in _other_families(p))
    if verdict == "boundary" and band is not None:
        return (f"{seen}, and {round(100 * band.share)}% of the wrong steps have {band.column} "
                f"within {band.text()} ({100 * band.width:.1f}% of its range): a boundary "
                f"the {p.spec.text} model cannot draw, not a lack of data; try another "
                f"model family ({others}), or give the skill the input the teacher decides "
                f"by there")
    return (f"{seen}: the choice may depend on something the skill does not see (give it "
            f"the input the teacher decides by) or need another model family ({others})")


def _other_families(p: Problem) -> list[str]:
    written = p.spec.text
    out = []
    for f in FAMILIES.values():
        text = f.name if f.degree is not None else f"{f.name}(3)"
        if text not in written:
            out.append(text)
    return out


def _show(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def diagnose_failures(program, new_demos, past_demos, reports, *, learner: str = "hsl",
                      folds: int = 20, seed: int = 0) -> dict[str, Diagnosis]:
    """Per hole that did not validate with wrong choices (hsl.learn.SkillReport), its
    diagnosis: what ``hsl learn`` reports instead of a bare "needs more demonstrations"."""
    from .data import problems
    failed = [s for s, r in reports.items() if r.hole and not r.validated and r.mode
              and r.op_accuracy < 1]
    if not failed:
        return {}
    probs = problems(program, new_demos, past_demos, learner, failed)
    out = {}
    for s in failed:
        d = diagnose(probs[s], reports[s].mode, learner=learner, folds=folds, seed=seed)
        if d is not None:
            out[s] = d
    return out
