"""The `hsl` command: one small module per sub-command under hsl.cli.

Only the module of the command being run is imported: `hsl check` must not pay for
scikit-learn or MuJoCo, which `hsl learn` and `hsl run` need.  Every other command appears
in `hsl --help` from the table below alone.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from .. import __version__
from ..errors import HslError
from .flags import with_flags
from ..headless import ensure_headless_gl

# sub-command -> (module under hsl.cli, one-line help).  Each module has add_parser(sub),
# which adds its command(s) and sets `func`; a module may serve several commands.
COMMANDS: dict[str, tuple[str, str]] = {
    "check": ("check", "check sketches and report every problem"),
    "fmt": ("fmt", "rewrite sketches in the canonical layout"),
    "graph": ("graph", "print a sketch's call graph (Graphviz DOT)"),
    "run": ("run", "run a task of a sketch on its robot"),
    "trace": ("trace", "inspect demonstration files"),
    "scene": ("scene", "write a PNG of a task's initial scene"),
    "learn": ("learn", "learn skill models from demonstrations and write a policy"),
    "curve": ("curve", "how many demonstrations until every skill validates (paper protocol)"),
    "import": ("importer", "convert other systems' recordings into demonstrations"),
    "experiment": ("experiment", "reproduce the papers' experiments in simulation"),
    "serve": ("serve", "run the learning server (HTTP API over SQLite)"),
    "push": ("client", "upload demonstrations to a learning server"),
    "status": ("client", "per-skill training status of a server's task"),
    "remove": ("client", "delete demonstrations from a server's task"),
    "token": ("serve", "create, list or revoke the server's API tokens"),
    "lsp": ("lsp", "run the language server for editors (LSP on stdin/stdout)"),
    "view": ("view", "demonstrations and learning results as one offline HTML page"),
    "train": ("train", "train goal-conditioned holes by hierarchical reinforcement learning (HAC)"),
    "export": ("export", "write demonstrations as a Minari or LeRobot dataset"),
}


class _Commands:
    """The subparsers object handed to a command module: the help line comes from COMMANDS."""

    def __init__(self, sub):
        self._sub = sub

    def add_parser(self, name: str, **kw):
        kw["help"] = COMMANDS[name][1]
        return self._sub.add_parser(name, **kw)


def _command_in(argv: list[str]) -> str | None:
    """The sub-command word of a command line (the first word that is not a global option)."""
    words = iter(argv)
    for w in words:
        if w == "--color":
            next(words, None)
        elif w == "--":
            return next(words, None)
        elif not w.startswith("-"):
            return w
    return None


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser; only ``command``'s module is imported (None: no module at all)."""
    p = argparse.ArgumentParser(
        prog="hsl", description="Hierarchical robot programs whose skills are learned from "
        "demonstrations.")
    p.add_argument("--version", action="version", version=f"hsl {__version__}")
    p.add_argument("--color", choices=["auto", "always", "never"], default="auto",
                   help="colour diagnostics (default: when writing to a terminal)")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    chosen = COMMANDS[command][0] if command in COMMANDS else None
    added: set[str] = set()
    for name, (modname, help_line) in COMMANDS.items():
        if name in added:
            continue
        if modname == chosen:
            before = set(sub.choices)
            importlib.import_module(f"hsl.cli.{modname}").add_parser(_Commands(sub))
            added |= set(sub.choices) - before
        else:
            # A placeholder, so that `hsl --help` lists the command; never parsed.
            sub.add_parser(name, help=help_line, add_help=False)
            added.add(name)
    return p


def use_color(args) -> bool:
    if getattr(args, "color", "auto") == "always":
        return True
    if getattr(args, "color", "auto") == "never" or os.environ.get("NO_COLOR"):
        return False
    return sys.stderr.isatty()


def main(argv: list[str] | None = None) -> int:
    ensure_headless_gl()  # before any robot imports mujoco
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(_command_in(argv))
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except HslError as e:
        print(with_flags(e).render(color=use_color(args)), file=sys.stderr)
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
