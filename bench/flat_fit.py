"""The flat behaviour-cloning baseline's fit, with one job and with two: the same policy, and
what the second job buys.

The flat policy of an experiment (hsl.experiments.flat) is one ``table | quadratic`` skill, and
its fit is most of the suite's time (docs/learning.md, "The suite at the sizes the report
holds"): an inner cross-validation of 20 folds of a logistic regression on quadratic features.
With ``jobs=2`` those folds run side by side.  Prints CPU (this process and its workers, which
are stopped before it is read) and wall seconds for each, and whether the two policies are the
same to the bit.

    python bench/flat_fit.py [--program push.hsl --task push --demos 5 --out DIR]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time

from _common import cpu_seconds
from joblib.externals.loky import get_reusable_executor

from hsl.bundled import sketch
from hsl.check import check_file
from hsl.experiments.episodes import record
from hsl.experiments.flat import flat_program, flatten
from hsl.experiments.imitation import TASK_INDEX
from hsl.learn import fit
from hsl.seeds import TASK_SEED


def timed(fn):
    get_reusable_executor().shutdown(wait=True)
    c, w = cpu_seconds(), time.perf_counter()
    out = fn()
    get_reusable_executor().shutdown(wait=True)  # a worker's time counts once it has ended
    return out, cpu_seconds() - c, time.perf_counter() - w


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--program", default="push.hsl")
    ap.add_argument("--task", default="push")
    ap.add_argument("--demos", type=int, default=5)
    ap.add_argument("--out", help="a folder of recorded demonstrations (default: record anew)")
    a = ap.parse_args()
    prog = check_file(sketch(a.program))
    base = TASK_SEED * TASK_INDEX[a.task]
    folder = a.out or tempfile.mkdtemp()
    demos = record(sketch(a.program), a.task, range(base, base + a.demos), folder)
    fprog, _ = flat_program(prog)
    flat = [flatten(d, prog, fprog) for d in demos]
    runs = {}
    for jobs in (1, 2):
        policy, cpu, wall = timed(lambda j=jobs: fit(fprog, flat, (), "new", jobs=j))
        runs[jobs] = json.dumps(policy.to_json(), sort_keys=True)
        print(f"jobs {jobs}: {cpu:.1f} s CPU, {wall:.1f} s wall")
    print("the same policy:", runs[1] == runs[2])


if __name__ == "__main__":
    main()
