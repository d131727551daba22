"""Demonstrations edited for the viewer's tests."""

from __future__ import annotations

from pathlib import Path

from hsl.demos.format import Header, Step, save


def diverging_copy(header: Header, steps: list[Step], at: int, folder: Path) -> Path:
    """The same run, except that step ``at`` returns early (a different operation)."""
    s = steps[at]
    changed = s._replace(op=None, op_args=tuple(s.args[:len(header.signatures[s.skill].returns)]))
    rest = [x for x in steps[at + 1:] if x.depth < s.depth]
    new = steps[:at] + [changed] + rest
    h = Header(**{**header.__dict__, "outcome": {**header.outcome, "steps": len(new)},
                  "teacher": "edited"})
    return save(folder, h, new)
