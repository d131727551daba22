"""`hsl import minari NAME` / `hsl import lerobot DIR`: datasets back into demonstrations."""

from __future__ import annotations

import sys


def add_parsers(formats) -> None:
    for fmt, what, src in (("minari", "a Minari dataset", "NAME"),
                           ("lerobot", "a LeRobot v3 dataset folder", "DIR")):
        p = formats.add_parser(
            fmt, help=f"{what} (action-level episodes) as demonstrations of a sketch",
            description=f"Turn {what} into demonstrations of --program. A dataset hsl "
            "exported gives back every recorded demonstration whole (every skill's steps, "
            "the header, the frames), for a sketch whose skills match; a dataset recorded "
            "elsewhere (observations and actions only) becomes one activation per episode of "
            "a leaf skill (--skill) calling one action (--action). Exit 0 when every episode "
            "imported, 1 otherwise.")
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


def _builder(args, program, voc):
    """episode, where -> Demo, for this dataset and sketch; UsageError when none can be made."""
    from ..datasets.rebuild import leaf_problem, rebuild, rebuild_leaf, sketch_problems
    from ..errors import DataError, UsageError
    source = {"kind": f"{args.format} import", "dataset": str(args.source)}
    if voc.hierarchical:
        problems = sketch_problems(voc, program.signatures)
        if problems:
            raise DataError(f"{args.source}: recorded with a different sketch "
                            f"({voc.program}): " + "; ".join(problems))
        if args.skill or args.action:
            print("hsl: the dataset carries its skill steps; --skill and --action are not "
                  "needed and not used", file=sys.stderr)
        return lambda ep, where: rebuild(ep, voc, source, where), voc.actions
    why = leaf_problem(program.signatures, args.skill, args.action, voc.widths)
    if why:
        raise UsageError(
            f"{args.source} was not exported by hsl: it holds no skill steps, only an "
            "observation and an action per row, so it can fill only a leaf skill that takes "
            "no arguments, returns nothing and calls actions only (one activation per "
            f"episode, calling one action at every row): {why}",
            option=() if args.skill and args.action else ("skill", "action"))
    return (lambda ep, where: rebuild_leaf(ep, program.signatures, args.skill, args.action,
                                           program.name, program.robot or "", source, where),
            [args.action])


def run(args) -> int:
    from ..check import check_file
    from ..datasets.pictures import save_frames
    from ..demos.format import save
    from ..errors import DataError
    program = check_file(args.program, args.robot)
    from ..datasets import lerobot_io, minari_io
    reader = minari_io if args.format == "minari" else lerobot_io
    episodes, voc = reader.read(args.source)
    build, actions = _builder(args, program, voc)
    done, failed = 0, 0
    for j, ep in enumerate(episodes):
        try:
            demo = build(ep, f"{args.source}: episode {j}")
            path = save(args.out, demo.header, demo.steps)
            if ep.frames is not None:
                save_frames(path, demo, ep.frames, actions)
        except DataError as e:
            print(f"error: {e}", file=sys.stderr)
            failed += 1
            continue
        done += 1
    print(f"imported {done} episode{'s' * (done != 1)} into {args.out}"
          + (f"; {failed} could not be imported" if failed else ""))
    return 1 if failed else 0
