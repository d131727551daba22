"""`hsl graph FILE`: the call graph as Graphviz DOT, or rendered with `-o graph.svg`."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from ..check import check_file
from ..check.graph import call_graph, to_dot
from ..errors import HslError, UsageError

FORMATS = {".svg": "svg", ".png": "png", ".pdf": "pdf"}
INSTALL = ("Graphviz's 'dot' program is not installed: install Graphviz (Debian/Ubuntu: "
           "apt-get install graphviz; macOS: brew install graphviz; conda: conda install "
           "graphviz), or write DOT text with -o FILE.dot (or no -o) and render it elsewhere")


def add_parser(sub) -> None:
    p = sub.add_parser("graph",
                       description="Print the call graph of a sketch as Graphviz DOT, styled "
                       "like the HIL-MT paper's Fig. 3: skills are green boxes (holes dashed), "
                       "robot actions yellow; dashed grey edges are callees a coded body never "
                       "calls. With -o FILE.svg/.png/.pdf it is rendered with Graphviz's 'dot'.")
    p.add_argument("file", metavar="FILE")
    p.add_argument("-o", "--output", metavar="OUT",
                   help="write to OUT instead of stdout: .dot for DOT text, .svg/.png/.pdf to "
                   "render it (needs Graphviz)")
    p.add_argument("--robot", metavar="DIR", help="use the robot in DIR instead of the bundled one")
    p.add_argument("--modules", action="store_true",
                   help="group the skills by the file (module) that declares each")
    p.set_defaults(func=run)


def run(args) -> int:
    out = Path(args.output) if args.output else None
    fmt = None
    if out is not None and out.suffix.lower() != ".dot":
        fmt = FORMATS.get(out.suffix.lower())
        if fmt is None:
            raise UsageError(f"{out}: unknown output format '{out.suffix or out.name}'; use "
                             ".dot, .svg, .png or .pdf")
    dot = to_dot(call_graph(check_file(args.file, args.robot)), modules=args.modules)
    if out is None:
        sys.stdout.write(dot)
        return 0
    if fmt is None:
        _write(out, dot)
        return 0
    render(dot, fmt, out)
    print(f"wrote {out}", file=sys.stderr)
    return 0


def render(dot: str, fmt: str, out: Path) -> None:
    """Run Graphviz's `dot` to turn DOT text into an image file."""
    exe = shutil.which("dot")
    if exe is None:
        raise UsageError(INSTALL)
    try:
        done = subprocess.run([exe, f"-T{fmt}", "-o", str(out)], input=dot.encode(),
                              capture_output=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise HslError(f"running Graphviz's dot failed: {e}") from None
    if done.returncode != 0:
        msg = done.stderr.decode(errors="replace").strip() or f"exit status {done.returncode}"
        raise HslError(f"Graphviz's dot could not render {out}: {msg}")


def _write(path: Path, text: str) -> None:
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as e:
        raise UsageError(f"{path}: cannot write ({e.strerror})") from None
