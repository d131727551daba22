"""Coded skill bodies -> Python generator functions that suspend at every call.

Each hsl call becomes ``(yield (callee, args))``: the generator hands the operation to the
driver (hsl.interp.machine) and resumes with the callee's return values.  Only names and
literals the checker accepted reach the generated text; callee names appear as string
literals and variables are renamed, so no program text can reach Python itself.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import GeneratorType
from typing import Any, Callable

from ..check.program import Program, SkillInfo
from ..syntax import ast as A

_BINOPS = {"+": "+", "-": "-", "*": "*", "/": "/", "%": "%"}
_CMPS = {"==", "!=", "<", "<=", ">", ">="}


@dataclass
class _Emitter(A.NodeVisitor):
    skill: str
    enums: dict
    info: SkillInfo | None = None
    records: dict[str, tuple[str, ...]] = field(default_factory=dict)  # python name -> fields
    lines: list[str] = field(default_factory=list)
    linemap: list[int] = field(default_factory=list)  # python line (0-based) -> hsl line
    scopes: list[dict[str, str]] = field(default_factory=list)
    counter: int = 0
    hsl_line: int = 0

    def emit(self, indent: int, text: str) -> None:
        self.lines.append("    " * indent + text)
        self.linemap.append(self.hsl_line)

    def fresh(self, name: str) -> str:
        self.counter += 1
        return f"v{self.counter}_{name}"

    def bind(self, name: str) -> str:
        py = self.fresh(name)
        self.scopes[-1][name] = py
        return py

    def lookup(self, name: str) -> str | None:
        for s in reversed(self.scopes):
            if name in s:
                return s[name]
        return None

    # -- expressions: each visit_<Expr class> gives the Python text of one
    def expr(self, e) -> str:
        return self.visit(e)

    def generic_visit(self, node, *args):
        raise AssertionError(f"cannot compile {type(node).__name__}")  # the checker forbids it

    def visit_Num(self, e: A.Num) -> str:
        return repr(float(e.value))

    def visit_Bool(self, e: A.Bool) -> str:
        return "1.0" if e.value else "0.0"

    def visit_Var(self, e: A.Var) -> str:
        py = self.lookup(e.name)
        if py is not None:
            return py
        value = self.info.consts.get(e.name, e.name) if self.info else e.name
        return repr(value)  # a constant's value, or else an enum member

    def visit_Member(self, e: A.Member) -> str:
        py = self.lookup(e.enum.text)
        if py is not None:  # record.field
            return f"{py}[{self.records[py].index(e.member.text)}]"
        return repr(e.member.text)

    def visit_Unary(self, e: A.Unary) -> str:
        inner = self.expr(e.operand)
        if e.op == "not":
            return f"(0.0 if {inner} else 1.0)"
        return f"({e.op}{inner})"

    def visit_Binary(self, e: A.Binary) -> str:
        left, right = self.expr(e.left), self.expr(e.right)
        if e.op in _BINOPS:
            return f"({left} {_BINOPS[e.op]} {right})"
        if e.op in _CMPS:
            return f"(1.0 if {left} {e.op} {right} else 0.0)"
        if e.op in ("and", "or"):
            return f"(1.0 if ({left} {e.op} {right}) else 0.0)"
        raise AssertionError(f"cannot compile the operator {e.op}")

    def visit_Call(self, e: A.Call) -> str:
        return f"(yield {self.call(e)})[0]"

    def visit_Tuple(self, e: A.Tuple) -> str:
        raise AssertionError("a tuple is a constant's value, spread into a call's arguments")

    def call(self, c) -> str:
        """The operation ``(callee, args)`` of call ``c`` (a Call: the checker allows no other
        value where a call's returns are destructured or recorded)."""
        items: list[str] = []
        for a in c.args:  # a tuple constant stands for its items
            value = self.info.consts.get(a.name) if self.info and isinstance(a, A.Var) \
                and self.lookup(a.name) is None else None
            items.extend(map(repr, value) if isinstance(value, tuple) else [self.expr(a)])
        args = ", ".join(items) + ("," if len(items) == 1 else "")
        return f"({c.callee.text!r}, ({args}))"

    def record_fields(self, e) -> tuple[str, ...] | None:
        """The return names when ``e`` is a call of several returns (bound as a record)."""
        if self.info is None or not isinstance(e, A.Call):
            return None
        sig = self.info.sig.callee(e.callee.text)
        return tuple(f.name for f in sig.returns) if sig and len(sig.returns) > 1 else None

    # -- statements
    def block(self, block: A.Block, indent: int) -> None:
        self.scopes.append({})
        start = len(self.lines)
        for s in block.stmts:
            self.stmt(s, indent)
        if len(self.lines) == start:
            self.emit(indent, "pass")
        self.scopes.pop()

    def stmt(self, s, indent: int) -> None:
        self.hsl_line = s.span.line
        self.visit(s, indent)

    # -- statements: each visit_<Stmt class> emits the lines of one
    def visit_Let(self, s: A.Let, indent: int) -> None:
        if s.destructure:
            tmp = self.fresh("t")
            self.emit(indent, f"{tmp} = (yield {self.call(s.value)})")
            for i, t in enumerate(s.targets):
                if t.text != "_":
                    self.emit(indent, f"{self.bind(t.text)} = {tmp}[{i}]")
        elif (fields := self.record_fields(s.value)) is not None:
            value = f"(yield {self.call(s.value)})"
            py = self.bind(s.targets[0].text)
            self.records[py] = fields
            self.emit(indent, f"{py} = {value}")
        else:
            value = self.expr(s.value)  # before binding: `let x = x + 1` reads the outer x
            self.emit(indent, f"{self.bind(s.targets[0].text)} = {value}")

    def visit_Assign(self, s: A.Assign, indent: int) -> None:
        value = f"(yield {self.call(s.value)})" if self.record_fields(s.value) is not None \
            else self.expr(s.value)
        self.emit(indent, f"{self.lookup(s.target.text)} = {value}")

    def visit_AssignTuple(self, s: A.AssignTuple, indent: int) -> None:
        tmp = self.fresh("t")
        self.emit(indent, f"{tmp} = (yield {self.call(s.value)})")
        for i, t in enumerate(s.targets):
            if t.text != "_":
                self.emit(indent, f"{self.lookup(t.text)} = {tmp}[{i}]")

    def visit_If(self, s: A.If, indent: int) -> None:
        for i, (cond, body) in enumerate(s.branches):
            self.hsl_line = cond.span.line
            self.emit(indent, f"{'if' if i == 0 else 'elif'} {self.expr(cond)}:")
            self.block(body, indent + 1)
        if s.orelse is not None:
            self.emit(indent, "else:")
            self.block(s.orelse, indent + 1)

    def visit_While(self, s: A.While, indent: int) -> None:
        self.emit(indent, f"while {self.expr(s.cond)}:")
        self.block(s.body, indent + 1)

    def visit_Break(self, s: A.Break, indent: int) -> None:
        self.emit(indent, "break")

    def visit_Continue(self, s: A.Continue, indent: int) -> None:
        self.emit(indent, "continue")

    def visit_Return(self, s: A.Return, indent: int) -> None:
        values = ", ".join(self.expr(v) for v in s.values)
        if len(s.values) == 1:
            values += ","
        self.emit(indent, f"yield (None, ({values}))")
        self.emit(indent, "return")

    def visit_CallStmt(self, s: A.CallStmt, indent: int) -> None:
        self.emit(indent, f"yield {self.call(s.call)}")


@dataclass(frozen=True)
class CompiledSkill:
    """A coded body as a generator function plus the map back to hsl source lines."""

    name: str
    func: Callable[..., GeneratorType[Any, Any, Any]]  # (*args) -> generator of operations
    linemap: tuple[int, ...]
    filename: str
    source: str

    def hsl_line(self, py_line: int) -> int:
        i = py_line - 1
        return self.linemap[i] if 0 <= i < len(self.linemap) else 0


def compile_skill(info: SkillInfo, path: str) -> CompiledSkill:
    decl = info.decl
    assert isinstance(decl.body, A.Block), "holes are not compiled"
    em = _Emitter(info.name, dict(info.sig.enums), info)
    em.scopes.append({})
    params = [em.bind(p.name) for p in info.sig.params]
    em.hsl_line = decl.span.line
    em.emit(0, f"def skill_{info.name}({', '.join(params)}):")
    em.block(decl.body, 1)
    em.hsl_line = decl.body.span.end_line
    em.emit(1, "yield (None, ())")  # falling off the end returns nothing (checked: no returns)
    source = "\n".join(em.lines) + "\n"
    filename = f"<hsl {info.path or path}:{info.name}>"  # machine._in_generated_code reads it
    namespace: dict = {"__builtins__": {}}
    exec(compile(source, filename, "exec"), namespace)  # noqa: S102 - generated from the AST
    return CompiledSkill(info.name, namespace[f"skill_{info.name}"], tuple(em.linemap),
                         filename, source)


def compile_program(program: Program) -> dict[str, CompiledSkill]:
    return {name: compile_skill(info, program.path)
            for name, info in program.skills.items() if not info.is_hole}
