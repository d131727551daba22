"""A recorded run (a demonstration, with frames when it has them) as the viewer's data.

Steps are stored column by column with a table of names, so a 20,000-step trace is a few
hundred kilobytes of JSON that the page reads in milliseconds.
"""

from __future__ import annotations

from typing import Any, Sequence

from ..demos.format import Demo, Header, Step
from ..errors import DataError
from ..signature import SkillSig


def check_complete(header: Header, steps: Sequence[Step], where: str) -> None:
    """Refuse a file that lost its last lines: the header counts the steps recorded."""
    expected = header.outcome.get("steps")
    if isinstance(expected, int) and not isinstance(expected, bool) and expected != len(steps):
        raise DataError(f"{where}: truncated demonstration: its header records {expected} "
                        f"skill steps, the file holds {len(steps)}")


def _fields(fields) -> list[list[str]]:
    return [[f.name, f.unit, f.type] for f in fields]


def signature_json(sig: SkillSig) -> dict[str, Any]:
    """What the page needs to show values with their names and units."""
    return {"params": _fields(sig.params), "returns": _fields(sig.returns),
            "calls": {c.name: {"kind": c.kind, "params": _fields(c.params),
                               "returns": _fields(c.returns)} for c in sig.calls}}


def run_json(name: str, header: Header, steps: Sequence[Step],
             frames: dict | None = None, origin: str = "") -> dict[str, Any]:
    """One run for the page: its header facts, its steps as columns, its frames."""
    names: dict[str, int] = {}

    def idx(n: str | None) -> int:
        if n is None:
            return -1
        if n not in names:
            names[n] = len(names)
        return names[n]

    cols: dict[str, list] = {k: [] for k in ("skill", "cnt", "prev", "op", "depth", "args",
                                             "ret", "op_args")}
    for s in steps:
        cols["skill"].append(idx(s.skill))
        cols["cnt"].append(s.cnt)
        cols["prev"].append(idx(s.prev))
        cols["op"].append(idx(s.op))
        cols["depth"].append(s.depth)
        cols["args"].append(list(s.args))
        cols["ret"].append(list(s.ret))
        cols["op_args"].append(list(s.op_args))
    return {"name": name, "origin": origin, "program": header.program, "task": header.task,
            "robot": header.robot, "seed": header.seed, "teacher": header.teacher,
            "outcome": header.outcome, "source": header.source,
            "signatures": {k: signature_json(v) for k, v in sorted(header.signatures.items())},
            "names": list(names), "n": len(steps), "steps": cols, "frames": frames}


def demo_run(demo: Demo, frames: dict | None = None) -> dict[str, Any]:
    where = str(demo.path) if demo.path else demo.name
    check_complete(demo.header, demo.steps, where)
    return run_json(demo.name, demo.header, demo.steps, frames, where)
