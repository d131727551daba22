"""Robot manifests (robots/NAME/robot.yaml), the robot protocol, and finding a robot's adapter.

A robot is a folder: ``robot.yaml`` (actions, enums, tasks), its scene files and the adapter
module named by the manifest.  See docs/robots.md for the manifest format.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import math
import os
import sys
import sysconfig
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Protocol, runtime_checkable

import yaml

from . import bundled
from .errors import DataError, HslError, HslRuntimeError, UsageError
from .files import Missing, read_text
from .schema import check_manifest, manifest_error
from .signature import BOOL, REAL, Field
from .units import SUFFIXES

MANIFEST = "robot.yaml"
MANIFEST_VERSION = 1
MAX_MANIFEST_BYTES = 4 * 1024 * 1024  # a robot.yaml (a long one is a few KB)
# A search path of folders holding robot folders, searched before the bundled robots.
PATH_VARIABLE = "HSL_ROBOT_PATH"
# libyaml's loader where PyYAML has it: the pure-Python one takes tens of milliseconds per
# manifest, which the language server pays on every keystroke.
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
# Robot kinds (`kind: NAME` in a manifest): the module that describes and drives such robots,
# with describe(raw, folder, path) -> Described and an adapter class ``Robot``.
KINDS = {"gym": f"{bundled.ROBOTS_PACKAGE}.gym"}
# Manifest keys kept whole in Manifest.extra for the module that reads them: a robot kind and
# its section (hsl.robot.KINDS), and the gymnasium environment a dataset export records.
EXTRA_KEYS = ("kind", "gym", "gymnasium")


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
    teachers: tuple[str, ...] = ()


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
    extra: Mapping[str, Any] = field(default_factory=dict)  # the robot kind's keys (EXTRA_KEYS)

    @property
    def runnable(self) -> bool:
        """Whether something can drive it: an adapter of its own or its kind's."""
        return bool(self.adapter) or self.extra.get("kind") in KINDS


def _fail(path: Path, msg: str, text: str | None = None, loc: tuple = ()) -> DataError:
    """A manifest error; at its line and column, quoted, when ``text`` and ``loc`` (the keys
    down to the value, as hsl.schema locates them) are given."""
    if text is not None and loc:
        return manifest_error(path, text, loc, msg)
    return DataError(f"{path}: error: {msg}")


def _arg(path: Path, where: str, d: Any, enums: Mapping[str, tuple], text: str | None = None,
         loc: tuple = ()) -> ArgSpec:
    if isinstance(d, str):
        d = {"name": d}
    if not isinstance(d, dict) or "name" not in d:
        raise _fail(path, f"{where}: each argument needs a 'name'", text, loc)
    typ = str(d.get("type", "real"))
    if typ not in (REAL, BOOL) and typ not in enums:
        raise _fail(path, f"{where}: unknown type '{typ}' (real, bool, or declare it under "
                    "'enums')", text, loc + ("type",))
    unit = str(d.get("unit", "") or "")
    if unit and unit not in SUFFIXES:
        raise _fail(path, f"{where}: unknown unit '{unit}' (one of {', '.join(SUFFIXES)})",
                    text, loc + ("unit",))
    factor = SUFFIXES[unit][1] if unit else 1.0
    si = SUFFIXES[unit][0] if unit else ""
    lo = float(d["min"]) * factor if "min" in d else -math.inf
    hi = float(d["max"]) * factor if "max" in d else math.inf
    return ArgSpec(str(d["name"]), typ, si, lo, hi)


def load_manifest(folder: str | Path) -> Manifest:
    """Read and validate ``folder/robot.yaml`` (keys and types: hsl.schema); units given in
    the file are converted to SI."""
    folder = Path(folder)
    path = folder / MANIFEST
    raw, text = _read_manifest(folder, path)
    enums, actions, tasks = _declared(raw, path, text)
    teachers = tuple(raw.get("teachers") or ())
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
        teachers += tuple(t for t in derived.teachers if t not in teachers)
    return Manifest(
        name=str(raw.get("name") or folder.name), path=folder,
        adapter=str(raw.get("adapter") or ""), actions=actions, enums=enums, tasks=tasks,
        teachers=teachers, doc=str(raw.get("doc", "")),
        extra={k: raw[k] for k in EXTRA_KEYS if k in raw})


def _read_manifest(folder: Path, path: Path) -> tuple[dict, str]:
    """The manifest's mapping, of this format version, its keys checked against the schema;
    and its text."""
    try:
        text = read_text(path, MAX_MANIFEST_BYTES, "robot manifest")
        raw = yaml.load(text, Loader=SAFE_LOADER)
    except Missing:
        raise UsageError(f"{folder}: not a robot folder (no {MANIFEST})") from None
    except (yaml.YAMLError, UnicodeDecodeError) as e:
        raise _fail(path, f"not valid YAML: {e}") from None
    if not isinstance(raw, dict):
        raise _fail(path, "the manifest must be a mapping")
    if raw.get("hsl_robot") != MANIFEST_VERSION:
        raise _fail(path, f"'hsl_robot: {MANIFEST_VERSION}' (the format version) is missing")
    check_manifest(raw, text, path)
    return raw, text


def _declared(raw: dict, path: Path, text: str | None = None):
    """(enums, actions, tasks) as the manifest declares them."""
    enums = {}
    for name, members in (raw.get("enums") or {}).items():
        if not members:
            raise _fail(path, f"enum {name}: needs a list of members", text, ("enums", name))
        enums[str(name)] = tuple(str(m) for m in members)
    actions = {}
    for name, spec in (raw.get("actions") or {}).items():
        spec = spec or {}
        args, rets = (tuple(_arg(path, f"action {name}", a, enums, text, ("actions", name, k, i))
                            for i, a in enumerate(spec.get(k) or ()))
                      for k in ("args", "returns"))
        actions[str(name)] = ActionSpec(str(name), args, rets, str(spec.get("doc", "")))
    tasks = {str(name): TaskSpec(str(name), str((spec or {}).get("doc", "")),
                                 int((spec or {}).get("max_steps", 100_000)))
             for name, spec in (raw.get("tasks") or {}).items()}
    return enums, actions, tasks


def search_path(env: Mapping[str, str] | None = None) -> list[Path]:
    """Folders searched for robots by name: ``$HSL_ROBOT_PATH`` entries, then the bundled ones."""
    env = os.environ if env is None else env
    roots = [Path(p) for p in env.get(PATH_VARIABLE, "").split(os.pathsep) if p]
    found = bundled.robots_dir()
    return roots + ([found] if found else [])


def known_robots() -> list[str]:
    """Names of every robot found on the search path, for messages."""
    return sorted({d.name for root in search_path() if root.is_dir()
                   for d in root.iterdir() if (d / MANIFEST).is_file()})


def robot_folder(robot_dir: str | Path) -> Path:
    """``robot_dir`` checked to be a robot folder, or a usage error saying what it is instead."""
    p = Path(robot_dir)
    if p.is_file() and p.name == MANIFEST:
        raise UsageError(f"{p}: that is a robot's {MANIFEST}; the robot is its folder, "
                         f"{p.parent}", option="robot_dir")
    if not p.exists():
        raise UsageError(f"{p}: no such robot folder")
    if not p.is_dir():
        raise UsageError(f"{p}: not a folder (a robot is a folder holding {MANIFEST})")
    if not (p / MANIFEST).is_file():
        what = "an empty folder" if not any(p.iterdir()) else f"a folder without {MANIFEST}"
        raise UsageError(f"{p}: {what}, not a robot folder")
    return p


class UnknownRobot(UsageError):
    """No robot of that name on the search path."""


def find_robot(name: str, robot_dir: str | Path | None = None) -> Path:
    """The folder of robot ``name``: ``robot_dir`` when given, else found on :func:`search_path`."""
    if robot_dir is not None:
        return robot_folder(robot_dir)
    for root in search_path():
        if (root / name / MANIFEST).is_file():
            return root / name
    raise UnknownRobot(f"unknown robot '{name}' (known: {', '.join(known_robots()) or 'none'}); "
                       f"give the folder of a robot of your own, or list the folders holding "
                       f"your robots in {PATH_VARIABLE}", option="robot_dir")


# ---------------------------------------------------------------------------- protocols

Value = float | str  # reals are floats, enum values are member names
Op = tuple  # (callee or None, args) or, already executed by a teacher, (callee, args, returns)


# Why an invocation ended, as the interpreter tells an activation's ``terminate`` (py_trees'
# behaviour lifecycle): it returned; the robot's episode ended under it; a failure (of the
# sketch, the robot or a body) ended the run; the run used up its step budget.
TERMINATIONS = ("returned", "episode_end", "error", "step_limit")


@runtime_checkable
class Activation(Protocol):
    """One running invocation of a skill body, driven one skill step at a time (Fig. 2).

    It may also have ``terminate(status)``: the interpreter calls it once, with one of
    :data:`TERMINATIONS`, when the invocation's frame leaves the stack, however the run goes
    on or ends (innermost frames first), so that a body keeping state across its steps (an RL
    hole recording its transitions) can close it.  Bodies without one need nothing."""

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


class RefusedAction(HslRuntimeError):
    """An action the robot refused (its ActionError): the error of whoever chose it."""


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
    if manifest.path.resolve().parent == bundled.robots_dir():
        return importlib.import_module(
            f"{bundled.ROBOTS_PACKAGE}.{manifest.path.name}.{Path(file).stem}")
    # One module per file: a folder's environments register once however often it is
    # opened, while another folder's robot of the same name gets a module of its own.
    where = hashlib.sha256(str(src.resolve()).encode()).hexdigest()[:12]
    modname = f"_hsl_robot_{manifest.name}_{Path(file).stem}_{where}"
    if modname in sys.modules:
        return sys.modules[modname]
    spec = importlib.util.spec_from_file_location(modname, src)
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    sys.modules[modname] = mod
    try:
        user_code(f"robot {manifest.name}: loading {file}", spec.loader.exec_module, mod)
    except BaseException:
        del sys.modules[modname]  # a module that failed to load is not kept half-made
        raise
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


def user_code(what: str, fn, *args, **kwargs):
    """Call a robot's or teacher's own code: its exceptions are the author's error, reported
    with where in their file it was raised, not as a failure of hsl."""
    return _own(what, fn, (), args, kwargs)


def robot_act(what: str, robot: "Robot", name: str, args: tuple) -> tuple:
    """``robot.act(name, args)``, as ``user_code(what, ...)``, except that an ActionError (the
    robot refusing the action: its base blocked) is a RefusedAction, not a fault of its code:
    the interpreter adds who chose the action."""
    try:
        return _own(what, robot.act, (ActionError,), (name, args), {})
    except ActionError as e:
        raise RefusedAction(f"{name}: the robot refused it: {e}") from None


def _own(what: str, fn, passes: tuple, args: tuple, kwargs: dict):
    try:
        return fn(*args, **kwargs)
    except (HslError, EpisodeEnd, KeyboardInterrupt, MemoryError, *passes):
        raise  # EpisodeEnd: a clean end of the robot's episode, not a fault
    except Exception as e:  # noqa: BLE001 - anything a user's module raises
        raise HslRuntimeError(f"{what} raised {type(e).__name__}: {e}{_where(e)}",
                              hint="the error is in that code, not in the sketch") from None


def _where(e: BaseException) -> str:
    """The innermost line of the author's own code (not of a library it called)."""
    libs = {sysconfig.get_path(k) for k in ("stdlib", "purelib", "platlib")}
    tb = traceback.extract_tb(e.__traceback__)[1:]  # [0] is user_code itself
    own = [t for t in tb if not any(t.filename.startswith(p) for p in libs if p)] or tb
    return f" at {Path(own[-1].filename).name}:{own[-1].lineno}" if own else ""


def open_robot(name: str, robot_dir: str | Path | None = None, **options) -> Robot:
    """Find, load and construct a robot: ``Class(manifest, **options)``."""
    manifest = load_manifest(find_robot(name, robot_dir))
    return user_code(f"robot {manifest.name}: {manifest.adapter}", load_adapter(manifest),
                     manifest, **options)
