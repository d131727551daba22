"""AST + robot manifest -> checked Program and diagnostics.  Entry points: check_source/check_file."""

from __future__ import annotations

import math
from pathlib import Path

from ..bundled import find_sketch
from ..errors import (Diagnostic, DiagnosticSink, HslCheckError, HslError, UsageError,
                      did_you_mean)
from ..modelspec import DEFAULT, Spec
from ..modelspec import resolve as resolve_model
from ..robot import Manifest, UnknownRobot, find_robot, known_robots, load_manifest
from ..signature import REAL, CalleeSig, Field, SkillSig
from ..syntax import ast as A
from ..syntax.parser import decode, parse
from ..units import SUFFIXES, si_unit
from .body import BodyContext, check_body, show_type
from .learnable import check_learnable
from .program import Program, SkillInfo, Task
from .rl import check_rl

def _robot(sink: DiagnosticSink, module: A.Module, path: str,
           robot_dir: str | Path | None) -> Manifest | None:
    decls = module.robots
    for extra in decls[1:]:
        sink.error(extra.span, f"a sketch declares one robot; '{decls[0].name.text}' was "
                   f"declared at {decls[0].span}", "duplicate")
    if not decls:
        return None
    name = decls[0].name
    try:
        folder = find_robot(name.text, robot_dir)
    except UnknownRobot:
        known = known_robots()
        sink.error(name.span, f"unknown robot '{name.text}'", "unknown-robot",
                   did_you_mean(name.text, known) or
                   f"known robots: {', '.join(known) or 'none'}; or pass --robot DIR")
        return None
    try:
        manifest = load_manifest(folder)
    except HslError as e:
        sink.error(name.span, f"robot '{name.text}' has a bad manifest: {e.message}",
                   "bad-robot")
        return None
    if manifest.name != name.text:
        sink.error(name.span, f"the sketch is for robot '{name.text}', but the manifest in "
                   f"{folder} is robot '{manifest.name}'", "unknown-robot",
                   f"write 'robot {manifest.name}', or pass the folder of robot '{name.text}'")
    return manifest


def _enums(sink: DiagnosticSink, module: A.Module,
           manifest: Manifest | None) -> dict[str, tuple[str, ...]]:
    enums: dict[str, tuple[str, ...]] = dict(manifest.enums) if manifest else {}
    seen: dict[str, A.EnumDecl] = {}
    for e in module.enums:
        members = []
        for m in e.members:
            if m.text in members:
                sink.error(m.span, f"enum {e.name.text} lists '{m.text}' twice", "duplicate")
            else:
                members.append(m.text)
        if not members:
            sink.error(e.span, f"enum {e.name.text} has no members", "empty-enum")
        if e.name.text == REAL:
            sink.error(e.name.span, "'real' is a built-in type", "duplicate")
            continue
        if e.name.text in seen:
            sink.error(e.name.span, f"enum {e.name.text} is already defined at "
                       f"{seen[e.name.text].span}", "duplicate")
            continue
        seen[e.name.text] = e
        if manifest and e.name.text in manifest.enums:
            if tuple(members) != manifest.enums[e.name.text]:
                sink.error(e.name.span, f"enum {e.name.text} differs from robot "
                           f"{manifest.name}'s ({', '.join(manifest.enums[e.name.text])})",
                           "enum-mismatch", "remove it to use the robot's, or rename yours")
            continue
        enums[e.name.text] = tuple(members)
    return enums


def _fields(sink: DiagnosticSink, params: tuple[A.Param, ...], enums, what: str) -> list[Field]:
    out, seen = [], set()
    for p in params:
        if p.name.text in seen and p.name.text != "_":
            sink.error(p.name.span, f"{what} '{p.name.text}' is declared twice", "duplicate")
        seen.add(p.name.text)
        typ = p.type.text
        if typ != REAL and typ not in enums:
            sink.error(p.type.span, f"unknown type '{typ}'", "unknown-type",
                       did_you_mean(typ, set(enums) | {REAL}) or
                       f"types: {', '.join([REAL, *sorted(enums)])}")
            typ = REAL
        unit = ""
        if p.unit is not None:
            if p.unit.text not in SUFFIXES:
                sink.error(p.unit.span, f"unknown unit '{p.unit.text}'", "unknown-unit",
                           did_you_mean(p.unit.text, SUFFIXES) or
                           f"units: {', '.join(SUFFIXES)}")
            elif typ != REAL:
                sink.error(p.unit.span, "only real values carry units", "unknown-unit")
            else:
                unit = si_unit(p.unit.text)
        out.append(Field(p.name.text, typ, unit))
    return out


def _model(sink: DiagnosticSink, model: A.ModelSpec | None) -> Spec | None:
    """The spec of a ``model`` clause; its problems reported (the rules: hsl.modelspec)."""
    spec, problems = resolve_model(model)
    for p in problems:
        sink.error(p.span, p.message, "bad-model", p.hint)
    return spec


def const_value(sink: DiagnosticSink, e, enums, expected: str | None = None):
    """Evaluate a constant (task argument, tolerance); None after reporting an error."""
    if isinstance(e, A.Num):
        return e.value
    if isinstance(e, A.Bool):
        return 1.0 if e.value else 0.0
    if isinstance(e, A.Unary) and e.op in "+-":
        v = const_value(sink, e.operand, enums)
        if isinstance(v, float):
            return -v if e.op == "-" else v
        if v is not None:
            sink.error(e.span, "'-' needs a number", "type")
        return None
    if isinstance(e, A.Binary) and e.op in "+-*/":
        a, b = const_value(sink, e.left, enums), const_value(sink, e.right, enums)
        if not (isinstance(a, float) and isinstance(b, float)):
            return None
        if e.op == "/" and b == 0:
            sink.error(e.span, "division by zero", "const")
            return None
        return {"+": a + b, "-": a - b, "*": a * b, "/": a / b if b else 0.0}[e.op]
    if isinstance(e, A.Var):
        owners = [n for n, ms in enums.items() if e.name in ms]
        if len(owners) == 1 or (expected in owners):
            return e.name
        if owners:
            sink.error(e.span, f"'{e.name}' is a member of several enums", "ambiguous",
                       "qualify it: " + " or ".join(f"{o}.{e.name}" for o in owners))
            return None
    if isinstance(e, A.Member):
        if e.enum.text in enums and e.member.text in enums[e.enum.text]:
            return e.member.text
        sink.error(e.span, f"unknown enum member '{e.enum.text}.{e.member.text}'",
                   "unknown-member")
        return None
    sink.error(e.span, "expected a constant (a number, with an optional unit, or an enum member)",
               "const")
    return None


def _const_type(value, e, enums, expected: str | None = None) -> str:
    if isinstance(value, float):
        return REAL
    if isinstance(e, A.Member):
        return e.enum.text
    owners = [n for n, ms in enums.items() if value in ms]
    return expected if expected in owners else (owners[0] if owners else REAL)


def analyze(text: str, path: str = "<string>", robot_dir: str | Path | None = None, *,
            module: A.Module | None = None) -> tuple[Program | None, list[Diagnostic]]:
    """Parse and check one sketch; the program (None on errors) and every diagnostic.

    ``module`` is ``text`` already parsed (the language server re-parses only what changed)."""
    module = parse(text, path) if module is None else module
    sink = DiagnosticSink(path)
    manifest = _robot(sink, module, path, robot_dir)
    enums = _enums(sink, module, manifest)

    actions: dict[str, CalleeSig] = {}
    if manifest:
        for a in manifest.actions.values():
            actions[a.name] = CalleeSig(a.name, "action", tuple(x.field() for x in a.args),
                                        tuple(x.field() for x in a.returns))
    # Pass 1: every skill's own interface, so that bodies may call skills defined later.
    skill_decls: dict[str, A.SkillDecl] = {}
    interfaces: dict[str, CalleeSig] = {}
    for s in module.skills:
        name = s.name.text
        if name in skill_decls:
            sink.error(s.name.span, f"skill {name} is already defined at "
                       f"{skill_decls[name].span}", "duplicate")
            continue
        if name in actions:
            sink.error(s.name.span, f"skill {name} has the name of an action of robot "
                       f"{manifest.name}", "duplicate")
            continue
        if name in enums:
            sink.error(s.name.span, f"{name} is already an enum", "duplicate")
        skill_decls[name] = s
        params = _fields(sink, s.params, enums, "parameter")
        rets = _fields(sink, s.returns, enums, "return value")
        interfaces[name] = CalleeSig(name, "skill", tuple(params), tuple(rets))
    callables = {**actions, **interfaces}

    skills: dict[str, SkillInfo] = {}
    for name, s in skill_decls.items():
        me = interfaces[name]
        if s.calls_clauses > 1:
            sink.error(s.name.span, f"skill {name} has {s.calls_clauses} 'calls' clauses",
                       "duplicate", "list every callee in one 'calls' clause")
        if s.model_clauses > 1:
            sink.error(s.name.span, f"skill {name} has {s.model_clauses} 'model' clauses",
                       "duplicate")
        callees: dict[str, CalleeSig] = {}
        for c in s.calls:
            if c.text in callees:
                sink.warning(c.span, f"{c.text} is listed twice in 'calls'", "duplicate")
            elif c.text not in callables:
                hint = did_you_mean(c.text, callables)
                if c.text in enums:
                    hint = f"{c.text} is an enum, not a skill or action"
                sink.error(c.span, f"'calls' names unknown skill or action '{c.text}'",
                           "unknown-name", hint)
            else:
                callees[c.text] = callables[c.text]
        spec = _model(sink, s.model) or DEFAULT
        used_enums = {f.type for f in (*me.params, *me.returns) if f.type != REAL}
        for c in callees.values():
            used_enums |= {f.type for f in (*c.params, *c.returns) if f.type != REAL}
        sig = SkillSig(name, me.params, me.returns,
                       tuple(sorted(callees.values(), key=lambda c: c.name)),
                       tuple(sorted((e, enums[e]) for e in used_enums if e in enums)))
        tols: dict[str, tuple[float, ...]] = {}
        for t in s.tolerances:
            target = t.target.text
            if target in tols:
                sink.error(t.target.span, f"a second tolerance for {target}", "duplicate")
                continue
            if target == "return":
                fields = me.returns
                what = f"{name} returns"
            elif target in callees:
                fields = callees[target].params
                what = f"{target} takes"
            else:
                hint = did_you_mean(target, list(callees) + ["return"])
                sink.error(t.target.span, f"tolerance names '{target}', which {name} does not "
                           "call", "bad-tolerance", hint or "a tolerance applies to the "
                           "arguments of a callee in the 'calls' list, or to 'return'")
                continue
            if len(t.values) != len(fields):
                sink.error(t.span, f"{what} {len(fields)} value{'s' if len(fields) != 1 else ''}"
                           f", the tolerance gives {len(t.values)}", "bad-tolerance")
                continue
            values = []
            for v, f in zip(t.values, fields):
                x = const_value(sink, v, {})
                if x is None:
                    values.append(0.0)
                    continue
                if not isinstance(x, float) or not math.isfinite(x) or x < 0:
                    sink.error(v.span, "a tolerance must be a non-negative number", "bad-tolerance")
                elif f.type != REAL and x != 0:
                    sink.error(v.span, f"'{f.name}' is {show_type(f.type)}: enum values are "
                               "always matched exactly", "bad-tolerance", "write 0")
                values.append(x if isinstance(x, float) else 0.0)
            tols[target] = tuple(values)
        skills[name] = SkillInfo(sig, s, tols, spec)
        if not s.is_hole:
            errors_before = sum(d.severity == "error" for d in sink.items)
            check_body(BodyContext(sink, enums, callables, sig), s, s.body)
            if sum(d.severity == "error" for d in sink.items) == errors_before:
                check_learnable(sink, s)  # only meaningful for a body that is otherwise right

    check_rl(sink, skill_decls, {n: i.sig for n, i in skills.items()}, manifest)

    tasks: dict[str, Task] = {}
    task_decls: dict[str, A.TaskDecl] = {}  # every task seen, also those with errors
    for t in module.tasks:
        tname = t.name.text
        if tname in task_decls:
            sink.error(t.name.span, f"task {tname} is already defined at "
                       f"{task_decls[tname].span}", "duplicate")
            continue
        task_decls[tname] = t
        if manifest and manifest.tasks and tname not in manifest.tasks:
            sink.error(t.name.span, f"robot {manifest.name} has no task '{tname}'",
                       "unknown-task", did_you_mean(tname, manifest.tasks) or
                       f"its tasks: {', '.join(manifest.tasks)}")
        root = t.root.callee.text
        if root not in interfaces:
            hint = did_you_mean(root, interfaces)
            if root in actions:
                hint = f"{root} is an action; a task starts a skill"
            sink.error(t.root.callee.span, f"task {tname} starts unknown skill '{root}'",
                       "unknown-name", hint)
            continue
        sig = interfaces[root]
        if len(t.root.args) != len(sig.params):
            sink.error(t.root.callee.span, f"{root} takes {len(sig.params)} argument"
                       f"{'s' if len(sig.params) != 1 else ''}, task {tname} gives "
                       f"{len(t.root.args)}", "arity")
            continue
        args = []
        for a, f in zip(t.root.args, sig.params):
            v = const_value(sink, a, enums, f.type)
            if v is None:
                args.append(None)
                continue
            vt = _const_type(v, a, enums, f.type)
            if vt != f.type:
                sink.error(a.span, f"argument '{f.name}' of {root} must be {show_type(f.type)}, "
                           f"got {show_type(vt)}", "type")
            args.append(v)
        tasks[tname] = Task(tname, root, tuple(args), t)

    diags = sink.sorted()
    if sink.has_errors:
        return None, diags
    program = Program(path=path, name=Path(path).stem, module=module, manifest=manifest,
                      enums=enums, skills=skills, tasks=tasks, source=text)
    return program, diags


def check_source(text: str, path: str = "<string>",
                 robot_dir: str | Path | None = None) -> Program:
    """A checked program, or HslCheckError carrying every diagnostic (warnings are dropped)."""
    program, diags = analyze(text, path, robot_dir)
    if program is None:
        errors = [d for d in diags if d.severity == "error"]
        # The message names the first error, so that str(e) alone says what is wrong.
        more = f" (and {len(errors) - 1} more error{'s' if len(errors) != 2 else ''})" \
            if len(errors) > 1 else ""
        err = HslCheckError(f"{errors[0].path}:{errors[0].span}: {errors[0].message}{more}",
                            diags)
        err.sources = {path: text}
        raise err
    return program


def read_source(path: str | Path) -> str:
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise UsageError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise UsageError(f"{p}: is a directory, not a sketch file") from None
    except OSError as e:
        raise UsageError(f"{p}: cannot read ({e.strerror})") from None
    return decode(str(p), data)


def check_file(path: str | Path, robot_dir: str | Path | None = None) -> Program:
    """Read, parse and check a sketch file (a missing ``programs/...`` path: the bundled one)."""
    path = find_sketch(path)
    text = read_source(path)
    try:
        return check_source(text, str(path), robot_dir)
    except HslError as e:
        e.sources = {str(path): text}
        raise
