"""Robot manifests (robots/NAME/robot.yaml), the robot protocol, and finding a robot's adapter.

A robot is a folder: ``robot.yaml`` (actions, enums, tasks), its scene files and the adapter
module named by the manifest.  See docs/robots.md for the manifest format.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Protocol, Sequence, runtime_checkable

import yaml

from .errors import DataError, UsageError
from .signature import Field
from .units import SUFFIXES

MANIFEST = "robot.yaml"
MANIFEST_VERSION = 1
# Robot kinds (`kind: NAME` in a manifest): the module that describes and drives such robots,
# with describe(raw, folder, path) -> Described and an adapter class ``Robot``.
KINDS = {"gym": "robots.gym"}
BUNDLED = Path(__file__).resolve().parent.parent / "robots"


@dataclass(frozen=True, slots=True)
class ArgSpec:
    """One argument or return value of an action, with its SI unit and allowed range."""

    name: str
    type: str = "real"
    unit: str = ""
    min: float = -math.inf
    max: float = math.inf

    def field(self) -> Field:
        return Field(self.name, self.type, self.unit)


@dataclass(frozen=True, slots=True)
class ActionSpec:
    name: str
    args: tuple[ArgSpec, ...]
    returns: tuple[ArgSpec, ...]
    doc: str = ""


@dataclass(frozen=True, slots=True)
class TaskSpec:
    name: str
    doc: str = ""
    max_steps: int = 100_000


@dataclass(frozen=True)
class Described:
    """What a robot kind derives for a manifest."""

    actions: Mapping[str, "ActionSpec"]
    enums: Mapping[str, tuple[str, ...]]
    tasks: Mapping[str, "TaskSpec"]


@dataclass(frozen=True)
class Manifest:
    name: str
    path: Path  # the robot's folder
    adapter: str  # "file.py:ClassName", relative to path
    actions: Mapping[str, ActionSpec]
    enums: Mapping[str, tuple[str, ...]]
    tasks: Mapping[str, TaskSpec]
    teachers: tuple[str, ...] = ()
    doc: str = ""
    extra: Mapping[str, Any] = field(default_factory=dict)

    @property
    def runnable(self) -> bool:
        """Whether something can drive it: an adapter of its own or its kind's."""
        return bool(self.adapter) or self.extra.get("kind") in KINDS


def _fail(path: Path, msg: str) -> DataError:
    return DataError(f"{path}: error: {msg}")


def _arg(path: Path, where: str, d: Any, enums: Mapping[str, tuple]) -> ArgSpec:
    if isinstance(d, str):
        d = {"name": d}
    if not isinstance(d, dict) or "name" not in d:
        raise _fail(path, f"{where}: each argument needs a 'name'")
    typ = str(d.get("type", "real"))
    if typ != "real" and typ not in enums:
        raise _fail(path, f"{where}: unknown type '{typ}' (declare it under 'enums')")
    unit = str(d.get("unit", "") or "")
    if unit and unit not in SUFFIXES:
        raise _fail(path, f"{where}: unknown unit '{unit}' (one of {', '.join(SUFFIXES)})")
    factor = SUFFIXES[unit][1] if unit else 1.0
    si = SUFFIXES[unit][0] if unit else ""
    lo = float(d["min"]) * factor if "min" in d else -math.inf
    hi = float(d["max"]) * factor if "max" in d else math.inf
    return ArgSpec(str(d["name"]), typ, si, lo, hi)


def load_manifest(folder: str | Path) -> Manifest:
    """Read and validate ``folder/robot.yaml``; units given in the file are converted to SI."""
    folder = Path(folder)
    path = folder / MANIFEST
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UsageError(f"{folder}: not a robot folder (no {MANIFEST})") from None
    except (yaml.YAMLError, UnicodeDecodeError) as e:
        raise _fail(path, f"not valid YAML: {e}") from None
    if not isinstance(raw, dict):
        raise _fail(path, "the manifest must be a mapping")
    if raw.get("hsl_robot") != MANIFEST_VERSION:
        raise _fail(path, f"'hsl_robot: {MANIFEST_VERSION}' (the format version) is missing")
    enums = {}
    for name, members in dict(raw.get("enums") or {}).items():
        if not isinstance(members, list) or not members:
            raise _fail(path, f"enum {name}: needs a list of members")
        enums[str(name)] = tuple(str(m) for m in members)
    actions = {}
    for name, spec in dict(raw.get("actions") or {}).items():
        spec = spec or {}
        where = f"action {name}"
        args = tuple(_arg(path, where, a, enums) for a in spec.get("args") or ())
        rets = tuple(_arg(path, where, a, enums) for a in spec.get("returns") or ())
        actions[str(name)] = ActionSpec(str(name), args, rets, str(spec.get("doc", "")))
    tasks = {}
    for name, spec in dict(raw.get("tasks") or {}).items():
        spec = spec or {}
        tasks[str(name)] = TaskSpec(str(name), str(spec.get("doc", "")),
                                    int(spec.get("max_steps", 100_000)))
    kind = raw.get("kind")
    if kind is not None:
        # A robot kind derives actions, enums and tasks from elsewhere (a gymnasium
        # environment's spaces); what the manifest declares itself is kept.
        if kind not in KINDS:
            raise _fail(path, f"unknown robot kind '{kind}' (kinds: {', '.join(KINDS)})")
        derived = importlib.import_module(KINDS[kind]).describe(raw, folder, path)
        actions = {**derived.actions, **actions}
        enums = {**derived.enums, **enums}
        tasks = {**derived.tasks, **tasks}
    known = {"hsl_robot", "name", "adapter", "enums", "actions", "tasks", "teachers", "doc"}
    return Manifest(
        name=str(raw.get("name", folder.name)), path=folder,
        adapter=str(raw.get("adapter", "")), actions=actions, enums=enums, tasks=tasks,
        teachers=tuple(raw.get("teachers") or ()), doc=str(raw.get("doc", "")),
        extra={k: v for k, v in raw.items() if k not in known})


def find_robot(name: str, robot_dir: str | Path | None = None) -> Path:
    """The folder of robot ``name``: ``robot_dir`` when given, else the bundled one."""
    if robot_dir is not None:
        p = Path(robot_dir)
        if not (p / MANIFEST).is_file():
            raise UsageError(f"{p}: not a robot folder (no {MANIFEST})")
        return p
    p = BUNDLED / name
    if not (p / MANIFEST).is_file():
        known = sorted(d.name for d in BUNDLED.iterdir() if (d / MANIFEST).is_file()) \
            if BUNDLED.is_dir() else []
        raise UsageError(f"unknown robot '{name}' (bundled: {', '.join(known) or 'none'}); "
                         "pass --robot DIR for a robot of your own")
    return p


# ---------------------------------------------------------------------------- protocols

Value = float | str  # reals are floats, enum values are member names
Op = tuple  # (callee or None, args) or, already executed by a teacher, (callee, args, returns)


@runtime_checkable
class Activation(Protocol):
    """One running invocation of a skill body, driven one skill step at a time (Fig. 2)."""

    def step(self, cnt: int, prev: str | None, ret: tuple) -> Op: ...


@runtime_checkable
class Body(Protocol):
    """Anything that can implement a skill: coded, a teacher, or a learned model."""

    def start(self, args: tuple) -> Activation: ...


class Teacher(Protocol):
    """Supplies bodies for holes while demonstrating; ``None`` when it cannot do a skill."""

    def body(self, skill: str) -> Body | None: ...


class Robot(Protocol):
    """What the interpreter needs of a robot (MuJoCo-backed or a pure-Python test double)."""

    manifest: Manifest

    def reset(self, task: str, seed: int | None = None) -> None: ...

    def act(self, name: str, args: tuple) -> tuple: ...

    def success(self) -> bool: ...

    @property
    def sim_time(self) -> float: ...

    def render(self, width: int = 640, height: int = 480, camera: str | None = None): ...

    def teacher(self, kind: str, seed: int | None = None, **options) -> Teacher: ...

    def close(self) -> None: ...


class ActionError(Exception):
    """Raised by an adapter when an action cannot be carried out; hsl adds the call stack."""


class EpisodeEnd(Exception):
    """Raised by an adapter asked to act after its episode ended (a gymnasium environment
    terminated or truncated): the episode ends there, cleanly, judged by ``success()``."""


def load_module(manifest: Manifest, file: str):
    """The Python module ``file`` of a robot's folder (its adapter, teachers, environments)."""
    src = manifest.path / file
    if not src.is_file():
        raise DataError(f"{manifest.path / MANIFEST}: error: file {file} not found")
    # Bundled robots are a package so that their modules can share code; a user's folder is
    # loaded as a stand-alone module under a private name.
    if manifest.path.resolve().parent == BUNDLED and (BUNDLED / "__init__.py").exists():
        return importlib.import_module(f"robots.{manifest.path.name}.{Path(file).stem}")
    modname = f"_hsl_robot_{manifest.name}_{Path(file).stem}"
    if modname in sys.modules:
        return sys.modules[modname]
    spec = importlib.util.spec_from_file_location(modname, src)
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    sys.modules[modname] = mod
    spec.loader.exec_module(mod)
    return mod


def load_object(manifest: Manifest, ref: str, what: str):
    """``file.py:Name`` of a robot's folder."""
    file, _, name = ref.partition(":")
    if not file or not name:
        raise DataError(f"{manifest.path / MANIFEST}: error: {what} must be 'file.py:Name'")
    mod = load_module(manifest, file)
    try:
        return getattr(mod, name)
    except AttributeError:
        raise DataError(f"{manifest.path / file}: error: no {name}") from None


def load_adapter(manifest: Manifest):
    """The robot class named by the manifest's ``adapter: file.py:Class``, or its kind's."""
    kind = manifest.extra.get("kind")
    if not manifest.adapter and kind in KINDS:
        return importlib.import_module(KINDS[kind]).Robot
    if not manifest.adapter:
        # A manifest-only robot (e.g. one whose recordings are imported) declares actions for
        # checking and learning; nothing can drive it.
        raise UsageError(f"robot {manifest.name} has no adapter: its programs can be checked "
                         "and learned from, not run")
    return load_object(manifest, manifest.adapter, "'adapter'")


def open_robot(name: str, robot_dir: str | Path | None = None, **options) -> Robot:
    """Find, load and construct a robot: ``Class(manifest, **options)``."""
    manifest = load_manifest(find_robot(name, robot_dir))
    return load_adapter(manifest)(manifest, **options)


def action_fields(spec: ActionSpec) -> tuple[Sequence[Field], Sequence[Field]]:
    return tuple(a.field() for a in spec.args), tuple(a.field() for a in spec.returns)
