"""AST + robot manifest -> checked Program and diagnostics.  Entry points: check_source/check_file.

Checking goes file by file, in phases: the robot, the imports (each imported file is checked
first, once per program), enums, constants, the skills' interfaces (so that bodies may call
skills declared later), each skill's clauses and body, the tasks.  Then the program: every
skill the sketch can reach, through its own declarations and its imports, with one definition
per name — a skill is known to the learner by name and signature, so two skills of one name
in one program could not both be learned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Mapping, Sequence

from ..bundled import find_sketch
from ..errors import (Diagnostic, DiagnosticSink, HslCheckError, HslError, HslSyntaxError, Span,
                      UsageError, did_you_mean)
from ..modelspec import DEFAULT, Spec
from ..modelspec import resolve as resolve_model
from ..robot import MANIFEST, Manifest, UnknownRobot, find_robot, known_robots, load_manifest
from ..signature import BOOL, REAL, CalleeSig, Field, SkillSig
from ..syntax import ast as A
from ..syntax.parser import parse, read_source
from ..units import SUFFIXES, si_unit
from . import modules as M
from .body import BodyContext, check_body, show_type, value_type
from .consts import Const, const_type, const_value, eval_const
from .learnable import check_learnable
from .program import Definition, Program, SkillInfo, Task
from .rl import check_rl

# Diagnostics about names a robot defines (actions, enums, tasks): not reported while the
# robot cannot be read, since its error is their cause.
ROBOT_NAMES = frozenset({"unknown-name", "unknown-type", "unknown-task", "unknown-member",
                         "not-callable", "ambiguous"})
ROBOT_UNREAD = "the names of its actions, enums and tasks are checked once it can be read"


# ----------------------------------------------------------------------- clause checks

def _fields(sink: DiagnosticSink, params: tuple[A.Param, ...], enums, what: str) -> list[Field]:
    out, seen = [], set()
    for p in params:
        if p.name.text in seen and p.name.text != "_":
            sink.error(p.name.span, f"{what} '{p.name.text}' is declared twice", "duplicate")
        seen.add(p.name.text)
        typ = p.type.text
        if typ not in (REAL, BOOL) and typ not in enums:
            sink.error(p.type.span, f"unknown type '{typ}'", "unknown-type",
                       did_you_mean(typ, set(enums) | {REAL, BOOL}) or
                       f"types: {', '.join([REAL, BOOL, *sorted(enums)])}")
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
        assert p.span is not None  # a clause of a sketch has its place
        sink.error(p.span, p.message, "bad-model", p.hint)
    return spec


def _tolerances(sink: DiagnosticSink, s: A.SkillDecl, me: CalleeSig,
                callees: dict[str, CalleeSig], consts) -> dict[str, tuple[float, ...]]:
    tols: dict[str, tuple[float, ...]] = {}
    for t in s.tolerances:
        target = t.target.text
        if target in tols:
            sink.error(t.target.span, f"a second tolerance for {target}", "duplicate")
            continue
        if target == "return":
            fields, what = me.returns, f"{me.name} returns"
        elif target in callees:
            fields, what = callees[target].params, f"{target} takes"
        else:
            hint = did_you_mean(target, list(callees) + ["return"])
            sink.error(t.target.span, f"tolerance names '{target}', which {me.name} does not "
                       "call", "bad-tolerance", hint or "a tolerance applies to the "
                       "arguments of a callee in the 'calls' list, or to 'return'")
            continue
        given = _spread(t.values, consts)
        if len(given) != len(fields):
            sink.error(t.span, f"{what} {len(fields)} value{'s' if len(fields) != 1 else ''}"
                       f", the tolerance gives {len(given)}", "bad-tolerance")
            continue
        values = []
        for v, f in zip(given, fields):
            x = const_value(sink, v, {}, consts=consts)
            if x is None:
                values.append(0.0)
                continue
            if not isinstance(x, float) or not math.isfinite(x) or x < 0:
                sink.error(v.span, "a tolerance must be a non-negative number", "bad-tolerance")
            elif f.type != REAL and x != 0:
                sink.error(v.span, f"'{f.name}' is {show_type(f.type)}: "
                           f"{'bool' if f.type == BOOL else 'enum'} values are always matched "
                           "exactly", "bad-tolerance", "write 0")
            values.append(x if isinstance(x, float) else 0.0)
        tols[target] = tuple(values)
    return tols


def _spread(values, consts) -> list:
    """Tolerance values with each tuple constant replaced by its items (as literals)."""
    out: list = []
    for v in values:
        c = consts.get(v.name) if isinstance(v, A.Var) else None
        if c is None or not c.is_tuple:
            out.append(v)
            continue
        out.extend(A.Num(x, repr(x), v.span) if isinstance(x, float) else A.Var(x, v.span)
                   for x in c.value)
    return out


def _iface_enums(sig: CalleeSig, enums) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """The enums a skill's or action's parameters and returns name, with their members."""
    used = {f.type for f in (*sig.params, *sig.returns)}
    return tuple(sorted((e, enums[e]) for e in used if e in enums))


def _callees(sink: DiagnosticSink, s: A.SkillDecl, callables, enums) -> dict[str, CalleeSig]:
    """The skill's `calls` list, resolved."""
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
    return callees


# ----------------------------------------------------------------------------- one file

@dataclass
class CheckedModule:
    """One file, checked: what it can see, what it defines, its skills and tasks."""

    path: str
    key: str  # resolved path (or the path as given, for text that is not a file)
    text: str
    ast: A.Module
    sink: DiagnosticSink
    manifest: Manifest | None = None
    robot_name: str | None = None  # as declared (with --robot DIR the manifest may differ)
    robot_folder: Path | None = None
    robot_unread: bool = False  # a robot is declared but cannot be found or read
    enums: dict[str, tuple[str, ...]] = field(default_factory=dict)  # visible
    consts: dict[str, Const] = field(default_factory=dict)  # visible
    callables: dict[str, CalleeSig] = field(default_factory=dict)  # visible actions, skills
    home: dict[str, str] = field(default_factory=dict)  # visible skill -> key of its module
    # visible skill or action -> the enums its parameters and returns name, as its own
    # module resolved them (a caller need not see them to call it)
    iface_enums: dict[str, tuple[tuple[str, tuple[str, ...]], ...]] = \
        field(default_factory=dict)
    definitions: dict[str, Definition] = field(default_factory=dict)  # visible names
    own: dict[str, Definition] = field(default_factory=dict)  # defined here: its exports
    decls: dict[str, A.SkillDecl] = field(default_factory=dict)
    skills: dict[str, SkillInfo] = field(default_factory=dict)
    tasks: dict[str, Task] = field(default_factory=dict)

    @property
    def robot(self) -> str | None:
        return self.robot_name

    def bind(self, d: Definition, span: Span, via: str = "") -> bool:
        """Make a name visible here; an error when it already names something else."""
        old = self.definitions.get(d.name)
        if old is not None and old != d:
            where = f"{old.path}:{old.span}" if old.span.line else old.path
            self.sink.error(span, f"{d.name} {via or 'defined here'} clashes with the "
                            f"{old.kind} {d.name} {'imported from' if old.path != self.path else 'at'}"
                            f" {where}", "import-clash",
                            "one name can have one definition in a module; rename one, or "
                            "import only the names you need ('from M import A, B')")
            return False
        self.definitions[d.name] = d
        return True

    def define(self, d: Definition, span: Span) -> bool:
        if self.bind(d, span):
            self.own[d.name] = d
            return True
        return False


class _Phases:
    """The checking phases of one file, in order (see the module docstring)."""

    def __init__(self, loader: "_Loader", m: CheckedModule):
        self.loader, self.m, self.sink = loader, m, m.sink

    def run(self) -> CheckedModule:
        self.robot()
        self.imports()
        self.enums()
        self.consts()
        self.interfaces()
        for name, s in self.m.decls.items():
            self.skill(name, s)
        check_rl(self.sink, self.m.decls, {n: i.sig for n, i in self.m.skills.items()},
                 self.m.manifest)
        self.tasks()
        if self.m.robot_unread:
            # One error per cause: the robot's actions, enums and tasks are unknown because
            # its manifest could not be read, not because the sketch misnames them.
            self.sink.items[:] = [d for d in self.sink.items if d.code not in ROBOT_NAMES]
        return self.m

    def robot(self) -> None:
        m, decls = self.m, self.m.ast.robots
        for extra in decls[1:]:
            self.sink.error(extra.span, f"a sketch declares one robot; '{decls[0].name.text}' "
                            f"was declared at {decls[0].span}", "duplicate")
        if not decls:
            return
        m.robot_name = decls[0].name.text
        m.manifest, m.robot_folder = self.loader.robot(self.sink, decls[0].name)
        if m.manifest is None:
            m.robot_unread = self.loader.robots[m.robot_name][2] is not None
            return
        m.enums.update(m.manifest.enums)
        for a in m.manifest.actions.values():
            m.callables[a.name] = CalleeSig(a.name, "action", tuple(x.field() for x in a.args),
                                            tuple(x.field() for x in a.returns))
            m.iface_enums[a.name] = _iface_enums(m.callables[a.name], m.enums)
        where = str(m.manifest.path / MANIFEST)
        for name in (*m.manifest.enums, *m.manifest.actions):
            kind = "enum" if name in m.manifest.enums else "action"
            m.definitions[name] = Definition(name, kind, where, Span(0, 0, 0, 0))

    def imports(self) -> None:
        for decl in self.m.ast.imports:
            lib = self.loader.imported(self.m, decl)
            if lib is None:
                continue
            self.robot_matches(decl, lib)
            if lib.sink.has_errors:
                self.sink.error(decl.module[0].span.to(decl.module[-1].span),
                                f"module {decl.module_name} ({lib.path}) has errors",
                                "import-error", "they are listed after this file's")
            names = decl.names if decl.names is not None else tuple(
                A.Name(n, decl.span) for n in lib.own)
            for n in names:
                self.import_name(decl, lib, n)

    def robot_matches(self, decl: A.ImportDecl, lib: CheckedModule) -> None:
        if lib.robot is not None and lib.robot != self.m.robot:
            mine = f"this file's robot is {self.m.robot}" if self.m.robot else \
                f"declare 'robot {lib.robot}' to use it"
            self.sink.error(decl.module[0].span.to(decl.module[-1].span),
                            f"module {decl.module_name} is written for robot {lib.robot}",
                            "robot-mismatch", mine)

    def import_name(self, decl: A.ImportDecl, lib: CheckedModule, n: A.Name) -> None:
        m = self.m
        d = lib.own.get(n.text)
        if d is None:
            self.sink.error(n.span, f"module {decl.module_name} defines no '{n.text}'",
                            "unknown-import", did_you_mean(n.text, lib.own) or
                            f"it defines: {', '.join(lib.own) or 'nothing'}")
            return
        if not m.bind(d, n.span, f"imported from {decl.module_name}"):
            return
        if d.kind == "skill":
            m.callables[n.text] = lib.callables[n.text]
            m.home[n.text] = lib.home[n.text]
            m.iface_enums[n.text] = lib.iface_enums[n.text]
        elif d.kind == "enum":
            m.enums[n.text] = lib.enums[n.text]
        else:
            m.consts[n.text] = lib.consts[n.text]

    def enums(self) -> None:
        m, manifest = self.m, self.m.manifest
        for e in m.ast.enums:
            members: list[str] = []
            for x in e.members:
                if x.text in members:
                    self.sink.error(x.span, f"enum {e.name.text} lists '{x.text}' twice",
                                    "duplicate")
                else:
                    members.append(x.text)
            if not members:
                self.sink.error(e.span, f"enum {e.name.text} has no members", "empty-enum")
            if e.name.text in (REAL, BOOL):
                self.sink.error(e.name.span, f"'{e.name.text}' is a built-in type", "duplicate")
                continue
            old = m.own.get(e.name.text)
            if old is not None and old.kind == "enum":
                self.sink.error(e.name.span, f"enum {e.name.text} is already defined at "
                                f"{old.span}", "duplicate")
                continue
            if manifest and e.name.text in manifest.enums:
                if tuple(members) != manifest.enums[e.name.text]:
                    self.sink.error(e.name.span, f"enum {e.name.text} differs from robot "
                                    f"{manifest.name}'s ({', '.join(manifest.enums[e.name.text])})",
                                    "enum-mismatch", "remove it to use the robot's, or rename yours")
                continue
            if m.define(Definition(e.name.text, "enum", m.path, e.name.span), e.name.span):
                m.enums[e.name.text] = tuple(members)

    def consts(self) -> None:
        m = self.m
        for c in m.ast.consts:
            name = c.name.text
            old = m.own.get(name)
            if old is not None and old.kind == "const":
                self.sink.error(c.name.span, f"constant {name} is already defined at "
                                f"{old.span}", "duplicate")
                continue
            owners = [e for e, ms in m.enums.items() if name in ms]
            if name in m.enums or owners:
                what = f"enum {name}" if name in m.enums else f"a member of enum {owners[0]}"
                self.sink.error(c.name.span, f"constant {name} has the name of {what}",
                                "duplicate")
                continue
            value = eval_const(self.sink, c, m.enums, m.consts, m.path)
            if m.define(Definition(name, "const", m.path, c.name.span), c.name.span) \
                    and value is not None:
                m.consts[name] = value

    def interfaces(self) -> None:
        m = self.m
        for s in m.ast.skills:
            name = s.name.text
            if name in m.decls:
                self.sink.error(s.name.span, f"skill {name} is already defined at "
                                f"{m.decls[name].span}", "duplicate")
                continue
            if m.callables.get(name) is not None and m.callables[name].kind == "action" \
                    and m.manifest is not None:
                self.sink.error(s.name.span, f"skill {name} has the name of an action of robot "
                                f"{m.manifest.name}", "duplicate")
                continue
            if name in m.enums:
                self.sink.error(s.name.span, f"{name} is already an enum", "duplicate")
            elif not m.define(Definition(name, "skill", m.path, s.name.span), s.name.span):
                continue
            m.decls[name] = s
            params = _fields(self.sink, s.params, m.enums, "parameter")
            rets = _fields(self.sink, s.returns, m.enums, "return value")
            m.callables[name] = CalleeSig(name, "skill", tuple(params), tuple(rets))
            m.iface_enums[name] = _iface_enums(m.callables[name], m.enums)
            m.home[name] = m.key

    def skill(self, name: str, s: A.SkillDecl) -> None:
        m, sink = self.m, self.sink
        me = m.callables[name]
        for what, n in (("calls", s.calls_clauses), ("model", s.model_clauses)):
            if n > 1:
                sink.error(s.name.span, f"skill {name} has {n} '{what}' clauses", "duplicate",
                           "list every callee in one 'calls' clause" if what == "calls" else None)
        callees = _callees(sink, s, m.callables, m.enums)
        spec = _model(sink, s.model) or DEFAULT
        sig = SkillSig(name, me.params, me.returns,
                       tuple(sorted(callees.values(), key=lambda c: c.name)),
                       self.interface_enums(name, s, callees))
        tols = _tolerances(sink, s, me, callees, m.consts)
        m.skills[name] = SkillInfo(sig, s, tols, path=m.path, spec=spec,
                                   consts={k: c.value for k, c in m.consts.items()})
        if isinstance(s.body, A.Block):  # not a hole
            errors_before = sum(d.severity == "error" for d in sink.items)
            check_body(BodyContext(sink, m.enums, m.callables, sig, m.consts), s, s.body)
            if sum(d.severity == "error" for d in sink.items) == errors_before:
                check_learnable(sink, s)  # only meaningful for a body that is otherwise right

    def interface_enums(self, name: str, s: A.SkillDecl, callees) -> tuple:
        """The enums of the skill's and its callees' parameters and returns, each resolved in
        the module that declares the skill or callee: a library skill's enum is known to a
        caller that does not import it.  One of them that differs from the enum of that name
        this file sees is an error (a value would mean one thing here, another there)."""
        m = self.m
        types = dict(m.iface_enums[name])
        for c in s.calls:
            if c.text not in callees:
                continue
            for e, members in m.iface_enums.get(c.text, ()):
                mine = types.get(e) or m.enums.get(e)
                if mine is not None and mine != members:
                    where = m.home.get(c.text)
                    self.sink.error(c.span, f"{c.text} takes or returns the enum {e} of "
                                    f"{where or 'its robot'} ({', '.join(members)}), not the "
                                    f"enum {e} this file has ({', '.join(mine)})",
                                    "import-clash", f"rename one of the two enums {e}")
                    continue
                types[e] = members
        return tuple(sorted(types.items()))

    def tasks(self) -> None:
        m, sink, manifest = self.m, self.sink, self.m.manifest
        seen: dict[str, A.TaskDecl] = {}  # every task, also those with errors
        for t in m.ast.tasks:
            tname = t.name.text
            if tname in seen:
                sink.error(t.name.span, f"task {tname} is already defined at "
                           f"{seen[tname].span}", "duplicate")
                continue
            seen[tname] = t
            if manifest and manifest.tasks and tname not in manifest.tasks:
                sink.error(t.name.span, f"robot {manifest.name} has no task '{tname}'",
                           "unknown-task", did_you_mean(tname, manifest.tasks) or
                           f"its tasks: {', '.join(manifest.tasks)}")
            task = self.task(tname, t)
            if task is not None:
                m.tasks[tname] = task

    def task(self, tname: str, t: A.TaskDecl) -> Task | None:
        m, sink = self.m, self.sink
        root = t.root.callee.text
        sig = m.callables.get(root)
        if sig is None or sig.kind != "skill":
            skills = [n for n, c in m.callables.items() if c.kind == "skill"]
            hint = f"{root} is an action; a task starts a skill" if sig is not None \
                else did_you_mean(root, skills)
            sink.error(t.root.callee.span, f"task {tname} starts unknown skill '{root}'",
                       "unknown-name", hint)
            return None
        if len(t.root.args) != len(sig.params):
            sink.error(t.root.callee.span, f"{root} takes {len(sig.params)} argument"
                       f"{'s' if len(sig.params) != 1 else ''}, task {tname} gives "
                       f"{len(t.root.args)}", "arity")
            return None
        args: list = []
        for a, f in zip(t.root.args, sig.params):
            v = const_value(sink, a, m.enums, f.type, m.consts)
            if v is None:
                args.append(None)
                continue
            vt = m.consts[a.name].type if isinstance(a, A.Var) and a.name in m.consts \
                else const_type(v, a, m.enums, f.type)
            if vt != value_type(f.type):
                sink.error(a.span, f"argument '{f.name}' of {root} must be {show_type(f.type)}, "
                           f"got {show_type(vt)}", "type")
            args.append(v)
        return Task(tname, root, tuple(args), t)


# ------------------------------------------------------------------ files and programs

class _Loader:
    """Reads, parses and checks every file of one program, each once; finds import cycles."""

    def __init__(self, robot_dir: str | Path | None, resolver):
        self.robot_dir, self.resolver = robot_dir, resolver
        self.named: dict[str, set[str]] = {}  # module name -> keys of the files it named
        self.modules: dict[str, CheckedModule] = {}  # by key, in the order they finished
        self.syntax: dict[str, list[Diagnostic]] = {}  # imported files that do not parse
        self.sources: dict[str, str] = {}
        self.loading: list[CheckedModule] = []
        self.order: list[CheckedModule] = []  # in the order their checks began
        self.robots: dict[str, tuple[Manifest | None, Path | None, HslError | str | None]] = {}
        self.notes: list[Diagnostic] = []  # where in a bad manifest its error is

    def robot(self, sink: DiagnosticSink, name: A.Name) -> tuple[Manifest | None, Path | None]:
        if name.text not in self.robots:
            self.robots[name.text] = self._find_robot(name.text)
            problem = self.robots[name.text][2]
            if isinstance(problem, HslError):  # the manifest's own error, quoting its line
                self.notes.extend(replace(d, severity="note") for d in problem.diagnostics)
                self.sources.update(problem.sources)
        manifest, folder, problem = self.robots[name.text]
        if problem == "unknown":
            known = known_robots()
            sink.error(name.span, f"unknown robot '{name.text}'", "unknown-robot",
                       did_you_mean(name.text, known) or
                       f"known robots: {', '.join(known) or 'none'}; or give the robot's folder")
        elif problem is not None:
            why = problem.message if isinstance(problem, HslError) else problem
            if isinstance(problem, HslError) and problem.diagnostics:
                d = problem.diagnostics[0]  # quoted below the sketch's diagnostics
                why = f"{d.message} ({d.path}:{d.span})" if d.span.line else d.message
            sink.error(name.span, f"robot '{name.text}' has a bad manifest: {why}",
                       "bad-robot", ROBOT_UNREAD)
        elif manifest is not None and manifest.name != name.text:
            sink.error(name.span, f"the sketch is for robot '{name.text}', but the manifest in "
                       f"{folder} is robot '{manifest.name}'", "unknown-robot",
                       f"write 'robot {manifest.name}', or pass the folder of robot '{name.text}'")
        return manifest, folder

    def _find_robot(self, name: str):
        try:
            folder = find_robot(name, self.robot_dir)
        except UnknownRobot:
            return None, None, "unknown"
        try:
            return load_manifest(folder), folder, None
        except HslError as e:
            return None, folder, e

    def check(self, text: str, path: str, key: str, module: A.Module) -> CheckedModule:
        m = CheckedModule(path, key, text, module, DiagnosticSink(path))
        self.sources[path] = text
        self.loading.append(m)
        self.order.append(m)
        _Phases(self, m).run()
        self.loading.pop()
        self.modules[key] = m
        return m

    def imported(self, importer: CheckedModule, decl: A.ImportDecl) -> CheckedModule | None:
        """The checked module an import names, or None after reporting why there is none."""
        sink, where = importer.sink, decl.module[0].span.to(decl.module[-1].span)
        if len(decl.module) > M.MAX_PARTS:
            sink.error(where, f"a module name of {len(decl.module)} parts (at most "
                       f"{M.MAX_PARTS})", "unknown-module")
            return None
        found = self.resolver.find(importer.path, importer.robot_folder,
                                   [n.text for n in decl.module])
        if found is None:
            sink.error(where, f"unknown module '{_cut(decl.module_name)}'", "unknown-module",
                       self.resolver.missing(decl.module_name, importer.path,
                                             importer.robot_folder))
            return None
        self.named.setdefault(decl.module_name, set()).add(found.key)
        if found.key in self.modules:
            return self.modules[found.key]
        chain = [x.key for x in self.loading]
        if found.key in chain:
            loop = [x.path for x in self.loading[chain.index(found.key):]] + [found.path]
            sink.error(where, "import cycle: " + " -> ".join(loop), "import-cycle",
                       "move what both files need into a third module that imports neither")
            return None
        if len(self.loading) >= M.MAX_IMPORT_DEPTH:
            sink.error(where, f"imports nested more than {M.MAX_IMPORT_DEPTH} deep", "too-deep")
            return None
        if found.key in self.syntax:
            return None
        text = ""
        try:
            text = self.resolver.read(found)
            module = parse(text, found.path)
        except HslSyntaxError as e:
            self.syntax[found.key] = list(e.diagnostics)
            self.sources[found.path] = text
            sink.error(where, f"module {decl.module_name} ({found.path}) does not parse",
                       "import-error", "its error is listed after this file's")
            return None
        except UsageError as e:
            sink.error(where, f"module {decl.module_name}: {e.message}", "unknown-module")
            return None
        return self.check(text, found.path, found.key, module)

    def diagnostics(self, root: CheckedModule) -> list[Diagnostic]:
        """The sketch's own diagnostics first, then each imported file's, in load order."""
        out = root.sink.sorted()
        for m in self.order:
            if m is not root:
                out.extend(m.sink.sorted())
        for diags in self.syntax.values():
            out.extend(diags)
        return out + self.notes


def _cut(text: str, n: int = 80) -> str:
    return text if len(text) <= n else text[:n] + "..."


def _reachable(loader: _Loader, root: CheckedModule) -> dict[str, tuple[CheckedModule, Span]]:
    """Every skill the sketch can run, by name: its module and the span that brought it in."""
    todo = [(name, root.home[name], root.definitions[name].span if root.home[name] == root.key
             else _import_span(root, name)) for name in root.callables if name in root.home]
    out: dict[str, tuple[CheckedModule, Span]] = {}
    while todo:
        name, key, via = todo.pop(0)
        m = loader.modules.get(key) or root
        if name in out:
            other = out[name][0]
            if other.key != key:
                d, o = m.own[name], other.own[name]
                root.sink.error(via, f"skill {name} of {m.path}:{d.span} and skill {name} of "
                                f"{o.path}:{o.span} both belong to this program",
                                "import-clash", "a program holds one skill of each name (its "
                                "demonstrations are matched by name): rename one")
            continue
        if name not in m.skills:
            continue  # its declaration had errors, already reported
        out[name] = (m, via)
        for c in m.skills[name].sig.calls:
            if c.kind == "skill" and c.name in m.home:
                todo.append((c.name, m.home[c.name], via))
    return out


def _import_span(m: CheckedModule, name: str) -> Span:
    for decl in m.ast.imports:
        for n in decl.names or ():
            if n.text == name:
                return n.span
    return next((d.span for d in m.ast.imports), Span(0, 0, 0, 0))


def _program(loader: _Loader, root: CheckedModule) -> tuple[dict, dict]:
    """The program's skills (the sketch's own first, in source order) and enums."""
    reach = _reachable(loader, root)
    own = [n for n in root.skills if n in reach]
    skills = {n: reach[n][0].skills[n] for n in own + [n for n in reach if n not in own]}
    enums: dict[str, tuple[str, ...]] = dict(root.enums)
    for info in skills.values():
        for e, members in info.sig.enums:
            if enums.setdefault(e, members) != members:
                root.sink.error(reach[info.name][1], f"enum {e} of {info.path} differs from "
                                f"the enum {e} this program already has "
                                f"({', '.join(enums[e])})", "import-clash")
    return skills, enums


@dataclass(frozen=True)
class Analysis:
    """Everything checking found: the program (None on errors), each file's scope, the texts."""

    program: Program | None
    diagnostics: list[Diagnostic]
    modules: dict[str, CheckedModule]  # by path, the sketch's first
    sources: dict[str, str]
    # module name -> the texts of the files it named (two: two importers' folders differ)
    imports: dict[str, tuple[str, ...]] = field(default_factory=dict)


def analyze_modules(text: str, path: str = "<string>", robot_dir: str | Path | None = None,
                    search: Sequence[str] | None = None, *,
                    module: A.Module | None = None,
                    sent: Mapping[str, str] | None = None) -> Analysis:
    """Parse and check a sketch and every module it imports (``search``: extra folders for
    imports; default: ``$HSL_PATH``; ``module``: ``text`` already parsed; ``sent``: the
    modules, by name, of a sketch that has no folder: no file is then read).  Raises
    HslSyntaxError when the sketch itself does not parse."""
    module = parse(text, path) if module is None else module
    resolver = M.SentModules(sent) if sent is not None else \
        M.ModuleFiles(M.search_path() if search is None else search)
    loader = _Loader(robot_dir, resolver)
    root = loader.check(text, path, resolver.root_key(path), module)
    skills, enums = _program(loader, root)
    diags = loader.diagnostics(root)
    by_path = {root.path: root, **{m.path: m for m in loader.modules.values()}}
    program = None
    if not any(d.severity == "error" for d in diags):
        program = Program(path=path, name=Path(path).stem, module=module, manifest=root.manifest,
                          enums=enums, skills=skills, tasks=root.tasks, source=text,
                          modules={p: m.ast for p, m in by_path.items()},
                          definitions={p: dict(m.definitions) for p, m in by_path.items()})
    imports = {name: tuple(sorted({loader.modules[k].text for k in keys
                                   if k in loader.modules}))
               for name, keys in loader.named.items()}
    return Analysis(program, diags, by_path, dict(loader.sources), imports)


def analyze(text: str, path: str = "<string>", robot_dir: str | Path | None = None, *,
            module: A.Module | None = None) -> tuple[Program | None, list[Diagnostic]]:
    """Parse and check one sketch; the program (None on errors) and every diagnostic.

    ``module`` is ``text`` already parsed (the language server re-parses only what changed)."""
    result = analyze_modules(text, path, robot_dir, module=module)
    return result.program, result.diagnostics


def check_source(text: str, path: str = "<string>", robot_dir: str | Path | None = None,
                 sent: Mapping[str, str] | None = None) -> Program:
    """A checked program, or HslCheckError carrying every diagnostic (warnings are dropped);
    ``sent``: see :func:`analyze_modules`."""
    try:
        result = analyze_modules(text, path, robot_dir, sent=sent)
    except HslSyntaxError as e:
        e.sources.setdefault(path, text)
        raise
    if result.program is None:
        errors = [d for d in result.diagnostics if d.severity == "error"]
        # The message names the first error, so that str(e) alone says what is wrong.
        more = f" (and {len(errors) - 1} more error{'s' if len(errors) != 2 else ''})" \
            if len(errors) > 1 else ""
        raise HslCheckError(f"{errors[0].path}:{errors[0].span}: {errors[0].message}{more}",
                            result.diagnostics, result.sources)
    return result.program


def check_file(path: str | Path, robot_dir: str | Path | None = None) -> Program:
    """Read, parse and check a sketch file (a missing ``programs/...`` path: the bundled one)."""
    path = find_sketch(path)
    text = read_source(path)
    try:
        return check_source(text, str(path), robot_dir)
    except HslError as e:
        e.sources.setdefault(str(path), text)
        raise
