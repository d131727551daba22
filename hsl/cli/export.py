"""`hsl export minari|lerobot DEMOS -o NAME`: demonstrations as action-level datasets."""

from __future__ import annotations

import sys


def add_parser(sub) -> None:
    p = sub.add_parser("export",
                       description="Flatten a demonstration set into one row per robot "
                       "action (observation, action, reward, termination, the frames 'hsl run "
                       "--frames' recorded), keeping the hierarchy (skill stack, step "
                       "counters, every skill step) as extra fields. See docs/export.md.")
    formats = p.add_subparsers(dest="format", metavar="FORMAT", required=True)
    m = formats.add_parser("minari", help="a Minari dataset (gymnasium's offline-RL format)",
                           description="Create Minari dataset NAME under "
                           "$MINARI_DATASETS_PATH (default ~/.minari/datasets).")
    m.add_argument("demos", metavar="DEMOS", help="demonstration folder (.jsonl files)")
    m.add_argument("-o", "--out", required=True, metavar="NAME",
                   help="dataset id, e.g. hsl/clear_table-v0")
    m.add_argument("--env", metavar="ID", help="gymnasium environment id to record "
                   "(default: the robot manifest's 'gymnasium' entry, if any)")
    le = formats.add_parser("lerobot", help="a LeRobot dataset (v3.0: parquet + JSON)",
                            description="Write a LeRobot v3.0 dataset into folder DIR.")
    le.add_argument("demos", metavar="DEMOS", help="demonstration folder (.jsonl files)")
    le.add_argument("-o", "--out", required=True, metavar="DIR", help="dataset folder")
    for q in (m, le):
        q.add_argument("--task", metavar="NAME", help="only demonstrations of this task")
        q.add_argument("--robot", metavar="DIR", help="robot folder (default: bundled)")
        q.add_argument("--no-frames", action="store_true",
                       help="leave out the frames recorded with the demonstrations")
        q.set_defaults(func=run)


def _gym_env(args, robot: str, task: str):
    """--env, else the manifest's `gymnasium` entry (one environment, or one per task), else
    the environment a gym-kind robot runs the task in."""
    if getattr(args, "env", None):
        return args.env
    from ..errors import HslError
    from ..robot import find_robot, load_manifest
    try:
        folder = find_robot(robot, args.robot)
        extra = load_manifest(folder).extra
    except HslError:
        return None  # a robot not installed here: no environment to record
    env = extra.get("gymnasium")
    if env is None and extra.get("kind") == "gym":
        return _gym_kind_env(extra.get("gym") or {}, folder, task)
    if isinstance(env, dict) and "id" not in env:
        env = env.get(task)
    return env


def _gym_kind_env(section: dict, folder, task: str):
    """A gym robot's environment of ``task`` (its manifest's `gym: tasks:`), as ``module:id``
    when the folder's registering module has a name a fresh process can import: that of a
    bundled robot, ``hsl.robots.NAME.MODULE``."""
    from pathlib import Path

    from ..bundled import ROBOTS_PACKAGE, robots_dir
    entry = (section.get("tasks") or {}).get(task)
    if not isinstance(entry, dict) or not entry.get("env"):
        return None
    env = {"id": str(entry["env"]), "kwargs": dict(entry.get("kwargs") or {})}
    imports = list(section.get("imports") or ())
    if imports and robots_dir() is not None and Path(folder).resolve().parent == robots_dir():
        env["id"] = f"{ROBOTS_PACKAGE}.{Path(folder).name}.{Path(imports[0]).stem}:{env['id']}"
    return env


def run(args) -> int:
    from ..datasets.episodes import flatten, vocabulary
    from ..datasets.pictures import set_frames
    from ..demos.format import load_set
    from ..errors import UsageError
    demos = load_set(args.demos, task=args.task)
    if not demos:
        raise UsageError(f"{args.demos}: no demonstrations (.jsonl files)")
    programs = {d.header.signature_hash for d in demos}
    if len(programs) > 1:
        raise UsageError(f"{args.demos}: demonstrations of {len(programs)} different sketches; "
                         "export one sketch's at a time (--task)")
    voc = vocabulary(demos)
    episodes = [flatten(d, voc) for d in demos]
    for ep, frames in zip(episodes, set_frames(demos, voc.actions, not args.no_frames)):
        ep.frames = frames
    rows = sum(e.n for e in episodes)
    if args.format == "minari":
        from ..datasets import minari_io
        where = minari_io.write(args.out, episodes, voc,
                                gym_env=_gym_env(args, demos[0].header.robot,
                                                 demos[0].header.task),
                                description=f"hsl demonstrations of {voc.program}")
    else:
        from ..datasets import lerobot_io
        where = lerobot_io.write(args.out, episodes, voc)
    pictures = " with frames" if episodes[0].frames is not None else ""
    print(f"exported {len(episodes)} episodes ({rows:,} actions){pictures} to {where}",
          file=sys.stderr)
    return 0
