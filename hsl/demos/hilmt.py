"""Importing the HIL-MT authors' real-robot demonstrations (Python 2 pickles) without running them.

The authors (BerkeleyAutomation/HIL-MT, ``data/``) saved each demonstration as a pickled list of
time steps, one per robot action: ``{act_name, act_arg, info}``, where ``info`` is the list of
skill steps taken since the previous action (dishes) or a mapping whose ``steps`` is that list
(pyramid).  A skill step ``{name, arg, cnt, ret_name, ret_val, sub_name, sub_arg}`` is one
step of Fig. 2 and becomes one hsl :class:`~hsl.demos.format.Step`.

Loading a pickle can run any code, so the files are read by :mod:`hsl.demos.safepickle`,
which admits only the three globals those files use and rebuilds them itself.  Values are
converted by the sketch's signatures: a real stays a float, and where the sketch declares an
enum the authors' numeric code ``k`` becomes the enum's ``k``-th member (so the members must
be listed in the authors' code order).
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from ..bundled import sketch
from ..check.program import Program
from ..errors import DataError, UsageError
from ..files import read_bytes
from ..signature import BOOL, REAL, Field, SkillSig, diff_signatures, is_bool
from .format import MAX_FILE_BYTES, SUFFIX, Header, Step, parse_header, save
from .safepickle import describe, load_pickle

AUTHORS_REPOSITORY = "BerkeleyAutomation/HIL-MT"
AUTHORS_COMMIT = "8b0dfd0f50d506538825e8d619596114e928f58c"  # 2019-03-15, README of the data
SOURCE_KIND = "hilmt import"
STEP_KEYS = ("name", "arg", "cnt", "ret_name", "ret_val", "sub_name", "sub_arg")
# The authors' recorder named a teleoperated action "Record_X" and their fix.py renamed it.
RECORD_PREFIX = "Record_"
MAX_NAME = 128  # characters of a skill or action name (the authors' are identifiers)


# ------------------------------------------------------------------------ the authors' records

@dataclass(frozen=True, slots=True)
class RawStep:
    """One skill step as the authors recorded it (vectors as tuples of floats)."""

    name: str
    arg: tuple
    cnt: int
    ret_name: str | None
    ret_val: tuple
    sub_name: str | None
    sub_arg: tuple


@dataclass(frozen=True)
class Trace:
    """One trace file, read and checked for shape but not yet matched to a sketch."""

    path: Path
    sha256: str
    steps: tuple[RawStep, ...]
    n_actions: int
    act_mismatches: int  # actions whose executed arguments differ from the recorded step's
    wall_time: float | None  # from the pyramid files' timestamps


def _name(v: Any, where: str) -> str | None:
    if v is None:
        return None
    if not isinstance(v, str) or not v or len(v) > MAX_NAME:
        raise DataError(f"{where}: a skill or action name must be a short text, got "
                        f"{describe(v)}")
    return v[len(RECORD_PREFIX):] if v.startswith(RECORD_PREFIX) else v


class _Budget:
    """What a trace may have us visit, in bytes it would take in a pickle without sharing: a
    number at least 1, a time step 8, a skill step 16 (its seven keys and values take more).
    Shared parts (one list referenced a million times costs a few bytes per reference) would
    otherwise make a small file take hours to walk."""

    def __init__(self, path: Path, size: int) -> None:
        self.path, self.size, self.left = path, size, size + 1000

    def spend(self, n: int) -> None:
        self.left -= n
        if self.left < 0:
            raise DataError(f"{self.path}: holds more items than a pickle of {self.size} bytes "
                            "can without sharing parts many times over; not a recorded trace")


def _vector(v: Any, where: str, budget: _Budget | None = None) -> tuple:
    if v is None:  # the authors' "no arguments" / "no return values"
        return ()
    if not isinstance(v, (list, tuple)):
        raise DataError(f"{where}: expected a list of numbers, got {describe(v)}")
    if budget is not None:
        budget.spend(len(v))
    out = []
    for x in v:
        if not isinstance(x, (int, float)):  # bool is an int: the authors' success flag
            raise DataError(f"{where}: {describe(x)} is not a number")
        try:
            x = float(x)
        except OverflowError:
            raise DataError(f"{where}: {describe(x)} is beyond the range of a float") from None
        if not math.isfinite(x):
            raise DataError(f"{where}: non-finite value {x}")
        out.append(x)
    return tuple(out)


def _raw_step(s: Any, where: str, budget: _Budget) -> RawStep:
    if not isinstance(s, dict):
        raise DataError(f"{where}: a skill step must be a mapping, got {type(s).__name__}")
    budget.spend(16)
    missing = [k for k in STEP_KEYS if k not in s]
    if missing:
        raise DataError(f"{where}: skill step lacks {', '.join(missing)}")
    name = _name(s["name"], where)
    if name is None:
        raise DataError(f"{where}: skill step without a skill name")
    cnt = s["cnt"]
    if not isinstance(cnt, int) or isinstance(cnt, bool) or cnt < 0:
        raise DataError(f"{where}: step counter {describe(cnt)} is not a non-negative "
                        "integer")
    return RawStep(name, _vector(s["arg"], f"{where} arg", budget), cnt,
                   _name(s["ret_name"], where),
                   _vector(s["ret_val"], f"{where} ret_val", budget),
                   _name(s["sub_name"], where), _vector(s["sub_arg"], f"{where} sub_arg", budget))


def parse_trace(obj: Any, path: Path, data: bytes) -> Trace:
    """Check the shape of an unpickled trace and flatten its skill steps in order."""
    if not isinstance(obj, list) or not obj:
        raise DataError(f"{path}: expected a non-empty list of time steps, got "
                        f"{type(obj).__name__}")
    steps: list[RawStep] = []
    n_actions = mismatches = 0
    stamps = []
    budget = _Budget(path, len(data))
    budget.spend(8 * len(obj))
    for t, ts in enumerate(obj):
        where = f"{path}: time step {t}"
        if not isinstance(ts, dict) or not all(k in ts for k in ("act_name", "act_arg", "info")):
            raise DataError(f"{where}: expected a mapping with act_name, act_arg and info")
        info = ts["info"]
        if isinstance(info, dict):
            info = info.get("steps")
        if not isinstance(info, list):
            raise DataError(f"{where}: 'info' must be a list of skill steps or a mapping "
                            "with 'steps'")
        budget.spend(len(info))
        for i, s in enumerate(info):
            steps.append(_raw_step(s, f"{where}, skill step {i}", budget))
        act = _name(ts["act_name"], where)
        if act is not None:
            n_actions += 1
            last = steps[-1] if steps else None
            if last is None or last.sub_name != act or \
                    last.sub_arg != _vector(ts["act_arg"], f"{where} act_arg", budget):
                mismatches += 1
        if isinstance(ts.get("timestamp"), (int, float)):
            stamps.append(float(ts["timestamp"]))
    if not steps:
        raise DataError(f"{path}: the trace holds no skill steps")
    wall = round(stamps[-1] - stamps[0], 3) if len(stamps) >= 2 else None
    return Trace(path, hashlib.sha256(data).hexdigest(), tuple(steps), n_actions, mismatches,
                 wall)


def read_trace(path: str | Path) -> Trace:
    """One trace file, read and checked; DataError naming the file for anything wrong."""
    path = Path(path)
    obj, data = load_pickle(path)
    try:
        return parse_trace(obj, path, data)
    except RecursionError:  # comparing or hashing parts nested thousands deep
        raise DataError(f"{path}: nested too deeply to be a recorded trace") from None


# ------------------------------------------------------------------------ conversion

@dataclass(frozen=True)
class Converted:
    """One trace as an hsl demonstration, with what was odd about it."""

    header: Header
    steps: list[Step]
    notes: Mapping[str, str]  # what was odd -> how often, e.g. "16 steps"


def snake(folder: str) -> str:
    """A folder's task name: ClearTable -> clear_table, Pyramid3 -> pyramid3."""
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", folder).lower()


def _values(raw: tuple, fields: Sequence[Field], enums: Mapping[str, tuple[str, ...]],
            where: str) -> tuple:
    if len(raw) != len(fields):
        names = ", ".join(f.name for f in fields) or "none"
        raise DataError(f"{where}: {len(raw)} value{'s' if len(raw) != 1 else ''} where the "
                        f"sketch has {len(fields)} ({names})")
    out: list = []
    for x, f in zip(raw, fields):
        if f.type == REAL:
            out.append(x)
            continue
        if f.type == BOOL:
            if not is_bool(x):
                raise DataError(f"{where}: '{f.name}' is bool, but {x:g} is neither 0 nor 1")
            out.append(float(x))
            continue
        members = enums[f.type]
        if x != int(x) or not 0 <= x < len(members):
            raise DataError(f"{where}: '{f.name}' is {f.type}, but {x:g} is not one of its codes "
                            f"0..{len(members) - 1} ({', '.join(members)})")
        out.append(members[int(x)])
    return tuple(out)


def _where(trace: Trace, i: int, s: RawStep) -> str:
    return f"{trace.path}: skill step {i} ({s.name}, counter {s.cnt})"


def convert_steps(trace: Trace, sigs: Mapping[str, SkillSig],
                  enums: Mapping[str, tuple[str, ...]], program: str,
                  ) -> tuple[list[Step], Counter, list[str]]:
    """Map every raw step to a Step, rebuilding the call stack for depths and consistency notes.

    Also returns the skills still active when the trace ends (outermost first).
    """
    out: list[Step] = []
    notes: Counter = Counter()
    # Frames: [skill, arguments its caller passed, next expected counter, last callee and
    # what it returned (None until a sub-skill returns)]
    stack: list[list] = []
    for i, s in enumerate(trace.steps):
        where = _where(trace, i, s)
        sig = sigs.get(s.name)
        if sig is None:
            raise DataError(f"{where}: skill {s.name} is not in sketch {program}")
        if not stack:
            if out:
                raise DataError(f"{where}: steps go on after the root skill returned")
            stack.append([s.name, None, 0, None])
        top = stack[-1]
        if top[0] != s.name:
            raise DataError(f"{where}: {s.name} takes a step while {top[0]} is active (the "
                            "trace is not one call tree)")
        args = _values(s.arg, sig.params, enums, f"{where}: arguments of {s.name}")
        if top[1] is not None and top[1] != args:
            notes[f"{s.name} was recorded with other arguments than its caller passed"] += 1
        if s.cnt != top[2]:
            notes[f"the counter of {s.name} was recorded as {s.cnt} where {top[2]} was due"] += 1
        top[2] = s.cnt + 1
        if top[3] is not None and top[3] != (s.ret_name, s.ret_val):
            notes[f"{s.name} was recorded with other return values of {top[3][0]} than it "
                  "returned"] += 1
        top[3] = None
        if s.ret_name is None:
            if s.ret_val:
                raise DataError(f"{where}: return values without a callee that returned them")
            ret: tuple = ()
        else:
            prev = sig.callee(s.ret_name)
            if prev is None:
                raise DataError(f"{where}: previous callee {s.ret_name} is not one that "
                                f"{s.name} calls in sketch {program}")
            ret = _values(s.ret_val, prev.returns, enums, f"{where}: returns of {s.ret_name}")
        if s.sub_name is None:
            op_args = _values(s.sub_arg, sig.returns, enums, f"{where}: returns of {s.name}")
        else:
            callee = sig.callee(s.sub_name)
            if callee is None:
                raise DataError(f"{where}: {s.name} calls {s.sub_name}, which sketch {program} "
                                f"does not list in its 'calls'")
            op_args = _values(s.sub_arg, callee.params, enums,
                              f"{where}: arguments of {s.sub_name}")
        out.append(Step(s.name, args, s.cnt, s.ret_name, ret, s.sub_name, op_args,
                        len(stack) - 1))
        if s.sub_name is None:
            stack.pop()
            if stack:
                stack[-1][3] = (s.name, s.sub_arg)
        elif sig.called(s.sub_name).kind == "skill":
            stack.append([s.sub_name, op_args, 0, None])
    return out, notes, [f[0] for f in stack]


def choose_task(trace: Trace, steps: list[Step], program: Program) -> str:
    """The task from the trace's folder name, else from the root step's arguments."""
    root = steps[0]
    matching = [t.name for t in program.tasks.values()
                if t.root == root.skill and tuple(t.args) == tuple(root.args)]
    folder = snake(trace.path.parent.name)
    shown = f"{root.skill}({', '.join(str(a) for a in root.args)})"
    if folder in program.tasks:
        if folder not in matching:
            t = program.tasks[folder]
            raise DataError(f"{trace.path}: its folder says task {folder}, which is "
                            f"{t.root}({', '.join(str(a) for a in t.args)}), but the root step "
                            f"is {shown}")
        return folder
    if len(matching) != 1:
        raise DataError(f"{trace.path}: the root step {shown} matches "
                        f"{'no task' if not matching else 'several tasks'} of sketch "
                        f"{program.name} (tasks: {', '.join(program.tasks) or 'none'})")
    return matching[0]


def source_path(path: Path) -> str | None:
    """Where the file sits in the authors' repository, when its folder is one of theirs."""
    folder = path.parent.name
    if folder in ("ClearTable", "SetTable"):
        return f"data/dishes/{folder}/{path.name}"
    if re.fullmatch(r"Pyramid\d*", folder):
        return f"data/pyramid/{folder}/{path.name}"
    return None


def convert(trace: Trace, program: Program, versions: Mapping[str, str] | None = None) -> Converted:
    """One trace as an hsl demonstration of ``program`` (raises DataError when it does not fit)."""
    steps, notes, active = convert_steps(trace, program.signatures, program.enums, program.name)
    task = choose_task(trace, steps, program)
    n_actions = sum(1 for s in steps
                    if s.op is not None and program.signatures[s.skill].called(s.op).kind
                    == "action")
    counts = {msg: f"{n} step{'s' if n != 1 else ''}" for msg, n in notes.items()}
    if trace.act_mismatches:
        n = trace.act_mismatches
        counts["the robot executed other arguments than the skill step records (the steps "
               "are kept)"] = f"{n} action{'s' if n != 1 else ''}"
    if active:
        counts[f"the trace ends before {active[0]} returned"] = ""
    text = [f"{msg} ({n})" if n else msg for msg, n in sorted(counts.items())]
    source: dict[str, Any] = {
        "kind": SOURCE_KIND, "file": trace.path.name, "folder": trace.path.parent.name,
        "sha256": trace.sha256, "repository": AUTHORS_REPOSITORY, "commit": AUTHORS_COMMIT,
        "success": "not recorded; every published trace is one the authors trained on",
    }
    if source_path(trace.path):
        source["path"] = source_path(trace.path)
    if text:
        source["notes"] = text
    outcome: dict[str, Any] = {"success": True, "steps": len(steps), "actions": n_actions}
    if trace.wall_time is not None:
        outcome["wall_time"] = trace.wall_time
    header = Header(program=program.name, signatures=program.signatures,
                    robot=program.robot or "", task=task, seed=None, outcome=outcome,
                    versions=dict(versions or {}), teacher="hilmt-authors", source=source)
    return Converted(header, steps, counts)


# ------------------------------------------------------------------------ importing many files

DEFAULT_SKETCHES = ("hilmt/dishes.hsl", "hilmt/pyramid.hsl")  # the enum variant is the default for dishes


@dataclass(frozen=True)
class FileResult:
    """What became of one trace file."""

    path: Path
    status: str  # "imported" | "duplicate" | "failed"
    output: Path | None = None
    task: str | None = None
    program: str | None = None
    steps: int = 0
    message: str = ""
    notes: Mapping[str, str] = field(default_factory=dict)
    options: tuple[str, ...] = ()  # what would change the outcome (as HslError.options)


def find_traces(paths: Sequence[str | Path]) -> list[Path]:
    """Every ``.pkl`` file under the given files and folders, in a stable order."""
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_file():
            found = [p]
        elif p.is_dir():
            found = sorted(f for f in p.rglob("*.pkl") if f.is_file())
            if not found:
                raise UsageError(f"{p}: no .pkl trace files in this folder")
        else:
            raise UsageError(f"{p}: no such file or folder")
        out.extend(f for f in found if f not in out)
    return out


def existing_sources(folder: Path) -> tuple[dict[str, str], dict[str, SkillSig]]:
    """sha256 -> file of the HIL-MT imports already in ``folder``, and their signatures."""
    shas: dict[str, str] = {}
    sigs: dict[str, SkillSig] = {}
    if not folder.is_dir():
        return shas, sigs
    for f in sorted(folder.glob(f"*{SUFFIX}")):
        if f.name.startswith("."):
            continue
        try:
            head = read_bytes(f, MAX_FILE_BYTES, "demonstration").split(b"\n", 1)[0]
            header = parse_header(json.loads(head.decode("utf-8")), str(f))
        except (ValueError, RecursionError, DataError):
            continue  # not ours to judge here; `hsl learn` will say what is wrong with it
        sigs.update(header.signatures)
        if header.source.get("kind") == SOURCE_KIND and header.source.get("sha256"):
            shas[str(header.source["sha256"])] = f.name
    return shas, sigs


def import_traces(paths: Sequence[str | Path], out: str | Path,
                  program: Program | None = None, robot_dir: str | Path | None = None,
                  ) -> list[FileResult]:
    """Convert every trace under ``paths`` into a demonstration in ``out``.

    A file that cannot be read or does not fit the sketch is reported and skipped; the others
    are still imported.  Without ``program`` the bundled sketch whose root skill starts the
    trace is used.  A trace already imported into ``out`` (same sha256) is not written again.
    """
    from .record import versions
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{out}: not a folder (the demonstrations go into a folder)")
    traces: list[Trace | FileResult] = []
    for f in find_traces(paths):
        try:
            traces.append(read_trace(f))
        except DataError as e:
            traces.append(FileResult(f, "failed", message=e.message, options=e.options))
    chosen = _sketches_of(traces, program, robot_dir)
    seen, old_sigs = existing_sources(out)
    for p in {p.name: p for p in chosen.values() if p is not None}.values():
        _refuse_another_sketch(out, p, old_sigs)
    vers = versions()
    results: list[FileResult] = []
    for t in traces:
        if isinstance(t, FileResult):
            results.append(t)
        elif (program := chosen[t.path]) is None:
            results.append(FileResult(t.path, "failed", message=(
                f"{t.path}: no bundled sketch starts with skill {t.steps[0].name}; name the "
                "sketch to convert against"), options=("program",)))
        else:
            results.append(_import_one(t, program, out, seen, vers))
    return results


def _sketches_of(traces, program: Program | None, robot_dir) -> dict[Path, Program | None]:
    """Per trace, the sketch it is a run of: ``program``, else the bundled sketch whose task
    starts with the trace's root skill; all of them one sketch, or a usage error."""
    from ..check import check_file  # the checker is a later phase than the format module
    programs = [program] if program else [check_file(sketch(n), robot_dir)
                                          for n in DEFAULT_SKETCHES if sketch(n).is_file()]
    if not programs:
        raise UsageError("the bundled HIL-MT sketches are not installed; name the sketch to "
                         "convert against", option="program")

    def pick(t: Trace) -> Program | None:
        root = t.steps[0].name
        for p in programs:
            if any(task.root == root for task in p.tasks.values()):
                return p
        return programs[0] if program else None

    chosen = {t.path: pick(t) for t in traces if isinstance(t, Trace)}
    names = sorted({p.name for p in chosen.values() if p is not None})
    if len(names) > 1:
        raise UsageError(f"these traces belong to {len(names)} sketches ({', '.join(names)}); "
                         "import each into a folder of its own, e.g. the dishes and the "
                         "pyramid folders separately")
    return chosen


def _refuse_another_sketch(out: Path, p: Program, old_sigs) -> None:
    """A folder holds the demonstrations of one sketch: refuse to add another's."""
    shared = set(old_sigs) & set(p.signatures)
    problems = diff_signatures({k: p.signatures[k] for k in shared},
                               {k: old_sigs[k] for k in shared})
    if problems:
        more = f"; and {len(problems) - 2} more" if len(problems) > 2 else ""
        raise UsageError(f"{out} already holds demonstrations of another sketch than "
                         f"{p.name}: {'; '.join(problems[:2])}{more}")


def _import_one(t: Trace, p: Program, out: Path, seen: dict[str, str], vers) -> FileResult:
    """Convert and save one trace (unless the same bytes were imported before)."""
    if t.sha256 in seen:
        return FileResult(t.path, "duplicate", program=p.name,
                          message=f"same bytes as {seen[t.sha256]}")
    try:
        c = convert(t, p, vers)
    except DataError as e:
        return FileResult(t.path, "failed", program=p.name, message=e.message,
                          options=e.options)
    try:
        dest = save(out, c.header, c.steps)
    except OSError as e:
        raise UsageError(f"{out}: cannot write ({e.strerror})") from None
    seen[t.sha256] = dest.name
    return FileResult(t.path, "imported", dest, c.header.task, p.name, len(c.steps),
                      notes=c.notes)
