"""Quick fixes, applied to the text, leave a sketch that checks."""

from __future__ import annotations

from hsl.errors import Span
from hsl.lsp.document import Analyzer
from hsl.lsp.fixes import fixes_for


def _apply(text: str, edits: tuple[tuple[Span, str], ...]) -> str:
    lines = text.split("\n")
    starts = [0]
    for row in lines:
        starts.append(starts[-1] + len(row) + 1)

    def off(line, col):
        return starts[line - 1] + col - 1
    for span, new in sorted(edits, key=lambda e: (e[0].line, e[0].col), reverse=True):
        text = text[:off(span.line, span.col)] + new + text[off(span.end_line, span.end_col):]
    return text


def _fix(text: str, code: str) -> list:
    an = Analyzer("t.hsl").update(text)
    (d,) = [d for d in an.diagnostics if d.code == code]
    return fixes_for(an, d)


def _checks(text: str) -> bool:
    an = Analyzer("t.hsl").update(text)
    return an.program is not None


HEADER = "robot toy\n"


def test_add_a_first_calls_clause_after_the_model():
    text = HEADER + "skill A(x: real)\n    model linear\n{\n    Move(x)\n}\n"
    (fix,) = _fix(text, "not-callable")
    fixed = _apply(text, fix.edits)
    assert "    model linear\n    calls Move\n{" in fixed and _checks(fixed)


def test_add_a_first_calls_clause_to_a_bare_header():
    text = HEADER + "skill A(x: real) {\n    Move(x)\n}\n"
    (fix,) = _fix(text, "not-callable")
    fixed = _apply(text, fix.edits)
    assert _checks(fixed), fixed


def test_qualify_an_ambiguous_member():
    text = HEADER + "enum P { a, b }\nenum Q { a, c }\nskill A(p: P) -> (r: real)\n{\n" \
        "    let x = a\n    return 0\n}\n"
    fixes = _fix(text, "ambiguous")
    assert [f.title for f in fixes] == ["Change to 'P.a'", "Change to 'Q.a'"]
    assert _checks(_apply(text, fixes[0].edits))
