"""The `hsl` command: one small module per sub-command under hsl.cli."""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from .. import __version__
from ..errors import HslError

# sub-command -> module under hsl.cli; each module has add_parser(subparsers) and run(args)
COMMANDS = {
    "check": "check", "fmt": "fmt", "graph": "graph", "run": "run", "trace": "trace",
    "scene": "scene", "learn": "learn", "curve": "curve", "import": "importer",
    "experiment": "experiment", "serve": "serve", "push": "client", "status": "client",
    "token": "serve",
    "export": "export",
}


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="hsl", description="Hierarchical robot programs whose skills are learned from "
        "demonstrations.")
    p.add_argument("--version", action="version", version=f"hsl {__version__}")
    p.add_argument("--color", choices=["auto", "always", "never"], default="auto",
                   help="colour diagnostics (default: when writing to a terminal)")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    seen = set()
    for name, modname in COMMANDS.items():
        try:
            mod = importlib.import_module(f"hsl.cli.{modname}")
        except ModuleNotFoundError as e:
            if e.name == f"hsl.cli.{modname}":
                continue  # command not built in this checkout
            raise
        if modname in seen:
            continue
        seen.add(modname)
        mod.add_parser(sub)
    return p


def use_color(args) -> bool:
    if getattr(args, "color", "auto") == "always":
        return True
    if getattr(args, "color", "auto") == "never" or os.environ.get("NO_COLOR"):
        return False
    return sys.stderr.isatty()


def main(argv: list[str] | None = None) -> int:
    from ..render import ensure_headless_gl
    ensure_headless_gl()  # before any robot imports mujoco
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except HslError as e:
        print(e.render(getattr(e, "sources", None), use_color(args)), file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt:
        print("hsl: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except Exception as e:  # a bug in hsl, not in the user's input
        if os.environ.get("HSL_DEBUG"):
            raise
        print(f"hsl: internal error: {type(e).__name__}: {e}\n"
              "hsl: this is a bug in hsl; rerun with HSL_DEBUG=1 for the Python traceback",
              file=sys.stderr)
        return 70


if __name__ == "__main__":
    sys.exit(main())
