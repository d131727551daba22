"""The checked program: what every later phase (run, trace, learn, serve) works from."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from ..errors import Span, UsageError
from ..modelspec import DEFAULT, Spec
from ..robot import Manifest
from ..signature import SkillSig
from ..syntax import ast as A

DEFAULT_TOLERANCE = 1e-6


@dataclass(frozen=True)
class SkillInfo:
    """One skill of a checked program."""

    sig: SkillSig
    decl: A.SkillDecl
    # Per callee (or "return"), one tolerance per argument, in SI units.
    tolerances: Mapping[str, tuple[float, ...]] = field(default_factory=dict)
    path: str = ""  # the file that declares it (a module's, for an imported skill)
    # The constants its body may name: value, or tuple of values, by name.
    consts: Mapping[str, object] = field(default_factory=dict)
    spec: Spec = DEFAULT  # the `model` clause, resolved (hsl.modelspec)

    @property
    def name(self) -> str:
        return self.sig.name

    @property
    def model(self) -> A.ModelSpec | None:
        return self.decl.model

    @property
    def is_hole(self) -> bool:
        return self.decl.is_hole

    def tolerance(self, callee: str | None) -> tuple[float, ...]:
        """Tolerances for the arguments of ``callee`` (None: for the returned values)."""
        if callee is None:
            n = len(self.sig.returns)
            return self.tolerances.get("return", (DEFAULT_TOLERANCE,) * n)
        c = self.sig.callee(callee)
        n = len(c.params) if c else 0
        return self.tolerances.get(callee, (DEFAULT_TOLERANCE,) * n)


@dataclass(frozen=True, slots=True)
class Definition:
    """Where a name a module can see is defined (for an editor's "go to definition")."""

    name: str
    kind: str  # "skill" | "enum" | "const" | "action" | "module"
    path: str  # the defining file; a robot's manifest for an action or a robot's enum
    span: Span


@dataclass(frozen=True)
class Task:
    name: str
    root: str
    args: tuple  # constant values, SI / enum member names
    decl: A.TaskDecl


@dataclass(frozen=True)
class Program:
    """A sketch that passed ``hsl check``: resolved names, signatures, constant task args."""

    path: str
    name: str  # the file's stem, e.g. "table"
    module: A.Module
    manifest: Manifest | None
    enums: Mapping[str, tuple[str, ...]]
    skills: Mapping[str, SkillInfo]
    tasks: Mapping[str, Task]
    source: str = ""
    # Every file of the program, the sketch's first: its AST and, per name it can see, where
    # that name is defined.
    modules: Mapping[str, A.Module] = field(default_factory=dict)
    definitions: Mapping[str, Mapping[str, Definition]] = field(default_factory=dict)

    @property
    def signatures(self) -> dict[str, SkillSig]:
        return {k: v.sig for k, v in self.skills.items()}

    @property
    def holes(self) -> list[str]:
        return [k for k, v in self.skills.items() if v.is_hole]

    @property
    def robot(self) -> str | None:
        return self.manifest.name if self.manifest else None

    @property
    def robot_name(self) -> str:
        """The robot the program runs on, for a caller that runs it."""
        if self.manifest is None:
            raise UsageError(f"{self.path}: the sketch names no robot (`robot NAME`), so it "
                             "cannot run")
        return self.manifest.name
