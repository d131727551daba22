"""The language server's analysis equals the checker's, however the text was edited."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from hsl.check import analyze
from hsl.cli.main import main
from hsl.errors import HslSyntaxError
from hsl.lsp.document import Analyzer
from hsl.syntax.parser import parse

ROOT = Path(__file__).resolve().parents[2]
PROGRAMS = sorted((ROOT / "programs").rglob("*.hsl"))


def _checker(text: str, path: str):
    try:
        return analyze(text, path)[1]
    except HslSyntaxError as e:
        return e.diagnostics


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: p.name)
def test_pieces_parse_to_the_whole_module(path):
    text = path.read_text()
    an = Analyzer(str(path)).update(text)
    assert an.module == parse(text, str(path))
    assert an.diagnostics == _checker(text, str(path))


EDITS = [
    ("let n = 0", "let n = 1"),  # inside one declaration
    ("let n = 0", "let n = 0\n    let m = 2\n    m = m + n"),  # lines added: later pieces move
    ("MoveHome()\n    let n", "MoveHom()\n    let n"),  # a check error
    ("let n = 0", "let n = "),  # a syntax error
    ("skill MoveDish(task: real, n: real)", "skill MoveDish(\ntask: real, n: real)"),  # a bad cut
    ("\nskill PickDish", "\nskil PickDish"),
    ("# Clear Table", "\n\n# Clear Table"),  # every declaration moves down
    ("robot hsr\n", ""),  # ... and up
]


def test_successive_edits_give_the_checkers_diagnostics():
    path = str(ROOT / "programs" / "table.hsl")
    original = Path(path).read_text()
    analyzer = Analyzer(path)
    analyzer.update(original)
    for old, new in EDITS:
        assert old in original
        edited = original.replace(old, new, 1)
        for text in (edited, original):
            an = analyzer.update(text)
            assert an.diagnostics == _checker(text, path), (old, new)
            if an.diagnostics == [] or an.diagnostics[0].code != "syntax":
                assert an.module == parse(text, path)  # also where pieces moved
    assert analyzer.update(original).program is not None


def test_an_unparsable_text_keeps_the_last_module_for_hover():
    path = str(ROOT / "programs" / "table.hsl")
    text = Path(path).read_text()
    analyzer = Analyzer(path)
    good = analyzer.update(text)
    broken = analyzer.update(text.replace("let n = 0", "let n = ", 1))
    assert broken.program is None and broken.diagnostics[0].code == "syntax"
    assert broken.module is good.module and broken.manifest is not None
    line = text.splitlines().index("    while MoveDish(task, n) {") + 1
    assert broken.index.at(line, 13).symbol.name == "MoveDish"  # names still resolve


def test_lsp_without_its_extra_says_how_to_install_it(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "pygls", None)
    monkeypatch.setitem(sys.modules, "pygls.lsp.server", None)
    monkeypatch.delitem(sys.modules, "hsl.lsp.server", raising=False)
    assert main(["lsp"]) == 2
    assert "pip install 'hsl[lsp]'" in capsys.readouterr().err
