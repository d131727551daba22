"""How well issue 5's model families fit the fetch oracle's decisions, per skill, held out by demonstration.

    python bench/fit_fetch_oracle.py [--demos 30] [--folds 5] [--subgoal-error 0] [--move-error 0]

For every fetch task it records demonstrations with the oracle, then for each skill fits
(scikit-learn, inputs standardised) exactly what a learned model of it sees — own arguments,
step counter, previous callee (one-hot) and its returns — and reports, over folds that never
split a demonstration: the share of operations predicted right (logistic regression on
linear or quadratic features) and the RMSE of each argument (least squares, trained on the
true operation).  High-level skills are fitted ``timed linear`` (one model per counter value).
Regressions leave out inputs that vary by less than 0.1 mm in the training folds.
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
from sklearn.linear_model import LinearRegression, LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import PolynomialFeatures, StandardScaler

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from hsl.check import check_file  # noqa: E402
from hsl.interp import run_episode  # noqa: E402
from hsl.robot import open_robot  # noqa: E402

TASKS = ["push", "push_gate", "push_gap", "pick_and_place", "pick_and_place_wall",
         "pick_and_place_table"]
RET_WIDTH = 28  # the widest return vector (Move/Observe)


def features(step, callees) -> np.ndarray:
    prev = np.zeros(len(callees) + 1)
    prev[callees.index(step.prev) + 1 if step.prev else 0] = 1.0
    ret = np.zeros(RET_WIDTH)
    ret[:len(step.ret)] = step.ret
    return np.concatenate([np.asarray(step.args, float), [step.cnt], prev, ret])


def folds(groups: np.ndarray, k: int):
    ids = np.random.default_rng(0).permutation(np.unique(groups))  # folds mix the tasks
    for part in np.array_split(ids, min(k, len(ids))):
        test = np.isin(groups, part)
        yield ~test, test


def classify(x, y, groups, degree, k) -> float:
    if len(set(y)) == 1:
        return 1.0
    right = 0
    for tr, te in folds(groups, k):
        if len(set(y[tr])) == 1:
            pred = np.full(te.sum(), y[tr][0])
        else:
            # Standardised again after the expansion: the boundary |target - grip| < 1 cm is a
            # small difference of large squares, which lbfgs cannot find otherwise.
            clf = make_pipeline(StandardScaler(), PolynomialFeatures(degree), StandardScaler(),
                                LogisticRegression(C=1e6, max_iter=20000))
            pred = clf.fit(x[tr], y[tr]).predict(x[te])
        right += (pred == y[te]).sum()
    return right / len(y)


MIN_SPREAD = 1e-4  # inputs that vary less (0.1 mm: a resting cube's height) are left out


def regress(x, y, groups, degree, k) -> np.ndarray:
    err = np.zeros_like(y)
    for tr, te in folds(groups, k):
        # Standardising a near-constant input blows its micrometre jitter up to unit size,
        # and least squares then fits the teacher's error with it; such inputs carry nothing.
        keep = x[tr].std(axis=0) > MIN_SPREAD
        if not keep.any():  # e.g. a first step: nothing to go on but the mean
            err[te] = y[tr].mean(axis=0) - y[te]
            continue
        reg = make_pipeline(StandardScaler(), PolynomialFeatures(degree),
                            LinearRegression())
        err[te] = reg.fit(x[tr][:, keep], y[tr]).predict(x[te][:, keep]) - y[te]
    return np.sqrt((err ** 2).mean(axis=0))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--demos", type=int, default=30)
    ap.add_argument("--folds", type=int, default=5)
    ap.add_argument("--subgoal-error", type=float, default=0.0)
    ap.add_argument("--move-error", type=float, default=0.0)
    a = ap.parse_args(argv)
    opts = {"subgoal_error": a.subgoal_error, "move_error": a.move_error}
    robot = open_robot("fetch")
    print(f"{a.demos} oracle demonstrations per task, subgoal error {a.subgoal_error * 1000:g} "
          f"mm, move error {a.move_error * 1000:g} mm; {a.folds} folds by demonstration")
    print("| skill (tasks) | family | steps | operations right | argument RMSE (per callee) |")
    print("|---|---|---|---|---|")
    reach = defaultdict(list)
    for task in TASKS:
        program = check_file(str(ROOT / "programs" / f"{task}.hsl"))
        high = defaultdict(list)
        for i in range(a.demos):
            ep = run_episode(program, task, robot, seed=i, teacher="oracle", teacher_options=opts)
            for s in ep.steps:
                (reach if s.skill == "Reach" else high)[s.skill].append((f"{task}:{i}", s))
        for skill, rows in high.items():
            report_timed(skill, task, rows, a.folds)
    report_reach(reach["Reach"], a.folds)
    robot.close()
    return 0


def report_timed(skill, task, rows, k) -> None:
    by_cnt = defaultdict(list)
    for g, s in rows:
        by_cnt[s.cnt].append((g, s))
    ops_right, errs = 0, []
    for cnt, rs in sorted(by_cnt.items()):
        ops = {s.op for _, s in rs}
        ops_right += len(rs) if len(ops) == 1 else 0  # a timed model needs one op per counter
        calls = [(g, s) for g, s in rs if s.op == "Reach"]
        if len(calls) > 1:
            x = np.array([features(s, ["Observe", "Reach"]) for _, s in calls])
            y = np.array([s.op_args for _, s in calls])
            groups = np.array([g for g, _ in calls])
            errs.append(regress(x, y, groups, 1, k))
    rmse = np.sqrt(np.mean(np.square(errs), axis=0)) if errs else np.zeros(4)
    print(f"| {skill} ({task}) | timed linear | {len(rows)} | {ops_right / len(rows):.1%} | "
          f"Reach x,y,z {1000 * rmse[0]:.2f}, {1000 * rmse[1]:.2f}, {1000 * rmse[2]:.2f} mm, "
          f"grip {rmse[3]:.2g} |")


def report_reach(rows, k) -> None:
    callees = ["Observe", "Move"]
    x = np.array([features(s, callees) for _, s in rows])
    y = np.array([s.op or "return" for _, s in rows])
    groups = np.array([g for g, _ in rows])
    for degree, name in ((1, "linear"), (2, "quadratic")):
        acc = classify(x, y, groups, degree, k)
        move = y == "Move"
        mr = regress(x[move], np.array([s.op_args for _, s in rows if s.op == "Move"]),
                     groups[move], 1, k)
        ret = y == "return"
        rr = regress(x[ret], np.array([s.op_args for _, s in rows if s.op is None]),
                     groups[ret], 1, k)
        print(f"| Reach (all six) | {name} operation, linear arguments | {len(rows)} | "
              f"{acc:.2%} | Move dx,dy,dz {mr[0]:.3g}, {mr[1]:.3g}, {mr[2]:.3g} units, "
              f"gripper {mr[3]:.2g}; return max {1000 * rr.max():.3g} mm |")
    # The oracle's stop rule itself, on the inputs it combines: how far from a quadric.
    after = np.array([s.prev == "Move" for _, s in rows])
    moved = [s for (_, s), a in zip(rows, after) if a]
    off = np.array([np.subtract(s.args[:3], s.ret[:3]) for s in moved])
    q = (off ** 2).sum(axis=1)
    stop = y[after] == "return"
    near = ((q > 0.5e-4) & (q < 2e-4)).mean()
    print(f"| Reach stop rule | quadric: return iff |target - grip|^2 < (1 cm)^2 after a Move | "
          f"{after.sum()} after a Move | {((q < 1e-4) == stop).mean():.2%} | {near:.1%} of them "
          f"within 0.7..1.4 cm of the target (near the boundary) |")
    acc = classify(off, y[after], groups[after], 2, k)
    print(f"| Reach, after a Move | quadratic operation on target - grip only | {after.sum()} | "
          f"{acc:.2%} | the three inputs the rule combines, instead of all 36 |")

if __name__ == "__main__":
    sys.exit(main())
