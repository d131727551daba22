"""Finding the file of an imported module.

``import fetch.skills`` (or ``from fetch.skills import Reach``) names the file
``fetch/skills.hsl``, looked for, in this order:

1. relative to the folder of the importing file;
2. in the folder of the importing file's robot (a robot may ship a skill library next to its
   ``robot.yaml``);
3. in each folder of the ``HSL_PATH`` environment variable (separated like ``PATH``).

The first file found is the module.  A module is identified by its resolved path, so a file
reached by two routes is loaded once.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

SEARCH_ENV = "HSL_PATH"
SUFFIX = ".hsl"
MAX_IMPORT_DEPTH = 64  # a chain of imports longer than this is refused (bounded recursion)


@dataclass(frozen=True, slots=True)
class Found:
    path: str  # as shown in diagnostics: joined onto the place it was found in
    key: str  # the resolved path: one module per file


def search_path(environ: Mapping[str, str] | None = None) -> tuple[str, ...]:
    """The folders named by ``HSL_PATH`` (empty entries are skipped)."""
    value = (os.environ if environ is None else environ).get(SEARCH_ENV, "")
    return tuple(p for p in value.split(os.pathsep) if p)


def places(importer: str, robot_folder: Path | None, extra: Sequence[str]) -> list[Path]:
    """The folders searched for a module imported by the file ``importer``, in order."""
    out = [Path(os.path.dirname(importer))]
    if robot_folder is not None:
        out.append(Path(robot_folder))
    out.extend(Path(p) for p in extra)
    return out


def file_name(module: str) -> str:
    """``fetch.skills`` -> ``fetch/skills.hsl``."""
    return module.replace(".", "/") + SUFFIX


def find_module(parts: Sequence[str], folders: Sequence[Path]) -> Found | None:
    rel = file_name(".".join(parts))
    for folder in folders:
        candidate = folder / rel
        if candidate.is_file():
            return Found(_shown_path(candidate), str(candidate.resolve()))
    return None


def _shown_path(p: Path) -> str:
    """Relative to the working folder when the file is inside it (shorter messages)."""
    if p.is_absolute():
        try:
            return str(p.relative_to(Path.cwd()))
        except ValueError:
            return str(p)
    return str(p)


def shown(folders: Sequence[Path]) -> str:
    return ", ".join(str(f) if str(f) not in ("", ".") else "." for f in folders)
