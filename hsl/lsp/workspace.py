"""References beyond one file: the sketches that may name a skill, enum or constant of a module.

A module's skill (``Reach`` of robots/fetch/skills.hsl) is named by every sketch that imports
it.  Find references looks in the open documents (their current text) and in the ``.hsl``
files under the workspace's folders (as saved).  A file is analysed only when its text holds
the name, and its analysis is kept until the file changes on disk.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Iterable, Iterator

from ..errors import HslError
from ..syntax.parser import MAX_BYTES, read_source
from .document import DocumentAnalysis, Analyzer
from .index import SHARED, Index, Occurrence, Symbol

# Folders never searched: tools' and packagers' trees, not anybody's sketches.
SKIPPED = {"node_modules", "__pycache__", "build", "dist", "site-packages"}
# A workspace larger than this (a home folder opened whole) is searched in part, so that a
# request answers in a bounded time.
MAX_FILES = 2000
MAX_FOLDERS = 20_000
SUFFIX = ".hsl"

Origin = tuple[str, str, str, str]  # kind, scope, name, resolved path of the defining file


def origin(sym: Symbol, index: Index, path: str) -> Origin | None:
    """What a symbol is across files, or None for one that only its own file can name (a
    local, a parameter) or that the robot's manifest defines."""
    if sym.kind not in SHARED:
        return None
    if sym.path is not None:
        src = index.files.get(sym.path)
        if src is None:
            return None
        where = src.path
    elif sym.span is None:
        return None
    else:
        where = Path(path).resolve()
    return (sym.kind, sym.scope, sym.name, str(where))


def sketches(roots: Iterable[Path]) -> list[Path]:
    """The ``.hsl`` files under ``roots``, hidden and tool folders left out, at most
    MAX_FILES of them from at most MAX_FOLDERS folders."""
    out: list[Path] = []
    folders = 0
    for root in roots:
        for folder, dirs, files in os.walk(root):
            dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d not in SKIPPED)
            out.extend(Path(folder, f) for f in sorted(files) if f.endswith(SUFFIX))
            folders += 1
            if len(out) >= MAX_FILES or folders >= MAX_FOLDERS:
                return out[:MAX_FILES]
    return out


class Sketches:
    """The workspace's sketch files, each analysed when first needed and again when it
    changed on disk."""

    def __init__(self, robot_dir: str | Path | None = None):
        self.robot_dir = robot_dir
        # path -> (stat, analysis; None: the file cannot be a sketch)
        self._seen: dict[str, tuple[tuple, DocumentAnalysis | None]] = {}

    def analysis(self, path: Path, name: str) -> DocumentAnalysis | None:
        """The analysis of a saved file, or None when it cannot name ``name``."""
        try:
            st = path.stat()
        except OSError:
            return None
        key, stamp = str(path), (st.st_mtime_ns, st.st_size)
        cached = self._seen.get(key)
        if cached is not None and cached[0] == stamp:
            an = cached[1]
            return an if an is not None and name in an.text else None
        if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_BYTES:
            self._seen[key] = (stamp, None)  # a FIFO, a device, a huge file: never read
            return None
        try:
            text = read_source(path)  # bounded: the file may have changed since stat
        except HslError:
            self._seen[key] = (stamp, None)
            return None
        if name not in text:  # most files: read, not analysed
            return None
        fresh = Analyzer(key, self.robot_dir).update(text)
        self._seen[key] = (stamp, fresh)
        return fresh

    def references(self, target: Origin, open_docs: dict[str, DocumentAnalysis],
                   roots: Iterable[Path]) -> Iterator[tuple[str, DocumentAnalysis, Occurrence]]:
        """(uri, analysis, occurrence) of every place that names ``target``: the open
        documents first, then the saved files that are not open."""
        name = target[2]
        opened = set()
        for uri, an in open_docs.items():
            opened.add(str(Path(an.path).resolve()))
            yield from ((uri, an, o) for o in _named(an, target))
        candidates = [Path(target[3]), *sketches(roots)]
        done = set(opened)
        for path in candidates:
            resolved = str(path.resolve())
            if resolved in done:
                continue
            done.add(resolved)
            saved = self.analysis(path, name)
            if saved is not None:
                yield from ((path.resolve().as_uri(), saved, o) for o in _named(saved, target))


def _named(an: DocumentAnalysis, target: Origin) -> Iterator[Occurrence]:
    if target[2] not in an.text:
        return
    for o in an.index.occurrences:
        s = o.symbol
        if s.name == target[2] and s.kind == target[0] and s.scope == target[1] \
                and origin(s, an.index, an.path) == target:
            yield o
