"""Demonstrations as action-level episodes, the shape offline-RL and robot-learning tools read.

A demonstration records skill steps; other tools expect one row per robot action.
:func:`flatten` turns a demonstration set into such rows and keeps the hierarchy as extra
columns; :func:`rebuild` turns rows back into skill steps of a sketch's leaf skills (skills
whose every callee is an action).  Both formats (Minari, LeRobot) store the same table.

Per action row (N rows per episode):

* ``action_id``, ``action``: the action (an index into ``actions``) and its arguments,
  zero-padded to the widest action; enum values as their member index.
* ``obs_id``, ``obs``: what the robot last returned before this action: the action whose
  returns these are (-1: none yet) and its returned values, zero-padded.  ``final_obs_id``
  and ``final_obs`` are what the last action returned.
* ``reward``: 1 on the last action of a successful demonstration, else 0;
  ``terminated`` / ``truncated``: the last action of a successful / failed one.
* the hierarchy, for the leaf skill that chose the action: ``stack`` (indices into
  ``skills``, root first, -1-padded), ``counters`` (each stack skill's step counter), ``args``
  (the leaf's arguments), ``prev`` / ``ret`` (its previous callee, an index into ``callees``,
  and what that returned), ``returns`` / ``return_values`` (whether the leaf returned right
  after this action, and what).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..demos.format import Demo, Header, Step
from ..errors import DataError
from ..signature import Field, SkillSig

INT_COLUMNS = ("action_id", "obs_id", "prev")
MATRIX_COLUMNS = ("action", "obs", "stack", "counters", "args", "ret", "return_values")


@dataclass
class Episode:
    """One demonstration's action rows: column name -> array with one row per action."""

    columns: dict[str, np.ndarray]
    final_obs_id: int
    final_obs: np.ndarray
    task: str
    seed: int | None
    success: bool

    @property
    def n(self) -> int:
        return len(self.columns["action_id"])


@dataclass
class Vocabulary:
    """The names and widths every episode of a dataset shares (stored as dataset metadata)."""

    actions: list[str]
    skills: list[str]
    callees: list[str]
    widths: dict[str, int] = field(default_factory=dict)
    program: str = ""
    robot: str = ""

    def to_json(self) -> dict:
        return {"actions": self.actions, "skills": self.skills, "callees": self.callees,
                "widths": self.widths, "program": self.program, "robot": self.robot}

    @staticmethod
    def from_json(d: dict) -> "Vocabulary":
        try:
            return Vocabulary(list(d["actions"]), list(d["skills"]), list(d["callees"]),
                              {k: int(v) for k, v in dict(d["widths"]).items()},
                              str(d.get("program", "")), str(d.get("robot", "")))
        except (KeyError, TypeError, ValueError) as e:
            raise DataError(f"dataset metadata: malformed hsl vocabulary ({e})") from None


def _encode(values: Sequence, fields: Sequence[Field], enums: dict, width: int,
            where: str) -> np.ndarray:
    out = np.zeros(width)
    for i, v in enumerate(values):
        if isinstance(v, str):
            members = enums.get(fields[i].type, ()) if i < len(fields) else ()
            if v not in members:
                raise DataError(f"{where}: {v!r} is not a member of {fields[i].type}")
            v = members.index(v)
        out[i] = float(v)
    return out


def _decode(row: np.ndarray, fields: Sequence[Field], enums: dict, where: str) -> tuple:
    out = []
    for i, f in enumerate(fields):
        v = float(row[i]) if i < len(row) else 0.0
        if f.type != "real":
            members = enums.get(f.type, ())
            k = int(round(v))
            if not 0 <= k < len(members):
                raise DataError(f"{where}: {v} is no member index of {f.type}")
            out.append(members[k])
        else:
            out.append(v)
    return tuple(out)


def vocabulary(demos: Sequence[Demo]) -> Vocabulary:
    actions, skills, callees = set(), set(), set()
    w = {"action": 0, "obs": 0, "stack": 1, "args": 0, "ret": 0, "return_values": 0}
    for d in demos:
        for s, sig in d.header.signatures.items():
            skills.add(s)
            for c in sig.calls:
                callees.add(c.name)
                if c.kind == "action":
                    actions.add(c.name)
                    w["action"] = max(w["action"], len(c.params))
                    w["obs"] = max(w["obs"], len(c.returns))
                w["ret"] = max(w["ret"], len(c.returns))
            w["args"] = max(w["args"], len(sig.params))
            w["return_values"] = max(w["return_values"], len(sig.returns))
        w["stack"] = max([w["stack"]] + [s.depth + 1 for s in d.steps])
    w["counters"] = w["stack"]
    first = demos[0].header if demos else None
    return Vocabulary(sorted(actions), sorted(skills), sorted(callees), w,
                      first.program if first else "", first.robot if first else "")


def flatten(demo: Demo, voc: Vocabulary) -> Episode:
    """The action rows of one demonstration."""
    sigs, rows = demo.header.signatures, []
    stack: list[tuple[str, int]] = []  # (skill, its latest step counter), root first
    last_obs: tuple[int, np.ndarray] = (-1, np.zeros(voc.widths["obs"]))
    pending: dict[str, int] = {}  # leaf skill -> the row of its latest action, until its next step
    for i, st in enumerate(demo.steps):
        where = f"{demo.name}: step {i + 1}"
        sig = sigs.get(st.skill)
        if sig is None:
            raise DataError(f"{where}: skill {st.skill} is not in the header's signatures")
        del stack[st.depth:]
        stack.append((st.skill, st.cnt))
        enums = sig.enum_members
        prev = sig.callee(st.prev) if st.prev else None
        if st.skill in pending:  # the step after an action: what that action returned
            r = rows[pending.pop(st.skill)]
            if prev is not None and prev.kind == "action":
                last_obs = (voc.actions.index(prev.name),
                            _encode(st.ret, prev.returns, enums, voc.widths["obs"], where))
            if st.op is None:
                r["returns"] = True
                r["return_values"] = _encode(st.op_args, sig.returns, enums,
                                             voc.widths["return_values"], where)
        callee = sig.callee(st.op) if st.op else None
        if callee is None or callee.kind != "action":
            continue
        names = [voc.skills.index(s) for s, _ in stack]
        rows.append({
            "action_id": voc.actions.index(callee.name),
            "action": _encode(st.op_args, callee.params, enums, voc.widths["action"], where),
            "obs_id": last_obs[0], "obs": last_obs[1],
            "stack": np.pad(names, (0, voc.widths["stack"] - len(names)), constant_values=-1),
            "counters": np.pad([c for _, c in stack], (0, voc.widths["stack"] - len(stack)),
                               constant_values=-1),
            "args": _encode(st.args, sig.params, enums, voc.widths["args"], where),
            "prev": voc.callees.index(st.prev) if st.prev else -1,
            "ret": _encode(st.ret, prev.returns if prev else (), enums, voc.widths["ret"],
                           where),
            "returns": False, "return_values": np.zeros(voc.widths["return_values"])})
        pending[st.skill] = len(rows) - 1
    if not rows:
        raise DataError(f"{demo.name}: no actions recorded: nothing to export")
    success = bool(demo.header.outcome.get("success"))
    n = len(rows)
    cols = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    cols["reward"] = np.zeros(n)
    cols["reward"][-1] = 1.0 if success else 0.0
    cols["terminated"] = np.zeros(n, bool)
    cols["truncated"] = np.zeros(n, bool)
    (cols["terminated"] if success else cols["truncated"])[-1] = True
    return Episode(cols, last_obs[0], last_obs[1], demo.header.task, demo.header.seed, success)


def leaf_skills(signatures: dict[str, SkillSig], actions: Sequence[str]) -> list[str]:
    """Skills of a sketch whose every callee is one of ``actions``."""
    return sorted(s for s, sig in signatures.items()
                  if sig.calls and all(c.kind == "action" and c.name in actions
                                       for c in sig.calls))


def rebuild(ep: Episode, voc: Vocabulary, signatures: dict[str, SkillSig], program: str,
            robot: str, source: dict, skill: str | None = None) -> Demo:
    """Skill steps of the sketch's leaf skills from one episode's action rows.

    With the hierarchy columns (datasets hsl wrote) every step of every leaf skill comes
    back exactly; without them (``skill`` names the leaf), the rows become one activation of
    ``skill`` that must take no arguments, its returns read from the observations.
    """
    c = ep.columns
    leaves = leaf_skills(signatures, voc.actions)
    hier = "stack" in c
    steps: list[Step] = []
    for t in range(ep.n):
        where = f"episode {ep.task}-{ep.seed}: action {t + 1}"
        name = voc.actions[int(c["action_id"][t])]
        leaf = voc.skills[int([k for k in c["stack"][t] if k >= 0][-1])] if hier else skill
        if hier and leaf not in leaves:
            continue  # a skill that also calls skills: its other steps are not action rows
        if leaf not in leaves:
            raise DataError(f"{where}: skill {leaf} of the dataset is not a skill of this "
                            f"sketch that calls only the dataset's actions "
                            f"({', '.join(leaves) or 'none'})")
        sig = signatures[leaf]
        enums = sig.enum_members
        callee = sig.callee(name)
        if callee is None:
            raise DataError(f"{where}: {leaf} does not call {name}")
        if hier:
            depth = int((c["stack"][t] >= 0).sum()) - 1
            cnt = int(c["counters"][t][depth])
            prev = voc.callees[int(c["prev"][t])] if c["prev"][t] >= 0 else None
            pc = sig.callee(prev) if prev else None
            args = _decode(c["args"][t], sig.params, enums, where)
            ret = _decode(c["ret"][t], pc.returns, enums, where) if pc else ()
        else:
            if sig.params:
                raise DataError(f"{where}: {leaf} takes arguments the dataset does not record")
            depth, cnt, args = 0, t, ()
            prev = voc.actions[int(c["action_id"][t - 1])] if t else None
            pc = sig.callee(prev) if prev else None
            ret = _decode(c["obs"][t], pc.returns, enums, where) if pc else ()
        steps.append(Step(leaf, args, cnt, prev, ret, name,
                          _decode(c["action"][t], callee.params, enums, where), depth))
        back = bool(c["returns"][t]) if hier else t == ep.n - 1
        if back:
            obs = (_decode(c["obs"][t + 1] if t + 1 < ep.n else ep.final_obs, callee.returns,
                           enums, where))
            values = (_decode(c["return_values"][t], sig.returns, enums, where) if hier
                      else ())
            if not hier and sig.returns:
                raise DataError(f"{where}: {leaf} returns values the dataset does not record")
            steps.append(Step(leaf, args, cnt + 1, name, obs, None, values, depth))
    task = re.sub(r"[^A-Za-z0-9_.-]", "_", ep.task) or "imported"  # it names the file
    header = Header(program=program, signatures=signatures, robot=robot, task=task,
                    seed=ep.seed, outcome={"success": ep.success, "steps": len(steps),
                                           "actions": ep.n},
                    teacher=None, source=source)
    return Demo(header, steps)
