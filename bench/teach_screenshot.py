"""The picture of the teaching page in docs/teaching.md: Pyramid3 on the simulated HSR, the
first MoveToPos after its LocateMarkers, with the oracle's hint shown and two jogs made:

    python bench/teach_screenshot.py [--out docs/img]

writes teach_page.png (half a minute on two cores).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
from pathlib import Path

from hsl.cli.main import build_parser
from hsl.headless import ensure_headless_gl
from hsl.view import browser

ROOT = Path(__file__).resolve().parents[1]

# Until MoveToPos asks after looking at the markers: the hints followed, then two jogs.
UNTIL = """
const done = arguments[arguments.length - 1];
let clicks = 0;
(function go() {
  const b = document.body.dataset, s = window.hslTeach.state;
  if (!(s && b.phase === "ask" && +b.v > (window.lastV || 0))) return setTimeout(go, 5);
  window.lastV = +b.v;
  const a = s.ask;
  if (a.skill === "MoveToPos" && a.prev === "LocateMarkers") {
    const plus = '.call[data-callee="MoveBaseRel"] button.plus';
    if (clicks++ < 2) { document.querySelector(plus + '[data-axis="0"]').click(); return setTimeout(go, 5); }
    return setTimeout(() => done(true), 600);
  }
  const hint = document.getElementById("suggest");
  hint.querySelector("button.use").click();
  document.querySelector(`.call[data-callee="${hint.dataset.op}"] button.choose`).click();
  setTimeout(go, 5);
})();
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "img"))
    a = ap.parse_args()
    ensure_headless_gl()
    from hsl.cli.run import run_web
    tmp = tempfile.mkdtemp(prefix="hsl-teach-shot-")
    args = build_parser("run").parse_args(
        ["run", str(ROOT / "programs" / "pyramid.hsl"), "pyramid3", "--teacher", "web",
         "--suggest", "oracle", "--trace", tmp, "--page-timeout", "3"])
    urls: list[str] = []
    got = threading.Event()
    threading.Thread(target=run_web, args=(args,),
                     kwargs={"on_ready": lambda u: (urls.append(u), got.set())},
                     daemon=True).start()
    got.wait(120)
    out = Path(a.out) / "teach_page.png"
    with browser.chromium(1400, 900) as d:
        d.set_script_timeout(120)
        d.get(urls[0])
        d.execute_async_script(UNTIL)
        d.save_screenshot(str(out))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
