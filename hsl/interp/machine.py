"""The call-stack machine: drives every skill one step at a time (HIL-MT Fig. 2) against a robot.

Entry point: :func:`run_episode`.  Frames live on an explicit list, so recursion depth in a
program is bounded by ``max_depth``, never by Python's recursion limit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

from ..check.program import Program, SkillInfo
from ..demos.format import Step
from ..errors import HslError, HslRuntimeError, StackEntry
from ..robot import ActionError, Body, EpisodeEnd, Robot
from .bodies import Bodies, CodedActivation, choose_bodies

DEFAULT_MAX_DEPTH = 10_000
RANGE_SLACK = 1e-9  # relative: values this close outside an action's range are clipped


@dataclass
class Episode:
    """The outcome of one run of a task."""

    task: str
    seed: int | None
    success: bool
    steps: list[Step]
    n_steps: int
    n_actions: int
    wall_time: float
    sim_time: float
    returned: tuple = ()
    error: HslRuntimeError | None = None
    kinds: dict[str, str] = field(default_factory=dict)  # skill -> coded/teacher/learned

    @property
    def outcome(self) -> dict:
        out = {"success": self.success, "steps": self.n_steps, "actions": self.n_actions,
               "wall_time": round(self.wall_time, 4), "sim_time": round(self.sim_time, 4)}
        if self.error is not None:
            out["error"] = self.error.message
        return out


class _Frame:
    __slots__ = ("skill", "info", "args", "cnt", "prev", "ret", "act", "coded", "calls",
                 "kind")

    def __init__(self, skill, info, args, act, coded, calls, kind):
        self.skill = skill
        self.info = info
        self.args = args
        self.cnt = 0
        self.prev = None
        self.ret = ()
        self.act = act
        self.coded = coded
        self.calls = calls
        self.kind = kind


def _entry(program: Program, f: _Frame) -> StackEntry:
    line = f.act.line() if f.coded else f.info.decl.span.line
    label = f.skill if f.coded else f"{f.skill} [{f.kind}]"
    return StackEntry(label, f.args, program.path, line)


def _check_values(values, fields, what: str) -> tuple:
    """Type-check values crossing a frame boundary from a non-coded body or a robot."""
    if not isinstance(values, tuple):
        values = tuple(values)
    if len(values) != len(fields):
        raise HslRuntimeError(f"{what}: expected {len(fields)} values, got {len(values)}")
    out = []
    for v, f in zip(values, fields):
        if f.type == "real":
            try:
                x = float(v)
            except (TypeError, ValueError):
                raise HslRuntimeError(f"{what}: '{f.name}' must be a number, got {v!r}") from None
            if not math.isfinite(x):
                raise HslRuntimeError(f"{what}: '{f.name}' is {x}, not a finite number")
            out.append(x)
        else:
            out.append(v)
    return tuple(out)


def _check_enums(values, fields, enums, what: str) -> None:
    for v, f in zip(values, fields):
        if f.type != "real" and v not in enums.get(f.type, ()):
            raise HslRuntimeError(f"{what}: '{f.name}' must be a member of {f.type}, got {v!r}")


def run_episode(program: Program, task: str, robot: Robot, *, seed: int | None = 0,
                teacher=None, policy=None, learned_all: bool = False, trace: bool = True,
                max_steps: int | None = None, max_depth: int | None = None,
                bodies: Bodies | None = None, teacher_options: dict | None = None,
                compiled=None) -> Episode:
    """Run ``task`` of ``program`` once on ``robot``; errors end the episode, never raise
    (except usage errors such as an unknown task, raised before anything runs)."""
    if task not in program.tasks:
        from ..errors import UsageError, did_you_mean
        hint = did_you_mean(task, program.tasks)
        raise UsageError(f"{program.path} has no task '{task}'"
                         + (f"; {hint}" if hint else
                            f" (tasks: {', '.join(program.tasks) or 'none'})"))
    spec = program.tasks[task]
    manifest = robot.manifest
    if max_steps is None:
        t = manifest.tasks.get(task) if manifest else None
        max_steps = t.max_steps if t else 100_000
    max_depth = DEFAULT_MAX_DEPTH if max_depth is None else max_depth
    t0 = time.perf_counter()
    robot.reset(task, seed)
    if isinstance(teacher, str):
        teacher = robot.teacher(teacher, seed=seed, **(teacher_options or {}))
    if bodies is None:
        bodies = choose_bodies(program, teacher=teacher, policy=policy, learned_all=learned_all,
                               compiled=compiled)
    actions = manifest.actions
    enums = program.enums
    skills = program.skills
    steps: list[Step] = []
    record = steps.append
    n_steps = n_actions = 0
    stack: list[_Frame] = []
    returned: tuple = ()
    error: HslRuntimeError | None = None

    # Per skill, everything a push needs, looked up once per episode.
    table = {}
    for name, info in skills.items():
        body = bodies.get(name)
        kind = bodies.kind(name)
        table[name] = (info, body, kind == "coded", {c.name: c for c in info.sig.calls}, kind)

    def push(name: str, args: tuple) -> None:
        info, body, coded, calls, kind = table[name]
        if body is None:
            raise HslRuntimeError(f"{name} has no body", hint=bodies.missing_hint(name))
        if len(stack) >= max_depth:
            raise HslRuntimeError(f"call depth limit of {max_depth} reached calling {name}",
                                  hint="deep recursion? raise it with --max-depth")
        stack.append(_Frame(name, info, args, body.start(args), coded, calls, kind))

    try:
        push(spec.root, spec.args)
        while stack:
            f = stack[-1]
            if f.coded:
                op = f.act.send(f.ret if f.cnt else None)
                name, a = op
                pre = None
            else:
                op = f.act.step(f.cnt, f.prev, f.ret)
                name, a, pre = _split(op, f)
            n_steps += 1
            if trace:
                record(Step(f.skill, f.args, f.cnt, f.prev, f.ret, name, a, len(stack) - 1))
            if n_steps > max_steps:
                raise HslRuntimeError(f"step budget of {max_steps} skill steps used up",
                                      hint="a loop that never ends? raise it with --max-steps")
            if name is None:
                stack.pop()
                if stack:
                    p = stack[-1]
                    p.prev, p.ret = f.skill, a
                    p.cnt += 1
                else:
                    returned = a
            elif name in actions:
                spec_a = actions[name]
                if not f.coded:
                    _callee_ok(f, name)
                ret = _act(robot, spec_a, a, pre, enums)
                n_actions += 1
                f.prev, f.ret = name, ret
                f.cnt += 1
            else:
                if not f.coded:
                    _callee_ok(f, name)
                push(name, a)
        success = bool(robot.success())
    except EpisodeEnd:
        # The robot's episode is over (a gymnasium environment terminated or truncated):
        # the program stops where it is, which is no error.
        success = bool(robot.success())
    except HslRuntimeError as e:
        e.stack = [_entry(program, fr) for fr in stack] + e.stack
        error, success = e, False
    except ZeroDivisionError:
        error, success = _python_error(program, stack, "division by zero"), False
    except OverflowError:
        error, success = _python_error(program, stack, "arithmetic overflow"), False
    except (ArithmeticError, TypeError, ValueError) as e:
        error, success = _python_error(program, stack, f"{type(e).__name__}: {e}"), False
    if error is not None and trace and steps and steps[-1].op is not None:
        pass  # the failing step stays recorded: it shows what was attempted
    return Episode(task, seed, success, steps, n_steps, n_actions,
                   time.perf_counter() - t0, float(getattr(robot, "sim_time", 0.0)),
                   returned, error, {k: bodies.kind(k) for k in program.skills})


def _split(op, f: _Frame):
    """Validate an operation from a teacher or learned body; (name, args, pre-executed ret)."""
    if not isinstance(op, tuple) or len(op) not in (2, 3):
        raise HslRuntimeError(f"{f.skill} ({f.kind}) produced {op!r}, not an operation")
    name, a = op[0], op[1]
    pre = op[2] if len(op) == 3 else None
    sig = f.info.sig
    if name is None:
        a = _check_values(a, sig.returns, f"{f.skill} returned")
        _check_enums(a, sig.returns, dict(sig.enums), f"{f.skill} returned")
        return None, a, None
    callee = f.calls.get(name)
    if callee is None:
        raise HslRuntimeError(f"{f.skill} ({f.kind}) chose {name}, which is not in its 'calls' "
                              "list")
    a = _check_values(a, callee.params, f"argument of {name}")
    _check_enums(a, callee.params, dict(sig.enums), f"argument of {name}")
    return name, a, pre


def _callee_ok(f: _Frame, name: str) -> None:
    if name not in f.calls:  # pragma: no cover - _split already refused it
        raise HslRuntimeError(f"{f.skill} cannot call {name}")


def _act(robot: Robot, spec, a: tuple, pre, enums) -> tuple:
    clipped = None
    for i, (v, s) in enumerate(zip(a, spec.args)):
        if s.type == "real":
            if not math.isfinite(v):
                raise HslRuntimeError(f"{spec.name}: argument '{s.name}' is {v}")
            if not s.min <= v <= s.max:
                # A learned model's rounding (MoveGripper(-2e-16) for 0) is not a mistake.
                bound = s.min if v < s.min else s.max
                if abs(v - bound) <= RANGE_SLACK * max(1.0, abs(bound)):
                    clipped = list(a) if clipped is None else clipped
                    clipped[i] = bound
                    continue
                from ..units import show
                raise HslRuntimeError(
                    f"{spec.name}: argument '{s.name}' = {show(v, s.unit)} is out of range "
                    f"[{show(s.min, s.unit)}, {show(s.max, s.unit)}]")
        elif v not in enums.get(s.type, ()):
            raise HslRuntimeError(f"{spec.name}: argument '{s.name}' must be a member of "
                                  f"{s.type}, got {v!r}")
    if clipped is not None:
        a = tuple(clipped)
    if pre is not None:
        ret = pre
    else:
        try:
            ret = robot.act(spec.name, a)
        except ActionError as e:
            raise HslRuntimeError(f"{spec.name}: {e}") from None
    fields = tuple(s.field() for s in spec.returns)
    ret = _check_values(ret, fields, f"robot's {spec.name}")
    return ret


def _python_error(program: Program, stack: list[_Frame], message: str) -> HslRuntimeError:
    """An arithmetic error inside generated code, reported at its hsl line."""
    import sys
    tb = sys.exc_info()[2]
    line = 0
    top = stack[-1] if stack else None
    if top is not None and top.coded:
        while tb is not None:
            if tb.tb_frame.f_code.co_filename == top.act.compiled.filename:
                line = top.act.compiled.hsl_line(tb.tb_lineno)
            tb = tb.tb_next
    entries = [_entry(program, fr) for fr in stack]
    if entries and line:
        last = entries[-1]
        entries[-1] = StackEntry(last.skill, last.args, last.path, line)
    return HslRuntimeError(message, entries)
