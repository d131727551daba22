"""`hsl lsp` as an editor sees it: the real server as a subprocess, spoken to over stdio."""

from __future__ import annotations

import itertools

import pytest

pytest.importorskip("pygls", reason="the lsp extra is not installed: pip install 'hsl[lsp]'")

from lspclient import ROOT, rng, where  # noqa: E402

from hsl.syntax.format import format_source  # noqa: E402

TABLE = ROOT / "programs" / "table.hsl"
MANIFEST = ROOT / "robots" / "hsr" / "robot.yaml"
_versions = itertools.count(2)


@pytest.fixture
def doc(client, tmp_path):
    """A fresh editor buffer holding programs/table.hsl (under a path of its own)."""
    uri = (tmp_path / "table.hsl").as_uri()
    text = TABLE.read_text()
    assert client.open(uri, text) == []
    yield uri, text
    client.notify("textDocument/didClose", {"textDocument": {"uri": uri}})


def apply(text: str, edits: list[dict]) -> str:
    lines = text.split("\n")
    offsets = list(itertools.accumulate([0] + [len(x) + 1 for x in lines]))

    def off(p):
        return offsets[p["line"]] + p["character"]
    for e in sorted(edits, key=lambda e: off(e["range"]["start"]), reverse=True):
        text = text[:off(e["range"]["start"])] + e["newText"] + text[off(e["range"]["end"]):]
    return text


def test_an_error_is_reported_at_its_range_and_cleared_when_fixed(client, doc):
    uri, text = doc
    bad = text.replace("    MoveHome()\n    let n", "    MoveHom()\n    let n", 1)
    diags = client.change(uri, bad, next(_versions))
    (err,) = [d for d in diags if d["severity"] == 1]
    line, char = where(bad, "MoveHom()")
    assert rng(err) == (line, char, line, char + len("MoveHom"))
    assert err["code"] == "unknown-name" and err["source"] == "hsl"
    assert "MoveHom" in err["message"]
    assert "did you mean 'MoveHome'" in err["relatedInformation"][0]["message"]
    assert client.change(uri, text, next(_versions)) == []


def test_a_syntax_error_is_a_diagnostic_too(client, doc):
    uri, text = doc
    bad = text.replace("let n = 0", "let n = ", 1)
    (d,) = client.change(uri, bad, next(_versions))
    assert d["code"] == "syntax" and d["severity"] == 1
    assert d["range"]["start"]["line"] == where(bad, "let n = ")[0] + 1  # at the next token


def _hover(client, uri: str, text: str, needle: str, **at) -> str:
    """The hover text at ``needle`` (``where``'s nth and offset) in the document."""
    return client.at("textDocument/hover", uri, *where(text, needle, **at))["contents"]["value"]


def test_hover_on_a_skill_shows_its_header_and_comment(client, doc):
    uri, text = doc
    value = _hover(client, uri, text, "while MoveDish(", offset=8)
    assert "skill MoveDish(task: real, n: real) -> (ok: bool)" in value
    assert "model quadratic | table" in value
    assert "Dish number n: any dish when clearing" in value  # the comment above it


def test_hover_on_a_hole_shows_units_and_tolerances(client, doc):
    uri, text = doc
    value = _hover(client, uri, text, "MoveToLoc(", nth=0, offset=2)
    assert "px: real px" in value and "tolerance MoveBaseRel" in value
    assert "a hole" in value


def test_hover_on_an_action_shows_the_manifest(client, doc):
    uri, text = doc
    value = _hover(client, uri, text, "MoveArm(BIN_DROP", offset=3)
    assert "action MoveArm(lift: real m in [0cm, 69cm]" in value
    assert "move the arm joints to these positions" in value


def test_hover_on_a_task_shows_its_line_and_the_robots_description(client, doc):
    uri, text = doc
    value = _hover(client, uri, text, "task clear_table", offset=6)
    assert "task clear_table = MoveDishes(0)" in value and "all must end in the bin" in value


def test_definition_of_a_call_is_the_skill(client, doc):
    uri, text = doc
    (loc,) = [client.at("textDocument/definition", uri, *where(text, "PickDish(d, c)"))]
    line, char = where(text, "skill PickDish", offset=6)
    assert loc["uri"] == uri and rng(loc) == (line, char, line, char + len("PickDish"))


def test_definition_of_an_action_is_its_line_in_the_manifest(client, doc):
    uri, text = doc
    loc = client.at("textDocument/definition", uri, *where(text, "MoveArm(BIN_DROP"))
    assert loc["uri"] == MANIFEST.as_uri()
    yaml_text = MANIFEST.read_text()
    assert loc["range"]["start"] == dict(zip(("line", "character"),
                                             where(yaml_text, "  MoveArm:", offset=2)))


def test_definition_of_an_enum_member_is_in_the_manifest(client, doc):
    uri, text = doc
    loc = client.at("textDocument/definition", uri, *where(text, "Dish.plate", offset=6))
    assert loc["uri"] == MANIFEST.as_uri()
    line = MANIFEST.read_text().split("\n")[loc["range"]["start"]["line"]]
    assert line.strip().startswith("Dish:") and "plate" in line


def test_references_of_a_skill(client, doc):
    uri, text = doc
    refs = client.at("textDocument/references", uri, *where(text, "skill PickDish", offset=7),
                     context={"includeDeclaration": True})
    starts = sorted((r["range"]["start"]["line"], r["range"]["start"]["character"])
                    for r in refs)
    expected = sorted([where(text, "calls PickDish", offset=6), where(text, "PickDish(d, c)"),
                       where(text, "skill PickDish", offset=6)])
    assert starts == expected
    no_decl = client.at("textDocument/references", uri, *where(text, "PickDish(d, c)"),
                        context={"includeDeclaration": False})
    assert len(no_decl) == 2


def test_references_of_a_local_stay_in_its_skill(client, doc):
    uri, text = doc
    refs = client.at("textDocument/references", uri, *where(text, "let n = 0", offset=4),
                     context={"includeDeclaration": True})
    lines = {r["range"]["start"]["line"] for r in refs}
    assert lines == {where(text, "let n = 0")[0], where(text, "MoveDish(task, n)")[0],
                     where(text, "n = n + 1")[0]}


def test_outline_lists_constants_tasks_and_skills(client, doc):
    uri, text = doc
    syms = client.request("textDocument/documentSymbol", {"textDocument": {"uri": uri}})
    consts = [s["name"] for s in syms if s["kind"] == 14]  # SymbolKind.Constant
    assert consts[:2] == ["HOVER", "PLATE_GRASP"] and len(consts) == text.count("\nconst ")
    names = [s["name"] for s in syms if s["kind"] != 14]
    assert names[:3] == ["clear_table", "set_table", "MoveDishes"]
    assert "MoveToLoc" in names and len(names) == 10
    move = next(s for s in syms if s["name"] == "MoveToLoc")
    assert [c["name"] for c in move["children"]] == ["d", "c", "px", "py"]


def _labels(result) -> list[str]:
    return [i["label"] for i in result["items"]]


def test_completion_of_enum_members(client, doc):
    uri, text = doc
    edited = text.replace("let d = Dish.any", "let d = Dish.", 1)
    client.change(uri, edited, next(_versions))
    line, char = where(edited, "let d = Dish.", offset=len("let d = Dish."))
    got = client.at("textDocument/completion", uri, line, char)
    assert _labels(got) == ["none", "any", "plate", "cup"]


def test_completion_in_calls_offers_skills_and_actions(client, doc):
    uri, text = doc
    got = _labels(client.at("textDocument/completion", uri,
                            *where(text, "calls MoveDish, MoveHome", offset=len("calls "))))
    assert {"PickDish", "MoveToLoc", "MoveArm", "MoveBaseRel"} <= set(got)
    assert "let" not in got


def test_completion_after_model_offers_families(client, doc):
    uri, text = doc
    got = client.at("textDocument/completion", uri,
                    *where(text, "model quadratic | table", offset=len("model ")))
    assert {"linear", "quadratic", "table", "poly(N)", "timed"} <= set(_labels(got))
    poly = next(i for i in got["items"] if i["label"] == "poly(N)")
    assert poly["insertText"].startswith("poly(") and poly["insertTextFormat"] == 2


def test_completion_in_a_body_offers_its_callees_and_names(client, doc):
    uri, text = doc
    got = _labels(client.at("textDocument/completion", uri, *where(text, "    let n = 0")))
    assert {"MoveDish", "MoveHome", "task", "let", "while", "Dish"} <= set(got)
    assert "PickDish" not in got  # not in MoveDishes' calls list


def test_formatting_gives_the_canonical_text(client, doc):
    uri, text = doc
    messy = text.replace("let n = 0", "let   n=0", 1).replace("    model quadratic\n{",
                                                             "  model   quadratic\n{", 1)
    client.change(uri, messy, next(_versions))
    edits = client.request("textDocument/formatting", {"textDocument": {"uri": uri},
                                                       "options": {"tabSize": 4,
                                                                   "insertSpaces": True}})
    assert apply(messy, edits) == format_source(messy) == format_source(text)


def _actions_for(client, uri: str, bad: str, code: str) -> list[dict]:
    """The code actions offered for the first diagnostic ``code`` of the text ``bad``."""
    diags = client.change(uri, bad, next(_versions))
    err = next(d for d in diags if d["code"] == code)
    return client.request("textDocument/codeAction", {
        "textDocument": {"uri": uri}, "range": err["range"], "context": {"diagnostics": [err]}})


def test_quick_fix_did_you_mean(client, doc):
    uri, text = doc
    bad = text.replace("    MoveHome()\n    let n", "    MoveHom()\n    let n", 1)
    actions = _actions_for(client, uri, bad, "unknown-name")
    (fix,) = [a for a in actions if a["title"] == "Change to 'MoveHome'"]
    assert fix["kind"] == "quickfix" and fix["isPreferred"]
    assert apply(bad, fix["edit"]["changes"][uri]) == text


def test_quick_fix_adds_a_callee_to_calls(client, doc):
    uri, text = doc
    bad = text.replace("calls MoveDish, MoveHome", "calls MoveDish", 1)
    actions = _actions_for(client, uri, bad, "not-callable")
    (fix,) = [a for a in actions if "calls" in a["title"]]
    assert fix["title"] == "Add MoveHome to the 'calls' list of MoveDishes"
    fixed = apply(bad, fix["edit"]["changes"][uri])
    assert fixed == text
    assert client.change(uri, fixed, next(_versions)) == []


def test_definition_and_references_of_a_constant(client, doc):
    uri, text = doc
    loc = client.at("textDocument/definition", uri, *where(text, "MoveArm(HOVER", offset=9))
    line, char = where(text, "const HOVER", offset=6)
    assert loc["uri"] == uri and rng(loc) == (line, char, line, char + len("HOVER"))
    refs = client.at("textDocument/references", uri, line, char + 1,
                     context={"includeDeclaration": True})
    assert {r["uri"] for r in refs} == {uri}
    assert len(refs) == text.count("HOVER")
