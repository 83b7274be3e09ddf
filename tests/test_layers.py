"""Imports point one way: each module of clbl imports only from its own layer or the layers
below it, and no modules import each other in a cycle.  Imports inside functions count the same
as those at the top of a module: a function-local import may defer a costly import, never hide
an upward one.  The order (docs/architecture.md) is the data flow: the source is read, parsed,
elaborated, band-limited, printed, rendered, scored, searched, reported, run as experiments and
driven by the CLI."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "clbl"

#: clbl's layers, lowest first: a module's layer is its subpackage or top-level module name
LAYERS = (
    # the vocabulary every layer may use: the package itself, its limits and Ctrl-C, JSON
    # text, the noise functions' numpy references, the OpenCL sources (data), files and
    # images, the scene's declared inputs and cameras, the device and the builtins' table
    ("clbl", "limits", "interrupt", "jsontext", "noise", "kernels"),
    ("io", "device", "scene", "builtins"),
    ("source",),
    ("lang",),
    ("ir",),
    ("library",),
    ("bandlimit",),
    ("shader",),
    ("codegen",),
    ("export",),
    ("render",),
    ("metrics",),
    ("protocol",),
    ("ga",),
    ("report",),
    ("experiments",),
    ("testing",),
    ("api",),  # the Python API over the layers (clbl.api)
    ("cli",),
)
RANK = {name: rank for rank, names in enumerate(LAYERS) for name in names}


def _module(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported(path: Path, module: str) -> set[str]:
    """Every clbl module name ``path`` imports, at any depth (functions included)."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(up + ([node.module] if node.module else []))
            names.add(base)
            names.update(f"{base}.{a.name}" for a in node.names)
    return {n for n in names if n == "clbl" or n.startswith("clbl.")}


def _graph() -> dict[str, set[str]]:
    """module → the clbl modules it imports (a name that is an attribute of a module, as
    ``from clbl.ir import nodes``'s ``clbl.ir.nodes`` is a module but ``clbl.ir.build.f`` is
    not, resolves to the module holding it)."""
    paths = {_module(p): p for p in PACKAGE.rglob("*.py")}

    def resolve(name: str) -> str:
        while name not in paths:
            name = name.rpartition(".")[0]
        return name

    graph = {}
    for module, path in paths.items():
        targets = {resolve(n) for n in _imported(path, module)}
        # a package importing its own parts, or a part its package, is one place
        graph[module] = {t for t in targets if t != module and not module.startswith(t + ".")}
    return graph


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


GRAPH = _graph()


def test_every_module_has_a_layer():
    assert sorted({_layer(m) for m in GRAPH} - set(RANK)) == []


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_imports_point_down(module):
    upward = sorted(t for t in GRAPH[module] if RANK[_layer(t)] > RANK[_layer(module)])
    assert upward == [], f"{module} ({_layer(module)}) imports from layers above it"


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iteratively)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            v, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[v] = min(low[v], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                component = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    component.append(w)
                    if w == v:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_no_import_cycle():
    assert _cycles(GRAPH) == []


def test_the_checks_find_what_they_look_for():
    """An upward import and a cycle, planted in a copy of the graph, are found."""
    graph = {m: set(t) for m, t in GRAPH.items()}
    graph["clbl.ir.nodes"].add("clbl.bandlimit.rules")
    assert any("clbl.ir.nodes" in c for c in _cycles(graph))
    assert RANK[_layer("clbl.bandlimit.rules")] > RANK[_layer("clbl.ir.nodes")]
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    path = PACKAGE / "ir" / "evaluate.py"
    assert "clbl.ir.nodes" in _imported(path, "clbl.ir.evaluate")
