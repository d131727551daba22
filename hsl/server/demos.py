"""Checking an uploaded demonstration against a task's signatures, and its content digest."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass

from ..demos.format import (Header, Step, check_signatures, parse_header, parse_line,
                            parse_step)
from ..errors import DataError
from ..signature import Field, SkillSig, numeric, program_hash


@dataclass(frozen=True)
class Upload:
    """A demonstration that passed every check, ready to be stored as uploaded."""

    header: Header
    steps: tuple[Step, ...]
    digest: str
    size: int


def digest(header: Header, steps: tuple[Step, ...]) -> str:
    """What was demonstrated, not when: timings, versions and provenance are left out, so a
    re-recording of the same episode, or a retried upload, has the same digest."""
    canon = {"robot": header.robot, "task": header.task, "seed": header.seed,
             "teacher": header.teacher, "signatures": program_hash(header.signatures),
             "steps": [s.to_json() for s in steps]}
    blob = json.dumps(canon, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def parse(text: str, where: str) -> tuple[Header, tuple[Step, ...]]:
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise DataError(f"{where}: empty demonstration")
    header = parse_header(parse_line(lines[0], f"{where}:1"), f"{where}:1")
    seed = header.seed
    if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool)
                             or abs(seed) >= 2**63):
        raise DataError(f"{where}:1: malformed header (seed must be an integer or null)")
    if header.teacher is not None and not isinstance(header.teacher, str):
        raise DataError(f"{where}:1: malformed header (teacher must be a string or null)")
    steps = []
    for i, line in enumerate(lines[1:], start=2):
        if line.strip():
            steps.append(parse_step(parse_line(line, f"{where}:{i}"), f"{where}:{i}"))
    return header, tuple(steps)


def check(text: str, expect: Mapping[str, SkillSig], program_task: str, robot: str | None,
          where: str = "demonstration") -> Upload:
    """Parse ``text`` and refuse it unless it is a demonstration of this task and sketch."""
    header, steps = parse(text, where)
    if header.task != program_task:
        raise DataError(f"{where}: a demonstration of task '{header.task}', not of "
                        f"'{program_task}'")
    if robot and header.robot and header.robot != robot:
        raise DataError(f"{where}: recorded on robot '{header.robot}', the task runs on "
                        f"'{robot}'")
    check_signatures(header, expect, where)
    if not set(header.signatures) & set(expect):
        raise DataError(f"{where}: recorded with a sketch that shares no skill with this "
                        "task's sketch")
    for i, s in enumerate(steps, start=2):
        _check_step(s, header.signatures, f"{where}:{i}")
    return Upload(header, steps, digest(header, steps), len(text.encode("utf-8")))


def _check_step(s: Step, sigs: Mapping[str, SkillSig], where: str) -> None:
    """Refuse steps that no learner could use: unknown names, wrong arities, bad values."""
    sig = sigs.get(s.skill)
    if sig is None:
        raise DataError(f"{where}: skill {s.skill} is not in the demonstration's signatures")
    _values(s.args, sig.params, sig, f"{where}: arguments of {s.skill}")
    if s.prev is not None:
        prev = sig.callee(s.prev)
        if prev is None:
            raise DataError(f"{where}: {s.skill} cannot have called {s.prev}")
        _values(s.ret, prev.returns, sig, f"{where}: values {s.prev} returned to {s.skill}")
    elif s.ret:
        raise DataError(f"{where}: returned values without a previous call")
    if s.op is None:
        _values(s.op_args, sig.returns, sig, f"{where}: values {s.skill} returned")
        return
    callee = sig.callee(s.op)
    if callee is None:
        raise DataError(f"{where}: {s.skill} does not call {s.op} (calls: "
                        f"{', '.join(c.name for c in sig.calls) or 'nothing'})")
    _values(s.op_args, callee.params, sig, f"{where}: arguments of {s.op}")


def _values(vals: tuple, fields: tuple[Field, ...], sig: SkillSig, what: str) -> None:
    if len(vals) != len(fields):
        raise DataError(f"{what}: {len(vals)} values, the signature has {len(fields)}")
    members = sig.enum_members
    for v, f in zip(vals, fields):
        if numeric(f.type):
            if isinstance(v, str):
                raise DataError(f"{what}: {f.name} must be a number, got '{v}'")
        elif not isinstance(v, str):
            raise DataError(f"{what}: {f.name} must be a member of {f.type}, got {v!r}")
        elif f.type in members and v not in members[f.type]:
            raise DataError(f"{what}: '{v}' is not a member of {f.type}")
