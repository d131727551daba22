"""Action-level episodes back into demonstrations.

An episode hsl exported carries its skill steps (see :mod:`hsl.datasets.episodes`):
:func:`rebuild` gives back the recorded demonstration, every skill's steps and the header, so
``hsl learn`` can fill every hole from it.  A dataset recorded elsewhere holds only
observations and actions: :func:`rebuild_leaf` makes each of its episodes one activation of
a leaf skill that calls one action at every row.
"""

from __future__ import annotations

import re

import numpy as np

from ..demos.format import (FORMAT_VERSION, MAX_COUNT, MAX_DEPTH, MAX_REAL, Demo, Header,
                            Step, parse_header)
from ..errors import DataError
from ..signature import SkillSig, diff_signatures
from .episodes import STEP_HEAD, EpisodeRows, Vocabulary, decode


def sketch_problems(voc: Vocabulary, signatures: dict[str, SkillSig]) -> list[str]:
    """Why the dataset's demonstrations are no data for this sketch (empty: they are)."""
    shared = set(voc.signatures) & set(signatures)
    if not shared:
        return [f"none of its skills ({', '.join(sorted(voc.signatures))}) is a skill of "
                "this sketch"]
    return diff_signatures({k: signatures[k] for k in shared},
                           {k: voc.signatures[k] for k in shared})


def _name(v: float, names: list[str], what: str, where: str) -> str | None:
    if not -1 <= v < len(names) or v != int(v):  # NaN fails both comparisons
        raise DataError(f"{where}: {v} is no {what} index")
    return names[int(v)] if v != -1 else None


def _count(v: float, limit: int, what: str, where: str) -> int:
    if not (0 <= v < limit and v == int(v)):
        raise DataError(f"{where}: {what} {v} is not a count below {limit:.0e}")
    return int(v)


def _values(row: np.ndarray, fields, enums: dict, where: str) -> tuple:
    if not np.all(np.isfinite(row)) or np.any(np.abs(row) > MAX_REAL):
        raise DataError(f"{where}: a value is not finite or beyond ±{MAX_REAL:g}")
    return decode(row, fields, enums, where)


def decode_step(row: np.ndarray, voc: Vocabulary, where: str) -> Step:
    """The skill step of :func:`hsl.datasets.episodes.encode_step`'s numbers."""
    skill = _name(row[0], voc.skills, "skill", where)
    sig = voc.signatures.get(skill or "")
    if skill is None or sig is None:
        raise DataError(f"{where}: skill {skill} has no signature in the dataset")
    depth = _count(row[1], MAX_DEPTH, "depth", where)
    cnt = _count(row[2], MAX_COUNT, "counter", where)
    prev, op = (_name(row[3], voc.callees, "callee", where),
                _name(row[4], voc.callees, "callee", where))
    pc, callee = sig.callee(prev) if prev else None, sig.callee(op) if op else None
    for name, c in ((prev, pc), (op, callee)):
        if name and c is None:
            raise DataError(f"{where}: {skill} does not call {name}")
    w, enums = voc.widths, sig.enum_members
    a = len(STEP_HEAD)
    r, o = a + w["args"], a + w["args"] + w["ret"]
    return Step(skill, _values(row[a:r], sig.params, enums, where), cnt, prev,
                _values(row[r:o], pc.returns if pc else (), enums, where), op,
                _values(row[o:o + w["op_args"]], callee.params if callee else sig.returns,
                        enums, where), depth)


def _block(numbers, voc: Vocabulary, where: str) -> list[Step]:
    k, w = voc.widths["steps"], voc.widths["step"]
    block = np.asarray(numbers, dtype=float)
    if block.size != k * w:
        raise DataError(f"{where}: {block.size} step numbers, expected {k} x {w}")
    return [decode_step(row, voc, f"{where}, step {i + 1}")
            for i, row in enumerate(block.reshape(k, w)) if row[0] != -1]


def rebuild(ep: EpisodeRows, voc: Vocabulary, source: dict, where: str) -> Demo:
    """The demonstration an hsl-exported episode was flattened from."""
    if ep.final_steps is None or "steps" not in ep.columns:
        raise DataError(f"{where}: no skill steps (not exported by this version of hsl)")
    steps: list[Step] = []
    for t in range(ep.n):
        here = f"{where}: action {t + 1}"
        block = _block(ep.columns["steps"][t], voc, here)
        chosen = block[-1] if block else None
        action = _name(ep.columns["action_id"][t], voc.actions, "action", here)
        if chosen is None or chosen.op != action:
            raise DataError(f"{here}: the action column ({action}) is not the skill step's "
                            f"({chosen.op if chosen else 'none'}): edited after export?")
        steps += block
    steps += _block(ep.final_steps, voc, f"{where}: after the last action")
    return Demo(_header(ep, voc, source, where), steps)


def _header(ep: EpisodeRows, voc: Vocabulary, source: dict, where: str) -> Header:
    """The recorded header, checked by the rules of a demonstration file's header: a
    dataset is downloaded data, and its task and seed name the file the import writes."""
    h = ep.header
    if not isinstance(h, dict):
        raise DataError(f"{where}: the episode's hsl header is not an object")
    recorded = h.get("source") or {}
    if not isinstance(recorded, dict):
        raise DataError(f"{where}: the header's source is not an object")
    raw = {"hsl_demo": FORMAT_VERSION, "program": voc.program, "robot": voc.robot,
           "signatures": {k: v.to_json() for k, v in voc.signatures.items()},
           "task": h.get("task", ep.task), "seed": h.get("seed", ep.seed),
           "outcome": h.get("outcome") or {}, "versions": h.get("versions") or {},
           "teacher": h.get("teacher"), "source": {**source, "recorded": recorded}}
    return parse_header(raw, where)


def _task_name(text) -> str:
    """A dataset's free-text task as a task name (it names the files the import writes)."""
    name = re.sub(r"[^A-Za-z0-9_.-]", "_", str(text or ""))[:64]
    if not name or not (name[0].isalpha() or name[0] == "_"):
        name = ("_" + name)[:64] if name else "imported"
    return name


def leaf_problem(signatures: dict[str, SkillSig], skill: str | None, action: str | None,
                 widths: dict[str, int]) -> str | None:
    """Why rows of (observation, action) cannot be steps of ``skill`` calling ``action``."""
    fits = [s for s, sig in sorted(signatures.items())
            if not sig.params and not sig.returns and sig.calls
            and all(c.kind == "action" for c in sig.calls)]
    offer = ("; skills of this sketch that can be: " + ", ".join(
        f"{s} (calls {', '.join(c.name for c in signatures[s].calls)})" for s in fits)
        if fits else "; this sketch has no such skill")
    if not skill or not action:
        return "name the skill and the action its rows are" + offer
    sig = signatures.get(skill)
    if sig is None:
        return f"the sketch has no skill {skill}" + offer
    callee = sig.callee(action)
    if skill not in fits:
        return (f"{skill} takes arguments, returns values or calls skills, which the "
                "dataset does not record" + offer)
    if callee is None:
        return f"{skill} does not call {action} (it calls " \
            f"{', '.join(c.name for c in sig.calls)})"
    if widths.get("action") != len(callee.params) or widths.get("obs") != len(callee.returns):
        return (f"its rows have {widths.get('action')} action and {widths.get('obs')} "
                f"observation values; {action} takes {len(callee.params)} and returns "
                f"{len(callee.returns)}")
    return None


def rebuild_leaf(ep: EpisodeRows, signatures: dict[str, SkillSig], skill: str, action: str,
                 program: str, robot: str, source: dict, where: str) -> Demo:
    """One activation of ``skill`` calling ``action`` at every row, the previous row's
    observation as the action's returns (checked by :func:`leaf_problem`)."""
    sig = signatures[skill]
    c, callee, enums = ep.columns, sig.called(action), sig.enum_members
    steps: list[Step] = []
    for t in range(ep.n):
        here = f"{where}: action {t + 1}"
        ret = _values(c["obs"][t], callee.returns, enums, here) if t else ()
        steps.append(Step(sig.name, (), t, action if t else None, ret, action,
                          _values(c["action"][t], callee.params, enums, here), 0))
    steps.append(Step(sig.name, (), ep.n, action,
                      _values(ep.final_obs, callee.returns, enums, where), None, (), 0))
    task = _task_name(ep.task)
    seed = ep.seed if isinstance(ep.seed, int) and not isinstance(ep.seed, bool) else None
    header = Header(program=program, signatures=signatures, robot=robot, task=task,
                    seed=seed, outcome={"success": ep.success, "steps": len(steps),
                                        "actions": ep.n}, teacher=None, source=source)
    return Demo(header, steps)

