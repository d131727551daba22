"""`hsl fmt`: one canonical layout, idempotent, comments kept, the program never changed."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hsl.cli.main import main
from hsl.errors import HslCheckError, HslSyntaxError
from hsl.syntax import ast as A
from hsl.syntax.format import canonical, format_source
from hsl.syntax.parser import parse

ROOT = Path(__file__).resolve().parents[2]


def sketches() -> list[Path]:
    # Globbed at test time: other people keep adding programs.
    return sorted((ROOT / "programs").rglob("*.hsl")) + sorted((ROOT / "robots").rglob("*.hsl")) \
        + sorted((ROOT / "tests").rglob("*.hsl"))


def comments(text: str) -> list[str]:
    return [line[line.index("#"):].rstrip() for line in text.split("\n") if "#" in line]


@pytest.mark.parametrize("path", sketches(), ids=lambda p: str(p.relative_to(ROOT)))
def test_formatting_is_idempotent_keeps_comments_and_never_changes_the_program(path):
    text = path.read_text(encoding="utf-8-sig")
    try:
        module = parse(text, path.name)
    except HslSyntaxError:
        with pytest.raises(HslSyntaxError):
            format_source(text, path.name)
        return
    if any(s.calls_clauses > 1 or s.model_clauses > 1 for s in module.skills):
        with pytest.raises(HslCheckError, match="cannot format"):
            format_source(text, path.name)
        return
    out = format_source(text, path.name)
    assert A.compare(parse(out), canonical(module))
    assert format_source(out) == out
    kept = "\n".join(comments(out))
    for c in comments(text):
        assert c in kept
    assert not any(line != line.rstrip() for line in out.split("\n"))


MESSY = """\
# header

robot toy   # the robot
enum Colour {red,   # warm
  green,
  # cool
  blue}
enum Side { left, right }
task reach = Reach( 10 ) # ten tries


task count=Reach(2)
skill Reach(tries: real)
  model quadratic # mq
  calls Sense, Step, Look
  tolerance Step(1cm,2 cm)
{   # body
  # first
  let x, goal = Sense()


  let n = ((0))
  while n < tries and (x - goal) * (x - goal) > 0.0001 {   # loop
    x = Step(x, goal) ; n = n + 1 ;
    # before close
  }
  if not (n == 1) and - -n < 3 or (Look() == left) { return }
  elif n { Step(1,
     # inside a call
     2) }
  else {
  }
  return   # bare
}
skill Step(x: real m, goal: real m) -> (x: real m)
    calls Move ?
# the end
"""

CANONICAL = """\
# header

robot toy  # the robot

enum Colour {
    red,  # warm
    green,
    # cool
    blue,
}
enum Side { left, right }

task reach = Reach(10)  # ten tries

task count = Reach(2)

skill Reach(tries: real)
    calls Sense, Step, Look
    model quadratic  # mq
    tolerance Step (1 cm, 2 cm)
{  # body
    # first
    let (x, goal) = Sense()

    let n = 0
    while n < tries and (x - goal) * (x - goal) > 0.0001 {  # loop
        x = Step(x, goal)
        n = n + 1
        # before close
    }
    if not n == 1 and - -n < 3 or Look() == left {
        return
    } elif n {
        # inside a call
        Step(1, 2)
    } else {
    }
    return  # bare
}

skill Step(x: real m, goal: real m) -> (x: real m)
    calls Move
    ?
# the end
"""


def test_the_canonical_layout():
    assert format_source(MESSY) == CANONICAL


def test_trailing_comments_of_consecutive_lines_line_up():
    out = format_source("skill A()\n  calls Move  # what it may call\n"
                        "  model linear # how it is learned\n  ?")
    assert out == ("skill A()\n"
                   "    calls Move    # what it may call\n"
                   "    model linear  # how it is learned\n"
                   "    ?\n")


def test_long_headers_and_lists_wrap():
    params = ", ".join(f"a{i}: real m" for i in range(8))
    rets = ", ".join(f"r{i}: real" for i in range(12))
    out = format_source(f"skill Long({params}) -> ({rets})\n"
                        f"  calls {', '.join(f'Callee{i}' for i in range(15))}\n  ?")
    lines = out.splitlines()
    assert max(len(x) for x in lines) <= 100
    assert lines[0].startswith("skill Long(a0: real m,")
    assert lines[1].startswith("           a")  # continuation under the first parameter
    arrow = next(i for i, x in enumerate(lines) if "->" in x)
    assert lines[arrow].startswith("        -> (r0: real,")
    assert lines[arrow + 1].startswith("            r")  # under the first return
    assert any(x.startswith("          Callee") for x in lines)  # under the first callee
    assert format_source(out) == out


def test_crlf_tabs_and_blank_runs_are_normalised():
    out = format_source("robot toy\r\n\r\n\r\n\r\nskill A()\r\n\tcalls Noop\r\n"
                        "{\r\n\tNoop()\r\n}\r\n")
    assert out == "robot toy\n\nskill A()\n    calls Noop\n{\n    Noop()\n}\n"


def test_empty_and_comment_only_files():
    assert format_source("") == ""
    assert format_source("\n\n  \n") == ""
    assert format_source("  # just a note   \n\n\n# and another\n") == \
        "# just a note\n\n# and another\n"


def test_a_skill_with_two_model_clauses_is_not_formatted():
    with pytest.raises(HslCheckError, match="cannot format: skill A has 2 'model' clauses"):
        format_source("skill A() model linear model table ?")


# Random expressions: printing with the fewest parentheses must parse back to the same tree.
_leaf = st.one_of(
    st.builds(lambda n: f"{n}", st.integers(0, 99)),
    st.sampled_from(["x", "y", "true", "false", "Side.left", "3 cm", "F()"]))


def _node(children):
    return st.one_of(
        st.tuples(st.sampled_from(["or", "and", "==", "!=", "<", ">=", "+", "-", "*", "/", "%"]),
                  children, children).map(lambda t: f"({t[1]} {t[0]} {t[2]})"),
        st.tuples(st.sampled_from(["not ", "-", "+"]), children).map(lambda t: f"({t[0]}{t[1]})"),
        st.lists(children, min_size=1, max_size=3).map(lambda a: f"G({', '.join(a)})"))


@settings(max_examples=300, deadline=None)
@given(st.recursive(_leaf, _node, max_leaves=12))
def test_minimal_parentheses_keep_every_expression(src):
    text = f"skill A() {{\n    let v = {src}\n}}\n"
    try:
        before = parse(text)
    except HslSyntaxError:  # a comparison of a comparison needs its parentheses: not generated
        return
    out = format_source(text)
    assert A.compare(parse(out), before)
    assert len(out) <= len(text)


def test_every_expression_form_round_trips():
    text = ("skill A(x: real) -> (a: real, b: real) {\n"
            "    let v = (x, -x)\n    let w = Side.left\n    a, b = G(1, 2)\n"
            "    while not x { break }\n    if x { continue }\n    return (a, b)\n}\n")
    out = format_source(text)
    assert "    return a, b\n" in out and "    let v = (x, -x)\n" in out
    assert A.compare(parse(out), parse(text))
    assert isinstance(parse(out).skills[0].body.stmts[2], A.AssignTuple)


# ----------------------------------------------------------------------------- the command

def test_hsl_fmt_rewrites_and_then_finds_nothing_to_do(tmp_path, capsys):
    f = tmp_path / "a.hsl"
    f.write_text("robot   toy\nskill A()  calls Noop {Noop()}\n")
    assert main(["fmt", str(f)]) == 0
    assert f.read_text() == "robot toy\n\nskill A()\n    calls Noop\n{\n    Noop()\n}\n"
    assert "reformatted" in capsys.readouterr().err
    assert main(["fmt", "--check", str(f)]) == 0
    assert "0 files would be reformatted, 1 unchanged" in capsys.readouterr().err


def test_hsl_fmt_check_and_diff_write_nothing(tmp_path, capsys):
    f = tmp_path / "a.hsl"
    f.write_text("robot   toy\n")
    assert main(["fmt", "--check", str(f)]) == 1
    assert f"would reformat {f}" in capsys.readouterr().err
    assert main(["fmt", "--diff", str(f)]) == 0
    out = capsys.readouterr().out
    assert "-robot   toy\n+robot toy\n" in out
    assert f.read_text() == "robot   toy\n"


def test_hsl_fmt_reports_syntax_errors_and_usage_errors(tmp_path, capsys):
    bad = tmp_path / "bad.hsl"
    bad.write_text("skill A( {\n")
    good = tmp_path / "good.hsl"
    good.write_text("robot toy\n")
    assert main(["--color", "never", "fmt", str(bad), str(good)]) == 1
    err = capsys.readouterr().err
    assert re.search(r"bad\.hsl:1:10: error: unexpected '\{'", err)
    assert "1 could not be formatted" in err
    assert main(["fmt", str(tmp_path / "missing.hsl")]) == 2


def test_hsl_fmt_reads_stdin(monkeypatch, capsys):
    import io
    import sys

    class Stdin:
        buffer = io.BytesIO(b"robot   toy # r\n")
    monkeypatch.setattr(sys, "stdin", Stdin)
    assert main(["fmt", "-"]) == 0
    assert capsys.readouterr().out == "robot toy  # r\n"


def test_hsl_fmt_formats_every_sketch_in_a_folder(tmp_path, capsys):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.hsl").write_text("robot   toy\n")
    (tmp_path / "b.hsl").write_text("robot toy\n")
    (tmp_path / "notes.txt").write_text("robot   toy\n")
    assert main(["fmt", str(tmp_path)]) == 0
    assert "1 file reformatted, 1 unchanged" in capsys.readouterr().err
    assert (tmp_path / "sub" / "a.hsl").read_text() == "robot toy\n"
    assert (tmp_path / "notes.txt").read_text() == "robot   toy\n"


def test_the_bundled_programs_are_in_canonical_layout(capsys):
    # What users copy from should already look the way `hsl fmt` would leave it.
    assert main(["fmt", "--check", str(ROOT / "programs")]) == 0, capsys.readouterr().err


def test_imports_are_grouped_sorted_and_keep_their_comments():
    text = """\
robot toy
# the walker
from lib.walk import Step,   STEP   # trailing
import zeta

import alpha.beta
const   HOVER = 48  cm
const POSE = ( 1 cm , -2 deg ,HOVER)
"""
    out = format_source(text)
    assert out == """\
robot toy

import alpha.beta
# the walker
from lib.walk import STEP, Step  # trailing
import zeta

const HOVER = 48 cm
const POSE = (1 cm, -2 deg, HOVER)
"""
    assert format_source(out) == out
    assert A.compare(parse(out), canonical(parse(text)))
