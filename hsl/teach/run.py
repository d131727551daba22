"""Episodes taught from a live page on loopback: :func:`teach`, the one entry point.

The interpreter runs on the caller's (the main) thread, as for every other teacher, so the robot
and its renderers are only ever touched there; the page's server answers from its own threads.
Saving, uploading and telling the person what happened are the caller's (``keep``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import UsageError
from ..interp import choose_bodies, run_episode
from ..interp.codegen import compile_program
from ..robot import Robot, Teacher
from .offer import failure_reason
from .server import TeachServer
from .session import Session
from .web import Live, WebTeacher, tracked

if TYPE_CHECKING:
    from ..check.program import Program
    from ..interp.machine import Episode
    from ..learn import Policy


@dataclass(frozen=True)
class TeachOptions:
    """What :func:`teach` runs, what fills the holes the person does not, and the page."""

    task: str
    episodes: int = 1
    seed: int = 0  # episode i uses seed + i
    policy: Policy | None = None
    learned_all: bool = False  # the policy's models replace coded bodies too
    max_steps: int | None = None
    max_depth: int | None = None
    suggest: str | None = None  # a teacher of the robot whose choices the page shows
    teacher_options: Mapping[str, object] = field(default_factory=dict)  # for ``suggest``
    port: int = 0  # 0: a free port
    page_timeout: float = 30.0  # s the driving page may be gone before the run ends


@dataclass(frozen=True)
class Finished:
    """An episode at its end: what ``keep`` saves."""

    episode: int  # from 0
    seed: int
    ep: Episode
    reason: str  # why it failed ("" when it succeeded): the error's message or the robot's


@dataclass(frozen=True)
class Kept:
    """Where ``keep`` saved an episode, and what uploading it said ("" when not uploaded)."""

    path: Path | None = None
    pushed: str = ""


@dataclass
class _Suggest:
    """A robot teacher made per episode, after reset, whose choices the page shows."""

    robot: Robot
    kind: str
    seed: int | None
    options: Mapping[str, object]
    made: Teacher | None = None

    def body(self, skill: str):
        if self.made is None:
            self.made = self.robot.teacher(self.kind, seed=self.seed, **self.options)
        return self.made.body(skill)


def _suggest_kind(kind: str | None, manifest) -> str | None:
    if kind is None:
        return None
    if kind in ("web", "keyboard") or kind not in manifest.teachers:
        offered = [t for t in manifest.teachers if t != "keyboard"]
        raise UsageError(f"robot {manifest.name} has no such teacher to ask (it has: "
                         f"{', '.join(offered) or 'none'}): {kind}", option="suggest")
    return kind


def _serve(session: Session, title: str, port: int) -> TeachServer:
    try:
        return TeachServer(session, title, port=port).start()
    except OSError as e:
        raise UsageError(f"cannot serve the page on port {port} ({e.strerror})",
                         option="port") from None


def teach(program: Program, robot: Robot, options: TeachOptions,
          keep: Callable[[Finished], Kept], on_ready: Callable[[str], None] | None = None
          ) -> int:
    """Run ``options.episodes`` episodes of ``options.task`` on ``robot``, the holes filled by
    a person from a page on 127.0.0.1; the number that succeeded.  ``on_ready(url)`` is called
    once the page is served, ``keep`` after each episode, before the page shows its end.

    Raises UsageError (naming its option) before anything is served, and
    :class:`~hsl.teach.session.TeacherLeft` when the driving page has been gone for
    ``options.page_timeout``.  The caller closes ``robot``."""
    suggest = _suggest_kind(options.suggest, robot.manifest)
    compiled = compile_program(program)
    session = Session(options.page_timeout)
    server = _serve(session, f"{Path(program.path).name} {options.task}", options.port)
    try:
        if on_ready is not None:
            on_ready(server.url)
        successes = 0
        for i in range(options.episodes):
            successes += _episode(program, robot, options, session, compiled, suggest, keep, i)
        return successes
    finally:
        server.stop()


def _episode(program, robot, options: TeachOptions, session: Session, compiled,
             suggest: str | None, keep, i: int) -> bool:
    """Episode ``i`` taught, kept and shown at its end; whether it succeeded."""
    seed = options.seed + i
    info = {"program": program.name, "task": options.task, "seed": seed, "episode": i,
            "episodes": options.episodes}
    hint = _Suggest(robot, suggest, seed, options.teacher_options) if suggest else None
    teacher = WebTeacher(session, program, robot, info, hint, f"{suggest} teacher")
    bodies = choose_bodies(program, teacher=teacher, policy=options.policy,
                           learned_all=options.learned_all, compiled=compiled)
    ep = run_episode(program, options.task, Live(robot, teacher), seed=seed,
                     bodies=tracked(bodies, teacher.stack), trace=True,
                     max_steps=options.max_steps, max_depth=options.max_depth)
    reason = _reason(ep, robot)
    kept = keep(Finished(i, seed, ep, reason))
    if ep.error is not None:  # as ``keep`` showed it (a command line adds the option's flag)
        reason = ep.error.message
    result = {"success": ep.success, "reason": reason,
              "path": str(kept.path) if kept.path else "", "steps": ep.n_steps,
              "actions": ep.n_actions, "pushed": kept.pushed}
    teacher.dirty = True
    _episode_end(session, teacher, result, last=i + 1 == options.episodes)
    return bool(ep.success)


def _reason(ep: Episode, robot) -> str:
    if ep.error is not None:
        return ep.error.message
    if not ep.success:
        return failure_reason(robot) or "the robot's success test says the task is not done"
    return ""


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
