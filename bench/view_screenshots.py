"""The README's pictures of `hsl view`: the timeline and a comparison, on the simulated HSR.

Records two oracle demonstrations of Clear Table, learns every skill from them (too few:
the learned policy goes wrong), then runs the oracle and the learned policy on the same new
seed with frames, and photographs the page in headless Chromium:

    python bench/view_screenshots.py [--out docs/img]

writes view_timeline.png and view_compare.png (about a minute on two cores).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from hsl.cli.main import main as hsl
from hsl.view import browser

ROOT = Path(__file__).resolve().parents[1]
PROGRAM = str(ROOT / "programs" / "table.hsl")
SEED = 10


def record(tmp: Path) -> tuple[Path, Path]:
    hsl(["run", PROGRAM, "clear_table", "--teacher", "oracle", "--episodes", "2",
         "--trace", str(tmp / "train"), "-q"])
    with open(tmp / "learn.json", "w") as out:  # hsl learn exits 1: not every hole validates
        subprocess.run([sys.executable, "-m", "hsl.cli.main", "learn", PROGRAM, "--demos",
                        str(tmp / "train"), "--folds", "2", "--force", "--json", "-q",
                        "-o", str(tmp / "policy.json")], stdout=out, check=False)
    runs = []
    for who, extra in (("demo", ["--teacher", "oracle"]),
                       ("learned", ["--policy", str(tmp / "policy.json"), "--learned", "all"])):
        hsl(["run", PROGRAM, "clear_table", *extra, "--seed", str(SEED), "--trace",
             str(tmp / who), "--frames", "-q"])
        (trace,) = (tmp / who).glob("*.jsonl")
        runs.append(trace)
    return runs[0], runs[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "img"))
    args = ap.parse_args()
    why = browser.missing()
    if why:
        print(f"cannot run: {why}", file=sys.stderr)
        return 2
    out = Path(args.out)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        demo, learned = record(tmp)
        page = tmp / "view.html"
        assert hsl(["view", str(demo), str(learned), str(tmp / "learn.json"), "-o", str(page),
                    "--title", f"Clear Table, seed {SEED}: oracle vs policy learned from 2 "
                    "demonstrations"]) == 0
        with browser.chromium(1400, 1240) as d:
            browser.open_page(d, page)
            # The demonstration at the step the learned policy will get wrong, with its frame.
            step = d.execute_script("hslView.open('compare');"
                                    "return Number(document.getElementById('divergence')"
                                    ".dataset.step)")
            d.execute_script("hslView.open('timeline'); hslTimeline.select(arguments[0]);"
                             "hslTimeline.flame.setView(0, hslTimeline.flame.extent);", step)
            time.sleep(0.5)
            d.save_screenshot(str(out / "view_timeline.png"))
            d.execute_script("hslView.open('compare')")
            time.sleep(0.5)
            d.save_screenshot(str(out / "view_compare.png"))
            errors = browser.console_errors(d)
    if errors:
        print(f"console errors: {errors}", file=sys.stderr)
        return 1
    print(f"wrote {out / 'view_timeline.png'} and {out / 'view_compare.png'} "
          f"(first different choice at step {step})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
