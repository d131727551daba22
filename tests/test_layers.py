"""hsl's packages form layers, each importing only from the layers below it, and no two modules
import each other (directly or round a longer loop).  Imports inside functions count: they run
too, only later.  Imports under ``if TYPE_CHECKING:`` do not (they never run)."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Lowest first.  A module belongs to the entry naming it or its longest enclosing package; a
# module of hsl's top folder not named here is in the core (so it may import only the core);
# "hsl" itself is the package's facade, whose run-time imports are all lazy (by name).
LAYERS = (
    ("core", ("hsl", "hsl.errors", "hsl.units", "hsl.cache", "hsl.bundled", "hsl.signature",
              "hsl.schema", "hsl.robot", "hsl.headless", "hsl.render", "hsl.seeds")),
    ("syntax", ("hsl.syntax",)),
    ("check", ("hsl.check", "hsl.modelspec", "hsl.rlspec")),
    ("demos", ("hsl.demos", "hsl.api")),
    ("interp", ("hsl.interp",)),
    ("learn", ("hsl.learn",)),
    ("rl", ("hsl.rl",)),
    ("tools", ("hsl.experiments", "hsl.server", "hsl.lsp", "hsl.view", "hsl.datasets",
               "hsl.teach")),
    ("cli", ("hsl.cli",)),
)


def modules(root: Path, top: str = "hsl") -> dict[str, tuple[Path, bool]]:
    """module name -> (file, whether it is a package's __init__)."""
    out = {}
    for path in sorted((root / top).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_pkg else parts)] = (path, is_pkg)
    return out


def _type_checking_only(tree: ast.AST) -> set[int]:
    """ids of the import nodes under ``if TYPE_CHECKING:``."""
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    return skip


def _targets(node: ast.AST, package: str, mods) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    if not isinstance(node, ast.ImportFrom):
        return []
    base = node.module or ""
    if node.level:
        parts = package.split(".")
        base = ".".join(parts[:len(parts) - node.level + 1] + ([base] if base else []))
    return [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names]


def imports(root: Path, top: str = "hsl") -> dict[str, set[tuple[str, int]]]:
    """module -> {(imported module of the same top package, line)}, every import that runs."""
    mods = modules(root, top)
    out: dict[str, set[tuple[str, int]]] = {m: set() for m in mods}
    for mod, (path, is_pkg) in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        package = mod if is_pkg else mod.rpartition(".")[0]
        skip = _type_checking_only(tree)
        for node in ast.walk(tree):
            if id(node) in skip:
                continue
            for name in _targets(node, package, mods):
                while name and name not in mods:  # an attribute of a module: the module
                    name = name.rpartition(".")[0]
                if name and name != mod:
                    out[mod].add((name, node.lineno))
    return out


def layer(mod: str) -> int:
    best = max(((len(p), i) for i, (_, ps) in enumerate(LAYERS) for p in ps
                if mod == p or (p != "hsl" and mod.startswith(p + "."))), default=None)
    if best is None and mod.count(".") == 1 and (ROOT / (mod.replace(".", "/") + ".py")).exists():
        return 0
    assert best is not None, f"{mod} is in no layer: add it to LAYERS in {Path(__file__).name}"
    return best[1]


def cycles(graph: dict[str, set[str]]) -> list[set[str]]:
    """The strongly connected groups of more than one module (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found = []
    for start in graph:
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on.add(start)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                group = set()
                while True:
                    w = stack.pop()
                    on.discard(w)
                    group.add(w)
                    if w == v:
                        break
                if len(group) > 1:
                    found.append(group)
    return found


def test_the_reader_sees_imports_inside_functions_but_not_type_checking_ones(tmp_path):
    pkg = tmp_path / "p"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from typing import TYPE_CHECKING\n"
                                     "if TYPE_CHECKING:\n    from .sub import b\n")
    (pkg / "a.py").write_text("def f():\n    from .sub.b import g\n    return g\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("from .. import a\nimport p.sub\n")
    got = imports(tmp_path, "p")
    assert got == {"p": set(), "p.sub": set(), "p.a": {("p.sub.b", 2)},
                   "p.sub.b": {("p.a", 1), ("p.sub", 2)}}
    assert cycles({m: {t for t, _ in ts} for m, ts in got.items()}) == [{"p.a", "p.sub.b"}]


def test_every_import_goes_down_the_layers():
    up = [f"{m} imports {t} (line {line}): {LAYERS[layer(m)][0]} is below {LAYERS[layer(t)][0]}"
          for m, ts in sorted(imports(ROOT).items()) for t, line in sorted(ts)
          if layer(t) > layer(m)]
    assert not up, "imports against the layer order:\n" + "\n".join(up)


def test_no_modules_import_each_other():
    graph = {m: {t for t, _ in ts} for m, ts in imports(ROOT).items()}
    found = [sorted(c) for c in cycles(graph)]
    assert not found, f"modules importing each other (round a loop): {found}"
