"""Demonstrations as action-level episodes, the shape offline-RL and robot-learning tools read.

A demonstration records skill steps; other tools expect one row per robot action.
:func:`flatten` turns a demonstration into such rows and keeps the hierarchy as extra columns,
so that :mod:`hsl.datasets.rebuild` can give back every skill step.  Both formats (Minari,
LeRobot) store the same table.

Per action row (N rows per episode):

* ``action_id``, ``action``: the action (an index into ``actions``) and its arguments,
  zero-padded to the widest action; enum values as their member index.
* ``obs_id``, ``obs``: what the robot last returned before this action: the action whose
  returns these are (-1: none yet) and its returned values, zero-padded.  ``final_obs_id``
  and ``final_obs`` are what the last action returned.
* ``reward``: 1 on the last action of a successful demonstration, else 0;
  ``terminated`` / ``truncated``: the last action of a successful / failed one.
* the hierarchy when the action was chosen: ``stack`` (the active skills, indices into
  ``skills``, root first, -1-padded) and ``counters`` (each one's step counter); for the leaf
  skill that chose it, ``args`` (its arguments), ``prev`` / ``ret`` (its previous callee, an
  index into ``callees``, and what that returned), ``returns`` / ``return_values`` (whether
  it returned right after this action, and what).
* ``steps``: every skill step since the previous action, up to and including the step that
  chose this one (``widths["steps"]`` rows of ``widths["step"]`` numbers, see
  :func:`encode_step`; unused rows have skill -1).  ``final_steps`` holds the steps after the
  last action (the skills returning).  Together they are the whole demonstration.

``frames`` (when the demonstration has them): N + 1 pictures, frame ``k`` taken after ``k``
actions, so frame ``t`` is what the robot looked like when action ``t`` was chosen.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..demos.format import Demo, Step
from ..errors import DataError
from ..signature import BOOL, REAL, CalleeSig, Field, SkillSig

# The numbers of one encoded skill step, before its args, ret and op_args (-1: none)
STEP_HEAD = ("skill", "depth", "cnt", "prev", "op")
# per-episode header fields kept so that an import gives back the recorded header
HEADER_KEYS = ("task", "seed", "teacher", "outcome", "versions", "source")


@dataclass
class EpisodeRows:
    """One demonstration's action rows: column name -> array with one row per action."""

    columns: dict[str, np.ndarray]
    final_obs_id: int
    final_obs: np.ndarray
    task: str
    seed: int | None
    success: bool
    final_steps: np.ndarray | None = None  # (steps, step) numbers; None: not an hsl export
    header: dict = field(default_factory=dict)  # HEADER_KEYS of the demonstration
    frames: np.ndarray | None = None  # (N + 1, height, width, 3) uint8

    @property
    def n(self) -> int:
        return len(self.columns["action_id"])

    def steps_after(self) -> np.ndarray:
        """``final_steps``, which a dataset format needs to store an hsl export."""
        if self.final_steps is None:
            raise DataError("an episode without hsl's skill steps (read from a dataset "
                            "recorded elsewhere) cannot be written as an hsl export")
        return self.final_steps


def all_frames(episodes: Sequence[EpisodeRows]) -> list[np.ndarray] | None:
    """Every episode's frames, or None unless there are episodes and each has frames."""
    frames = [ep.frames for ep in episodes if ep.frames is not None]
    return frames if episodes and len(frames) == len(episodes) else None


@dataclass
class Vocabulary:
    """The names and widths every episode of a dataset shares (stored as dataset metadata)."""

    actions: list[str]
    skills: list[str]
    callees: list[str]
    widths: dict[str, int] = field(default_factory=dict)
    program: str = ""
    robot: str = ""
    signatures: dict[str, SkillSig] = field(default_factory=dict)

    @property
    def hierarchical(self) -> bool:
        """Whether the episodes carry their skill steps (datasets hsl wrote)."""
        return bool(self.signatures) and "step" in self.widths

    def to_json(self) -> dict:
        return {"actions": self.actions, "skills": self.skills, "callees": self.callees,
                "widths": self.widths, "program": self.program, "robot": self.robot,
                "signatures": {k: v.to_json() for k, v in sorted(self.signatures.items())}}

    @staticmethod
    def from_json(d: dict) -> "Vocabulary":
        try:
            return Vocabulary(list(d["actions"]), list(d["skills"]), list(d["callees"]),
                              {k: int(v) for k, v in dict(d["widths"]).items()},
                              str(d.get("program", "")), str(d.get("robot", "")),
                              {k: SkillSig.from_json(v)
                               for k, v in dict(d.get("signatures") or {}).items()})
        except (KeyError, TypeError, ValueError, AttributeError) as e:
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


def decode(row: np.ndarray, fields: Sequence[Field], enums: dict, where: str) -> tuple:
    """Values of ``fields`` from their numbers (enum members from member indices)."""
    out = []
    for i, f in enumerate(fields):
        v = float(row[i]) if i < len(row) else 0.0
        if f.type == BOOL:
            out.append(float(round(v)))
        elif f.type != REAL:
            members = enums.get(f.type, ())
            k = int(round(v))
            if not 0 <= k < len(members):
                raise DataError(f"{where}: {v} is no member index of {f.type}")
            out.append(members[k])
        else:
            out.append(v)
    return tuple(out)


def _action(sig: SkillSig, op: str | None) -> CalleeSig | None:
    """The action ``op`` calls, or None when it is no action (a skill, or the return)."""
    callee = sig.callee(op) if op else None
    return callee if callee is not None and callee.kind == "action" else None


def _action_steps(demo: Demo) -> list[int]:
    """Indices of the steps whose operation is a robot action."""
    sigs = demo.header.signatures
    return [i for i, s in enumerate(demo.steps)
            if s.skill in sigs and _action(sigs[s.skill], s.op) is not None]


def _blocks(demo: Demo) -> list[list[Step]]:
    """The steps up to each action (one block per action), then the steps after the last."""
    out, start = [], 0
    for i in _action_steps(demo):
        out.append(demo.steps[start:i + 1])
        start = i + 1
    return out + [demo.steps[start:]]


def vocabulary(demos: Sequence[Demo]) -> Vocabulary:
    actions, skills, callees = set(), set(), set()
    w = {"action": 0, "obs": 0, "stack": 1, "args": 0, "ret": 0, "return_values": 0,
         "op_args": 0, "steps": 1}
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
                w["op_args"] = max(w["op_args"], len(c.params))
            w["args"] = max(w["args"], len(sig.params))
            w["return_values"] = max(w["return_values"], len(sig.returns))
            w["op_args"] = max(w["op_args"], len(sig.returns))
        w["stack"] = max([w["stack"]] + [s.depth + 1 for s in d.steps])
        w["steps"] = max([w["steps"]] + [len(b) for b in _blocks(d)])
    w["counters"] = w["stack"]
    w["step"] = len(STEP_HEAD) + w["args"] + w["ret"] + w["op_args"]
    first = demos[0].header if demos else None
    return Vocabulary(sorted(actions), sorted(skills), sorted(callees), w,
                      first.program if first else "", first.robot if first else "",
                      dict(first.signatures) if first else {})


def encode_step(st: Step, voc: Vocabulary, where: str) -> np.ndarray:
    """One skill step as ``widths["step"]`` numbers: skill, depth, cnt, prev, op (indices into
    ``skills`` and ``callees``; -1: none, and op -1 is the skill returning), then its
    arguments, what its previous callee returned and the operation's arguments (on a return:
    the returned values), each zero-padded to its width."""
    sig = voc.signatures.get(st.skill)
    if sig is None:
        raise DataError(f"{where}: skill {st.skill} is not in the header's signatures")
    enums, w = sig.enum_members, voc.widths
    prev = sig.callee(st.prev) if st.prev else None
    callee = sig.callee(st.op) if st.op else None
    for name, c in ((st.prev, prev), (st.op, callee)):
        if name and c is None:
            raise DataError(f"{where}: {st.skill} does not call {name}")
    head = [voc.skills.index(st.skill), st.depth, st.cnt,
            voc.callees.index(st.prev) if st.prev else -1,
            voc.callees.index(st.op) if st.op else -1]
    return np.concatenate([
        np.array(head, float), _encode(st.args, sig.params, enums, w["args"], where),
        _encode(st.ret, prev.returns if prev else (), enums, w["ret"], where),
        _encode(st.op_args, callee.params if callee else sig.returns, enums, w["op_args"],
                where)])


def encode_block(steps: Sequence[Step], voc: Vocabulary, where: str) -> np.ndarray:
    out = np.zeros((voc.widths["steps"], voc.widths["step"]))
    out[:, 0] = -1
    for k, st in enumerate(steps):
        out[k] = encode_step(st, voc, where)
    return out


def flatten(demo: Demo, voc: Vocabulary) -> EpisodeRows:
    """The action rows of one demonstration."""
    sigs = demo.header.signatures
    rows: list[dict] = []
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
        callee = _action(sig, st.op)
        if callee is None:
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
    blocks = [encode_block(b, voc, demo.name) for b in _blocks(demo)]
    success = bool(demo.header.outcome.get("success"))
    n = len(rows)
    cols = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    cols["steps"] = np.array(blocks[:-1])
    cols["reward"] = np.zeros(n)
    cols["reward"][-1] = 1.0 if success else 0.0
    cols["terminated"] = np.zeros(n, bool)
    cols["truncated"] = np.zeros(n, bool)
    (cols["terminated"] if success else cols["truncated"])[-1] = True
    h = demo.header
    return EpisodeRows(cols, last_obs[0], last_obs[1], h.task, h.seed, success, blocks[-1],
                   {k: getattr(h, k) for k in HEADER_KEYS})
