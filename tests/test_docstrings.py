"""Every public module, class, function and method of ``holefill_rs`` has a docstring (the
Python API reference of ``make doc`` is built from them). Public: no leading underscore in
its name or in the name of a module or class it is in; dunder methods are exempt."""

from __future__ import annotations

import ast
from pathlib import Path
from typing import List

SOURCE = Path(__file__).resolve().parents[1] / "python" / "holefill_rs"


def missing_docstrings(root: Path = SOURCE) -> List[str]:
    """``file:line name`` of each public definition below ``root`` without a docstring."""
    out: List[str] = []
    for path in sorted(root.rglob("*.py")):
        where = path.relative_to(root.parent)
        if any(part.startswith("_") and part != "__init__.py" for part in path.relative_to(root).parts):
            continue
        tree = ast.parse(path.read_text(), filename=str(path))
        if not ast.get_docstring(tree):
            out.append(f"{where}: module")

        def walk(body, prefix: str) -> None:
            for node in body:
                if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                    continue
                if node.name.startswith("_"):
                    continue
                if not ast.get_docstring(node):
                    out.append(f"{where}:{node.lineno} {prefix}{node.name}")
                if isinstance(node, ast.ClassDef):
                    walk(node.body, f"{prefix}{node.name}.")

        walk(tree.body, "")
    return out


def test_every_public_definition_has_a_docstring():
    missing = missing_docstrings()
    assert not missing, "public definitions without a docstring: " + "; ".join(missing)


def test_the_check_finds_a_missing_docstring(tmp_path):
    pkg = tmp_path / "holefill_rs"
    pkg.mkdir()
    (pkg / "__init__.py").write_text('"""A package."""\n')
    (pkg / "a.py").write_text('"""A module."""\n\nclass C:\n    """C."""\n\n    def m(self):\n        pass\n\n'
                              '    def _private(self):\n        pass\n\n\ndef f():\n    """f."""\n')
    (pkg / "b.py").write_text("def g():\n    return 1\n")
    assert missing_docstrings(pkg) == ["holefill_rs/a.py:6 C.m", "holefill_rs/b.py: module", "holefill_rs/b.py:1 g"]
