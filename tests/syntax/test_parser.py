"""The parser: AST shapes, precedence, units in SI, positions, and the grammar's corner cases."""

from __future__ import annotations

import math

import pytest

from hsl.errors import HslSyntaxError, Span
from hsl.syntax import ast as A
from hsl.syntax.parser import decode, parse


def sx(e) -> str:
    """An expression as an s-expression, to see how it grouped."""
    if isinstance(e, A.Num):
        return f"{e.value:g}"
    if isinstance(e, A.Bool):
        return str(e.value).lower()
    if isinstance(e, A.Var):
        return e.name
    if isinstance(e, A.Member):
        return f"{e.enum.text}.{e.member.text}"
    if isinstance(e, A.Unary):
        return f"({e.op} {sx(e.operand)})"
    if isinstance(e, A.Binary):
        return f"({e.op} {sx(e.left)} {sx(e.right)})"
    if isinstance(e, A.Call):
        return f"{e.callee.text}[{' '.join(sx(a) for a in e.args)}]"
    if isinstance(e, A.Tuple):
        return f"<{' '.join(sx(a) for a in e.items)}>"
    raise AssertionError(e)


def body(src: str) -> tuple:
    return parse("skill S() {\n" + src + "\n}").skills[0].body.stmts


def expr(src: str):
    (let,) = body(f"let v = {src}")
    return let.value


@pytest.mark.parametrize("src, tree", [
    ("1 + 2 * 3", "(+ 1 (* 2 3))"),
    ("(1 + 2) * 3", "(* (+ 1 2) 3)"),
    ("8 - 4 - 2", "(- (- 8 4) 2)"),
    ("8 / 4 / 2 % 3", "(% (/ (/ 8 4) 2) 3)"),
    ("-x * y", "(* (- x) y)"),
    ("- -x", "(- (- x))"),
    ("a - -b", "(- a (- b))"),
    ("a + b < c * d", "(< (+ a b) (* c d))"),
    ("not a == b", "(not (== a b))"),
    ("not a and b", "(and (not a) b)"),
    ("a or b and c", "(or a (and b c))"),
    ("a and b or c and d", "(or (and a b) (and c d))"),
    ("not not a", "(not (not a))"),
    ("x == Side.left", "(== x Side.left)"),
    ("F(1, G(x)) + 1", "(+ F[1 G[x]] 1)"),
    ("true or false", "(or true false)"),
    ("((((1))))", "1"),
])
def test_precedence_and_associativity(src, tree):
    assert sx(expr(src)) == tree


def test_comparisons_do_not_chain():
    with pytest.raises(HslSyntaxError, match="unexpected '<'"):
        expr("a < b < c")


@pytest.mark.parametrize("src, value", [
    ("45 cm", 0.45), ("45cm", 0.45), ("20 mm", 0.02), ("2 m", 2.0), ("90 deg", math.pi / 2),
    ("1.5 rad", 1.5), ("2 s", 2.0), ("300 ms", 0.3), ("300 px", 300.0), ("1e2 cm", 1.0),
    (".5 m", 0.5), ("7", 7.0), ("2.", 2.0),
])
def test_units_are_normalised_to_si(src, value):
    e = expr(src)
    assert isinstance(e, A.Num)
    assert e.value == pytest.approx(value, rel=1e-12)


def test_a_unit_keeps_its_written_form_and_a_negative_quantity_is_a_negation():
    e = expr("-90deg")
    assert isinstance(e, A.Unary) and e.op == "-"
    assert e.operand.text == "90 deg"
    assert e.operand.value == pytest.approx(math.pi / 2)


def test_a_unit_must_be_on_the_same_line():
    # `5` then a statement `m = 1` on the next line, not "5 metres".
    let, assign = body("let x = 5\nm = 1")
    assert let.value.value == 5.0 and let.value.text == "5"
    assert isinstance(assign, A.Assign) and assign.target.text == "m"


def test_a_name_that_merely_starts_like_a_unit_is_not_one():
    assert sx(expr("2 * mx")) == "(* 2 mx)"
    with pytest.raises(HslSyntaxError, match="unknown unit 'mx'"):
        expr("2 mx")


def test_positions_are_one_based_with_exclusive_ends():
    m = parse("robot toy\n\nskill Go(x: real m)\n    calls Move\n{\n    Move(x +\n         1)\n}\n")
    (skill,) = m.skills
    assert m.robots[0].name.span == Span(1, 7, 1, 10)
    assert skill.name.span == Span(3, 7, 3, 9)
    assert skill.params[0].span == Span(3, 10, 3, 19)
    assert skill.calls[0].span == Span(4, 11, 4, 15)
    assert skill.body.span == Span(5, 1, 8, 2)
    (call,) = skill.body.stmts
    assert call.span == Span(6, 5, 7, 12)  # to the closing parenthesis, over two lines
    assert call.call.args[0].span == Span(6, 10, 7, 11)


def test_crlf_and_tabs_do_not_move_positions():
    lf = parse("skill A() {\n\tlet x = 1\n}\n")
    crlf = parse("skill A() {\r\n\tlet x = 1\r\n}\r\n")
    assert lf == crlf
    assert lf.skills[0].body.stmts[0].targets[0].span == Span(2, 6, 2, 7)


def test_bare_return_ends_its_line():
    ret, assign = body("let x = 1\nreturn\nx = 2")[1:]
    assert ret.values == () and isinstance(assign, A.Assign)
    (ret,) = body("return x")
    assert [sx(v) for v in ret.values] == ["x"]
    assert body("return   # done")[0].values == ()
    assert parse("skill A() { return }").skills[0].body.stmts[0].values == ()
    assert body("return ()")[0].values == ()


def test_return_of_several_values_with_or_without_parentheses():
    a, = body("return a, b + 1")
    b, = body("return (a, b + 1)")
    assert A.compare(a, b)
    assert [sx(v) for v in a.values] == ["a", "(+ b 1)"]


def test_destructuring_with_underscore():
    (let,) = body("let (a, _, b) = F()")
    assert let.destructure and [t.text for t in let.targets] == ["a", "_", "b"]
    assert sx(let.value) == "F[]"
    (bare,) = body("let a, _, b = F()")
    assert A.compare(bare, let)
    (single,) = body("let a = F()")
    assert not single.destructure


def test_tuple_assignment():
    (st,) = body("x, goal = Step(x, goal)")
    assert isinstance(st, A.AssignTuple)
    assert [t.text for t in st.targets] == ["x", "goal"]


def test_model_specs():
    m = parse("skill A() model timed(4) quadratic | table ?\n"
              "skill B() model timed linear ?\nskill C() model poly(3) ?\nskill D() ?")
    a, b, c, d = (s.model for s in m.skills)
    assert isinstance(a, A.Choice) and len(a.options) == 2
    timed, table = a.options
    assert isinstance(timed, A.Timed) and timed.cap == 4
    assert timed.inner.name.text == "quadratic" and timed.inner.degree is None
    assert table.name.text == "table"
    assert isinstance(b, A.Timed) and b.cap is None and b.inner.name.text == "linear"
    assert c.name.text == "poly" and c.degree == 3
    assert d is None


def test_enums():
    m = parse("enum Dish { none, plate, cup, }\nenum Empty {}\nenum One { a }")
    dish, empty, one = m.enums
    assert [x.text for x in dish.members] == ["none", "plate", "cup"]
    assert empty.members == () and [x.text for x in one.members] == ["a"]


def test_tolerances_are_in_si_and_may_name_return():
    (s,) = parse("skill A() -> (x: real m)\n calls Move\n"
                 " tolerance Move (1 cm, 2 deg)\n tolerance return (0.5)\n ?").skills
    move, ret = s.tolerances
    assert move.target.text == "Move" and ret.target.text == "return"
    assert [v.value for v in move.values] == pytest.approx([0.01, math.radians(2)])
    assert ret.values[0].value == 0.5


def test_skill_header_clauses_and_holes():
    (s,) = parse("skill MoveToLoc(d: Dish, px: real px,) -> (d: Dish)\n"
                 "  model linear calls A, B calls C\n  ?").skills
    assert [(p.name.text, p.type.text, p.unit.text if p.unit else None) for p in s.params] == \
        [("d", "Dish", None), ("px", "real", "px")]
    assert [r.name.text for r in s.returns] == ["d"]
    assert [c.text for c in s.calls] == ["A", "B", "C"] and s.calls_clauses == 2
    assert s.is_hole


def test_tasks():
    (t,) = parse("task clear = MoveDishes(0, plate, -1 cm)").tasks
    assert t.name.text == "clear" and t.root.callee.text == "MoveDishes"
    assert [sx(a) for a in t.root.args] == ["0", "plate", "(- 0.01)"]


def test_statement_keywords_are_reserved_but_declaration_words_are_not():
    for word in ("not", "return", "if", "true", "let"):
        with pytest.raises(HslSyntaxError, match=f"unexpected '{word}'") as e:
            body(f"let {word} = 1")
        assert e.value.diagnostics[0].hint == f"'{word}' is a reserved word"
    # `task`, `model` and friends are ordinary names where a name is expected.
    (s,) = parse("skill A(task: real, model: real) { let timed = task + model }").skills
    assert sx(s.body.stmts[0].value) == "(+ task model)"
    # a name that only starts with a keyword is a name
    let, assign = body("let returned = 1\nreturned = notice")
    assert assign.target.text == "returned" and sx(assign.value) == "notice"


def test_semicolons_are_optional_separators():
    assert len(body("let a = 1; let b = 2;; a = b")) == 3


def test_bom_is_dropped_when_decoding_a_file():
    text = decode("t.hsl", "\ufeffrobot toy\n".encode())
    assert parse(text).robots[0].name.text == "toy"
    with pytest.raises(HslSyntaxError, match="unexpected character"):
        parse("robot toy\n\ufeff")


def test_not_utf8_and_nul_bytes_are_diagnostics():
    with pytest.raises(HslSyntaxError, match="not UTF-8") as e:
        decode("t.hsl", b"robot toy\n\xff\xfe")
    assert e.value.diagnostics[0].span.line == 2
    with pytest.raises(HslSyntaxError, match="NUL byte"):
        parse("robot toy\x00")


def test_empty_and_comment_only_files_parse_to_nothing():
    assert parse("").items == ()
    assert parse("# nothing here\n\n   # at all").items == ()


def test_nesting_is_limited_with_a_diagnostic():
    with pytest.raises(HslSyntaxError, match="nested too deeply"):
        body("if 1 {" * 60 + "}" * 60)
    with pytest.raises(HslSyntaxError, match="more than 100 operators"):
        expr(" + ".join(["1"] * 102))
    # Just under the limit is fine, and redundant parentheses cost nothing.
    body("if 1 {" * 40 + "}" * 40)
    expr("(" * 5000 + "1" + ")" * 5000)


def test_syntax_errors_carry_one_positioned_diagnostic():
    with pytest.raises(HslSyntaxError) as e:
        parse("skill A() {\n  let x = \n}", "f.hsl")
    (d,) = e.value.diagnostics
    assert (d.path, d.span.line, d.span.col, d.code) == ("f.hsl", 3, 1, "syntax")
    assert d.message.startswith("unexpected '}'")
