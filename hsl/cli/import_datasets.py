"""`hsl import minari NAME` / `hsl import lerobot DIR`: datasets back into demonstrations."""

from __future__ import annotations

import sys


def add_parsers(formats) -> None:
    for fmt, what, src in (("minari", "a Minari dataset", "NAME"),
                           ("lerobot", "a LeRobot v3 dataset folder", "DIR")):
        p = formats.add_parser(
            fmt, help=f"{what} (action-level episodes) for a sketch's leaf skills",
            description=f"Turn {what} into demonstrations of the leaf skills of --program "
            "(skills whose every callee is an action): datasets hsl exported give back "
            "every step of those skills; others become one activation of --skill per "
            "episode, calling --action. Exit 0 when every episode imported, 1 otherwise.")
        p.add_argument("source", metavar=src)
        p.add_argument("--program", required=True, metavar="FILE", help="the sketch")
        p.add_argument("-o", "--out", required=True, metavar="DIR",
                       help="demonstration folder to add to (created if missing)")
        p.add_argument("--skill", metavar="NAME",
                       help="for datasets recorded elsewhere: the leaf skill that chose them")
        p.add_argument("--action", metavar="NAME",
                       help="for datasets recorded elsewhere: the action their rows are")
        p.add_argument("--robot", metavar="DIR", help="robot folder (default: bundled)")
        p.set_defaults(func=run)


def run(args) -> int:
    from ..check import check_file
    from ..datasets.episodes import rebuild
    from ..demos.format import save
    from ..errors import DataError
    program = check_file(args.program, args.robot)
    if args.format == "minari":
        from ..datasets.minari_io import read
    else:
        from ..datasets.lerobot_io import read
    episodes, voc = read(args.source, args.action)
    source = {"kind": f"{args.format} import", "dataset": str(args.source)}
    done, failed = 0, 0
    for ep in episodes:
        try:
            demo = rebuild(ep, voc, program.signatures, program.name, program.robot or "",
                           source, args.skill)
        except DataError as e:
            print(f"error: {e}", file=sys.stderr)
            failed += 1
            continue
        if demo.steps:
            save(args.out, demo.header, demo.steps)
            done += 1
    print(f"imported {done} episode{'s' * (done != 1)} into {args.out}"
          + (f"; {failed} could not be imported" if failed else ""))
    return 1 if failed else 0
