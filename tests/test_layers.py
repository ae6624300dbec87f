"""The Python package has no import cycle, function-local imports and all (type-only imports
under TYPE_CHECKING aside), and no module over 600 lines (docs/architecture.md)."""

from __future__ import annotations

import ast
import pathlib

import drysusp

ROOT = pathlib.Path(drysusp.__file__).parent


def _module_name(path: pathlib.Path) -> tuple[str, list[str]]:
    parts = path.relative_to(ROOT).with_suffix("").parts
    package = list(parts[:-1])
    name = ".".join(parts[:-1]) if parts[-1] == "__init__" else ".".join(parts)
    return name or "drysusp", package


def _imports(path: pathlib.Path, package: list[str]) -> set[tuple[str, tuple[str, ...]]]:
    """(module imported from, names imported) of every relative import."""
    found: set[tuple[str, tuple[str, ...]]] = set()

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                continue
            if isinstance(child, ast.ImportFrom) and child.level >= 1:
                base = package[: len(package) - (child.level - 1)] if child.level > 1 else package
                module = base + (child.module.split(".") if child.module else [])
                found.add((".".join(module) or "drysusp", tuple(a.name for a in child.names)))
            visit(child)

    visit(ast.parse(path.read_text(encoding="utf-8")))
    return found


def _reexported() -> dict[str, str]:
    """Name -> module of every name the top package re-exports (``from .scene import Scene``)."""
    names = {}
    for path, package in [(ROOT / "__init__.py", [])]:
        for module, imported in _imports(path, package):
            for name in imported:
                names[name] = module
    return names


REEXPORTED = _reexported()


def _graph() -> dict[str, set[str]]:
    """Module -> the modules it imports. ``from pkg import sub`` is an edge to the submodule
    ``pkg.sub`` (a package's ``__init__`` runs before any of its modules in any case). The top
    package, ``drysusp/__init__.py``, is the public API over all the others and no node here:
    a module that takes ``__version__`` or the compiled ``_core`` from it depends on nothing of
    the others."""
    imports = {}
    for path in ROOT.rglob("*.py"):
        name, package = _module_name(path)
        imports[name] = _imports(path, package)
    graph: dict[str, set[str]] = {}
    for name, found in imports.items():
        edges = set()
        for module, names in found:
            subs = {f"{module}.{n}" if module != "drysusp" else n for n in names}
            if module == "drysusp":  # a name the top package re-exports: its own module
                subs |= {REEXPORTED[n] for n in names if n in REEXPORTED}
            subs &= imports.keys()
            edges |= subs if subs else {module}
        graph[name] = {e for e in edges if e in imports and e not in (name, "drysusp")}
    graph.pop("drysusp", None)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                strong(w)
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
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return found


def test_no_import_cycle_even_through_local_imports():
    graph = _graph()
    assert len(graph) > 30 and "reproduce.runner" in graph
    assert _cycles(graph) == []


def test_the_cycle_check_can_fail():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == [["a", "b", "c"]]


def test_no_module_over_600_lines():
    long = {
        p.relative_to(ROOT).as_posix(): n
        for p in ROOT.rglob("*.py")
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > 600
    }
    assert long == {}


#: The package's layers, bottom first (docs/architecture.md, "Layers"). A module imports only
#: from its own package or from a lower layer: the drawing layer takes arrays and rows, the
#: objects with a ``plot`` method sit above it, the workflows above the single run.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("units", "io", "observables", "forces", "materials", "simulation"),
    ("options",),
    ("scenefile",),
    ("plot",),
    ("specimen", "front", "plotting", "results"),
    ("scene", "movie"),
    ("ensemble",),
    ("study", "reproduce"),
    ("cli",),
    ("__main__",),
)


def _layer_of(module: str) -> int:
    package = module.split(".")[0]
    for level, names in enumerate(LAYERS):
        if package in names:
            return level
    raise AssertionError(f"{module}: in no layer of LAYERS; add it to docs/architecture.md too")


def _upward_edges(graph: dict[str, set[str]]) -> list[tuple[str, str]]:
    return sorted(
        (m, e)
        for m, edges in graph.items()
        for e in edges
        if m.split(".")[0] != e.split(".")[0] and _layer_of(e) >= _layer_of(m)
    )


def test_imports_go_only_downward_through_the_layers():
    graph = _graph()
    assert {m.split(".")[0] for m in graph} == {p for names in LAYERS for p in names}
    assert _upward_edges(graph) == []


def test_a_name_the_top_package_re_exports_is_an_edge_to_its_module():
    assert REEXPORTED["Scene"] == "scene" and REEXPORTED["Drying"] == "options"


def test_the_layer_check_can_fail():
    assert _upward_edges({"plot": {"results"}, "results": {"plot"}}) == [("plot", "results")]


RUST = pathlib.Path(__file__).resolve().parent.parent / "rust"


def _rust_graph() -> dict[str, set[str]]:
    """Top-level module of the Rust core -> the top-level modules its code uses (``crate::x``),
    comments and the test modules at the end of a file (``#[cfg(test)]``) aside; the binding
    (``rust/python``) is the layer above all of them."""
    import re

    graph: dict[str, set[str]] = {}
    for path in sorted(RUST.rglob("*.rs")):
        parts = path.relative_to(RUST).parts
        top = parts[0].removesuffix(".rs")
        if top in ("lib", "python") or path.stem.endswith("tests") or path.stem == "tests":
            continue
        text = path.read_text(encoding="utf-8").split("#[cfg(test)]")[0]
        code = "\n".join(line.split("//")[0] for line in text.splitlines())
        used = set(re.findall(r"crate::(\w+)", code)) - {top}
        graph.setdefault(top, set()).update(used)
    return {module: edges & set(graph) for module, edges in graph.items()}


def test_the_rust_core_has_no_module_cycle():
    graph = _rust_graph()
    assert {"material", "forces", "drying", "solver", "front", "scene"} <= graph.keys()
    assert _cycles(graph) == []


def test_importing_the_package_leaves_scipy_for_the_statistics_that_need_it():
    # scipy.stats takes most of a second to import; every run and every ensemble worker imports
    # drysusp, and only the air-entry statistics use scipy (drysusp.study.entry_stats).
    import subprocess
    import sys

    code = (
        "import sys, drysusp, drysusp.study; "
        "print(sorted(m for m in ('scipy', 'matplotlib', 'dask') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    code = "import sys, drysusp.study as s; s.entry_stats.stats.chi2; print('scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"
