"""One open sketch, analysed: parse (re-parsing only the declarations that changed) and check.

The editor sends the whole text after every keystroke.  A sketch is a sequence of top-level
declarations, so the text is cut before each line that starts a declaration and each piece is
parsed on its own, padded with the newlines before it so that every span stays where it is in
the file.  A piece whose text did not change is not parsed again; when lines were added or
removed above it, its spans are moved instead (several times faster than parsing).  Cutting can
only be wrong where a piece fails to parse (a parameter called ``task`` at the start of a
line, say); then the whole text is parsed as ``hsl check`` would, so the diagnostics are
always exactly the checker's.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field, fields, is_dataclass
from functools import cached_property
from pathlib import Path

from ..check import Definition, Program, analyze_modules
from ..errors import Diagnostic, HslError, HslSyntaxError, Span
from ..robot import MANIFEST, Manifest, find_robot, load_manifest
from ..syntax import ast as A
from ..syntax.parser import MAX_BYTES, parse
from .index import (IMPORTABLE, Index, ManifestPlace, Source, build_index, manifest_places,
                    text_lines)

# Words that start a top-level declaration (a piece may hold several declarations, so a word
# missing here only makes pieces larger).
_DECLARATION = re.compile(r"^(robot|import|from|const|enum|task|skill)\b", re.M)


@dataclass
class DocumentAnalysis:
    """Everything the editor features need about one version of a document."""

    text: str
    path: str
    diagnostics: list[Diagnostic]
    program: Program | None  # None while the sketch has errors
    module: A.Module | None  # the last text that parsed (positions may lag behind `text`)
    manifest: Manifest | None
    places: dict[tuple, ManifestPlace] = field(default_factory=dict)
    # Names the sketch imports, where they are defined, and the files that define them.
    imported: dict[str, Definition] = field(default_factory=dict)
    files: dict[str, Source] = field(default_factory=dict)  # by the definitions' path

    @cached_property
    def lines(self) -> list[str]:
        return text_lines(self.text)

    @cached_property
    def index(self) -> Index:
        # Built on the first request that needs it, not on every keystroke's diagnostics.
        return build_index(self.module, self.manifest, self.places, self.imported, self.files)

    def skill_decl(self, name: str) -> tuple[A.SkillDecl, list[str]] | None:
        """The declaration of a skill the sketch can see (its own or an imported one) and the
        lines of the file that holds it."""
        d = self.imported.get(name)
        mod: A.Module | None
        if d is not None and d.kind == "skill" and d.path in self.files:
            src = self.files[d.path]
            mod, lines = src.module, src.lines
        else:
            mod, lines = self.module, self.lines
        decl = next((s for s in mod.skills if s.name.text == name), None) if mod else None
        return (decl, lines) if decl is not None else None


class Analyzer:
    """Analyses successive versions of one document, reusing what did not change."""

    def __init__(self, path: str, robot_dir: str | Path | None = None):
        self.path = path
        self.robot_dir = robot_dir
        self._pieces: dict[str, tuple[int, tuple]] = {}  # text -> (first line, items)
        self._robots: dict[str, tuple[tuple, Manifest | None, dict]] = {}
        self._last_module: A.Module | None = None
        self._last_imports: tuple[dict, dict] = ({}, {})

    def update(self, text: str) -> DocumentAnalysis:
        if len(text) > MAX_BYTES:  # as `hsl check` refuses such a file, so does the editor
            d = Diagnostic(self.path, Span(0, 0, 0, 0), "error", f"the sketch has {len(text)} "
                           f"characters; sketches are limited to {MAX_BYTES} bytes", "syntax")
            return DocumentAnalysis(text, self.path, [d], None, None, None)
        try:
            module = self._parse(text)
        except HslSyntaxError as e:
            module = None
            diags = list(e.diagnostics)
            program = None
        else:
            self._last_module = module
            try:
                result = analyze_modules(text, self.path, self.robot_dir, module=module)
                program = result.program
                # An imported module's own diagnostics belong to that file; this one shows
                # its import-error at the import.
                diags = [d for d in result.diagnostics if d.path == self.path]
                self._last_imports = _imports(result, self.path)
            except HslError as e:  # e.g. a robot folder that cannot be read
                program, diags = None, list(e.diagnostics) or [Diagnostic(
                    self.path, Span.point(1, 1), "error", e.message, "usage")]
        shown = module or self._last_module
        manifest, places = self._robot(shown)
        if program is not None:
            manifest = program.manifest
        return DocumentAnalysis(text, self.path, diags, program, shown, manifest, places,
                        *self._last_imports)

    # ------------------------------------------------------------------ parsing

    def _parse(self, text: str) -> A.Module:
        starts = [m.start() for m in _DECLARATION.finditer(text)]
        if not starts or starts[0] != 0:
            starts.insert(0, 0)
        pieces: dict[str, tuple[int, tuple]] = {}
        items: list = []
        line = 1
        for i, start in enumerate(starts):
            end = starts[i + 1] if i + 1 < len(starts) else len(text)
            piece = text[start:end]
            got = pieces.get(piece) or self._pieces.get(piece)
            if got is None:
                try:
                    got = (line, parse("\n" * (line - 1) + piece, self.path).items)
                except HslSyntaxError:
                    # Cut in the wrong place, or a real error: let the whole text say which.
                    self._pieces = {}
                    return parse(text, self.path)
            if got[0] != line:  # the same text, moved up or down by lines added or removed
                got = (line, _shifted(got[1], line - got[0]))
            pieces[piece] = got
            items.extend(got[1])
            line += piece.count("\n")
        self._pieces = pieces  # only the current pieces: memory stays bounded
        return A.Module(self.path, tuple(items))

    # ------------------------------------------------------------------ the robot

    def _robot(self, module: A.Module | None) -> tuple[Manifest | None, dict]:
        """The robot a sketch names and where its manifest defines each name, also while the
        sketch has errors (hover and completion still need them)."""
        if module is None or not module.robots:
            return None, {}
        name = module.robots[0].name.text
        try:
            folder = find_robot(name, self.robot_dir)
            stat = (folder / MANIFEST).stat()
        except (HslError, OSError):
            return None, {}
        stamp = (str(folder), stat.st_mtime_ns, stat.st_size)
        cached = self._robots.get(name)
        if cached is None or cached[0] != stamp:
            try:
                manifest = load_manifest(folder)
            except HslError:
                manifest = None
            cached = self._robots[name] = (stamp, manifest, manifest_places(folder / MANIFEST))
        return cached[1], cached[2]


def _imports(result, path: str) -> tuple[dict[str, Definition], dict[str, Source]]:
    """What the sketch imports (skills, enums, constants of other files), and those files."""
    root = result.modules.get(path)
    if root is None:
        return {}, {}
    imported, files = {}, {}
    for name, d in root.definitions.items():
        lib = result.modules.get(d.path)
        if d.kind in IMPORTABLE and d.path != path and lib is not None:
            imported[name] = d
            if d.path not in files:
                files[d.path] = Source(Path(lib.key), lib.text, lib.ast)
    return imported, files


@functools.cache
def _field_names(t: type) -> tuple[str, ...]:
    return tuple(f.name for f in fields(t)) if is_dataclass(t) else ()


def _shifted(node, lines: int):
    """An AST (node, tuple of nodes, or leaf value) with every span moved down by ``lines``."""
    t: type = type(node)
    if t is Span:
        return Span(node.line + lines, node.col, node.end_line + lines, node.end_col)
    if t is tuple:
        return tuple([_shifted(x, lines) for x in node])
    names = _field_names(t)
    if not names:
        return node
    return t(*[_shifted(getattr(node, n), lines) for n in names])
