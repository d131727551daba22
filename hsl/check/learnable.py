"""Can a model learn this coded body?  Flags choices that depend on stale observations.

A learned model of a skill sees, at each step, its arguments, the step counter, the previous
callee and that callee's returns (HIL-MT Fig. 2).  A coded body may keep a callee's returns in
a local and use them after a later call; a model cannot, so such a body validates no matter
how many demonstrations it gets.  This pass tracks, per local, whether its value comes from the
arguments and constants (clean), from the latest call's returns (fresh) or from an earlier
call's (stale) — a record of a call's returns (``let o = Observe()``) and each of its fields
alike — and warns where a choice — a call's arguments, a returned value, or a condition
leading to either — depends on a stale value.  Loop counters count as clean: the step counter
carries them when each iteration makes the same number of calls.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import DiagnosticSink
from ..syntax import ast as A

CLEAN, FRESH, STALE = 0, 1, 2


@dataclass(frozen=True)
class Taint:
    level: int = CLEAN
    origin: str = ""  # "'goal' from Sense() at line 9"

    def join(self, other: "Taint") -> "Taint":
        return self if self.level >= other.level else other

    def aged(self) -> "Taint":
        return Taint(STALE, self.origin) if self.level == FRESH else self


_CLEAN = Taint()


class _Analysis:
    def __init__(self, sink: DiagnosticSink, skill: str):
        self.sink, self.skill = sink, skill
        self.reported: set[tuple[int, int]] = set()

    # the state is a dict name -> Taint; the "pc" is the taint of enclosing conditions
    def after_call(self, env: dict[str, Taint]) -> None:
        for k, t in env.items():
            env[k] = t.aged()

    def decide(self, taint: Taint, span, what: str) -> None:
        if taint.level != STALE or (span.line, span.col) in self.reported:
            return
        self.reported.add((span.line, span.col))
        self.sink.warning(span, f"{what} of {self.skill} depends on {taint.origin}, which a "
                          "learned model will not see", "unlearnable",
                          "a model sees only the arguments, the step counter and the previous "
                          "callee's returns: have that callee return the value again, or pass "
                          "it down as an argument")

    def expr(self, e, env, pc: Taint) -> Taint:
        """Taint of e's value; calls inside it are choices and age what was fresh."""
        if isinstance(e, A.Member):  # record.field: as old as the record; Enum.member: clean
            t = env.get(e.enum.text, _CLEAN)
            return Taint(t.level, f"'{e.enum.text}.{e.member.text}' ({t.origin})") \
                if t.level else _CLEAN
        if isinstance(e, (A.Num, A.Bool)):
            return _CLEAN
        if isinstance(e, A.Var):
            return env.get(e.name, _CLEAN)
        if isinstance(e, A.Unary):
            return self.expr(e.operand, env, pc)
        if isinstance(e, A.Binary):
            left = self.expr(e.left, env, pc)
            if _has_call(e.right):
                left = left.aged()  # the left value is held across the right side's calls
            return left.join(self.expr(e.right, env, pc))
        if isinstance(e, A.Call):
            return self.call(e, env, pc, f"'{e.callee.text}()' result")
        if isinstance(e, A.Tuple):
            t = _CLEAN
            for item in e.items:
                t = t.join(self.expr(item, env, pc))
            return t
        return _CLEAN

    def call(self, c: A.Call, env, pc: Taint, label: str) -> Taint:
        t = pc
        for i, a in enumerate(c.args):
            at = self.expr(a, env, pc)
            if any(_has_call(b) for b in c.args[i + 1:]):
                at = at.aged()
            t = t.join(at)
        self.decide(t, c.span, f"the call of {c.callee.text}")
        self.after_call(env)
        return Taint(FRESH, f"{label} at line {c.span.line}")

    def block(self, block: A.Block, env, pc: Taint) -> None:
        for s in block.stmts:
            self.stmt(s, env, pc)

    def stmt(self, s, env, pc: Taint) -> None:
        if isinstance(s, A.Let):
            if s.destructure and isinstance(s.value, A.Call):
                t = self.call(s.value, env, pc, f"{s.value.callee.text}()")
                for n in s.targets:
                    if n.text != "_":
                        env[n.text] = Taint(t.level, f"'{n.text}' from {t.origin}")
            else:
                t = self.expr(s.value, env, pc)
                name = s.targets[0].text
                env[name] = Taint(t.level, f"'{name}' ({t.origin})") if t.level else _CLEAN
        elif isinstance(s, A.AssignTuple) and isinstance(s.value, A.Call):
            t = self.call(s.value, env, pc, f"{s.value.callee.text}()")
            for n in s.targets:
                if n.text != "_":
                    env[n.text] = Taint(t.level, f"'{n.text}' from {t.origin}")
        elif isinstance(s, A.Assign):
            t = self.expr(s.value, env, pc)
            name = s.target.text
            env[name] = Taint(t.level, f"'{name}' ({t.origin})") if t.level else t
        elif isinstance(s, A.CallStmt):
            self.call(s.call, env, pc, s.call.callee.text + "()")
        elif isinstance(s, A.Return):
            t = pc
            for v in s.values:
                t = t.join(self.expr(v, env, pc))
            self.decide(t, s.span, "the value returned")
        elif isinstance(s, A.If):
            branches = []
            cond_pc = pc
            for cond, body in s.branches:
                cond_pc = cond_pc.join(self.expr(cond, env, cond_pc))
                inner = dict(env)
                self.block(body, inner, cond_pc)
                branches.append(inner)
            inner = dict(env)
            if s.orelse is not None:
                self.block(s.orelse, inner, cond_pc)
            branches.append(inner)
            _merge(env, branches)
        elif isinstance(s, A.While):
            # Twice round the loop: what the body leaves behind flows into the next test.
            for _ in range(2):
                inner = dict(env)
                cond = pc.join(self.expr(s.cond, inner, pc))
                self.block(s.body, inner, cond)
                _merge(env, [env, inner])
            self.expr(s.cond, env, pc)


def _merge(env: dict, branches: list[dict]) -> None:
    for b in branches:
        for k, t in b.items():
            env[k] = env[k].join(t) if k in env else t


def _has_call(e) -> bool:
    return any(isinstance(n, A.Call) for n in A.walk(e))


def check_learnable(sink: DiagnosticSink, decl: A.SkillDecl) -> None:
    """Warn where a coded body's choices depend on values a learned model cannot see."""
    if not isinstance(decl.body, A.Block):
        return
    _Analysis(sink, decl.name.text).block(decl.body, {}, _CLEAN)
