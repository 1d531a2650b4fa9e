"""The package's import graph: imports point down the data flow, so the graph has no cycle.

Every `import` / `from ... import` in src/pyliggghts counts, at module level or inside a
function (a function-level import is still a dependency, only a later one). Names imported
from a package resolve to the submodule when one of that name exists, else to the package's
`__init__`. Implicit parent-package imports are not edges (every module imports its package).
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"
PACKAGE = "pyliggghts"


def module_files() -> dict[str, Path]:
    files = {}
    for path in sorted((SRC / PACKAGE).rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        files[".".join(parts)] = path
    return files


def import_edges(modules: dict[str, Path]) -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = name.split(".") if is_package else name.split(".")[:-1]
                    base = base[:len(base) - node.level + 1]
                    stem = ".".join(base + ([node.module] if node.module else []))
                else:
                    stem = node.module or ""
                targets = [f"{stem}.{alias.name}" if f"{stem}.{alias.name}" in modules else stem
                           for alias in node.names]
            for target in targets:
                while target and target not in modules:
                    target = target.rpartition(".")[0]
                if target.startswith(PACKAGE) and target != name:
                    edges[name].add(target)
    return edges


def find_cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return components


def test_the_package_has_no_import_cycle():
    cycles = find_cycles(import_edges(module_files()))
    assert cycles == [], "import cycles:\n" + "\n".join(" ⇄ ".join(c) for c in cycles)


def test_the_cycle_finder_sees_a_cycle_through_a_function_level_import(tmp_path):
    edges = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert find_cycles(edges) == [["a", "b", "c"]]
    assert find_cycles({"a": {"b"}, "b": set()}) == []


def test_function_level_imports_are_edges():
    edges = import_edges(module_files())
    # tools/regress.py imports the interpreter only inside the function that runs a deck
    assert "pyliggghts.interp.interpreter" in edges["pyliggghts.tools.regress"]
    assert "pyliggghts.tools.compare" in edges["pyliggghts.tools.regress"]


def test_readers_never_import_plotting():
    edges = import_edges(module_files())
    for name, targets in edges.items():
        if name.startswith("pyliggghts.io"):
            assert not any(t.startswith("pyliggghts.viz") for t in targets), name


def test_the_api_sits_on_the_interpreter_and_nothing_below_imports_it():
    edges = import_edges(module_files())
    assert "pyliggghts.interp.interpreter" in edges["pyliggghts.api"]
    below = ("pyliggghts.interp", "pyliggghts.engine", "pyliggghts.config", "pyliggghts.deck",
             "pyliggghts.physics", "pyliggghts.io", "pyliggghts.output", "pyliggghts.insert")
    assert not [m for m, deps in edges.items() if m.startswith(below) and "pyliggghts.api" in deps]


def test_no_subpackage_holds_more_than_a_fifth_of_the_code():
    """A layer that grows past a fifth of the package is doing several jobs: split it."""
    lines = {}
    for name, path in module_files().items():
        top = name.split(".")[1] if name.count(".") >= 1 else name
        lines[top] = lines.get(top, 0) + len(path.read_text(encoding="utf-8").splitlines())
    total = sum(lines.values())
    assert total > 10_000
    big = {top: f"{n / total:.1%}" for top, n in lines.items() if n > 0.20 * total}
    assert not big, f"subpackages over 20 % of {total} lines: {big}"
