"""The abstract syntax of hsl sketches: plain frozen dataclasses, each with its source span."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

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
    """``Enum.member``."""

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


Item = Union[RobotDecl, EnumDecl, TaskDecl, SkillDecl]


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
