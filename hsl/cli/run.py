"""`hsl run PROGRAM TASK`: run a task on its robot, optionally tracing demonstrations."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..check import check_file
from ..demos.record import save_episode
from ..errors import UsageError
from ..interp import run_episode
from ..interp.codegen import compile_program
from ..robot import find_robot, load_adapter, load_manifest, user_code
from .flags import with_flags
from .progress import Progress


def add_parser(sub) -> None:
    p = sub.add_parser("run",
                       description="Run TASK of PROGRAM on the program's robot. Holes are "
                       "filled by --policy (learned models) or --teacher. Exit 0 when every "
                       "episode succeeds, 1 when any fails or errs, 2 on usage errors.")
    p.add_argument("program", metavar="PROGRAM")
    p.add_argument("task", metavar="TASK")
    p.add_argument("--robot", metavar="DIR", help="robot folder (default: the bundled robot "
                   "the program names)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0); "
                   "episode i uses seed+i")
    p.add_argument("--episodes", type=int, default=1, metavar="N")
    p.add_argument("--trace", metavar="DIR", help="record every episode as a demonstration "
                   "into the folder DIR")
    p.add_argument("--frames", action="store_true", help="with --trace: also record a small "
                   "picture after reset and after every action, next to each trace, for "
                   "'hsl view'")
    p.add_argument("--teacher", metavar="KIND", help="fill holes with a teacher: oracle or "
                   "keyboard (whatever the robot offers), or web: you, from a live page")
    p.add_argument("--teacher-option", action="append", default=[], metavar="KEY=VALUE",
                   help="option for the teacher, e.g. error_scale=0 (repeatable)")
    p.add_argument("--policy", metavar="FILE|URL", help="learned policy: a file from "
                   "'hsl learn', or a server URL from 'hsl serve'")
    p.add_argument("--learned", choices=["holes", "all"], default="holes",
                   help="'all' replaces coded bodies by their learned models too")
    p.add_argument("--render", metavar="FILE", help="record the first episode as .gif or .mp4")
    p.add_argument("--camera", metavar="NAME", help="with --render: the robot's camera to "
                   "record from (default: the robot's own choice for the task)")
    p.add_argument("--max-steps", type=int, metavar="N", help="skill-step budget per episode")
    p.add_argument("--max-depth", type=int, metavar="N", help="call-depth limit (default 10000)")
    p.add_argument("--json", action="store_true", help="print one JSON object per episode")
    p.add_argument("-q", "--quiet", action="store_true", help="print the summary only")
    _teaching_arguments(p)
    p.set_defaults(func=run)


def _teaching_arguments(p) -> None:
    g = p.add_argument_group("teaching in person (--teacher web, --teacher keyboard)")
    g.add_argument("--port", type=int, default=0, metavar="N", help="--teacher web: serve "
                   "the page on 127.0.0.1:N (default: a free port, printed)")
    g.add_argument("--suggest", metavar="TEACHER", help="--teacher web: show what this "
                   "teacher of the robot (e.g. oracle) would choose, next to the buttons")
    g.add_argument("--page-timeout", type=float, default=30.0, metavar="S", help="--teacher "
                   "web: end the run when the driving page has been closed this long (30 s)")
    g.add_argument("--push", metavar="URL", help="--teacher web: upload every finished "
                   "demonstration to a learning server (hsl serve) task URL; the token from "
                   "--token or $HSL_TOKEN")
    g.add_argument("--token", help="the learning server's API token for --push")
    g.add_argument("--viewer", action="store_true", help="--teacher keyboard: open MuJoCo's "
                   "passive viewer beside the terminal (needs a display)")


def _line(args, i: int, seed: int, ep, saved) -> str:
    """What ``hsl run`` prints for one episode: a JSON object with --json, else a sentence."""
    if args.json:
        return json.dumps({"episode": i, "seed": seed, **ep.outcome,
                           "trace": str(saved) if saved else None})
    status = "success" if ep.success else ("ERROR" if ep.error else "failure")
    line = (f"episode {i + 1}/{args.episodes} seed {seed}: {status} "
            f"({ep.n_steps} steps, {ep.n_actions} actions, "
            f"{ep.sim_time:.1f} s simulated in {ep.wall_time:.2f} s)")
    return line + (f" -> {saved}" if saved else "")


def _why(bar, robot) -> None:
    """The robot's reason why a failed episode's task is not done, when it gives one."""
    from ..teach.offer import failure_reason
    reason = failure_reason(robot)
    if reason:
        bar.write(f"  why: {reason}")


def _options(pairs: list[str]) -> dict:
    out = {}
    for pair in pairs:
        key, eq, value = pair.partition("=")
        if not eq or not key:
            raise UsageError(f"--teacher-option wants KEY=VALUE, got '{pair}'")
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def load_policy(ref: str, program):
    """A policy from a file or from a server (http/https URL)."""
    if ref.startswith(("http://", "https://")):
        from ..server.client import fetch_policy
        return fetch_policy(ref, program,
                            warn=lambda m: print(f"hsl: warning: {m}", file=sys.stderr))
    from ..learn import Policy
    return Policy.load(ref, program)


def run(args) -> int:
    if args.teacher == "web":
        return run_web(args)
    program, manifest = _program_and_robot(args)
    policy = load_policy(args.policy, program) if args.policy else None
    if args.learned == "all" and policy is None:
        raise UsageError("--learned all needs --policy")
    options = _options(args.teacher_option)
    robot = user_code(f"robot {manifest.name}: {manifest.adapter}", load_adapter(manifest),
                      manifest)
    robot = _with_viewer(args, robot)
    how = dict(teacher=args.teacher, policy=policy, learned_all=args.learned == "all",
               trace=bool(args.trace), max_steps=args.max_steps, max_depth=args.max_depth,
               teacher_options=options, compiled=compile_program(program))
    if args.frames and not args.trace:
        raise UsageError("--frames records pictures next to the traces: it needs --trace DIR")
    robot, grabber, recorder = _recording(args, robot)
    bar = Progress(args.episodes, "episodes", enabled=None if args.episodes > 1 else False)
    successes = failures = 0
    i = 0
    try:
        for i in range(args.episodes):
            ok = _episode(args, program, manifest, robot, recorder, grabber, how, i, bar)
            successes += ok
            failures += not ok
            bar.update(note=f"{successes} ok")
    except KeyboardInterrupt:
        bar.close()
        kept = f"; the {i} finished before it are saved in {args.trace}" if args.trace else ""
        print(f"hsl: interrupted during episode {i + 1}: its trace was not saved{kept}",
              file=sys.stderr)
        return 130
    finally:
        bar.close()
        robot.close()
    total = successes + failures
    # With --json, stdout holds only the JSON lines; the summary goes with the messages.
    print(f"{successes}/{total} episodes succeeded ({100.0 * successes / total:.0f}%)",
          file=sys.stderr if args.json else sys.stdout)
    return 0 if failures == 0 else 1


def _episode(args, program, manifest, robot, recorder, grabber, how: dict, i: int,
             bar) -> bool:
    """Run, save and report episode ``i``; whether it succeeded."""
    seed = args.seed + i
    first = recorder is not None and i == 0
    ep = run_episode(program, args.task, recorder.robot if first else robot, seed=seed, **how)
    if first:
        recorder.finish()
    saved = _save(args, program, ep, manifest, grabber) if args.trace else None
    if not args.quiet:
        bar.write(_line(args, i, seed, ep, saved))
    if ep.error is not None:
        print(with_flags(ep.error).render(), file=sys.stderr)
    elif not ep.success and not (args.quiet or args.json):
        _why(bar, robot)
    return bool(ep.success)


def _with_viewer(args, robot):
    """``robot`` shown in MuJoCo's passive viewer when --viewer asks for one."""
    if not args.viewer:
        return robot
    if args.teacher != "keyboard":
        raise UsageError("--viewer goes with --teacher keyboard (--teacher web shows the "
                         "robot in its page)")
    from ..teach.viewer import viewed
    return viewed(robot)


def _program_and_robot(args):
    """The checked program and its robot's manifest, refusing what cannot be run."""
    if args.episodes < 1:
        raise UsageError("--episodes must be at least 1")
    program = check_file(args.program, args.robot)
    if program.manifest is None:
        raise UsageError(f"{args.program} names no robot ('robot NAME' at the top)")
    if args.task not in program.tasks:
        from ..errors import did_you_mean
        hint = did_you_mean(args.task, program.tasks)
        raise UsageError(f"{args.program} has no task '{args.task}'"
                         + (f"; {hint}" if hint else f" (tasks: {', '.join(program.tasks)})"))
    manifest = load_manifest(find_robot(program.manifest.name, args.robot))
    if not manifest.runnable:
        raise UsageError(f"robot {manifest.name} has no adapter: it describes recorded data "
                         "and cannot be run")
    return program, manifest


def _recording(args, robot):
    """(robot, frame grabber, video recorder): the robot wrapped for --frames and --render."""
    grabber = recorder = None
    if args.frames:
        from ..demos.frames import FrameGrabber
        robot = grabber = FrameGrabber(robot)
    if args.render:
        from ..render import Recorder
        recorder = Recorder(robot, Path(args.render), camera=args.camera)
    elif args.camera:
        raise UsageError("--camera chooses the camera of --render FILE; give --render too")
    return robot, grabber, recorder


def _save(args, program, ep, manifest, grabber) -> Path:
    """Save an episode into --trace DIR, with its pictures under --frames."""
    extra = {"command": "hsl run"}
    if args.policy:  # who chose: the page says "policy FILE", not "teacher -"
        extra.update(policy=Path(args.policy).name if "://" not in args.policy else args.policy,
                     learned=args.learned)
    saved = save_episode(args.trace, program, ep, args.teacher, extra)
    if grabber is not None:
        from ..demos import frames
        frames.save(saved, grabber.frames,
                    frames.frame_steps(ep.steps, manifest.actions, len(grabber.frames)))
    return saved


DEFAULT_DEMOS = "demos"  # where --teacher web saves without --trace


def run_web(args, on_ready=None) -> int:
    """``hsl run --teacher web``: episodes taught from a live page; ``on_ready(url)`` is called
    once the page is served (tests)."""
    from ..teach.run import Kept, TeachOptions, teach
    from ..teach.session import TeacherLeft
    if args.render:
        raise UsageError("--teacher web shows the robot live; --render records videos of "
                         "unattended runs only")
    program, manifest = _program_and_robot(args)
    options = TeachOptions(
        task=args.task, episodes=args.episodes, seed=args.seed,
        policy=load_policy(args.policy, program) if args.policy else None,
        learned_all=args.learned == "all", max_steps=args.max_steps,
        max_depth=args.max_depth, suggest=args.suggest,
        teacher_options=_options(args.teacher_option), port=args.port,
        page_timeout=args.page_timeout)
    pusher = _pusher(args, program) if args.push else None
    args.trace = args.trace or DEFAULT_DEMOS
    robot = user_code(f"robot {manifest.name}: {manifest.adapter}", load_adapter(manifest),
                      manifest)
    kept: list = []

    def ready(url: str) -> None:
        print(f"teach {args.task} at {url}  (open it in a browser; Ctrl-C stops)", flush=True)
        if on_ready is not None:
            on_ready(url)

    def keep(done) -> Kept:
        saved = _save(args, program, done.ep, manifest, grabber)
        pushed = pusher(saved) if pusher else ""
        kept.append(saved)
        print(_line(args, done.episode, done.seed, done.ep, saved), flush=True)
        if done.ep.error is not None:
            print(with_flags(done.ep.error).render(), file=sys.stderr)
        elif done.reason:
            print(f"  why: {done.reason}", flush=True)
        return Kept(saved, pushed)
    try:
        robot, grabber, _ = _recording(args, robot)
        successes = teach(program, robot, options, keep, ready)
    except TeacherLeft:
        print(f"hsl: the page was closed during episode {len(kept) + 1}: its trace was not "
              f"saved; the {len(kept)} finished before it are saved in {args.trace}",
              file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"hsl: interrupted during episode {len(kept) + 1}: its trace was not saved; the "
              f"{len(kept)} finished before it are saved in {args.trace}", file=sys.stderr)
        return 130
    finally:
        robot.close()
    print(f"{successes}/{args.episodes} episodes succeeded "
          f"({100.0 * successes / args.episodes:.0f}%)")
    return 0 if successes == args.episodes else 1


def _pusher(args, program):
    """Upload a saved demonstration to the learning server's task (registered once)."""
    from ..errors import HslError
    from ..server.client import Client, split_task_url, token_from
    server, task = split_task_url(args.push)
    client = Client(server, token_from(args.token))
    source = Path(program.path).read_text(encoding="utf-8")
    registered = []

    def push(saved: Path) -> str:
        try:
            if not registered:
                client.register(task, source, Path(program.path).name, args.task)
                registered.append(task)
            r = client.upload(task, saved.read_text(encoding="utf-8"))
        except HslError as e:  # the demonstration is saved here all the same
            print(f"hsl: --push: {e.message}", file=sys.stderr)
            return f"not pushed: {e.message}"

        what = "already on" if r.get("duplicate") else "pushed to"
        return f"{what} {server} task {task} as demonstration {r.get('number')}"
    return push
