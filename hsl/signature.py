"""Skill signatures: what a skill's learned model sees and produces, hashed to match data to sketches."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Iterable, Mapping

REAL = "real"
# A flag: 0 or 1 at run time (the values of the literals false and true), two values to a
# learner (a choice between them, never a regression that can return 1e-16 for 0), so a
# rule can ask that both were seen.
BOOL = "bool"
BOOL_VALUES = ("false", "true")  # the learner's names for 0 and 1


def is_bool(v) -> bool:
    """Whether a value is a bool at run time or in data: 0 or 1 (as int, float or bool)."""
    return not isinstance(v, str) and v in (0, 1)


def numeric(typ: str) -> bool:
    """Values of this type are numbers at run time and in recorded data (real and bool)."""
    return typ in (REAL, BOOL)


@dataclass(frozen=True, slots=True)
class Field:
    """A parameter or a return value: its name, type ("real", "bool" or an enum name) and SI unit."""

    name: str
    type: str = REAL
    unit: str = ""

    def to_json(self) -> dict:
        d: dict[str, Any] = {"name": self.name, "type": self.type}
        if self.unit:
            d["unit"] = self.unit
        return d

    @staticmethod
    def from_json(d: Mapping) -> "Field":
        return Field(str(d["name"]), str(d.get("type", REAL)), str(d.get("unit", "")))


@dataclass(frozen=True, slots=True)
class CalleeSig:
    """Something a skill may call: a sub-skill or a robot action."""

    name: str
    kind: str  # "skill" | "action"
    params: tuple[Field, ...]
    returns: tuple[Field, ...]

    def to_json(self) -> dict:
        return {"name": self.name, "kind": self.kind,
                "params": [f.to_json() for f in self.params],
                "returns": [f.to_json() for f in self.returns]}

    @staticmethod
    def from_json(d: Mapping) -> "CalleeSig":
        return CalleeSig(str(d["name"]), str(d["kind"]),
                         tuple(Field.from_json(f) for f in d.get("params", ())),
                         tuple(Field.from_json(f) for f in d.get("returns", ())))


@dataclass(frozen=True)
class SkillSig:
    """The skill-step interface of one skill (HIL-MT Fig. 2) in a form that can be hashed.

    Two skills with the same signature take the same inputs and choose among the same
    operations, so demonstrations of one are training data for the other.
    """

    name: str
    params: tuple[Field, ...]
    returns: tuple[Field, ...]
    calls: tuple[CalleeSig, ...]
    enums: tuple[tuple[str, tuple[str, ...]], ...] = ()

    def callee(self, name: str) -> CalleeSig | None:
        for c in self.calls:
            if c.name == name:
                return c
        return None

    def called(self, name: str) -> CalleeSig:
        """The callee ``name``, for a caller that knows this skill calls it."""
        c = self.callee(name)
        if c is None:
            raise KeyError(f"skill {self.name} does not call {name}")
        return c

    @property
    def enum_members(self) -> dict[str, tuple[str, ...]]:
        return dict(self.enums)

    def to_json(self) -> dict:
        return {"name": self.name,
                "params": [f.to_json() for f in self.params],
                "returns": [f.to_json() for f in self.returns],
                "calls": [c.to_json() for c in self.calls],
                "enums": {k: list(v) for k, v in self.enums}}

    @staticmethod
    def from_json(d: Mapping) -> "SkillSig":
        return SkillSig(str(d["name"]),
                        tuple(Field.from_json(f) for f in d.get("params", ())),
                        tuple(Field.from_json(f) for f in d.get("returns", ())),
                        tuple(CalleeSig.from_json(c) for c in d.get("calls", ())),
                        tuple(sorted((str(k), tuple(map(str, v)))
                                     for k, v in dict(d.get("enums", {})).items())))

    @cached_property
    def hash(self) -> str:
        """A short digest of everything learning depends on (names of fields excluded)."""
        def fields(fs: Iterable[Field]) -> list:
            return [[f.type, f.unit] for f in fs]
        canon = {"name": self.name, "params": fields(self.params),
                 "returns": fields(self.returns),
                 "calls": [[c.name, c.kind, fields(c.params), fields(c.returns)]
                           for c in self.calls],
                 "enums": [[k, list(v)] for k, v in self.enums]}
        blob = json.dumps(canon, sort_keys=True, separators=(",", ":")).encode()
        return hashlib.sha256(blob).hexdigest()[:16]


def program_hash(sigs: Mapping[str, SkillSig]) -> str:
    """One digest for a whole sketch's set of skill signatures."""
    blob = ",".join(f"{n}={sigs[n].hash}" for n in sorted(sigs)).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def diff_signatures(expected: Mapping[str, SkillSig], found: Mapping[str, SkillSig]) -> list[str]:
    """Human-readable reasons why two sets of signatures differ (empty when they match)."""
    out = []
    for name in sorted(set(expected) | set(found)):
        a, b = expected.get(name), found.get(name)
        if a is None:
            out.append(f"skill {name} is not in the sketch")
        elif b is None:
            out.append(f"skill {name} is missing from the data")
        elif a.hash != b.hash:
            out.append(f"skill {name} changed: {describe_change(a, b)}")
    return out


def describe_change(a: SkillSig, b: SkillSig) -> str:
    """Why signature b (the data's) differs from a (the sketch's), in one phrase."""
    def types(fs):
        return ", ".join(f"{f.name}: {f.type}" + (f" {f.unit}" if f.unit else "")
                         for f in fs) or "none"
    if [(f.type, f.unit) for f in a.params] != [(f.type, f.unit) for f in b.params]:
        return f"arguments were ({types(b.params)}), now ({types(a.params)})"
    if [(f.type, f.unit) for f in a.returns] != [(f.type, f.unit) for f in b.returns]:
        return f"returns were ({types(b.returns)}), now ({types(a.returns)})"
    an, bn = [c.name for c in a.calls], [c.name for c in b.calls]
    if an != bn:
        return f"calls were {', '.join(bn) or 'nothing'}, now {', '.join(an) or 'nothing'}"
    for ca, cb in zip(a.calls, b.calls):
        if ca != cb:
            return f"callee {ca.name} changed its signature"
    if a.enums != b.enums:
        return "enum members changed"
    return "signature differs"
