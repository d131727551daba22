"""`hsl train PROGRAM TASK -o POLICY`: learn the sketch's RL holes by HAC (both levels at once)."""

from __future__ import annotations

import sys

from ..errors import UsageError
from ..rl.config import HacConfig

SETTINGS = ("batch", "updates", "warmup", "lr")  # options that set a HacConfig field


def add_parser(sub) -> None:
    p = sub.add_parser(
        "train",
        description="Train every hole of PROGRAM that has a 'reinforce' clause with "
        "Hierarchical Actor-Critic on TASK: hindsight action and goal transitions, subgoal "
        "testing, all levels at once, by default with the settings of the transfer paper's "
        "code (HAC's actor-critic above, HER's DDPG for the level that drives the robot), "
        "but for the subgoal level's normalised inputs and its actor's imitation of its own "
        "successful subgoals. "
        "Every --test-every episodes the greedy policy runs "
        "--test-episodes held-out episodes; the policy (-o) and a checkpoint (-o + "
        ".train.npz) are then written, so Ctrl-C or an error keeps the last ones. Needs the "
        "'rl' extra (pip install 'hsl[rl]'); running the policy (hsl run --policy) does not.")
    p.add_argument("program", metavar="PROGRAM", help="the sketch (.hsl)")
    p.add_argument("task", metavar="TASK", help="the task to train on")
    p.add_argument("-o", "--output", required=True, metavar="POLICY", help="policy file to write")
    p.add_argument("--episodes", type=int, default=1000, metavar="N",
                   help="training episodes in all (default 1000)")
    p.add_argument("--test-every", type=int, default=100, metavar="N",
                   help="test (and save) every N training episodes (default 100, the paper's)")
    p.add_argument("--test-episodes", type=int, default=100, metavar="N",
                   help="held-out test episodes per test (default 100, the paper's)")
    p.add_argument("--until", type=float, metavar="RATE",
                   help="stop once the test success rate reaches RATE (e.g. 0.9)")
    p.add_argument("--init", action="append", default=[], metavar="POLICY",
                   help="start skills from this policy, matched by name and signature "
                   "(repeatable): RL holes continue training (transfer), other holes are "
                   "filled by their learned models")
    p.add_argument("--init-skill", action="append", default=[], metavar="SKILL",
                   help="take only this skill from the --init policies (repeatable)")
    p.add_argument("--freeze", action="append", default=[], metavar="SKILL",
                   help="keep this RL skill (from --init) fixed")
    p.add_argument("--resume", action="store_true",
                   help="continue from the checkpoint next to -o")
    p.add_argument("--seed", type=int, default=0)
    # The training settings' defaults are HacConfig's (hsl.rl.config: the transfer paper's
    # code's settings), stated here from it; an option sets its field at every level.
    c = HacConfig()
    low = dict(c.action_level)
    p.add_argument("--batch", type=int,
                   help=f"minibatch of every level (default {c.batch}, the paper's code's)")
    p.add_argument("--updates", type=int,
                   help=f"gradient updates per level after each episode (default {c.updates})")
    p.add_argument("--warmup", type=int, metavar="N",
                   help="no updates of a level before its buffer holds N transitions; given, "
                   f"for every level (default {c.warmup}, and {low.get('warmup', c.warmup)} for "
                   "the level that drives the robot: it learns from its first episode)")
    p.add_argument("--lr", type=float,
                   help=f"Adam's learning rate, every level (default {c.lr:g})")
    p.add_argument("--robot", metavar="DIR", help="robot folder (default: the bundled one)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..check import check_file
    from ..robot import open_robot
    for name, v in (("--episodes", args.episodes), ("--test-every", args.test_every),
                    ("--test-episodes", args.test_episodes), ("--batch", args.batch),
                    ("--updates", args.updates), ("--warmup", args.warmup)):
        if v is not None and v < 1:
            raise UsageError(f"{name} must be at least 1")
    if args.lr is not None and not args.lr > 0:
        raise UsageError("--lr must be positive")
    program = check_file(args.program, args.robot)
    try:
        from ..rl.trainer import Trainer
        import jax  # noqa: F401
        import optax  # noqa: F401
    except ModuleNotFoundError as e:
        raise UsageError(f"hsl train needs the 'rl' extra ({e.name} is missing): "
                         "pip install 'hsl[rl]'") from None
    if program.manifest is None:
        raise UsageError(f"{args.program} declares no robot to train on")
    robot = open_robot(program.manifest.name, args.robot)
    say = None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    cfg = HacConfig().everywhere(**{k: getattr(args, k) for k in SETTINGS
                                    if getattr(args, k) is not None})
    try:
        tr = Trainer(program, args.task, robot, cfg, seed=args.seed, init=tuple(args.init),
                     init_skills=tuple(args.init_skill),
                     freeze=tuple(args.freeze), out=args.output, progress=say)
        if args.resume:
            tr.resume()
        res = tr.train(args.episodes, args.test_every, args.test_episodes, args.until)
    finally:
        robot.close()
    last = res.history[-1] if res.history else None
    if res.stopped == "interrupted":
        return 130
    print(f"{args.output}: {res.episodes} episodes" +
          (f", test success {100 * last['success']:.0f}%" if last else ""))
    return 0
