"""Completion: what may be written at the cursor, from the text before it and the last analysis.

The text being typed usually does not parse (``Dish.`` has no member yet), so the place is
recognised from the current line and the nearest ``skill`` line above it, while names come
from the last version of the sketch that parsed.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from ..modelspec import FAMILIES
from ..signature import BOOL, REAL
from ..syntax import ast as A
from ..syntax.parser import RESERVED
from .document import DocumentAnalysis
from .hover import action_signature
from .index import ACTION, CONST, LOCAL, SKILL

KEYWORDS = RESERVED  # the parser's reserved words
DECLARATIONS = ("robot", "enum", "task", "skill")
CLAUSES = ("calls", "model", "tolerance")

_MEMBER = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\.([A-Za-z0-9_]*)$")
_SKILL_LINE = re.compile(r"^\s*skill\s+([A-Za-z_][A-Za-z0-9_]*)")
_TYPE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\s*:\s*[A-Za-z0-9_]*$")
_TOLERANCE_TARGET = re.compile(r"^\s*tolerance\s+[A-Za-z0-9_]*$")
_TASK_ROOT = re.compile(r"^\s*task\s+[A-Za-z_][A-Za-z0-9_]*\s*=\s*[A-Za-z0-9_]*$")


@dataclass(frozen=True)
class Item:
    label: str
    kind: str  # "skill" | "action" | "member" | "enum" | "type" | "family" | "keyword" | "variable"
    detail: str = ""
    snippet: str | None = None  # LSP snippet syntax, e.g. "poly(${1:3})"


def complete(an: DocumentAnalysis, line: int, col: int) -> list[Item]:
    """Completions at a 1-based position."""
    text = an.lines[line - 1] if 0 < line <= len(an.lines) else ""
    before = text[:col - 1]
    if "#" in before:
        return []
    m = _MEMBER.search(before)
    if m:
        return [Item(x, "member", f"{m.group(1)}.{x}")
                for x in an.index.enums.get(m.group(1), ())]
    clause = _clause(an.lines, line, before)
    if clause == "calls":
        return _callees(an)
    if clause == "model":
        return _families()
    if clause == "tolerance":
        decl = _skill_decl(an, _enclosing_skill(an.lines, line))
        names = [c.text for c in decl.calls] if decl else []
        return [Item(n, "skill", "tolerance of its arguments") for n in names] + \
            [Item("return", "keyword", "tolerance of the returned values")]
    if _TASK_ROOT.search(before):
        return [i for i in _callees(an) if i.kind == "skill"]
    skill = _enclosing_skill(an.lines, line)
    if skill is None:
        return [Item(k, "keyword") for k in DECLARATIONS]
    if not _in_body(an.lines, line, before):
        if _TYPE.search(before):
            return [Item(REAL, "type", "a 64-bit float"),
                    Item(BOOL, "type", "a flag: 0 or 1, learned as a choice")] + \
                [Item(e, "enum", "enum") for e in an.index.enums]
        return [Item(k, "keyword") for k in CLAUSES]
    return _body(an, skill, line)


def _clause(lines: list[str], line: int, before: str) -> str | None:
    """The clause (calls, model, tolerance) the cursor is in, also on a continued line."""
    rows = [before] + [lines[i] for i in range(line - 2, max(line - 20, -1), -1)]
    for i, row in enumerate(rows):
        words = row.split()
        if words and words[0] in CLAUSES:
            if words[0] == "tolerance" and not (i == 0 and _TOLERANCE_TARGET.match(before)):
                return None  # past the target: its values follow
            return words[0]
        if i > 0 and not row.rstrip().endswith((",", "|")):
            return None
    return None


def _enclosing_skill(lines: list[str], line: int) -> str | None:
    for i in range(min(line, len(lines)) - 1, -1, -1):
        m = _SKILL_LINE.match(lines[i])
        if m:
            return m.group(1)
        if re.match(r"^(robot|enum|task)\b", lines[i]):
            return None
    return None


def _in_body(lines: list[str], line: int, before: str) -> bool:
    """Whether a `{` or `?` opens the body between the skill line and the cursor."""
    for i in range(min(line, len(lines)) - 1, -1, -1):
        row = before if i == line - 1 else lines[i]
        code = row.split("#", 1)[0]
        if "{" in code or code.strip().endswith("?") or code.strip() == "?":
            return True
        if _SKILL_LINE.match(row):
            return False
    return False


def _skill_decl(an: DocumentAnalysis, name: str | None) -> A.SkillDecl | None:
    if an.module is None or name is None:
        return None
    return next((s for s in an.module.skills if s.name.text == name), None)


def _callees(an: DocumentAnalysis) -> list[Item]:
    out = []
    for sym in an.index.of_kind(SKILL, ACTION):
        if sym.kind == ACTION and an.manifest and sym.name in an.manifest.actions:
            detail = action_signature(an.manifest.actions[sym.name])
        else:
            found = an.skill_decl(sym.name)
            detail = f"skill {sym.name}({_params(found[0].params)})" if found else "skill"
            if sym.path is not None:
                detail += f" (from {Path(sym.path).name})"
        out.append(Item(sym.name, sym.kind, detail))
    return out


def _params(params) -> str:
    return ", ".join(f"{p.name.text}: {p.type.text}" + (f" {p.unit.text}" if p.unit else "")
                     for p in params)


def _families() -> list[Item]:
    out = []
    for name, family in FAMILIES.items():
        degrees = None if family.degree is not None else family.degrees
        if degrees is None:
            out.append(Item(name, "family", "model family"))
        else:
            lo, hi = degrees
            out.append(Item(f"{name}(N)", "family", f"polynomial of degree {lo}..{hi}",
                            f"{name}(${{1:{lo + 1}}})"))
    out.append(Item("timed", "keyword", "one model per step-counter value"))
    return out


def _body(an: DocumentAnalysis, skill: str, line: int) -> list[Item]:
    decl = _skill_decl(an, skill)
    out: list[Item] = []
    if decl is not None:
        callable_names = [c.text for c in decl.calls]
        for item in _callees(an):
            if item.label in callable_names:
                out.append(Item(item.label, item.kind, item.detail, f"{item.label}($1)"))
        seen = set()
        for p in decl.params:
            seen.add(p.name.text)
            out.append(Item(p.name.text, "variable", f"parameter: {p.type.text}"))
        for occ in an.index.occurrences:
            s = occ.symbol
            if occ.is_definition and s.kind == LOCAL and s.scope == skill \
                    and s.span is not None and s.span.line < line and s.name not in seen:
                seen.add(s.name)
                out.append(Item(s.name, "variable", "local"))
    for sym in an.index.of_kind(CONST):
        where = f" (from {Path(sym.path).name})" if sym.path is not None else ""
        out.append(Item(sym.name, "variable", "constant" + where))
    for e, members in an.index.enums.items():
        out.append(Item(e, "enum", f"enum {e} {{ {', '.join(members)} }}"))
    out.extend(Item(k, "keyword") for k in KEYWORDS)
    return out
