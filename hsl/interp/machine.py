"""The call-stack machine: drives every skill one step at a time (HIL-MT Fig. 2) against a robot.

Entry point: :func:`run_episode`.  Frames live on an explicit list, so recursion depth in a
program is bounded by ``max_depth``, never by Python's recursion limit.
"""

from __future__ import annotations

import math
import re
import sys
import time
from dataclasses import dataclass, field, replace
from typing import Any, Mapping

from ..check.program import Program
from ..demos.format import Step
from ..errors import HslRuntimeError, StackEntry, UsageError, did_you_mean
from ..robot import EpisodeEnd, RefusedAction, Robot, robot_act, user_code
from ..signature import BOOL, is_bool, numeric
from .bodies import Bodies, choose_bodies
from .recorder import Recorder

DEFAULT_MAX_DEPTH = 10_000
RANGE_SLACK = 1e-9  # relative: values this close outside an action's range are clipped


@dataclass
class Episode:
    """The outcome of one run of a task."""

    task: str
    seed: int | None
    success: bool
    records: Recorder = field(repr=False)  # the trace, read as ``steps``
    n_steps: int
    n_actions: int
    wall_time: float
    sim_time: float
    returned: tuple = ()
    error: HslRuntimeError | None = None
    kinds: dict[str, str] = field(default_factory=dict)  # skill -> coded/teacher/learned

    @property
    def steps(self) -> list[Step]:
        """Every skill step of the run, in order (empty unless it was traced)."""
        return self.records.steps()

    @property
    def outcome(self) -> dict:
        out: dict[str, object] = {
            "success": self.success, "steps": self.n_steps, "actions": self.n_actions,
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
    return StackEntry(label, f.args, f.info.path or program.path, line,
                      tuple(p.unit for p in f.info.sig.params))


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
        elif f.type == BOOL:
            if not is_bool(v):
                raise HslRuntimeError(f"{what}: '{f.name}' must be a bool (0 or 1), got {v!r}")
            out.append(float(v))
        else:
            out.append(v)
    return tuple(out)


def _check_enums(values, fields, enums, what: str) -> None:
    for v, f in zip(values, fields):
        if not numeric(f.type) and v not in enums.get(f.type, ()):
            raise HslRuntimeError(f"{what}: '{f.name}' must be a member of {f.type}, got {v!r}")


@dataclass(frozen=True)
class RunOptions:
    """How :func:`run_episode` runs: who fills the holes, and the episode's limits."""

    seed: int | None = 0
    teacher: Any = None  # a Teacher, or the name of one of the robot's teachers
    teacher_options: Mapping[str, Any] | None = None  # for a teacher given by name
    policy: Any = None  # a hsl.learn.Policy: learned bodies for holes
    learned_all: bool = False  # every skill from the policy, coded ones included
    trace: bool = True  # record every skill step
    max_steps: int | None = None  # skill-step budget (None: the robot's task's)
    max_depth: int | None = None  # call-depth limit (None: DEFAULT_MAX_DEPTH)
    bodies: Bodies | None = None  # chosen beforehand (then teacher/policy are not consulted)
    compiled: Any = None  # compile_program(program), shared by many episodes


def run_episode(program: Program, task: str, robot: Robot, options: RunOptions | None = None,
                /, **fields) -> Episode:
    """Run ``task`` of ``program`` once on ``robot``; errors end the episode, never raise
    (except usage errors such as an unknown task, raised before anything runs).  ``fields``
    are :class:`RunOptions` fields, overriding ``options``."""
    opts = replace(options or RunOptions(), **fields)
    if task not in program.tasks:
        hint = did_you_mean(task, program.tasks)
        raise UsageError(f"{program.path} has no task '{task}'"
                         + (f"; {hint}" if hint else
                            f" (tasks: {', '.join(program.tasks) or 'none'})"))
    t0 = time.perf_counter()
    name = robot.manifest.name if robot.manifest else "robot"
    user_code(f"robot {name}: reset({task!r})", robot.reset, task, opts.seed)
    teacher = _teacher(robot, opts) if isinstance(opts.teacher, str) else opts.teacher
    who = f"robot {name}: " + _teacher_name(opts.teacher)
    if teacher is not None:
        teacher = _UserTeacher(teacher, who)
    bodies = opts.bodies or choose_bodies(program, teacher=teacher, policy=opts.policy,
                                          learned_all=opts.learned_all, compiled=opts.compiled)
    m = _Machine(program, robot, bodies, opts, _budget(opts, robot, task), who)
    success = m.run(program.tasks[task])
    return Episode(task, opts.seed, success, m.records, m.n_steps, m.n_actions,
                   time.perf_counter() - t0, float(getattr(robot, "sim_time", 0.0)),
                   m.returned, m.error, {k: bodies.kind(k) for k in program.skills})


def _teacher(robot: Robot, opts: RunOptions):
    """The robot's teacher called ``opts.teacher``: a name its manifest lists, with options
    its constructor takes (else a usage error, before anything runs)."""
    m, kind = robot.manifest, opts.teacher
    if kind not in m.teachers:
        hint = did_you_mean(kind, m.teachers)
        raise UsageError(f"robot {m.name} has no teacher '{kind}'" + (
            f"; {hint}" if hint else f" (teachers: {', '.join(m.teachers) or 'none'})"))
    try:
        return user_code(f"robot {m.name}: teacher({kind!r})", robot.teacher, kind,
                         seed=opts.seed, **(opts.teacher_options or {}))
    except HslRuntimeError as e:
        bad = re.search(r"unexpected keyword argument '(\w+)'", e.message)
        if bad:  # a misspelled option, not a defect of the teacher
            raise UsageError(f"the {kind} teacher of robot {m.name} has no option "
                             f"'{bad.group(1)}'") from None
        raise


def _teacher_name(teacher) -> str:
    """How messages name a teacher: by the robot's name for it, else by its class."""
    if isinstance(teacher, str):
        return f"teacher {teacher!r}"
    return f"teacher {type(teacher).__name__}" if teacher is not None else "teacher"


class _UserTeacher:
    """A robot's teacher whose ``body()`` is the author's code.  Its exception is kept, not
    raised, until the machine runs that skill, so that it is reported with the hsl call
    stack there (and a skill the run never reaches is no error)."""

    def __init__(self, teacher, who: str):
        self.teacher, self.who = teacher, who

    def body(self, skill: str):
        try:
            return user_code(self.who, self.teacher.body, skill)
        except HslRuntimeError as e:
            return _Failed(e)


@dataclass(frozen=True)
class _Failed:
    """The body of a skill whose teacher failed to give one: starting it raises the failure."""

    error: HslRuntimeError

    def start(self, args: tuple):
        raise self.error


def _budget(opts: RunOptions, robot: Robot, task: str) -> int:
    if opts.max_steps is not None:
        return opts.max_steps
    t = robot.manifest.tasks.get(task) if robot.manifest else None
    return t.max_steps if t else 100_000


class _Machine:
    """The explicit call stack of one episode."""

    def __init__(self, program: Program, robot: Robot, bodies: Bodies, opts: RunOptions,
                 max_steps: int, who: str):
        self.program, self.robot, self.bodies, self.opts = program, robot, bodies, opts
        self.max_steps = max_steps
        self.who = who  # names the teacher in messages: "robot toy: teacher 'oracle'"
        self.max_depth = DEFAULT_MAX_DEPTH if opts.max_depth is None else opts.max_depth
        self.robot_name = robot.manifest.name if robot.manifest else "robot"
        self.records = Recorder()
        # looked up once, not per step; see Recorder for what a head and an op hold
        self.record = self.records.ops.extend if opts.trace else None
        self.head = self.records.heads.extend
        self.n_steps = self.n_actions = 0
        self.stack: list[_Frame] = []
        self.returned: tuple = ()
        self.error: HslRuntimeError | None = None
        # Per skill, everything a push needs, looked up once per episode.
        self.table = {}
        for name, info in program.skills.items():
            kind = bodies.kind(name)
            self.table[name] = (info, bodies.get(name), kind == "coded",
                                {c.name: c for c in info.sig.calls}, kind)
        # Per action, one function that checks its arguments, acts and checks the returns.
        manifest_actions = robot.manifest.actions if robot.manifest else {}
        self.actions = {n: _action(robot, spec, program.enums)
                        for n, spec in manifest_actions.items()}

    def run(self, spec) -> bool:
        """Run the task's root skill to its end; True on success, else ``self.error`` is set.
        Every activation still on the stack is then terminated, innermost first."""
        status = "error"  # unless the run ends as below: an exception of hsl's own
        try:
            ok = self._run(spec)
            status = "returned" if not self.stack else "episode_end" if self.error is None \
                else "step_limit" if self.error.option == "max_steps" else "error"
            return ok
        finally:
            while self.stack:
                self._terminate(self.stack.pop(), status)

    def _terminate(self, f: _Frame, status: str) -> None:
        end = getattr(f.act, "terminate", None)  # the optional hook of hsl.robot.Activation
        if end is None:
            return
        if f.kind == "teacher":
            user_code(self.who, end, status)
        else:
            end(status)

    def _run(self, spec) -> bool:
        stack = self.stack
        try:
            self.push(spec.root, spec.args)
            coded, step = self.coded, self.step
            while stack:
                f = stack[-1]
                if f.coded:
                    coded(f)
                else:
                    step(f)
            return bool(user_code(f"robot {self.robot_name}: success()", self.robot.success))
        except EpisodeEnd:
            # The robot's episode is over (a gymnasium environment terminated or truncated):
            # the program stops where it is, which is no error.
            return bool(user_code(f"robot {self.robot_name}: success()", self.robot.success))
        except HslRuntimeError as e:
            if isinstance(e, RefusedAction) and stack and e.hint is None:
                # actions run in their caller's frame: the innermost frame chose this one
                who = REFUSED.get(stack[-1].kind)
                e.hint = who and who.format(skill=stack[-1].skill)
            e.stack = [_entry(self.program, fr) for fr in stack] + e.stack
            self.error = e
        except ZeroDivisionError:
            self.error = _python_error(self.program, stack, "division by zero")
        except OverflowError:
            self.error = _python_error(self.program, stack, "arithmetic overflow")
        except ArithmeticError as e:
            self.error = _python_error(self.program, stack, f"{type(e).__name__}: {e}")
        except (TypeError, ValueError) as e:
            if not _in_generated_code(sys.exc_info()[2]):
                raise  # hsl's own mistake, not the sketch's: an internal error
            self.error = _python_error(self.program, stack, f"{type(e).__name__}: {e}")
        return False  # the failing step stays recorded: it shows what was attempted

    def push(self, name: str, args: tuple) -> None:
        info, body, coded, calls, kind = self.table[name]
        if body is None:
            raise HslRuntimeError(f"{name} has no body", hint=self.bodies.missing_hint(name),
                                  option="teacher")
        if len(self.stack) >= self.max_depth:
            raise HslRuntimeError(f"call depth limit of {self.max_depth} reached calling {name}",
                                  hint="deep recursion? or raise the limit", option="max_depth")
        frame = _Frame(name, info, args, None, coded, calls, kind)
        if kind == "teacher":  # the author's code: on the stack first, so a failure shows it
            self.stack.append(frame)
            frame.act = user_code(self.who, body.start, args)
        else:
            frame.act = body.start(args)
            self.stack.append(frame)

    def coded(self, f: _Frame) -> None:
        """Skill steps of the innermost frame, a coded body, until it returns or calls a
        skill: its actions run here, one direct call each, with nothing allocated per step
        unless tracing records it (the same steps, counts and errors as :meth:`step`)."""
        send, actions, record, budget = f.act.send, self.actions, self.record, self.max_steps
        n = self.n_steps
        ret = f.ret if f.cnt else None
        if record is not None:  # one head for the steps this call runs
            self.head((f.skill, f.args, f.cnt, f.prev, len(self.stack) - 1, n))
        try:
            while True:
                name, a = send(ret)
                n += 1
                if record is not None:
                    record((name, a, ret))
                if n > budget:
                    raise _budget_error(budget)
                act = actions.get(name)
                if act is None:
                    break
                ret = act(a, None)
                f.prev, f.ret = name, ret
                self.n_actions += 1
                f.cnt += 1
        except BaseException:
            self.n_steps = n
            raise
        self.n_steps = n
        if name is None:
            self._returned(f, a)
        else:
            self.push(name, a)

    def step(self, f: _Frame) -> None:
        """One skill step of the innermost frame, a teacher's or a learned body."""
        op = f.act.step(f.cnt, f.prev, f.ret) if f.kind != "teacher" else user_code(
            self.who, f.act.step, f.cnt, f.prev, f.ret)
        name, a, pre = _split(op, f)
        self.n_steps += 1
        if self.record is not None:
            self.head((f.skill, f.args, f.cnt, f.prev, len(self.stack) - 1, self.n_steps - 1))
            self.record((name, a, f.ret))
        if self.n_steps > self.max_steps:
            raise _budget_error(self.max_steps)
        if name is None:
            self._returned(f, a)
            return
        _callee_ok(f, name)
        act = self.actions.get(name)
        if act is None:
            self.push(name, a)
            return
        f.prev, f.ret = name, act(a, pre)
        self.n_actions += 1
        f.cnt += 1

    def _returned(self, f: _Frame, a: tuple) -> None:
        """The innermost frame returned ``a``: its caller resumes with them."""
        self._terminate(self.stack.pop(), "returned")
        if self.stack:
            p = self.stack[-1]
            p.prev, p.ret = f.skill, a
            p.cnt += 1
        else:
            self.returned = a


def _budget_error(budget: int) -> HslRuntimeError:
    return HslRuntimeError(f"step budget of {budget} skill steps used up",
                           hint="a loop that never ends? or raise the budget",
                           option="max_steps")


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


# Who chose an action the robot refused, by the kind of body that called it (bodies.kinds).
REFUSED = {
    "learned": "the learned policy chose this action and the robot refused it: {skill}'s "
               "model is wrong here (hsl learn --verify tests a policy on held-out seeds)",
    "teacher": "the teacher chose this action and the robot refused it",
    "coded": "{skill}'s code called this action and the robot refused it",
}


def _action(robot: Robot, spec, enums):
    """``run(args, pre)`` for action ``spec``: :func:`_act` with everything that does not
    change between calls (the message prefix, the return fields) worked out once."""
    what = f"robot {robot.manifest.name}: act({spec.name!r})"
    fields = tuple(s.field() for s in spec.returns)
    returns = f"robot's {spec.name}"
    name = spec.name
    if not spec.args and not fields:
        def run_plain(a: tuple, pre) -> tuple:
            # No arguments to check, nothing returned: the common Noop-like action.
            ret = pre if pre is not None else robot_act(what, robot, name, a)
            return ret if type(ret) is tuple and not ret else _check_values(ret, fields,
                                                                            returns)
        return run_plain

    def run(a: tuple, pre) -> tuple:
        return _act(robot, spec, a, pre, enums, what, fields, returns)
    return run


def _act(robot: Robot, spec, a: tuple, pre, enums, what: str, fields, returns: str) -> tuple:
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
        elif s.type == BOOL:
            if not is_bool(v):
                raise HslRuntimeError(f"{spec.name}: argument '{s.name}' must be a bool "
                                      f"(0 or 1), got {v!r}")
        elif v not in enums.get(s.type, ()):
            raise HslRuntimeError(f"{spec.name}: argument '{s.name}' must be a member of "
                                  f"{s.type}, got {v!r}")
    if clipped is not None:
        a = tuple(clipped)
    # a refusal (RefusedAction) gets its hint in _Machine.run, which knows who chose it
    ret = pre if pre is not None else robot_act(what, robot, spec.name, a)
    return _check_values(ret, fields, returns)


def _in_generated_code(tb) -> bool:
    """Whether a traceback passes through a coded skill's generated code (hsl.interp.codegen
    names it "<hsl PATH:SKILL>"): where a sketch's values meet Python's operations."""
    while tb is not None:
        if tb.tb_frame.f_code.co_filename.startswith("<hsl "):
            return True
        tb = tb.tb_next
    return False


def _python_error(program: Program, stack: list[_Frame], message: str) -> HslRuntimeError:
    """An arithmetic error inside generated code, reported at its hsl line."""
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
        entries[-1] = StackEntry(last.skill, last.args, last.path, line, last.units)
    return HslRuntimeError(message, entries)
