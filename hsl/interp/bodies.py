"""Bodies: one interface (hsl.robot.Body) for coded skills, teachers and learned models."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..check.program import Program
from ..errors import HslRuntimeError
from ..robot import Body
from .codegen import CompiledSkill, compile_program


class CodedActivation:
    """A running coded body: a generator suspended at its current call.

    The driver feeds it the previous callee's returns with ``send``; ``step`` offers the
    general Activation protocol for code that drives bodies itself.
    """

    __slots__ = ("gen", "compiled", "send", "_last_line")

    def __init__(self, compiled: CompiledSkill, args: tuple):
        self.compiled = compiled
        self.gen = compiled.func(*args)
        self.send = self.gen.send
        self._last_line = 0

    def step(self, cnt: int, prev: str | None, ret: tuple):
        return self.send(ret if cnt else None)

    def line(self) -> int:
        """The hsl line the body is suspended at (0 when it has finished)."""
        fr = self.gen.gi_frame
        if fr is not None and fr.f_lineno:
            self._last_line = self.compiled.hsl_line(fr.f_lineno)
        return self._last_line


@dataclass(frozen=True)
class CodedBody:
    compiled: CompiledSkill

    def start(self, args: tuple) -> CodedActivation:
        return CodedActivation(self.compiled, args)


@dataclass
class Bodies:
    """The body chosen for every skill of a run, and why a hole has none."""

    program: Program
    table: dict[str, Body] = field(default_factory=dict)
    kinds: dict[str, str] = field(default_factory=dict)
    has_teacher: bool = False
    has_policy: bool = False

    def get(self, name: str) -> Body | None:
        return self.table.get(name)

    def kind(self, name: str) -> str:
        return self.kinds.get(name, "none")

    def missing_hint(self, name: str) -> str:
        if self.has_policy and self.has_teacher:
            return f"neither the policy nor the teacher knows {name}"
        if self.has_policy:
            return f"the policy has no model of {name}: learn it, or give a teacher too"
        if self.has_teacher:
            return f"the teacher cannot demonstrate {name}; give a policy that has it"
        return "holes need a teacher or a policy"


def choose_bodies(program: Program, *, teacher=None, policy=None, learned_all: bool = False,
                  compiled: dict[str, CompiledSkill] | None = None) -> Bodies:
    """Per skill: learned (with ``learned_all``, or for a hole), else coded, else teacher."""
    compiled = compile_program(program) if compiled is None else compiled
    out = Bodies(program, has_teacher=teacher is not None, has_policy=policy is not None)
    for name, info in program.skills.items():
        body, kind = None, "none"
        if policy is not None and (learned_all or info.is_hole):
            body = policy.body(name)
            kind = "learned"
            if body is None and learned_all:
                raise HslRuntimeError(f"every skill is to be learned, but the policy has no "
                                      f"model of {name}", hint="learn every skill, or learn "
                                      "only the holes", option="learned_all")
        if body is None and not info.is_hole:
            body, kind = CodedBody(compiled[name]), "coded"
        if body is None and teacher is not None:
            body = teacher.body(name)
            kind = "teacher"
        if body is not None:
            out.table[name] = body
            out.kinds[name] = kind
    return out
