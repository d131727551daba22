"""Hover text: what a name denotes, as Markdown, from the sketch and the robot's manifest."""

from __future__ import annotations

from ..robot import ActionSpec, ArgSpec
from ..syntax import ast as A
from ..units import show
from .document import DocumentAnalysis
from .index import (ACTION, CONST, ENUM, LOCAL, MEMBER, PARAM, RETURN, ROBOT, SKILL, TASK,
                    Occurrence, Symbol)


def hover_text(an: DocumentAnalysis, occ: Occurrence) -> str | None:
    hover = _BY_KIND.get(occ.symbol.kind)
    return hover(an, occ.symbol, an.manifest) if hover else None


def _hover_skill(an: DocumentAnalysis, sym: Symbol, m) -> str | None:
    found = an.skill_decl(sym.name)
    return _skill_text(*found) + _origin(an, sym) if found else None


def _hover_action(an: DocumentAnalysis, sym: Symbol, m) -> str | None:
    return _action_text(m.actions[sym.name], m.name) if m and sym.name in m.actions else None


def _hover_enum(an: DocumentAnalysis, sym: Symbol, m) -> str:
    members = an.index.enums.get(sym.name, ())
    where = _origin(an, sym) or ("" if sym.span else f"\n\nfrom robot `{m.name}`" if m else "")
    return _code(f"enum {sym.name} {{ {', '.join(members)} }}") + where


def _hover_member(an: DocumentAnalysis, sym: Symbol, m) -> str:
    members = an.index.enums.get(sym.scope, ())
    return _code(f"{sym.scope}.{sym.name}") + f"\n\nmember of enum `{sym.scope}` " \
        f"({', '.join(members)})"


def _hover_field(an: DocumentAnalysis, sym: Symbol, m) -> str | None:
    found = an.skill_decl(sym.scope)
    decl = found[0] if found else None
    fields = (decl.params if sym.kind == PARAM else decl.returns) if decl else ()
    for p in fields:
        if p.name.span == sym.span:
            unit = f" {p.unit.text}" if p.unit else ""
            return _code(f"({sym.kind}) {p.name.text}: {p.type.text}{unit}") + \
                f"\n\nof skill `{sym.scope}`"
    return None


def _hover_local(an: DocumentAnalysis, sym: Symbol, m) -> str:
    assert sym.span is not None  # a local is always made at its `let`
    return _code(f"(local) let {sym.name}") + f"\n\nin skill `{sym.scope}`, " \
        f"declared on line {sym.span.line}"


def _hover_task(an: DocumentAnalysis, sym: Symbol, m) -> str | None:
    parts = []
    decl = next((d for d in an.module.tasks if d.name.text == sym.name), None) \
        if an.module else None
    if decl is not None:
        parts.append(_code(_source_lines(an, decl.span.line, decl.span.line)))
    if m and sym.name in m.tasks:
        doc = m.tasks[sym.name].doc
        parts.append(f"task of robot `{m.name}`" + (f": {doc}" if doc else ""))
    return "\n\n".join(parts) or None


def _hover_robot(an: DocumentAnalysis, sym: Symbol, m) -> str | None:
    if not m:
        return None
    return _code(f"robot {m.name}") + (f"\n\n{m.doc.strip()}" if m.doc else "") + \
        f"\n\nactions: {', '.join(m.actions)}"


def _hover_const(an: DocumentAnalysis, sym: Symbol, m) -> str | None:
    return _const_text(an, sym)


# What a hover says, per kind of symbol.
_BY_KIND = {SKILL: _hover_skill, ACTION: _hover_action, ENUM: _hover_enum, CONST: _hover_const,
            MEMBER: _hover_member, PARAM: _hover_field, RETURN: _hover_field,
            LOCAL: _hover_local, TASK: _hover_task, ROBOT: _hover_robot}


def _origin(an: DocumentAnalysis, sym: Symbol) -> str:
    """Where an imported name comes from, as a line of hover text ("" for the sketch's own)."""
    if sym.path is None or sym.path not in an.files:
        return ""
    return f"\n\nfrom `{an.files[sym.path].path.name}` ({sym.path})"


def _const_text(an: DocumentAnalysis, sym: Symbol) -> str | None:
    if sym.path is not None:
        src = an.files.get(sym.path)
        mod, lines = (src.module, src.lines) if src else (None, [])
    else:
        mod, lines = an.module, an.lines
    decl = next((c for c in mod.consts if c.name.text == sym.name), None) if mod else None
    if decl is None:
        return None
    code, _, trailing = "\n".join(lines[decl.span.line - 1:decl.span.end_line]).partition("#")
    doc = comment_above(lines, decl.span.line) or trailing.strip()
    return _code(code.strip()) + (f"\n\n{doc}" if doc else "") + _origin(an, sym)


def _code(text: str) -> str:
    return f"```hsl\n{text}\n```"


def _source_lines(an: DocumentAnalysis, first: int, last: int) -> str:
    return "\n".join(an.lines[first - 1:last]).strip()


def comment_above(lines: list[str], line: int) -> str:
    """The `#` comment lines directly above a 1-based line, without their `#`."""
    out = []
    i = line - 2
    while i >= 0 and lines[i].lstrip().startswith("#"):
        out.append(lines[i].lstrip()[1:].strip())
        i -= 1
    return "\n".join(reversed(out)).strip()


def header_text(lines: list[str], decl: A.SkillDecl) -> str:
    """A skill's header as written: signature with units, then its calls, model, tolerances."""
    body = decl.body.span
    rows = lines[decl.span.line - 1:body.line]
    if not rows:  # the text moved on since it last parsed
        return decl.name.text
    rows[-1] = rows[-1][:body.col - 1]  # what precedes the `{` or `?`
    return "\n".join(r.rstrip() for r in rows).strip()


def _skill_text(decl: A.SkillDecl, lines: list[str]) -> str:
    parts = [_code(header_text(lines, decl))]
    notes = []
    if decl.model is None:
        notes.append("model `quadratic` (the default)")
    if decl.is_hole:
        notes.append("a hole: filled by a teacher or a learned model")
    if notes:
        parts.append("; ".join(notes))
    doc = comment_above(lines, decl.span.line)
    if doc:
        parts.append(doc)
    return "\n\n".join(parts)


def _arg(a: ArgSpec) -> str:
    unit = f" {a.unit}" if a.unit else ""
    text = f"{a.name}: {a.type}{unit}"
    if a.type == "real" and (a.min > float("-inf") or a.max < float("inf")):
        text += f" in [{show(a.min, a.unit)}, {show(a.max, a.unit)}]"
    return text


def action_signature(a: ActionSpec) -> str:
    rets = f" -> ({', '.join(_arg(r) for r in a.returns)})" if a.returns else ""
    return f"action {a.name}({', '.join(_arg(x) for x in a.args)}){rets}"


def _action_text(a: ActionSpec, robot: str) -> str:
    doc = a.doc.strip()
    return _code(action_signature(a)) + (f"\n\n{doc}" if doc else "") + \
        f"\n\naction of robot `{robot}`"
