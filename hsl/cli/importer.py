"""`hsl import hilmt PATH... -o DIR`: turn other systems' recordings into hsl demonstrations."""

from __future__ import annotations

import sys
from collections import Counter

from .flags import flags


def add_parser(sub) -> None:
    p = sub.add_parser("import",
                       description="Convert recordings made by other systems into hsl "
                       "demonstration files.")
    formats = p.add_subparsers(dest="format", metavar="FORMAT", required=True)
    h = formats.add_parser(
        "hilmt", help="the HIL-MT authors' trace pickles (their repository's data/ folder)",
        description="Import the HIL-MT authors' real-robot traces: one demonstration per "
        ".pkl file, read by a restricted unpickler that runs nothing. The task comes from the "
        "folder name (ClearTable, SetTable, Pyramid3, ...) or else from the root step's "
        "arguments. Exit 0 when every file imported (or was already there), 1 when some "
        "could not be, 2 on usage errors.")
    h.add_argument("paths", nargs="+", metavar="PATH", help="trace files or folders of them")
    h.add_argument("-o", "--out", required=True, metavar="DIR",
                   help="demonstration folder to add to (created if missing)")
    h.add_argument("--program", metavar="FILE",
                   help="sketch to convert against (default: the bundled programs/hilmt "
                   "sketch whose root skill starts the trace; dishes_numeric.hsl keeps the "
                   "categories as numbers)")
    h.add_argument("--robot", metavar="DIR", help="use the robot in DIR instead of the bundled one")
    h.add_argument("-v", "--verbose", action="store_true", help="one line per file")
    h.set_defaults(func=run)
    from .import_datasets import add_parsers as add_dataset_formats
    add_dataset_formats(formats)


def _report(results, done, verbose: bool) -> None:
    """Each failure, each file when verbose, and the notes of the imported traces."""
    for r in results:
        if r.status == "failed":
            said = flags(r.options)  # what the library names, as this command's flags
            print(f"error: {r.message}" + (f" ({said})" if said else ""), file=sys.stderr)
        elif verbose:
            what = f"{r.task}, {r.steps} steps -> {r.output.name}" if r.output else r.message
            print(f"{r.status}: {r.path}: {what}", file=sys.stderr)
    # The same oddity recurs across many files of one recording session: say it once.
    notes: Counter = Counter()
    for r in done:
        for n in r.notes:
            notes[n] += 1
    for n, k in sorted(notes.items()):
        print(f"note: {k} trace{'s' if k != 1 else ''}: {n}", file=sys.stderr)


def run(args) -> int:
    from ..check import check_file
    from ..demos.hilmt import import_traces

    program = check_file(args.program, args.robot) if args.program else None
    results = import_traces(args.paths, args.out, program, args.robot)
    failed = [r for r in results if r.status == "failed"]
    done = [r for r in results if r.status == "imported"]
    dups = [r for r in results if r.status == "duplicate"]
    _report(results, done, args.verbose)
    tasks = Counter(r.task for r in done)
    per_task = ", ".join(f"{t} {n}" for t, n in sorted(tasks.items()))
    print(f"imported {len(done)} trace{'s' if len(done) != 1 else ''} "
          f"({sum(r.steps for r in done):,} skill steps) into {args.out}"
          + (f": {per_task}" if per_task else "")
          + (f"; {len(dups)} already there" if dups else "")
          + (f"; {len(failed)} could not be imported" if failed else ""))
    return 1 if failed else 0
