"""What a robot offers a person who teaches it: cameras, marks, live readings, jogging.

A robot's optional ``teleop()`` returns a :class:`Teleop` (or a subclass); every method has
a default, so a robot without one is still taught through the page, with the default camera,
argument fields pre-filled by name and no jogging.  The web page (hsl.teach.web) and the
terminal keyboard teachers use the same offer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from ..signature import BOOL, REAL, CalleeSig, Field, SkillSig


@dataclass(frozen=True)
class Mark:
    """A point of a camera's image that a skill's arguments refer to (image fractions)."""

    camera: str | None
    u: float  # 0 left .. 1 right
    v: float  # 0 top .. 1 bottom
    label: str
    kind: str = "target"  # "target": where to get to; "robot": where the robot is


@dataclass(frozen=True)
class Axis:
    """One jog direction of an action's arguments: ``step`` (SI) per press of a key."""

    arg: int
    step: float
    unit: str
    label: str  # e.g. "ahead / back"
    keys: tuple[str, str]  # (plus, minus), as KeyboardEvent.key names


class Teleop:
    """The default offer; robots subclass it.  ``robot`` is the robot being taught."""

    cameras: tuple[str | None, ...] = (None,)  # named cameras, the first shown first
    sensing: frozenset[str] = frozenset()  # actions that look again (empty: see is_sensing)

    def __init__(self, robot):
        self.robot = robot

    def marks(self, skill: str, args: tuple) -> list[Mark]:
        """What ``skill(args)``'s arguments refer to, where the robot says it is."""
        return []

    def readings(self, skill: str, args: tuple) -> list[tuple[str, object, str]]:
        """(name, value, SI unit) the robot sees now: values that change while jogging."""
        return []

    def prefill(self, skill: str, args: tuple, callee: str) -> tuple | None:
        """The arguments a field for ``callee`` starts with (None: by name, else zero)."""
        return None

    def jog_axes(self, callee: str) -> tuple[Axis, ...]:
        """How ``callee`` can be jogged (empty: it cannot)."""
        return ()

    def jog(self, callee: str, axis: int, steps: int) -> None:
        """Move by ``steps`` (negative: the other way) along axis ``axis`` of ``callee``."""
        raise ValueError(f"{callee} cannot be jogged")

    def jogged(self, callee: str) -> tuple[tuple, tuple] | None:
        """(arguments, returns) of the motion jogged so far, recorded as one call of
        ``callee`` already carried out (None when nothing was jogged)."""
        return None

    def undo_jog(self, callee: str) -> bool:
        """Take back the last jog; False when there was none."""
        return False

    def end_jogs(self) -> None:
        """Forget the jogs (they were recorded as one operation, or a new skill began)."""

    def failure_reason(self) -> str:
        """Why the task is not done, in a sentence ('' when the robot cannot tell)."""
        return ""

    def mujoco(self):
        """(model, data) of the robot's MuJoCo scene, for a viewer (None: it has none)."""
        return None

    def is_sensing(self, callee: CalleeSig) -> bool:
        if self.sensing:
            return callee.name in self.sensing
        return callee.kind == "action" and not callee.params and bool(callee.returns)


def teleop_of(robot) -> Teleop:
    """The robot's offer, or the default one."""
    make = getattr(robot, "teleop", None)
    return make() if callable(make) else Teleop(robot)


def failure_reason(robot) -> str:
    """The robot's reason why its task is not done, or ''; never raises."""
    try:
        return teleop_of(robot).failure_reason() or ""
    except Exception:  # noqa: BLE001 - a reason is a courtesy, its failure no error
        return ""


def default_value(f: Field, enums: dict, lo: float = -math.inf, hi: float = math.inf):
    """A neutral starting value: zero (inside the range), false, the first enum member."""
    if f.type == REAL:
        return float(min(max(0.0, lo), hi))
    if f.type == BOOL:
        return 0.0
    members = enums.get(f.type, ())
    return members[0] if members else ""


def by_name(fields: Sequence[Field], *sources: tuple[Sequence[Field], tuple]):
    """Per field, the value of the first source field of the same name and type (or None)."""
    out = []
    for f in fields:
        value = None
        for src_fields, values in sources:
            for g, v in zip(src_fields, values):
                if g.name == f.name and g.type == f.type:
                    value = v
                    break
            if value is not None:
                break
        out.append(value)
    return out


def prefilled(fields: Sequence[Field], offered: tuple | None, named: list, enums: dict,
              ranges: Sequence[tuple[float, float]] | None = None) -> list:
    """Field values: the robot's offer, else a value of the same name, else a default."""
    out = []
    for k, f in enumerate(fields):
        lo, hi = ranges[k] if ranges else (-math.inf, math.inf)
        if offered is not None and k < len(offered):
            out.append(offered[k])
        elif named[k] is not None:
            out.append(named[k])
        else:
            out.append(default_value(f, enums, lo, hi))
    return out


def skill_fields(sig: SkillSig, enums: dict) -> dict:
    """A signature's fields as the page shows them (names, units, types, enum members)."""
    def one(fs):
        return [field_json(f, enums) for f in fs]
    return {"params": one(sig.params), "returns": one(sig.returns)}


def field_json(f: Field, enums: dict, lo: float = -math.inf, hi: float = math.inf) -> dict:
    d: dict[str, object] = {"name": f.name, "unit": f.unit, "type": f.type}
    if f.type not in (REAL, BOOL):
        d["members"] = list(enums.get(f.type, ()))
    if math.isfinite(lo):
        d["min"] = lo
    if math.isfinite(hi):
        d["max"] = hi
    return d
