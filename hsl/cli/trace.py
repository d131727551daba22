"""`hsl trace show FILE`: a demonstration as the HIL-MT paper's Table II."""

from __future__ import annotations

import shutil

from ..demos.format import Demo, load
from ..errors import UsageError, did_you_mean
from ..signature import SkillSig
from ..units import show


def add_parser(sub) -> None:
    p = sub.add_parser("trace",
                       description="Inspect recorded demonstrations.")
    tsub = p.add_subparsers(dest="trace_command", metavar="SUBCOMMAND")
    s = tsub.add_parser("show", help="print a demonstration as a table of skill steps",
                        description="Print a demonstration like Table II of the HIL-MT paper: "
                        "active skill and arguments, step counter, previous callee and its "
                        "returns, chosen operation and its arguments.")
    s.add_argument("file", metavar="FILE")
    s.add_argument("--skill", metavar="NAME", help="only the steps of this skill")
    s.add_argument("--limit", type=int, metavar="N", help="at most N steps")
    s.add_argument("--width", type=int, help="table width (default: the terminal's)")
    s.set_defaults(func=show_cmd)
    p.set_defaults(func=lambda args: p.print_help() or 2)


def _values(values, fields) -> str:
    out = []
    for i, v in enumerate(values):
        unit = fields[i].unit if i < len(fields) else ""
        out.append(show(v, unit))
    return ", ".join(out)


def _fields(sig: SkillSig | None, callee: str | None, which: str):
    if sig is None:
        return ()
    if callee is None:
        return sig.returns
    c = sig.callee(callee)
    if c is None:
        return ()
    return c.params if which == "params" else c.returns


def rows(demo: Demo, skill: str | None = None):
    sigs = demo.header.signatures
    for s in demo.steps:
        if skill and s.skill != skill:
            continue
        sig = sigs.get(s.skill)
        active = "  " * s.depth + f"{s.skill}({_values(s.args, sig.params if sig else ())})"
        prev = "-" if s.prev is None else \
            f"{s.prev}({_values(s.ret, _fields(sig, s.prev, 'returns'))})"
        if s.op is None:
            op = f"return ({_values(s.op_args, sig.returns if sig else ())})"
        else:
            op = f"{s.op}({_values(s.op_args, _fields(sig, s.op, 'params'))})"
        yield active, str(s.cnt), prev, op


def _cut(text: str, width: int) -> str:
    return text if len(text) <= width else text[: max(1, width - 1)] + "…"


def show_cmd(args) -> int:
    demo = load(args.file)
    h = demo.header
    if args.skill and args.skill not in h.signatures:
        hint = did_you_mean(args.skill, h.signatures)
        raise UsageError(f"{args.file} has no skill '{args.skill}'" + (f"; {hint}" if hint else ""))
    o = h.outcome
    print(f"# {h.program} / {h.task}  robot {h.robot}  seed {h.seed}  teacher {h.teacher or '-'}")
    print(f"# outcome: {'success' if o.get('success') else 'failure'}, {o.get('steps', '?')} "
          f"skill steps, {o.get('actions', '?')} actions, {o.get('wall_time', '?')} s wall"
          + (f"; error: {o['error']}" if o.get("error") else ""))
    table = list(rows(demo, args.skill))
    if args.limit is not None:
        table = table[: args.limit]
    head = ("Active skill (arguments)", "Step", "Prev. callee (returns)", "Operation (arguments)")
    width = args.width or shutil.get_terminal_size((160, 24)).columns
    cols = [max(len(head[i]), *(len(r[i]) for r in table)) if table else len(head[i])
            for i in range(4)]
    budget = max(40, width - cols[1] - 9)
    wide = [0, 2, 3]
    while sum(cols[i] for i in wide) > budget:
        j = max(wide, key=lambda i: cols[i])
        cols[j] -= 1
    line = " | ".join(_cut(h_, cols[i]).ljust(cols[i]) for i, h_ in enumerate(head))
    print(line)
    print("-+-".join("-" * c for c in cols))
    for r in table:
        print(" | ".join(_cut(x, cols[i]).ljust(cols[i]) for i, x in enumerate(r)).rstrip())
    return 0
