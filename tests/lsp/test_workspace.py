"""The workspace's sketches searched for references: tool and hidden folders left out, bounded."""

from __future__ import annotations

from hsl.lsp import workspace


def _touch(path):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("robot toy\n")


def test_sketches_leave_out_hidden_and_tool_folders(tmp_path):
    for rel in ("a.hsl", "sub/b.hsl", ".venv/c.hsl", "node_modules/x/d.hsl", "sub/e.txt"):
        _touch(tmp_path / rel)
    found = workspace.sketches([tmp_path])
    assert sorted(p.relative_to(tmp_path).as_posix() for p in found) == ["a.hsl", "sub/b.hsl"]


def test_a_large_workspace_is_searched_in_part(tmp_path, monkeypatch):
    for i in range(5):
        _touch(tmp_path / f"d{i}" / "s.hsl")
    monkeypatch.setattr(workspace, "MAX_FILES", 3)
    assert len(workspace.sketches([tmp_path])) == 3
    monkeypatch.setattr(workspace, "MAX_FILES", 100)
    monkeypatch.setattr(workspace, "MAX_FOLDERS", 2)  # the root and one folder below it
    assert len(workspace.sketches([tmp_path])) == 1


def test_a_file_is_analysed_again_only_when_it_changed(tmp_path):
    path = tmp_path / "s.hsl"
    path.write_text("robot toy\ntask reach = Go()\nskill Go() calls Move ?\n")
    files = workspace.Sketches()
    first = files.analysis(path, "Go")
    assert first is not None and files.analysis(path, "Go") is first
    assert files.analysis(path, "Nowhere") is None  # a file that cannot name it
    path.write_text("robot toy\ntask reach = Go()\nskill Go() calls Move ?\n\n")
    assert files.analysis(path, "Go") is not first
