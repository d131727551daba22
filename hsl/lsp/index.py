"""Name resolution for the editor: every name in a sketch, what it denotes, where that is defined.

This is the one place the language server decides what a name means; hover, go to definition,
find references, completion and code actions all ask it.  It follows the checker's rules
(docs/language.md): a bare name in a body is a local, else a parameter, else an enum member;
`Enum.member` is a member; a call names a skill or a robot action.  A name the sketch imports
(`from poses import DOWN`) is defined in the file it comes from, as the checker records it.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import yaml

from ..check import Definition
from ..errors import HslError, Span
from ..files import read_text
from ..robot import MAX_MANIFEST_BYTES, SAFE_LOADER, Manifest
from ..signature import REAL
from ..syntax import ast as A

# Kinds of symbol.  Definitions of "action", and of "enum"/"member"/"task" that only the robot
# declares, live in the robot's manifest rather than in the sketch.
SKILL, ACTION, ENUM, MEMBER, TASK, ROBOT, PARAM, RETURN, LOCAL, CONST = (
    "skill", "action", "enum", "member", "task", "robot", "parameter", "return value", "local",
    "constant")
# What one file can import from another (the checker's Definition kinds), and what other files
# can therefore name: the symbols whose references are looked for beyond one file.
IMPORTABLE = {"skill": SKILL, "enum": ENUM, "const": CONST}
SHARED = (SKILL, ENUM, MEMBER, CONST)


@dataclass(frozen=True)
class Symbol:
    kind: str
    name: str
    scope: str = ""  # the enum of a member; the skill of a parameter or local
    span: Span | None = None  # where the sketch defines it; None: in the robot's manifest
    path: str | None = None  # the file that defines it, when it is imported (a key of files)

    @property
    def key(self) -> tuple:
        # Locals of one skill may share a name in different blocks: their definitions differ.
        return (self.kind, self.scope, self.name, self.span if self.kind == LOCAL else None)


@dataclass(frozen=True)
class Source:
    """A file the sketch imports from: where it is, its text and its syntax tree."""

    path: Path  # resolved
    text: str
    module: A.Module

    @cached_property
    def lines(self) -> list[str]:
        return text_lines(self.text)


def text_lines(text: str) -> list[str]:
    """Lines as the parser counts them (and LSP clients do): ended by "\\n" only."""
    return [x[:-1] if x.endswith("\r") else x for x in text.split("\n")]


@dataclass(frozen=True)
class FilePlace:
    """A definition in another file than the one being edited."""

    path: Path
    span: Span
    lines: list[str]  # that file's, to convert the span to the client's positions


@dataclass(frozen=True)
class Occurrence:
    symbol: Symbol
    span: Span
    is_definition: bool = False


@dataclass(frozen=True)
class ManifestPlace:
    path: Path
    line: int  # 1-based
    col: int


@dataclass
class Index:
    occurrences: list[Occurrence] = field(default_factory=list)
    symbols: dict[tuple, Symbol] = field(default_factory=dict)  # every global symbol by key
    enums: dict[str, tuple[str, ...]] = field(default_factory=dict)
    manifest_places: dict[tuple, ManifestPlace] = field(default_factory=dict)
    files: dict[str, Source] = field(default_factory=dict)
    _starts: list[tuple[int, int]] = field(default_factory=list)

    def finish(self) -> "Index":
        self.occurrences.sort(key=lambda o: (o.span.line, o.span.col))
        self._starts = [(o.span.line, o.span.col) for o in self.occurrences]
        return self

    def at(self, line: int, col: int) -> Occurrence | None:
        """The occurrence under a 1-based position (the cursor may sit just after the name)."""
        i = bisect.bisect_right(self._starts, (line, col)) - 1
        for j in (i, i - 1):
            if 0 <= j < len(self.occurrences):
                o = self.occurrences[j]
                s = o.span
                if s.line == line and s.col <= col <= s.end_col:
                    return o
        return None

    def references(self, symbol: Symbol) -> list[Occurrence]:
        return [o for o in self.occurrences if o.symbol.key == symbol.key]

    def definition(self, symbol: Symbol) -> Span | FilePlace | ManifestPlace | None:
        if symbol.path is not None and symbol.span is not None and symbol.path in self.files:
            src = self.files[symbol.path]
            return FilePlace(src.path, symbol.span, src.lines)
        if symbol.span is not None:
            return symbol.span
        return self.manifest_places.get((symbol.kind, symbol.scope, symbol.name))

    def of_kind(self, *kinds: str) -> list[Symbol]:
        return [s for s in self.symbols.values() if s.kind in kinds]


class _Builder:
    def __init__(self, index: Index):
        self.ix = index

    def add(self, symbol: Symbol, span: Span, is_def: bool = False) -> None:
        self.ix.occurrences.append(Occurrence(symbol, span, is_def))

    def define(self, symbol: Symbol) -> Symbol:
        """A global symbol: the first definition wins, as in the checker."""
        return self.ix.symbols.setdefault(symbol.key, symbol)

    def lookup(self, kind: str, name: str, scope: str = "") -> Symbol | None:
        return self.ix.symbols.get((kind, scope, name, None))

    def defined(self, kind: str, name: str) -> Symbol:
        """A symbol `globals` defined from the sketch itself (so it is there)."""
        return self.ix.symbols[(kind, "", name, None)]

    def callee(self, name: A.Name) -> None:
        sym = self.lookup(SKILL, name.text) or self.lookup(ACTION, name.text)
        if sym is not None:
            self.add(sym, name.span)

    def type_name(self, name: A.Name) -> None:
        if name.text != REAL:
            sym = self.lookup(ENUM, name.text)
            if sym is not None:
                self.add(sym, name.span)

    def member(self, enum: str, member: str, span: Span) -> None:
        sym = self.lookup(MEMBER, member, enum)
        if sym is not None:
            self.add(sym, span)

    def bare_member(self, name: str, span: Span) -> bool:
        owners = [e for e, ms in self.ix.enums.items() if name in ms]
        if len(owners) == 1:
            self.member(owners[0], name, span)
            return True
        return False

    # ------------------------------------------------------------------ bodies

    def expr(self, e, scopes: list[dict[str, Symbol]]) -> None:
        t = type(e)
        if t is A.Var:
            for scope in reversed(scopes):
                if e.name in scope:
                    self.add(scope[e.name], e.span)
                    return
            const = self.lookup(CONST, e.name)
            if const is not None:
                self.add(const, e.span)
            else:
                self.bare_member(e.name, e.span)
        elif t is A.Member:
            record = next((sc[e.enum.text] for sc in reversed(scopes) if e.enum.text in sc),
                          None)
            if record is not None:  # `r.field` of a local r
                self.add(record, e.enum.span)
                return
            sym = self.lookup(ENUM, e.enum.text)
            if sym is not None:
                self.add(sym, e.enum.span)
                self.member(e.enum.text, e.member.text, e.member.span)
        elif t is A.Call:
            self.callee(e.callee)
            for a in e.args:
                self.expr(a, scopes)
        elif t is A.Unary:
            self.expr(e.operand, scopes)
        elif t is A.Binary:
            self.expr(e.left, scopes)
            self.expr(e.right, scopes)
        elif t is A.Tuple:
            for x in e.items:
                self.expr(x, scopes)

    def block(self, skill: str, b: A.Block, scopes: list[dict[str, Symbol]]) -> None:
        scopes.append({})
        for st in b.stmts:
            self.stmt(skill, st, scopes)
        scopes.pop()

    def stmt(self, skill: str, st, scopes: list[dict[str, Symbol]]) -> None:
        t = type(st)
        if t is A.Let:
            self.expr(st.value, scopes)
            for n in st.targets:
                if n.text != "_":
                    sym = Symbol(LOCAL, n.text, skill, n.span)
                    scopes[-1][n.text] = sym
                    self.add(sym, n.span, True)
        elif t is A.Assign or t is A.AssignTuple:
            self.expr(st.value, scopes)
            for n in (st.targets if t is A.AssignTuple else (st.target,)):
                self.expr(A.Var(n.text, n.span), scopes)
        elif t is A.If:
            for cond, then in st.branches:
                self.expr(cond, scopes)
                self.block(skill, then, scopes)
            if st.orelse is not None:
                self.block(skill, st.orelse, scopes)
        elif t is A.While:
            self.expr(st.cond, scopes)
            self.block(skill, st.body, scopes)
        elif t is A.Return:
            for v in st.values:
                self.expr(v, scopes)
        elif t is A.CallStmt:
            self.expr(st.call, scopes)

    # ------------------------------------------------------------------ declarations

    def globals(self, module: A.Module, manifest: Manifest | None,
                imported: dict[str, Definition], files: dict[str, Source]) -> None:
        """Every name the sketch can see and where it is defined: the robot's, the imported
        ones (in their own files: the checker binds imports first), then the sketch's own."""
        ix = self.ix
        if manifest is not None:
            for e, members in manifest.enums.items():
                ix.enums[e] = tuple(members)
        for name, d in imported.items():
            sym = self.define(Symbol(IMPORTABLE[d.kind], name, "", d.span, d.path))
            if sym.kind == ENUM and d.path in files:
                self.imported_members(files[d.path].module, sym)
        for decl in module.enums:
            ix.enums.setdefault(decl.name.text, tuple(m.text for m in decl.members))
            sym = self.define(Symbol(ENUM, decl.name.text, "", decl.name.span))
            self.add(sym, decl.name.span, sym.span == decl.name.span)
            for m in decl.members:
                msym = self.define(Symbol(MEMBER, m.text, decl.name.text, m.span))
                self.add(msym, m.span, msym.span == m.span)
        for e, members in ix.enums.items():  # enums only the robot declares
            self.define(Symbol(ENUM, e))
            for member in members:
                self.define(Symbol(MEMBER, member, e))
        if manifest is not None:
            for a in manifest.actions:
                self.define(Symbol(ACTION, a))
            for t in manifest.tasks:
                self.define(Symbol(TASK, t))
        for c in module.consts:
            self.define(Symbol(CONST, c.name.text, "", c.name.span))
        for s in module.skills:
            self.define(Symbol(SKILL, s.name.text, "", s.name.span))
        for task in module.tasks:
            self.define(Symbol(TASK, task.name.text, "", task.name.span))

    def imported_members(self, lib: A.Module, enum: Symbol) -> None:
        decl = next((e for e in lib.enums if e.name.text == enum.name), None)
        if decl is None:
            return
        self.ix.enums.setdefault(enum.name, tuple(m.text for m in decl.members))
        for m in decl.members:
            self.define(Symbol(MEMBER, m.text, enum.name, m.span, enum.path))

    def module(self, module: A.Module, manifest: Manifest | None) -> None:
        for r in module.robots:
            self.add(Symbol(ROBOT, r.name.text), r.name.span)
        for imp in module.imports:
            for n in imp.names or ():
                sym = next((x for x in (self.lookup(k, n.text) for k in IMPORTABLE.values())
                            if x is not None and x.path is not None), None)
                if sym is not None:
                    self.add(sym, n.span)
        for c in module.consts:
            sym = self.defined(CONST, c.name.text)
            self.add(sym, c.name.span, sym.span == c.name.span)
            self.expr(c.value, [])
        for t in module.tasks:
            self.add(self.defined(TASK, t.name.text), t.name.span, True)
            self.callee(t.root.callee)
            for a in t.root.args:
                self.expr(a, [])
        for s in module.skills:
            self.skill(s)

    def skill(self, s: A.SkillDecl) -> None:
        name = s.name.text
        sym = self.defined(SKILL, name)
        self.add(sym, s.name.span, sym.span == s.name.span)
        params: dict[str, Symbol] = {}
        for kind, fields in ((PARAM, s.params), (RETURN, s.returns)):
            for p in fields:
                psym = Symbol(kind, p.name.text, name, p.name.span)
                self.add(psym, p.name.span, True)
                self.type_name(p.type)
                if kind is PARAM:
                    params.setdefault(p.name.text, psym)
        for c in s.calls:
            self.callee(c)
        for tol in s.tolerances:
            if tol.target.text != "return":
                self.callee(tol.target)
            for v in tol.values:
                self.expr(v, [])
        if isinstance(s.body, A.Block):
            self.block(name, s.body, [params])


def build_index(module: A.Module | None, manifest: Manifest | None,
                places: dict[tuple, ManifestPlace] | None = None,
                imported: dict[str, Definition] | None = None,
                files: dict[str, Source] | None = None) -> Index:
    """Resolve every name of ``module``; ``places``: where the manifest defines its names;
    ``imported``: the names it imports, defined in ``files``."""
    ix = Index(manifest_places=places or {}, files=files or {})
    if module is None:
        return ix.finish()
    b = _Builder(ix)
    b.globals(module, manifest, imported or {}, ix.files)
    b.module(module, manifest)
    return ix.finish()


def manifest_places(path: Path) -> dict[tuple, ManifestPlace]:
    """Where a robot manifest names each action, enum, enum member and task."""
    try:
        root = yaml.compose(read_text(path, MAX_MANIFEST_BYTES, "robot manifest"),
                            Loader=SAFE_LOADER)
    except (HslError, yaml.YAMLError, RecursionError):
        return {}
    out: dict[tuple, ManifestPlace] = {}
    if not isinstance(root, yaml.MappingNode):
        return out

    def place(node) -> ManifestPlace:
        return ManifestPlace(path, node.start_mark.line + 1, node.start_mark.column + 1)

    for key, value in root.value:
        section = {"actions": ACTION, "enums": ENUM, "tasks": TASK}.get(key.value)
        if section is None or not isinstance(value, yaml.MappingNode):
            continue
        for k, v in value.value:
            out[(section, "", str(k.value))] = place(k)
            if section == ENUM and isinstance(v, yaml.SequenceNode):
                for m in v.value:
                    if isinstance(m, yaml.ScalarNode):
                        out[(MEMBER, str(k.value), str(m.value))] = place(m)
    return out
