"""The web teacher: a person fills the holes from a page (hsl.teach.server) that shows the robot.

Every step of a hole asks the page: the frame of every camera, the call stack, the skill's
Fig. 2 inputs, its callees with pre-filled arguments and, with a suggesting teacher, what
that teacher would choose.  The answer is an ordinary operation, so the machine records the
step exactly as it records an oracle's or a keyboard teacher's.
"""

from __future__ import annotations

import io
import itertools
import math
import time
from typing import Any

from ..check.program import Program
from ..interp.bodies import Bodies, CodedActivation, CodedBody
from ..errors import HslRuntimeError
from ..robot import Body, user_code
from ..signature import BOOL, REAL, is_bool
from .offer import by_name, field_json, prefilled, teleop_of
from .session import Session

FRAME_SIZE = (480, 360)
FRAME_EVERY = 0.1  # s: frames while coded skills run are drawn at most this often
_ids = itertools.count(1)


def jpeg(image) -> bytes:
    from PIL import Image
    buf = io.BytesIO()
    Image.fromarray(image).save(buf, "JPEG", quality=85)
    return buf.getvalue()


class Stack:
    """The call stack as the page shows it: one (skill, args, kind) per activation."""

    def __init__(self):
        self.frames: list[tuple[str, tuple, str]] = []

    def push(self, skill: str, args: tuple, kind: str) -> None:
        self.frames.append((skill, tuple(args), kind))

    def pop(self) -> None:
        if self.frames:
            self.frames.pop()


class _TrackedCoded(CodedActivation):
    """A coded activation that tells the stack when its body returns."""

    __slots__ = ("stack",)

    def __init__(self, compiled, args, stack: Stack):
        super().__init__(compiled, args)
        self.stack = stack
        inner = self.gen.send

        def send(value):
            op = inner(value)
            if op[0] is None:
                stack.pop()
            return op
        self.send = send


class _Tracked:
    """Any body, its activations pushed on and popped off the page's stack."""

    def __init__(self, name: str, body, kind: str, stack: Stack):
        self.name, self.body, self.kind, self.stack = name, body, kind, stack

    def start(self, args: tuple):
        self.stack.push(self.name, args, self.kind)
        if isinstance(self.body, CodedBody):
            return _TrackedCoded(self.body.compiled, args, self.stack)
        return _TrackedStep(self.body.start(args), self.stack)


class _TrackedStep:
    def __init__(self, act, stack: Stack):
        self.act, self.stack = act, stack

    def step(self, cnt, prev, ret):
        op = self.act.step(cnt, prev, ret)
        if isinstance(op, tuple) and op and op[0] is None:
            self.stack.pop()
        return op


def tracked(bodies: Bodies, stack: Stack) -> Bodies:
    """``bodies`` with every activation on ``stack``, same kinds (coded stays coded)."""
    table: dict[str, Body] = {n: _Tracked(n, b, bodies.kind(n), stack)
                              for n, b in bodies.table.items()}
    return Bodies(bodies.program, table, dict(bodies.kinds), bodies.has_teacher,
                  bodies.has_policy)


class Live:
    """The robot, publishing a frame after its actions while the interpreter runs."""

    def __init__(self, robot, teacher: "WebTeacher"):
        self._robot, self._teacher = robot, teacher

    def __getattr__(self, name):
        return getattr(self._robot, name)

    def act(self, name, args):
        out = self._robot.act(name, args)
        self._teacher.acted(name, args, out)
        return out


class WebTeacher:
    """Bodies for every hole; one per episode.  ``suggest`` is a teacher (or None) whose
    choice the page shows next to the buttons."""

    def __init__(self, session: Session, program: Program, robot, info: dict,
                 suggest=None, suggest_name: str = ""):
        self.session, self.program, self.robot = session, program, robot
        self.info = info  # episode facts for the page: task, seed, episode, episodes
        self.suggest, self.suggest_name = suggest, suggest_name
        self.teleop = teleop_of(robot)
        self.stack = Stack()
        self.enums = {k: tuple(v) for k, v in program.enums.items()}
        self.frames: dict[str, bytes] = {}
        self.frame_no = 0
        self.dirty = True
        self.last_drawn = -math.inf
        self.last: dict | None = None  # the latest choice, with the returns it got
        self.cameras = [c if c is not None else "default" for c in self.teleop.cameras]

    # ------------------------------------------------------------ Teacher protocol
    def body(self, skill: str):
        return _WebBody(self, skill)

    # ------------------------------------------------------------ frames and state
    def draw(self, force: bool = False) -> None:
        """Render the cameras some tab shows (the first one at least) when the world
        changed since the last frames, or one of them has none yet."""
        wanted = set(self.session.cameras()) | {self.cameras[0]}
        if not (self.dirty or force or wanted - set(self.frames)):
            return
        out = {}
        for cam, name in zip(self.teleop.cameras, self.cameras):
            if name not in wanted:
                continue
            img = user_code(f"robot {self.program.robot}: render()", self.robot.render,
                            *FRAME_SIZE, camera=cam)
            out[name] = jpeg(img)
        self.frames = out
        self.frame_no += 1
        self.dirty = False
        self.last_drawn = time.perf_counter()

    def base_state(self, phase: str) -> dict[str, Any]:
        return {**self.info, "phase": phase, "cameras": self.cameras, "frame": self.frame_no,
                "stack": [self.call_json(s, a) for s, a, _ in self.stack.frames],
                "kinds": [k for _, _, k in self.stack.frames], "last": self.last,
                "suggesting": self.suggest_name}

    def call_json(self, skill: str, args: tuple) -> dict:
        sig = self.program.skills[skill].sig
        return {"skill": skill, "args": self.values(sig.params, args)}

    def values(self, fields, values) -> list[dict]:
        return [{**field_json(f, self.enums), "value": v} for f, v in zip(fields, values)]

    def acted(self, name: str, args: tuple, ret: tuple) -> None:
        """After an action: a new frame for watchers, at most every FRAME_EVERY seconds."""
        self.dirty = True
        if time.perf_counter() - self.last_drawn >= FRAME_EVERY:
            self.draw()
            self.session.publish({**self.base_state("busy"), "acting": name},
                                 self.frames)

    def ask(self, question: dict) -> dict:
        """Publish ``question`` and return the driver's message."""
        self.draw()
        self.session.publish({**self.base_state("ask"), "ask": question,
                              "ask_v": question["id"]}, self.frames)
        return self.session.receive()


class _WebBody:
    def __init__(self, teacher: WebTeacher, skill: str):
        self.t, self.skill = teacher, skill

    def start(self, args: tuple):
        return _Asking(self.t, self.skill, tuple(args))


class _Asking:
    """One activation of a hole: each step asks the page."""

    def __init__(self, t: WebTeacher, skill: str, args: tuple):
        self.t, self.skill, self.args = t, skill, args
        self.sig = t.program.skills[skill].sig
        self.hint = None
        if t.suggest is not None:
            body = user_code(f"the {t.suggest_name} teacher", t.suggest.body, skill)
            self.hint = user_code(f"the {t.suggest_name} teacher", body.start, args) \
                if body is not None else None
        t.teleop.end_jogs()
        self.chosen: tuple | None = None

    def step(self, cnt: int, prev, ret):
        t = self.t
        if self.chosen is not None and t.last is not None:
            t.last = {**t.last, "ret": t.values(self._ret_fields(prev), ret)}
        error, qid = "", next(_ids)  # one question per step, however often it is redrawn
        try:
            suggestion = self._suggestion(cnt, prev, ret)
        except HslRuntimeError as e:  # the hint's failure is no reason to end your episode
            suggestion, error = None, f"no hint: {e.message}"
        while True:
            q = self._question(qid, cnt, prev, ret, suggestion, error)
            msg = t.ask(q)
            error = ""
            kind = msg.get("kind")
            try:
                if kind == "choose":
                    op = self._op(msg)
                    break
                if kind == "jog":
                    t.teleop.jog(str(msg.get("callee")), int(msg.get("axis", -1)),
                                 int(msg.get("steps", 0)))
                    t.dirty = True
                elif kind == "undo":
                    t.teleop.undo_jog(str(msg.get("callee")))
                    t.dirty = True
            except (ValueError, TypeError) as e:
                error = str(e)
        t.teleop.end_jogs()
        self.chosen = op
        fields = self.sig.returns if op[0] is None else self.sig.called(op[0]).params
        t.last = {"skill": self.skill, "op": op[0], "args": t.values(fields, op[1]), "ret": None}
        t.session.publish({**t.base_state("busy"), "acting": op[0] or "return"})
        return op

    def _ret_fields(self, prev):
        c = self.sig.callee(prev) if prev else None
        return c.returns if c is not None else ()

    def _suggestion(self, cnt, prev, ret) -> dict | None:
        if self.hint is None:
            return None
        op = user_code(f"the {self.t.suggest_name} teacher", self.hint.step, cnt, prev, ret)
        name, args = op[0], tuple(op[1])
        return {"op": name, "args": list(args)}

    def _question(self, qid: int, cnt, prev, ret, suggestion, error) -> dict:
        t, sig = self.t, self.sig
        calls = []
        for c in sig.calls:
            spec = t.robot.manifest.actions.get(c.name) if c.kind == "action" else None
            ranges = [(a.min, a.max) for a in spec.args] if spec else None
            offered = t.teleop.prefill(self.skill, self.args, c.name)
            named = by_name(c.params, (self._ret_fields(prev), ret), (sig.params, self.args))
            values = prefilled(c.params, offered, named, t.enums, ranges)
            jog = t.teleop.jog_axes(c.name)
            jogged = t.teleop.jogged(c.name) if jog else None
            if jogged is not None:
                values = list(jogged[0])
            params = [{**field_json(f, t.enums, *(ranges[k] if ranges else ())), "value": v}
                      for k, (f, v) in enumerate(zip(c.params, values))]
            calls.append({"name": c.name, "kind": c.kind, "params": params,
                          "sensing": t.teleop.is_sensing(c), "jogged": jogged is not None,
                          "jog": [{"arg": a.arg, "step": a.step, "unit": a.unit,
                                   "label": a.label, "keys": list(a.keys)} for a in jog]})
        named = by_name(sig.returns, (self._ret_fields(prev), ret), (sig.params, self.args))
        rets = prefilled(sig.returns, None, named, t.enums)
        return {"id": qid, "skill": self.skill, "args": t.values(sig.params, self.args),
                "cnt": cnt, "prev": prev, "ret": t.values(self._ret_fields(prev), ret),
                "calls": calls, "returns": t.values(sig.returns, rets),
                "suggest": suggestion, "error": error,
                "readings": [[n, v, u] for n, v, u in t.teleop.readings(self.skill, self.args)],
                "marks": [m.__dict__ for m in t.teleop.marks(self.skill, self.args)]}

    def _op(self, msg: dict) -> tuple:
        """The operation the driver chose, checked as the machine would check it."""
        name = msg.get("op")
        values = msg.get("args")
        if not isinstance(values, list):
            raise ValueError("the arguments must be a list")
        if name is None:
            return (None, check_values(self.sig.returns, values, self.t.enums, None))
        callee = self.sig.callee(str(name))
        if callee is None:
            raise ValueError(f"{self.skill} cannot call {name}")
        if msg.get("jogged"):
            done = self.t.teleop.jogged(callee.name)
            if done is None:
                raise ValueError(f"nothing was jogged for {callee.name}")
            return (callee.name, tuple(done[0]), tuple(done[1]))
        spec = self.t.robot.manifest.actions.get(callee.name) if callee.kind == "action" \
            else None
        ranges = [(a.min, a.max) for a in spec.args] if spec else None
        return (callee.name, check_values(callee.params, values, self.t.enums, ranges))


def check_values(fields, values: list, enums: dict, ranges) -> tuple:
    """A person's values for ``fields``: numbers finite and in range, enums members."""
    from ..units import show
    if len(values) != len(fields):
        raise ValueError(f"expected {len(fields)} values, got {len(values)}")
    out = []
    for k, (f, v) in enumerate(zip(fields, values)):
        if f.type == REAL:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{f.name} must be a number")
            lo, hi = ranges[k] if ranges else (-math.inf, math.inf)
            if not lo <= v <= hi:
                raise ValueError(f"{f.name} = {show(v, f.unit)} is outside "
                                 f"[{show(lo, f.unit)}, {show(hi, f.unit)}]")
            out.append(float(v))
        elif f.type == BOOL:
            if not is_bool(v):
                raise ValueError(f"{f.name} must be 0 or 1")
            out.append(float(v))
        else:
            if v not in enums.get(f.type, ()):
                raise ValueError(f"{f.name} must be one of {', '.join(enums.get(f.type, ()))}")
            out.append(v)
    return tuple(out)
