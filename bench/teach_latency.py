"""Latency of the teaching page (`hsl run --teacher web`): from a click to the new frame shown.

Teaches Pyramid3 on the simulated HSR in headless Chromium by clicking what the oracle's hint
says; the page itself times each click to the load of the frame drawn after it
(performance.now(), click to the image's load event).  Per operation clicked: the count, the
median and the 95th percentile, for the hsr actions (MoveBaseRel drives and settles the base,
LocateMarkers looks) and for one jog of the base (the jog key's motion, without noise); and
the interpreter's CPU time per click (physics, rendering the shown camera, JPEG), which load
distorts least.  The target is 150 ms from click to frame for an hsr action.

    python bench/teach_latency.py [--task pyramid3] [--seed 0] [--jogs 20]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import threading
import time
from pathlib import Path

from _common import pct  # noqa: E402

from hsl.cli.main import build_parser  # noqa: E402
from hsl.headless import ensure_headless_gl  # noqa: E402
from hsl.view import browser  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PROGRAM = str(ROOT / "programs" / "pyramid.hsl")

# In the page: wait for a state newer than arguments[0] that asks; then click the hint's
# 'use it' and the button it names (arguments[1] "hint"), or one jog ahead ("jog") or its
# undo ("undo"), and wait for the frame drawn after it; the op clicked and the page's
# latency of that click.
STEP = """
const [after, mode, done] = [arguments[0], arguments[1], arguments[arguments.length - 1]];
const T = window.hslTeach;
function ready() {  // a newer state, its frame shown (so no earlier frame is still loading)
  const b = document.body.dataset, img = document.getElementById("frame");
  const shown = img.dataset.frame === String(T.frame);
  return b.v && +b.v > after && shown && ["ask", "end", "over"].includes(b.phase) ? b.phase : null;
}
(function wait() {
  const phase = ready();
  if (!phase) return setTimeout(wait, 2);
  if (phase !== "ask") return done([phase]);
  const v = +document.body.dataset.v, n = T.latencies.length;
  let op;
  const box = '.call[data-callee="MoveBaseRel"] ';
  if (mode === "jog" || mode === "undo") {
    op = mode;
    document.querySelector(box + (mode === "jog" ? 'button.plus[data-axis="0"]' : "button.undo")).click();
  } else {
    const hint = document.getElementById("suggest");
    op = hint.dataset.op || "return";
    hint.querySelector("button.use").click();
    document.querySelector(`.call[data-callee="${hint.dataset.op}"] button.choose`).click();
  }
  (function frame() {
    if (T.latencies.length > n) return done(["ask", v, op, T.latencies[n]]);
    if (op === "return" && +document.body.dataset.v > v) return done(["ask", v, op, null]);
    setTimeout(frame, 2);
  })();
})();
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--task", default="pyramid3")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jogs", type=int, default=20, help="jogs timed at the first MoveBaseRel")
    a = ap.parse_args()
    ensure_headless_gl()
    from hsl.cli.run import run_web
    out = Path(os.environ.get("TMPDIR", "/tmp")) / "hsl-teach-bench"
    args = build_parser("run").parse_args(
        ["run", PROGRAM, a.task, "--teacher", "web", "--suggest", "oracle", "--seed",
         str(a.seed), "--trace", str(out), "--page-timeout", "60"])
    urls: list[str] = []
    got = threading.Event()
    cpu: list[float] = []

    def serve():
        c = time.process_time()  # the process: llvmpipe renders on threads of its own
        run_web(args, on_ready=lambda u: (urls.append(u), got.set()))
        cpu.append(time.process_time() - c)
    t = threading.Thread(target=serve, daemon=True)
    t.start()
    got.wait(120)
    times: dict[str, list[float]] = {}
    clicks = 0
    with browser.chromium(1400, 950) as d:
        d.set_script_timeout(120)
        d.get(urls[0])
        v, plan = 0, None
        while True:
            if plan is None and d.execute_script(
                    "return !!document.querySelector('.call[data-callee=\"MoveBaseRel\"] .plus')"
                    " && document.body.dataset.phase === 'ask'"):
                plan = ["jog"] * a.jogs + ["undo"] * a.jogs  # then taught as the hint says
            mode = plan.pop(0) if plan else "hint"
            r = d.execute_async_script(STEP, v, mode)
            if r[0] != "ask":
                break
            _, v, op, ms = r
            clicks += 1
            if ms is not None:
                times.setdefault(op, []).append(ms)
    t.join(60)
    load = os.getloadavg()[0]
    print(f"{a.task} seed {a.seed}: {clicks} clicks; load average {load:.1f} on "
          f"{os.cpu_count()} cores")
    print(f"{'clicked':14} {'n':>4} {'median ms':>10} {'p95 ms':>8}")
    for op, ms in sorted(times.items()):
        print(f"{op:14} {len(ms):4d} {statistics.median(ms):10.0f} {pct(ms, 95):8.0f}")
    if cpu:
        print(f"hsl's process: {cpu[0]:.2f} s CPU in all, {1000 * cpu[0] / clicks:.0f} ms per "
              "click (physics, rendering, JPEG, the oracle's hint, serving; not the browser)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
