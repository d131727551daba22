"""Every bad sketch in tests/data/check/ reports exactly the diagnostics written in its header.

Convention: a data file's header comments hold one line per expected diagnostic,

    # error LINE:COL [code] message
    # warning LINE:COL [code] message
    # note LINE:COL hint            (the hint of the diagnostic just above)

with ``FILE LINE:COL`` instead of ``LINE:COL`` for a diagnostic in an imported module (a path
relative to the data folder, e.g. ``lib/broken.hsl``).  The sketch is checked from the data
folder against the manifest-only robot in tests/data/check/lab/.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from hsl.check import analyze, check_source
from hsl.cli.main import main
from hsl.errors import HslCheckError, HslSyntaxError

DATA = Path(__file__).resolve().parent.parent / "data" / "check"
ROBOT = DATA / "lab"
FILES = sorted(DATA.glob("*.hsl"))
_EXPECT = re.compile(r"^# (error|warning|note) (?:(\S+\.hsl) )?(\d+):(\d+) (?:\[([\w-]+)\] )?(.*)$")


def expected(path: Path) -> list[tuple]:
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        m = _EXPECT.match(line)
        if m:
            sev, where, ln, col, code, msg = m.groups()
            out.append((sev, where or path.name, int(ln), int(col), code or "", msg))
    return out


@pytest.fixture(autouse=True)
def in_data_folder(monkeypatch):
    # Paths in messages are as the files were found from here: "lib/broken.hsl", "lab".
    monkeypatch.chdir(DATA)
    monkeypatch.delenv("HSL_PATH", raising=False)


def actual(path: Path) -> list[tuple]:
    text = path.read_text(encoding="utf-8")
    try:
        _, diags = analyze(text, path.name, "lab")
    except HslSyntaxError as e:
        diags = e.diagnostics
    out = []
    for d in diags:
        out.append((d.severity, d.path, d.span.line, d.span.col, d.code, d.message))
        if d.hint:
            out.append(("note", d.path, d.span.line, d.span.col, "", d.hint))
    return out


def test_there_are_data_files():
    assert len(FILES) >= 20


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_diagnostics_match_the_header(path):
    want = expected(path)
    assert want, f"{path.name} states no expected diagnostics"
    assert actual(path) == want


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_check_source_raises_with_the_first_error(path):
    text = path.read_text(encoding="utf-8")
    errors = [e for e in expected(path) if e[0] == "error"]
    if not errors:  # warnings only: the sketch checks
        assert check_source(text, path.name, "lab").skills
        return
    _, _, line, col, code, msg = errors[0]
    kind = HslSyntaxError if code == "syntax" else HslCheckError
    with pytest.raises(kind, match=re.escape(msg)) as info:
        check_source(text, path.name, "lab")
    assert [(d.span.line, d.span.col) for d in info.value.diagnostics
            if d.severity == "error"][0] == (line, col)
    if kind is HslCheckError:  # str(e) alone says where and what
        assert str(info.value).startswith(f"{path.name}:{line}:{col}: {msg}")


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_hsl_check_prints_them_and_sets_the_exit_code(path, capsys):
    want = expected(path)
    status = main(["--color", "never", "check", "--robot", "lab", path.name])
    err = capsys.readouterr().err
    assert status == (1 if any(e[0] == "error" for e in want) else 0)
    for sev, where, line, col, code, msg in want:
        if sev != "note":
            assert f"{where}:{line}:{col}: {sev}: {msg}  [{code}]" in err
        else:
            assert f"{where}:{line}:{col}: note: {msg}" in err


def test_every_check_of_the_issue_is_covered():
    codes = {e[4] for p in FILES for e in expected(p)}
    messages = " | ".join(e[5] for p in FILES for e in expected(p))
    for code in ("unknown-name", "unknown-member", "arity", "destructure-arity", "not-callable",
                 "return-arity", "bad-model", "bad-tolerance", "unknown-task", "duplicate",
                 "unreachable", "unused-callee", "syntax", "unknown-module", "import-cycle",
                 "import-clash", "import-error", "unknown-import", "robot-mismatch",
                 "unknown-field", "field-access", "assign-const", "tuple"):
        assert code in codes, code
    for phrase in ("unknown skill or action", "unknown variable", "'calls' names unknown",
                   "starts unknown skill", "missing '}' to close skill", "did you mean"):
        assert phrase in messages, phrase



def test_every_code_the_checker_can_emit_is_in_the_table():
    # Every literal code passed to a sink (or a Diagnostic) anywhere in the checker or parser.
    import ast as pyast

    from hsl.check.codes import CODES
    root = Path(__file__).resolve().parents[2] / "hsl"
    emitted = set()
    for source in [*(root / "check").glob("*.py"), *(root / "syntax").glob("*.py")]:
        for node in pyast.walk(pyast.parse(source.read_text(encoding="utf-8"))):
            if not isinstance(node, pyast.Call):
                continue
            name = getattr(node.func, "attr", getattr(node.func, "id", ""))
            at = {"error": 2, "warning": 2, "Diagnostic": 4}.get(name)
            if at is not None and len(node.args) > at and \
                    isinstance(node.args[at], pyast.Constant):
                emitted.add(node.args[at].value)
    assert len(emitted) > 30
    assert emitted <= set(CODES), sorted(emitted - set(CODES))
    seen = {e[4] for p in FILES for e in expected(p)} - {""}
    assert seen <= set(CODES), sorted(seen - set(CODES))


def test_docs_list_every_code():
    from hsl.check.codes import CODES
    text = (Path(__file__).resolve().parents[2] / "docs" / "language.md").read_text("utf-8")
    for code, meaning in CODES.items():
        assert f"| `{code}` | {meaning} |" in text, code
