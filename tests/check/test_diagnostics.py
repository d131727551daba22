"""Every bad sketch in tests/data/check/ reports exactly the diagnostics written in its header.

Convention: a data file's header comments hold one line per expected diagnostic,

    # error LINE:COL [code] message
    # warning LINE:COL [code] message
    # note LINE:COL hint            (the hint of the diagnostic just above)

and the sketch is checked against the manifest-only robot in tests/data/check/lab/.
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
_EXPECT = re.compile(r"^# (error|warning|note) (\d+):(\d+) (?:\[([\w-]+)\] )?(.*)$")


def expected(path: Path) -> list[tuple]:
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        m = _EXPECT.match(line)
        if m:
            sev, ln, col, code, msg = m.groups()
            out.append((sev, int(ln), int(col), code or "", msg))
    return out


def actual(path: Path) -> list[tuple]:
    text = path.read_text(encoding="utf-8")
    try:
        _, diags = analyze(text, path.name, ROBOT)
    except HslSyntaxError as e:
        diags = e.diagnostics
    out = []
    for d in diags:
        out.append((d.severity, d.span.line, d.span.col, d.code, d.message))
        if d.hint:
            out.append(("note", d.span.line, d.span.col, "", d.hint))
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
        assert check_source(text, path.name, ROBOT).skills
        return
    _, line, col, code, msg = errors[0]
    kind = HslSyntaxError if code == "syntax" else HslCheckError
    with pytest.raises(kind, match=re.escape(msg)) as info:
        check_source(text, path.name, ROBOT)
    assert [(d.span.line, d.span.col) for d in info.value.diagnostics
            if d.severity == "error"][0] == (line, col)
    if kind is HslCheckError:  # str(e) alone says where and what
        assert str(info.value).startswith(f"{path.name}:{line}:{col}: {msg}")


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_hsl_check_prints_them_and_sets_the_exit_code(path, capsys):
    want = expected(path)
    status = main(["--color", "never", "check", "--robot", str(ROBOT), str(path)])
    err = capsys.readouterr().err
    assert status == (1 if any(e[0] == "error" for e in want) else 0)
    for sev, line, col, code, msg in want:
        if sev != "note":
            assert f"{path}:{line}:{col}: {sev}: {msg}  [{code}]" in err
        else:
            assert f"{path}:{line}:{col}: note: {msg}" in err


def test_every_kind_of_check_is_covered():
    codes = {e[3] for p in FILES for e in expected(p)}
    messages = " | ".join(e[4] for p in FILES for e in expected(p))
    for code in ("unknown-name", "unknown-member", "arity", "destructure-arity", "not-callable",
                 "return-arity", "bad-model", "bad-tolerance", "unknown-task", "duplicate",
                 "unreachable", "unused-callee", "syntax"):
        assert code in codes, code
    for phrase in ("unknown skill or action", "unknown variable", "'calls' names unknown",
                   "starts unknown skill", "missing '}' to close skill", "did you mean"):
        assert phrase in messages, phrase

