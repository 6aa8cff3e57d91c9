"""No import circle among the modules of ``holefill_rs`` (and no import of one that does
not exist): every module's imports, those inside
functions included, are read from its source with ``ast`` and no module may (through any
chain) import one that imports it.

An import of a submodule (``from . import api``, ``from .bench.metrics import chamfer``) is an
edge to that submodule; an import of a name from a package's ``__init__`` (``import
holefill_rs as hf``, ``from holefill_rs import fill_holes``) is an edge to the package. The
implicit run of a parent package's ``__init__`` is not counted (``holefill_rs/__init__.py``
importing ``api`` while ``api`` imports ``holefill_rs.errors`` is how packages work, not a circle).
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Dict, List, Set

PACKAGE = "holefill_rs"
SOURCE = Path(__file__).resolve().parents[1] / "python" / PACKAGE


def module_files(root: Path = SOURCE) -> Dict[str, Path]:
    """Dotted module name -> file, for every ``.py`` and ``.pyi`` below ``root`` (a ``.py``
    wins over a stub of the same module)."""
    out: Dict[str, Path] = {}
    for path in sorted(root.rglob("*.py*"), key=lambda p: p.suffix == ".py"):
        if path.suffix not in (".py", ".pyi"):
            continue
        parts = [root.name, *path.relative_to(root).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _is_package(name: str, files: Dict[str, Path]) -> bool:
    return files[name].stem == "__init__"


def imports_of(name: str, files: Dict[str, Path]) -> Set[str]:
    """The modules of the package that ``name`` imports anywhere in its source."""
    tree = ast.parse(files[name].read_text(), filename=str(files[name]))
    package = name if _is_package(name, files) else name.rpartition(".")[0]
    found: Set[str] = set()

    def target(dotted: str) -> None:
        # the longest prefix of ``dotted`` that is a module of ours
        parts = dotted.split(".")
        for k in range(len(parts), 0, -1):
            candidate = ".".join(parts[:k])
            if candidate in files:
                found.add(candidate)
                return

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                target(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            for alias in node.names:
                submodule = f"{module}.{alias.name}"
                target(submodule if submodule in files else module)
    found.discard(name)
    return found


def unresolved_imports(root: Path = SOURCE) -> List[str]:
    """Imports of the package's own modules that name nothing: a module that does not exist,
    or a name that is neither a submodule of the package it is taken from nor defined or
    imported at the top of that package's ``__init__`` (what a file moved to another folder
    without its relative imports adjusted gives)."""
    files = module_files(root)
    top_names: Dict[str, Set[str]] = {}
    for name in files:
        if _is_package(name, files):
            names: Set[str] = set()
            for node in ast.parse(files[name].read_text()).body:
                if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                    names.add(node.name)
                elif isinstance(node, ast.Assign):
                    names.update(t.id for t in node.targets if isinstance(t, ast.Name))
                elif isinstance(node, (ast.Import, ast.ImportFrom)):
                    names.update((a.asname or a.name).split(".")[0] for a in node.names)
            top_names[name] = names
    bad = []
    for name, path in files.items():
        package = name if _is_package(name, files) else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    module = ".".join(base[: len(base) - (node.level - 1)] + ([node.module] if node.module else []))
                elif (node.module or "").split(".")[0] == root.name:
                    module = node.module
                else:
                    continue
                where = f"{path.relative_to(root.parent)}:{node.lineno}"
                if module not in files:
                    bad.append(f"{where}: no module {module}")
                    continue
                for alias in node.names:
                    if f"{module}.{alias.name}" in files or module.endswith("._core"):
                        continue
                    if _is_package(module, files) and alias.name not in top_names[module]:
                        bad.append(f"{where}: {module} has no submodule or name {alias.name}")
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.split(".")[0] == root.name and alias.name not in files:
                        bad.append(f"{path.relative_to(root.parent)}:{node.lineno}: no module {alias.name}")
    return bad


def import_graph(root: Path = SOURCE) -> Dict[str, Set[str]]:
    """Module -> the modules of the package it imports."""
    files = module_files(root)
    return {name: imports_of(name, files) for name in files}


def cycles(graph: Dict[str, Set[str]]) -> List[List[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm), each
    sorted: every module in one imports, through some chain, every other."""
    index: Dict[str, int] = {}
    low: Dict[str, int] = {}
    stack: List[str] = []
    on_stack: Set[str] = set()
    out: List[List[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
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
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_module_imports_one_that_imports_it():
    graph = import_graph()
    found = cycles(graph)
    assert not found, "import circles: " + "; ".join(" <-> ".join(c) for c in found)


def test_every_import_of_our_own_modules_resolves():
    bad = unresolved_imports()
    assert not bad, "imports that name nothing: " + "; ".join(bad)


def test_the_graph_sees_top_level_function_level_and_package_imports():
    # the check above is only as good as the graph: these edges are in the sources today
    graph = import_graph()
    assert "holefill_rs.errors" in graph["holefill_rs.cli"]  # top level
    assert "holefill_rs.api" in graph["holefill_rs.cli"]  # inside a function
    assert "holefill_rs.bench.metrics" in graph["holefill_rs.evaluate"]  # a subpackage's module
    assert "holefill_rs" in graph["holefill_rs.bench.peers"]  # ``import holefill_rs as hf``
    assert "holefill_rs._core" in graph["holefill_rs.io"]  # the extension, by its stub
    assert len(graph) >= 25


def test_a_circle_is_found(tmp_path):
    pkg = tmp_path / PACKAGE
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .a import x\n")
    (pkg / "a.py").write_text("x = 1\n\ndef f():\n    from .sub import b\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("from .. import a\n")
    (pkg / "c.py").write_text("import holefill_rs.sub.b\n")
    graph = import_graph(pkg)
    assert graph["holefill_rs.c"] == {"holefill_rs.sub.b"}
    assert cycles(graph) == [["holefill_rs.a", "holefill_rs.sub.b"]]
    assert unresolved_imports(pkg) == []
    (pkg / "sub" / "d.py").write_text("def f():\n    from . import a\n    from .e import y\n")
    assert unresolved_imports(pkg) == [
        "holefill_rs/sub/d.py:2: holefill_rs.sub has no submodule or name a",
        "holefill_rs/sub/d.py:3: no module holefill_rs.sub.e",
    ]
