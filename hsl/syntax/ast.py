"""The abstract syntax of hsl sketches: plain frozen dataclasses, each with its source span."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Iterator, Union

from ..errors import Span


@dataclass(frozen=True, slots=True)
class Name:
    text: str
    span: Span


# ------------------------------------------------------------------------ expressions

@dataclass(frozen=True, slots=True)
class Num:
    value: float  # already in SI units
    text: str  # as written, e.g. "45 cm"
    span: Span


@dataclass(frozen=True, slots=True)
class Bool:
    value: bool
    span: Span


@dataclass(frozen=True, slots=True)
class Var:
    """A bare name: a local, a parameter or an enum member (resolved by the checker)."""

    name: str
    span: Span


@dataclass(frozen=True, slots=True)
class Member:
    """``Enum.member``, or ``record.field`` when ``enum`` names a local (the checker tells)."""

    enum: Name
    member: Name
    span: Span


@dataclass(frozen=True, slots=True)
class Unary:
    op: str  # "-", "+", "not"
    operand: "Expr"
    span: Span


@dataclass(frozen=True, slots=True)
class Binary:
    op: str  # + - * / % == != < <= > >= and or
    left: "Expr"
    right: "Expr"
    span: Span


@dataclass(frozen=True, slots=True)
class Call:
    callee: Name
    args: tuple["Expr", ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Tuple:
    items: tuple["Expr", ...]
    span: Span


Expr = Union[Num, Bool, Var, Member, Unary, Binary, Call, Tuple]


# ------------------------------------------------------------------------- statements

@dataclass(frozen=True, slots=True)
class Let:
    targets: tuple[Name, ...]  # more than one: destructuring a multi-value call
    value: Expr
    span: Span
    destructure: bool = False


@dataclass(frozen=True, slots=True)
class Assign:
    target: Name
    value: Expr
    span: Span


@dataclass(frozen=True, slots=True)
class AssignTuple:
    """``a, b = Call(...)``: destructuring into variables declared before."""

    targets: tuple[Name, ...]
    value: Expr
    span: Span


@dataclass(frozen=True, slots=True)
class Block:
    stmts: tuple["Stmt", ...]
    span: Span


@dataclass(frozen=True, slots=True)
class If:
    branches: tuple[tuple[Expr, Block], ...]  # if, then each elif
    orelse: Block | None
    span: Span


@dataclass(frozen=True, slots=True)
class While:
    cond: Expr
    body: Block
    span: Span


@dataclass(frozen=True, slots=True)
class Break:
    span: Span


@dataclass(frozen=True, slots=True)
class Continue:
    span: Span


@dataclass(frozen=True, slots=True)
class Return:
    values: tuple[Expr, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class CallStmt:
    call: Call
    span: Span


Stmt = Union[Let, Assign, AssignTuple, If, While, Break, Continue, Return, CallStmt]


# ------------------------------------------------------------------------ declarations

@dataclass(frozen=True, slots=True)
class Param:
    name: Name
    type: Name
    unit: Name | None
    span: Span


@dataclass(frozen=True, slots=True)
class Family:
    """A model family by name (``quadratic``), optionally with a degree (``poly(3)``)."""

    name: Name
    degree: int | None
    span: Span


@dataclass(frozen=True, slots=True)
class Timed:
    """``timed X``: one X per step-counter value, up to ``cap`` when given."""

    inner: "ModelSpec"
    cap: int | None
    span: Span


@dataclass(frozen=True, slots=True)
class Choice:
    """``A | B``: chosen by internal cross-validation."""

    options: tuple["ModelSpec", ...]
    span: Span


ModelSpec = Union[Family, Timed, Choice]


@dataclass(frozen=True, slots=True)
class Tolerance:
    target: Name  # a callee, or "return"
    values: tuple[Expr, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class RangeSpec:
    """``range Callee (lo, ...) (hi, ...)`` inside a ``reinforce`` clause."""

    target: Name
    low: tuple[Expr, ...]
    high: tuple[Expr, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Reinforce:
    """``reinforce goal (...) achieved (...) within T budget N observe S [range C (...) (...)]``:
    the hole is goal-conditioned and learned by reinforcement (meaning: hsl/check/rl.py).
    ``parts`` lists the part keywords in the order written (repeats are errors)."""

    goal: tuple[Name, ...]
    achieved: tuple[Name, ...]
    within: Expr | None
    budget: Expr | None
    observe: Name | None
    ranges: tuple[RangeSpec, ...]
    parts: tuple[str, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Hole:
    span: Span


@dataclass(frozen=True, slots=True)
class RobotDecl:
    name: Name
    span: Span


@dataclass(frozen=True, slots=True)
class ImportDecl:
    """``import a.b`` (every definition of module a/b.hsl) or ``from a.b import X, Y``."""

    module: tuple[Name, ...]  # the dotted parts
    names: tuple[Name, ...] | None  # None: everything the module defines
    span: Span

    @property
    def module_name(self) -> str:
        return ".".join(n.text for n in self.module)


@dataclass(frozen=True, slots=True)
class ConstDecl:
    """``const NAME = value``: a number (with a unit), an enum member or a tuple of them."""

    name: Name
    value: "Expr"
    span: Span


@dataclass(frozen=True, slots=True)
class EnumDecl:
    name: Name
    members: tuple[Name, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class TaskDecl:
    name: Name
    root: Call
    span: Span


@dataclass(frozen=True, slots=True)
class SkillDecl:
    name: Name
    params: tuple[Param, ...]
    returns: tuple[Param, ...]
    calls: tuple[Name, ...]
    model: ModelSpec | None
    tolerances: tuple[Tolerance, ...]
    body: Block | Hole
    span: Span
    calls_clauses: int = 0  # how many `calls` clauses there were (more than one is an error)
    model_clauses: int = 0
    reinforce: tuple[Reinforce, ...] = ()  # more than one is an error

    @property
    def is_hole(self) -> bool:
        return isinstance(self.body, Hole)


Item = Union[RobotDecl, ImportDecl, ConstDecl, EnumDecl, TaskDecl, SkillDecl]


@dataclass(frozen=True, slots=True)
class Module:
    """One parsed sketch file."""

    path: str
    items: tuple[Item, ...]

    @property
    def skills(self) -> tuple[SkillDecl, ...]:
        return tuple(i for i in self.items if isinstance(i, SkillDecl))

    @property
    def enums(self) -> tuple[EnumDecl, ...]:
        return tuple(i for i in self.items if isinstance(i, EnumDecl))

    @property
    def tasks(self) -> tuple[TaskDecl, ...]:
        return tuple(i for i in self.items if isinstance(i, TaskDecl))

    @property
    def robots(self) -> tuple[RobotDecl, ...]:
        return tuple(i for i in self.items if isinstance(i, RobotDecl))

    @property
    def imports(self) -> tuple[ImportDecl, ...]:
        return tuple(i for i in self.items if isinstance(i, ImportDecl))

    @property
    def consts(self) -> tuple[ConstDecl, ...]:
        return tuple(i for i in self.items if isinstance(i, ConstDecl))


# --------------------------------------------------------------------------- utilities
# Like CPython's ``ast``: one generic way to visit a tree, so that no pass hand-writes its own
# walk (and misses a node kind added later).  Every walk here is iterative: bodies may nest
# up to the parser's limit, and recursion would cost Python frames for each level.

_POSITIONS = frozenset({"span", "path"})  # where a node was read from, not what it says
_PRIMITIVE = frozenset({"str", "float", "bool", "int", "int | None"})
_NODE, _FLAT, _NESTED = 0, 1, 2
_SPECS: dict[type, tuple[tuple[str, int], ...]] = {}


def _spec(cls: type) -> tuple[tuple[str, int], ...]:
    """The fields of a node class that may hold nodes, and how (read from the annotations)."""
    spec = _SPECS.get(cls)
    if spec is None:
        out = []
        for f in fields(cls):
            t = str(f.type)
            if f.name in _POSITIONS or t in _PRIMITIVE or t.startswith("tuple[str"):
                continue
            kind = _NESTED if t.startswith("tuple[tuple[") else \
                _FLAT if t.startswith("tuple[") else _NODE
            out.append((f.name, kind))
        spec = _SPECS[cls] = tuple(out)
    return spec


def iter_child_nodes(node) -> Iterator:
    """The AST nodes directly inside ``node``, in source order (tuples are looked into)."""
    for name, kind in _spec(type(node)):
        value = getattr(node, name)
        if value is None:
            continue
        if kind == _NODE:
            yield value
        elif kind == _FLAT:
            yield from value
        else:
            for part in value:
                yield from part


def walk(node) -> Iterator:
    """``node`` and every node inside it, parents before children, in source order."""
    todo = [node]
    while todo:
        n = todo.pop()
        yield n
        todo.extend(reversed(tuple(iter_child_nodes(n))))


def compare(a, b) -> bool:
    """Whether two trees say the same thing, wherever they were read from (spans ignored)."""
    todo = [(a, b)]
    while todo:
        x, y = todo.pop()
        if type(x) is not type(y):
            return False
        if type(x) is tuple:
            if len(x) != len(y):
                return False
            todo.extend(zip(x, y))
        elif hasattr(x, "__dataclass_fields__"):
            todo.extend((getattr(x, f.name), getattr(y, f.name)) for f in fields(x)
                        if f.name not in _POSITIONS)
        elif x != y:
            return False
    return True
