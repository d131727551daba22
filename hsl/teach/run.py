"""`hsl run PROGRAM TASK --teacher web`: episodes taught from a live page on loopback.

The interpreter runs on this (the main) thread, as for every other teacher, so the robot and
its renderers are only ever touched here; the page's server answers from its own threads.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

from ..errors import HslError, HslRuntimeError, UsageError
from ..interp import choose_bodies, run_episode
from ..interp.codegen import compile_program
from ..robot import Robot, Teacher, load_adapter, user_code
from .cli import DEFAULT_DEMOS
from .offer import failure_reason
from .server import TeachServer
from .session import Session, TeacherLeft
from .web import Live, WebTeacher, tracked


@dataclass
class _Suggest:
    """A robot teacher made per episode, after reset, whose choices the page shows."""

    robot: Robot
    kind: str
    seed: int | None
    options: dict
    made: Teacher | None = None

    def body(self, skill: str):
        if self.made is None:
            self.made = self.robot.teacher(self.kind, seed=self.seed, **self.options)
        return self.made.body(skill)


def _suggest_kind(args, manifest) -> str | None:
    kind = args.suggest
    if kind is None:
        return None
    if kind in ("web", "keyboard") or kind not in manifest.teachers:
        offered = [t for t in manifest.teachers if t != "keyboard"]
        raise UsageError(f"--suggest {kind}: robot {manifest.name} has no such teacher to ask "
                         f"(it has: {', '.join(offered) or 'none'})")
    return kind


def _server(args, session: Session, title: str) -> TeachServer:
    try:
        return TeachServer(session, title, port=args.port).start()
    except OSError as e:
        raise UsageError(f"--port {args.port}: cannot serve there ({e.strerror})") from None


def _result(ep, robot, saved, pushed: str) -> dict:
    reason = ""
    if ep.error is not None:
        reason = ep.error.message
    elif not ep.success:
        reason = failure_reason(robot) or "the robot's success test says the task is not done"
    return {"success": ep.success, "reason": reason, "path": str(saved) if saved else "",
            "steps": ep.n_steps, "actions": ep.n_actions, "pushed": pushed}


def run_web(args, on_ready=None) -> int:
    """Run the episodes; ``on_ready(url)`` is called once the page is served (tests)."""
    from ..cli import run as cli_run
    if args.render:
        raise UsageError("--teacher web shows the robot live; --render records videos of "
                         "unattended runs only")
    program, manifest = cli_run._program_and_robot(args)
    policy = cli_run.load_policy(args.policy, program) if args.policy else None
    options = cli_run._options(args.teacher_option)
    suggest = _suggest_kind(args, manifest)
    pusher = _pusher(args, program) if args.push else None
    args.trace = args.trace or DEFAULT_DEMOS
    compiled = compile_program(program)
    session = Session(args.page_timeout)
    server = _server(args, session, f"{Path(args.program).name} {args.task}")
    try:
        robot = user_code(f"robot {manifest.name}: {manifest.adapter}",
                          load_adapter(manifest), manifest)
    except BaseException:
        server.stop()
        raise
    robot, grabber, _ = cli_run._recording(args, robot)
    print(f"teach {args.task} at {server.url}  (open it in a browser; Ctrl-C stops)",
          flush=True)
    if on_ready is not None:
        on_ready(server.url)
    successes = i = 0
    try:
        for i in range(args.episodes):
            seed = args.seed + i
            info = {"program": program.name, "task": args.task, "seed": seed, "episode": i,
                    "episodes": args.episodes}
            hint = _Suggest(robot, suggest, seed, options) if suggest else None
            teacher = WebTeacher(session, program, robot, info, hint, f"{suggest} teacher")
            bodies = choose_bodies(program, teacher=teacher, policy=policy,
                                   learned_all=args.learned == "all", compiled=compiled)
            ep = run_episode(program, args.task, Live(robot, teacher), seed=seed,
                             bodies=tracked(bodies, teacher.stack), trace=True,
                             max_steps=args.max_steps, max_depth=args.max_depth)
            saved = cli_run._save(args, program, ep, manifest, grabber)
            pushed = pusher(saved) if pusher else ""
            successes += ep.success
            print(cli_run._line(args, i, seed, ep, saved), flush=True)
            if ep.error is not None:
                print(cli_run.with_flags(ep.error).render(), file=sys.stderr)
            result = _result(ep, robot, saved, pushed)
            if result["reason"] and ep.error is None:
                print(f"  why: {result['reason']}", flush=True)
            teacher.dirty = True
            _episode_end(session, teacher, result, last=i + 1 == args.episodes)
    except HslRuntimeError as e:
        raise cli_run.with_flags(e) from None
    except TeacherLeft:
        print(f"hsl: the page was closed during episode {i + 1}: its trace was not saved; "
              f"the {i} finished before it are saved in {args.trace}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"hsl: interrupted during episode {i + 1}: its trace was not saved; the {i} "
              f"finished before it are saved in {args.trace}", file=sys.stderr)
        return 130
    finally:
        server.stop()
        robot.close()
    print(f"{successes}/{args.episodes} episodes succeeded "
          f"({100.0 * successes / args.episodes:.0f}%)")
    return 0 if successes == args.episodes else 1


_END_IDS = iter(range(-1, -10**9, -1))  # end screens' question ids: apart from the asks'


def _episode_end(session: Session, teacher: WebTeacher, result: dict, last: bool) -> None:
    """Show the episode's end; wait for 'Next episode', or (after the last) until the page
    has seen it, then say the run is over."""
    ask_v = next(_END_IDS)
    state = {**teacher.base_state("end"), "stack": [], "kinds": [], "result": result,
             "ask_v": None if last else ask_v}
    if last:
        v = session.publish({**state, "phase": "over",
                             "summary": "The run is over; this page can be closed."},
                            teacher.frames)
        session.wait_seen(v, limit=min(5.0, session.timeout))
        return
    while True:
        teacher.draw()
        session.publish(state, teacher.frames)
        if session.receive().get("kind") == "next":
            return


def _pusher(args, program):
    """Upload a saved demonstration to the learning server's task (registered once)."""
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

