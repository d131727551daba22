"""The TextMate grammar, run by the engine VS Code uses, against what hsl's own parser sees."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from hsl.lsp.index import ACTION, SKILL, build_index
from hsl.syntax.parser import _lark, parse

ROOT = Path(__file__).resolve().parents[2]
VSCODE = ROOT / "editors" / "vscode"
GRAMMAR = VSCODE / "syntaxes" / "hsl.tmLanguage.json"
TOOLS = VSCODE / "test"
PROGRAMS = sorted((ROOT / "programs").rglob("*.hsl"))
KEYWORDS = {"let", "if", "elif", "else", "while", "break", "continue", "return"}

pytestmark = pytest.mark.skipif(
    shutil.which("node") is None or not (TOOLS / "node_modules" / "vscode-textmate").is_dir(),
    reason="needs node and the grammar test tools: npm ci --prefix editors/vscode/test")


def _tokenise(files: list[Path]) -> dict[str, list[list[dict]]]:
    r = subprocess.run(["node", str(TOOLS / "tokenize.js"), str(GRAMMAR), *map(str, files)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


@pytest.fixture(scope="module")
def tokens():
    return _tokenise(PROGRAMS)


def _scope(lines, line: int, col: int) -> list[str]:
    """Scopes of the token at a 1-based position."""
    for t, start in _starts(lines[line - 1]):
        if start <= col - 1 < start + len(t["text"]):
            return t["scopes"]
    raise AssertionError(f"no token at {line}:{col}")


def _starts(tokens_of_line):
    at = 0
    for t in tokens_of_line:
        yield t, at
        at += len(t["text"])


def _has(scopes: list[str], prefix: str) -> bool:
    return any(s.startswith(prefix) for s in scopes)


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: p.name)
def test_scopes_match_the_parser(tokens, path):
    text = path.read_text()
    lines = tokens[str(path)]
    _check_comments(text, lines)
    _check_lexemes(text, lines)
    module = parse(text, str(path))
    _check_names(module, lines)
    _check_parameter_types(module, lines)


def _check_comments(text: str, lines) -> None:
    """Everything from '#' on a line that is only a comment is a comment."""
    for i, row in enumerate(text.split("\n"), 1):
        if row.lstrip().startswith("#"):
            assert all(_has(t["scopes"], "comment.line") for t in lines[i - 1] if t["text"].strip())


def _check_lexemes(text: str, lines) -> None:
    """Keywords, numbers and units, as hsl's own lexer reads them."""
    for tok in _lark().lex(text):
        if tok.type in ("NUMBER", "QUANTITY"):
            assert _has(_scope(lines, tok.line, tok.column), "constant.numeric"), tok
            if tok.type == "QUANTITY":
                assert _has(_scope(lines, tok.end_line, tok.end_column - 1), "keyword.other.unit")
        elif str(tok) in KEYWORDS:
            assert _has(_scope(lines, tok.line, tok.column), "keyword.control"), tok
        elif str(tok) in ("skill", "enum", "task", "robot") and tok.column == 1:
            # (Lexed without the parser's context, a parameter called `task` looks like the
            # keyword; a declaration starts its line.)
            assert _has(_scope(lines, tok.line, tok.column), "keyword.declaration"), tok


def _check_names(module, lines) -> None:
    """Skill definitions and callees, as the language server's index finds them."""
    seen_skill = False
    for o in build_index(module, None).occurrences:
        scopes = _scope(lines, o.span.line, o.span.col)
        if o.symbol.kind == SKILL and o.is_definition:
            assert "entity.name.function.skill.hsl" in scopes, (o, scopes)
            seen_skill = True
        elif o.symbol.kind in (SKILL, ACTION):
            assert _has(scopes, "entity.name.function"), (o, scopes)
    assert seen_skill or not module.skills  # a library of constants defines no skill


def _check_parameter_types(module, lines) -> None:
    for s in module.skills:
        for p in s.params:
            if p.unit is not None:
                assert _has(_scope(lines, p.unit.span.line, p.unit.span.col),
                            "keyword.other.unit")
            want = "support.type.primitive" if p.type.text == "real" else "entity.name.type"
            assert _has(_scope(lines, p.type.span.line, p.type.span.col), want)


def test_members_families_and_quoted_text(tmp_path):
    f = tmp_path / "t.hsl"
    f.write_text('robot hsr\nskill A(d: Dish) -> (ok: real)\n    calls B\n'
                 '    model timed(3) poly(2) | linear\n{\n    if d == Dish.plate { return 1 }\n'
                 '    return 0  # done\n}\n"a quoted path"\nfrom fetch.skills import Reach\n'
                 'const HOVER = 48 cm\n')
    (lines) = _tokenise([f])[str(f)]

    def scope_of(line, word):
        col = next(start for t, start in _starts(lines[line - 1]) if t["text"] == word)
        return _scope(lines, line, col + 1)
    assert _has(scope_of(4, "timed"), "storage.modifier")
    assert _has(scope_of(4, "poly"), "support.constant.model")
    assert _has(scope_of(4, "linear"), "support.constant.model")
    assert _has(scope_of(6, "Dish"), "entity.name.type.enum")
    assert _has(scope_of(6, "plate"), "variable.other.enummember")
    assert _has(scope_of(7, "#"), "comment.line")
    assert _has(scope_of(9, "a quoted path"), "string.quoted.double")
    # Modules and constants (what sketches that import libraries are written with).
    assert _has(scope_of(10, "from"), "keyword.control.import")
    assert _has(scope_of(10, "fetch.skills"), "entity.name.namespace")
    assert _has(scope_of(10, "import"), "keyword.control.import")
    assert _has(scope_of(11, "HOVER"), "variable.other.constant")
    assert _has(scope_of(11, "cm"), "keyword.other.unit")
