"""The package's layout rules, read from the sources: no import cycle between project
modules (imports inside functions included), lower packages never import the commands,
the viewer or ``data_gen``, and at most six modules at the package root."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("meshlab_vis", "data_gen", "apps")
#: Packages that must not import the apps on top of them.
LOWER = ("meshlab_vis.geometry", "meshlab_vis.bake", "meshlab_vis.render", "meshlab_vis.analysis", "meshlab_vis.io")
UPPER = ("meshlab_vis.commands", "meshlab_vis.viewer", "data_gen")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, Path]:
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            found[_module_name(path)] = path
    return found


def import_graph() -> dict[str, set[str]]:
    """Module -> the project modules it imports anywhere in its text."""
    known = modules()
    graph: dict[str, set[str]] = {}
    for name, path in known.items():
        edges = set()
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
            else:
                continue
            for target in targets:
                while target and target not in known:
                    target = target.rpartition(".")[0]
                if target and target != name:
                    edges.add(target)
        graph[name] = edges
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                on.discard(w)
                part.append(w)
                if w == v:
                    break
            if len(part) > 1:
                out.append(sorted(part))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles():
    assert cycles(import_graph()) == []


def test_lower_packages_never_import_the_apps_above_them():
    bad = [(a, b) for a, edges in import_graph().items() if a.startswith(LOWER)
           for b in edges if b.startswith(UPPER)]
    assert bad == []


def test_only_the_commands_use_data_gen_and_nothing_below_the_cli_imports_them():
    graph = import_graph()
    library = [m for m in graph if m.startswith("meshlab_vis") and not m.startswith("meshlab_vis.commands")]
    assert [(a, b) for a in library for b in graph[a] if b.startswith("data_gen")] == []
    assert [(a, b) for a in library for b in graph[a] if b.startswith("meshlab_vis.commands")] == []


def test_at_most_six_modules_at_the_package_root():
    root = sorted(p.name for p in (ROOT / "meshlab_vis").glob("*.py"))
    assert len(root) <= 6, root


def test_test_files_have_unique_names():
    """pytest imports test files by their base name: two of one name cannot both run."""
    names = [p.name for p in (ROOT / "tests").rglob("test_*.py")]
    assert sorted({n for n in names if names.count(n) > 1}) == []


def test_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
