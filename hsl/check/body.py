"""Checking coded bodies: scopes, names, calls, arity, types, returns, reachability."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Union

from ..errors import DiagnosticSink, Span, did_you_mean
from ..signature import BOOL, REAL, CalleeSig, Field, SkillSig
from ..syntax import ast as A
from .consts import Const

ORDER = {"<", "<=", ">", ">="}
EQUALITY = {"==", "!="}
MAX_LOOP_NESTING = 16  # generated code runs on CPython, which allows 20 nested loops


@dataclass(frozen=True, slots=True)
class Record:
    """The type of ``let o = Observe()``: the callee's returns, read by name (``o.grip_x``)."""

    callee: str
    fields: tuple[Field, ...]

    def field(self, name: str) -> Field | None:
        return next((f for f in self.fields if f.name == name), None)

    def same_shape(self, other: "Record") -> bool:
        return [(f.name, f.type) for f in self.fields] == [(f.name, f.type) for f in other.fields]


Type = Union[str, Record]  # "real", an enum's name, or a record


@dataclass
class Scope:
    names: dict[str, Type] = field(default_factory=dict)  # name -> type
    params: set[str] = field(default_factory=set)
    parent: "Scope | None" = None

    def lookup(self, name: str) -> Type | None:
        s: Scope | None = self
        while s is not None:
            if name in s.names:
                return s.names[name]
            s = s.parent
        return None

    def is_param(self, name: str) -> bool:
        s: Scope | None = self
        while s is not None:
            if name in s.names:
                return name in s.params
            s = s.parent
        return False

    def visible(self) -> set[str]:
        out: set[str] = set()
        s: Scope | None = self
        while s is not None:
            out |= set(s.names)
            s = s.parent
        return out


@dataclass
class BodyContext:
    """What a body check needs to know about the rest of the program."""

    sink: DiagnosticSink
    enums: dict[str, tuple[str, ...]]
    callables: dict[str, CalleeSig]  # every skill and action in the program
    sig: SkillSig
    consts: Mapping[str, Const] = field(default_factory=dict)
    called: set[str] = field(default_factory=set)
    loop_depth: int = 0

    def member_types(self, member: str) -> list[str]:
        return [e for e, ms in self.enums.items() if member in ms]

    def interface_enum(self, name: str) -> tuple[str, ...] | None:
        """The members of enum ``name`` where the skill's or a callee's interface names it
        (resolved in the callee's module, so possibly not visible in this file)."""
        return dict(self.sig.enums).get(name)


def value_type(t: str) -> str:
    """A field's type as a value in a body: a bool is a number (0 or 1), like true and false."""
    return REAL if t == BOOL else t


def show_type(t) -> str:
    if isinstance(t, Record):
        return f"the record of {t.callee}'s returns"
    if isinstance(t, tuple):
        return f"a tuple of {len(t)} values"
    if t in (REAL, BOOL):
        return t
    return f"enum {t}" if t else "?"


def check_body(ctx: BodyContext, decl: A.SkillDecl, block: A.Block) -> None:
    scope = Scope()
    for p in ctx.sig.params:
        scope.names[p.name] = value_type(p.type)
        scope.params.add(p.name)
    always_returns = _block(ctx, block, Scope(parent=scope))
    if ctx.sig.returns and not always_returns:
        ret = ", ".join(f.name for f in ctx.sig.returns)
        ctx.sink.error(Span.point(block.span.end_line, max(1, block.span.end_col - 1)),
                       f"skill {decl.name.text} may reach the end of its body without "
                       f"returning ({ret})", "missing-return",
                       f"end every path with 'return {ret}'")
    for name in decl.calls:
        if name.text not in ctx.called and name.text in ctx.callables:
            ctx.sink.warning(name.span, f"{name.text} is in the 'calls' list of "
                             f"{decl.name.text} but its body never calls it", "unused-callee",
                             "a learned model may still choose it; remove it if it is not "
                             "meant to be called")


def _block(ctx: BodyContext, block: A.Block, scope: Scope) -> bool:
    """Check a block; True when every path through it ends in return/break/continue."""
    ends = False
    for stmt in block.stmts:
        if ends:
            ctx.sink.warning(stmt.span, "unreachable code", "unreachable",
                             "nothing after return, break or continue in a block runs")
            break
        ends = _stmt(ctx, stmt, scope)
    return ends


def _stmt(ctx: BodyContext, stmt, scope: Scope) -> bool:
    """Check a statement; True when it always ends its block (return, break, continue)."""
    return _STATEMENTS.visit(stmt, ctx, scope)


class _Statements(A.NodeVisitor):
    """Checks one statement, ``visit(stmt, ctx, scope)``: whether it always ends its block.
    Holds nothing: what a check needs is in ctx and scope."""

    def generic_visit(self, node, *args):
        raise AssertionError(type(node))  # pragma: no cover

    def visit_Let(self, stmt: A.Let, ctx: BodyContext, scope: Scope) -> bool:
        _let(ctx, stmt, scope)
        return False

    def visit_Assign(self, stmt: A.Assign, ctx: BodyContext, scope: Scope) -> bool:
        _assign_to(ctx, scope, stmt.target, _value(ctx, stmt.value, scope), stmt.value.span)
        return False

    def visit_AssignTuple(self, stmt: A.AssignTuple, ctx: BodyContext, scope: Scope) -> bool:
        types = _call_returns(ctx, stmt.value, scope, len(stmt.targets))
        for name, vt in zip(stmt.targets, types):
            if name.text != "_":
                _assign_to(ctx, scope, name, vt, stmt.value.span)
        return False

    def visit_If(self, stmt: A.If, ctx: BodyContext, scope: Scope) -> bool:
        all_end = stmt.orelse is not None
        for cond, block in stmt.branches:
            _condition(ctx, cond, scope)
            all_end &= _block(ctx, block, Scope(parent=scope))
        if stmt.orelse is not None:
            all_end &= _block(ctx, stmt.orelse, Scope(parent=scope))
        return all_end

    def visit_While(self, stmt: A.While, ctx: BodyContext, scope: Scope) -> bool:
        _while(ctx, stmt, scope)
        return False  # the condition may be false on entry

    def visit_Break(self, stmt, ctx: BodyContext, scope: Scope) -> bool:
        if ctx.loop_depth == 0:
            word = "break" if isinstance(stmt, A.Break) else "continue"
            ctx.sink.error(stmt.span, f"'{word}' outside a loop", "bad-break")
        return True

    visit_Continue = visit_Break

    def visit_Return(self, stmt: A.Return, ctx: BodyContext, scope: Scope) -> bool:
        _return(ctx, stmt, scope)
        return True

    def visit_CallStmt(self, stmt: A.CallStmt, ctx: BodyContext, scope: Scope) -> bool:
        _call(ctx, stmt.call, scope)
        return False


def _let(ctx: BodyContext, stmt: A.Let, scope: Scope) -> None:
    if stmt.destructure:
        types: list[Type | None] = list(_call_returns(ctx, stmt.value, scope,
                                                      len(stmt.targets)))
    else:
        types = [_value(ctx, stmt.value, scope)]
    for name, t in zip(stmt.targets, types):
        if name.text == "_":
            continue
        if name.text in ctx.enums:
            ctx.sink.error(name.span, f"'{name.text}' is an enum type, not a variable name",
                           "bad-name")
        elif name.text in ctx.consts:
            ctx.sink.error(name.span, f"'{name.text}' is a constant; a variable cannot hide it",
                           "assign-const", "choose another name")
        scope.names[name.text] = t or REAL


def _while(ctx: BodyContext, stmt: A.While, scope: Scope) -> None:
    _condition(ctx, stmt.cond, scope)
    if ctx.loop_depth == MAX_LOOP_NESTING:
        ctx.sink.error(stmt.span, f"loops nested more than {MAX_LOOP_NESTING} deep",
                       "too-deep", "move the inner loops into a sub-skill")
    ctx.loop_depth += 1
    _block(ctx, stmt.body, Scope(parent=scope))
    ctx.loop_depth -= 1


def _return(ctx: BodyContext, stmt: A.Return, scope: Scope) -> None:
    want = ctx.sig.returns
    if len(stmt.values) != len(want):
        declared = ", ".join(f"{f.name}: {f.type}" for f in want) or "nothing"
        ctx.sink.error(stmt.span, f"{ctx.sig.name} returns {len(want)} value"
                       f"{'s' if len(want) != 1 else ''} ({declared}), "
                       f"this return gives {len(stmt.values)}", "return-arity")
        for v in stmt.values:
            _expr(ctx, v, scope)
        return
    for v, f in zip(stmt.values, want):
        t = _expr(ctx, v, scope, expected=value_type(f.type))
        if t is not None and t != value_type(f.type):
            ctx.sink.error(v.span, f"return value '{f.name}' must be {show_type(f.type)}, "
                           f"got {show_type(t)}", "type")


def _assign_to(ctx: BodyContext, scope: Scope, name: A.Name, vt: Type | None,
               vspan: Span) -> None:
    sink, target = ctx.sink, name.text
    t = scope.lookup(target)
    if t is None and target in ctx.consts:
        sink.error(name.span, f"cannot assign to constant '{target}'", "assign-const",
                   f"declare a variable: let x = {target}")
    elif t is None:
        hint = did_you_mean(target, scope.visible()) or f"declare it with 'let {target} = ...'"
        sink.error(name.span, f"assignment to undeclared variable '{target}'",
                   "unknown-name", hint)
    elif scope.is_param(target):
        sink.error(name.span, f"cannot assign to parameter '{target}'", "assign-param",
                   "a skill's arguments are fixed for its whole execution (HIL-MT Fig. 2); "
                   "copy it into a 'let' variable")
    elif vt is not None and vt != t and not (isinstance(vt, Record) and isinstance(t, Record)
                                             and vt.same_shape(t)):
        sink.error(vspan, f"'{target}' holds {show_type(t)}, cannot assign {show_type(vt)}",
                   "type")


def _condition(ctx: BodyContext, cond, scope: Scope) -> None:
    t = _expr(ctx, cond, scope)
    if t is not None and t != REAL:
        member = ctx.enums[t][0] if isinstance(t, str) and ctx.enums.get(t) else "..."
        ctx.sink.error(cond.span, f"a condition must be a number, got {show_type(t)}", "type",
                       f"compare it with a member, e.g. '... == {member}'")


def _call(ctx: BodyContext, call: A.Call, scope: Scope) -> CalleeSig | None:
    """Check a call's callee and arguments; its signature, or None when unknown."""
    name = call.callee.text
    sig = ctx.callables.get(name)
    allowed = {c.name for c in ctx.sig.calls}
    if sig is None:
        hint = did_you_mean(name, set(ctx.callables) | allowed)
        ctx.sink.error(call.callee.span, f"unknown skill or action '{name}'", "unknown-name", hint)
        for a in call.args:
            _expr(ctx, a, scope)
        return None
    if name not in allowed:
        ctx.sink.error(call.callee.span, f"{ctx.sig.name} calls {name}, which is not in its "
                       "'calls' list", "not-callable", f"add it: calls "
                       f"{', '.join(sorted(allowed | {name}))}")
    ctx.called.add(name)
    args = _spread(ctx, call.args, scope)
    if len(args) != len(sig.params):
        params = ", ".join(f"{f.name}: {f.type}" for f in sig.params)
        ctx.sink.error(call.span, f"{name} takes {len(sig.params)} argument"
                       f"{'s' if len(sig.params) != 1 else ''}{f' ({params})' if params else ''}, "
                       f"given {len(args)}", "arity")
        for a, _t, _span in args:
            if a is not None:
                _expr(ctx, a, scope)
        return sig
    for (a, const_t, where), f in zip(args, sig.params):
        t = const_t if a is None else _expr(ctx, a, scope, expected=value_type(f.type))
        if t is not None and t != value_type(f.type):
            ctx.sink.error(where, f"argument '{f.name}' of {name} must be {show_type(f.type)}, "
                           f"got {show_type(t)}", "type")
    return sig


def _spread(ctx: BodyContext, args, scope: Scope) -> list:
    """A call's arguments with tuple constants spread into their items: (expr, None, span)
    for an argument written out, (None, type, span) for one item of a tuple constant."""
    out: list = []
    for a in args:
        c = _tuple_const(ctx, a, scope)
        if c is None:
            out.append((a, None, a.span))
        else:
            out.extend((None, t, a.span) for t in c.type)
    return out


def _tuple_const(ctx: BodyContext, e, scope: Scope) -> Const | None:
    if isinstance(e, A.Var) and scope.lookup(e.name) is None:
        c = ctx.consts.get(e.name)
        if c is not None and c.is_tuple:
            return c
    return None


def _call_returns(ctx: BodyContext, value, scope: Scope, n: int) -> list[str | None]:
    if not isinstance(value, A.Call):
        _expr(ctx, value, scope)
        ctx.sink.error(value.span, "only a call can be destructured", "destructure")
        return [None] * n
    sig = _call(ctx, value, scope)
    if sig is None:
        return [None] * n
    if len(sig.returns) != n:
        ctx.sink.error(value.span, f"{sig.name} returns {len(sig.returns)} value"
                       f"{'s' if len(sig.returns) != 1 else ''}, destructured into {n}",
                       "destructure-arity")
        return [None] * n
    return [value_type(f.type) for f in sig.returns]


def _value(ctx: BodyContext, e, scope: Scope) -> Type | None:
    """The type of a `let` or assignment's value: a call of several returns is a record."""
    if isinstance(e, A.Call):
        sig = _call(ctx, e, scope)
        if sig is None:
            return None
        if len(sig.returns) > 1:
            return Record(sig.name, sig.returns)
        return _single(ctx, e, sig)
    return _expr(ctx, e, scope)


def _expr(ctx: BodyContext, e, scope: Scope, expected: str | None = None) -> Type | None:
    """The type of an expression, or None after an error (so errors do not cascade)."""
    return _EXPRESSIONS.visit(e, ctx, scope, expected)


class _Expressions(A.NodeVisitor):
    """The type of one expression, ``visit(e, ctx, scope, expected)``, or None after an error.
    Holds nothing: what a check needs is in ctx and scope."""

    def generic_visit(self, node, *args):
        raise AssertionError(type(node))  # pragma: no cover

    def visit_Num(self, e, ctx: BodyContext, scope: Scope, expected) -> Type | None:
        return REAL

    visit_Bool = visit_Num

    def visit_Var(self, e: A.Var, ctx: BodyContext, scope: Scope, expected) -> Type | None:
        return _var(ctx, e, scope, expected)

    def visit_Member(self, e: A.Member, ctx: BodyContext, scope: Scope, expected) -> Type | None:
        return _member(ctx, e, scope)

    def visit_Unary(self, e: A.Unary, ctx: BodyContext, scope: Scope, expected) -> Type | None:
        t = _expr(ctx, e.operand, scope)
        if t is not None and t != REAL:
            ctx.sink.error(e.span, f"'{e.op}' needs a number, got {show_type(t)}", "type")
            return None
        return REAL

    def visit_Binary(self, e: A.Binary, ctx: BodyContext, scope: Scope, expected) -> Type | None:
        return _binary(ctx, e, scope)

    def visit_Call(self, e: A.Call, ctx: BodyContext, scope: Scope, expected) -> Type | None:
        sig = _call(ctx, e, scope)
        return None if sig is None else _single(ctx, e, sig)

    def visit_Tuple(self, e: A.Tuple, ctx: BodyContext, scope: Scope, expected) -> Type | None:
        for item in e.items:
            _expr(ctx, item, scope)
        ctx.sink.error(e.span, "a tuple can only be returned or destructured", "tuple")
        return None


_STATEMENTS, _EXPRESSIONS = _Statements(), _Expressions()


def _single(ctx: BodyContext, e: A.Call, sig: CalleeSig) -> Type | None:
    if len(sig.returns) == 1:
        return value_type(sig.returns[0].type)
    what = "nothing" if not sig.returns else f"{len(sig.returns)} values"
    hint = ("call it as a statement" if not sig.returns else
            f"name them: let r = {sig.name}(...), then r.{sig.returns[0].name}; or destructure "
            f"it: let ({', '.join(f.name for f in sig.returns)}) = {sig.name}(...)")
    ctx.sink.error(e.span, f"{sig.name} returns {what}, so it cannot be used as a value",
                   "call-value", hint)
    return None


def _var(ctx: BodyContext, e: A.Var, scope: Scope, expected) -> Type | None:
    t = scope.lookup(e.name)
    if t is not None:
        return t
    if e.name in ctx.consts:
        c = ctx.consts[e.name]
        if not isinstance(c.value, tuple):
            assert isinstance(c.type, str)  # a single value has a single type
            return c.type
        ctx.sink.error(e.span, f"'{e.name}' is a tuple of {len(c.value)} values; it can only "
                       "stand among a call's arguments", "tuple")
        return None
    owners = ctx.member_types(e.name)
    if not owners and isinstance(expected, str) and e.name in (ctx.interface_enum(expected) or ()):
        return expected  # a bare member of the callee's enum, which this file need not import
    if len(owners) == 1:
        return owners[0]
    if len(owners) > 1:
        if expected in owners:
            return expected
        ctx.sink.error(e.span, f"'{e.name}' is a member of several enums "
                       f"({', '.join(sorted(owners))})", "ambiguous",
                       "qualify it: " + " or ".join(f"{o}.{e.name}" for o in sorted(owners)))
        return None
    pool = scope.visible() | set(ctx.consts) | {m for ms in ctx.enums.values() for m in ms}
    hint = did_you_mean(e.name, pool)
    what = "variable or enum member"
    if e.name in ctx.callables:
        hint = f"{e.name} is a skill or action: call it with {e.name}(...)"
    elif e.name in ctx.enums:
        what, hint = "value", f"{e.name} is an enum type; name a member, e.g. " \
            f"{e.name}.{ctx.enums[e.name][0]}"
    ctx.sink.error(e.span, f"unknown {what} '{e.name}'", "unknown-name", hint)
    return None


def _member(ctx: BodyContext, e: A.Member, scope: Scope) -> Type | None:
    """``Enum.member``, or ``record.field`` when the left name is a variable."""
    sink, en, mem = ctx.sink, e.enum.text, e.member.text
    t = scope.lookup(en)
    if isinstance(t, Record):
        f = t.field(mem)
        if f is None:
            names = [x.name for x in t.fields]
            sink.error(e.member.span, f"{t.callee} returns no '{mem}'", "unknown-field",
                       did_you_mean(mem, names) or f"its returns: {', '.join(names)}")
            return None
        return value_type(f.type)
    if t is not None or en in ctx.consts:
        what = f"holds {show_type(t)}" if t is not None else "is a constant"
        sink.error(e.span, f"'{en}' {what}, not a record: it has no fields", "field-access",
                   "fields are read from 'let r = F()' where F returns several values")
        return None
    if en not in ctx.enums:
        members = ctx.interface_enum(en)
        hint = did_you_mean(en, ctx.enums)
        if members is not None:  # a callee's enum, from a module this file did not import it from
            bare = f"'{mem}'" if mem in members else f"one of {', '.join(members)}"
            hint = (f"{en} is the enum of a callee's interface but is not imported here: "
                    f"write the member bare ({bare}) or import {en} from the callee's module")
        sink.error(e.enum.span, f"unknown enum '{en}'", "unknown-name", hint)
        return None
    if mem not in ctx.enums[en]:
        sink.error(e.member.span, f"enum {en} has no member '{mem}'", "unknown-member",
                   did_you_mean(mem, ctx.enums[en]) or
                   f"members: {', '.join(ctx.enums[en])}")
        return None
    return en


def _binary(ctx: BodyContext, e: A.Binary, scope: Scope) -> Type | None:
    if e.op in EQUALITY:
        lt = _expr(ctx, e.left, scope)
        rt = _expr(ctx, e.right, scope, expected=lt if isinstance(lt, str) else None)
        if lt is not None and rt is not None and lt != rt:
            ctx.sink.error(e.span, f"cannot compare {show_type(lt)} with {show_type(rt)}",
                           "type")
        return REAL
    lt = _expr(ctx, e.left, scope)
    rt = _expr(ctx, e.right, scope)
    for side, t in ((e.left, lt), (e.right, rt)):
        if t is not None and t != REAL:
            ctx.sink.error(side.span, f"'{e.op}' needs numbers, got {show_type(t)}", "type")
    return REAL
