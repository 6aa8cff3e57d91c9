"""The benchmark's "Load and save" section: reading and writing each format with holefill,
trimesh and MeshLib on the same files, and the import times of the three apart.

Every model is first written by holefill in each format (OBJ, binary and ASCII PLY, binary
STL, OFF), so that all tools read the same bytes. A load is the tool's own call from path to
its mesh in memory (``holefill_rs.load_mesh``, ``trimesh.load(..., process=False)``,
``mrmeshpy.loadMesh``); a save from its mesh to a closed file (``save_mesh``,
``Trimesh.export``, ``mrmeshpy.saveMesh``). Each time is the best of ``repeats`` runs in this
process after one warm-up. Import times and ``holefill --help`` are measured in fresh
interpreters (best of three), the interpreter's own start subtracted.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..io import load_mesh, save_mesh

#: (label, extension, ascii) of the files measured.
FORMATS: Tuple[Tuple[str, str, bool], ...] = (
    ("OBJ", ".obj", False),
    ("PLY binary", ".ply", False),
    ("PLY ascii", ".ply", True),
    ("STL binary", ".stl", False),
    ("OFF", ".off", False),
)


def _best(call: Callable[[], object], repeats: int) -> float:
    """The shortest wall time of ``repeats`` calls, after one warm-up call."""
    call()
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        best = min(best, time.perf_counter() - start)
    return best


def _tools() -> Dict[str, Tuple[Callable, Callable]]:
    """``name -> (load(path) -> mesh, save(mesh, path, ascii))`` of the tools installed here."""
    tools: Dict[str, Tuple[Callable, Callable]] = {
        "holefill": (load_mesh, lambda mesh, path, ascii: save_mesh(path, *mesh, ascii=ascii)),
    }
    try:
        import trimesh

        def trimesh_save(mesh, path, ascii):
            kind = Path(path).suffix[1:]
            if kind == "ply":
                mesh.export(path, encoding="ascii" if ascii else "binary")
            else:
                mesh.export(path)

        tools["trimesh"] = (lambda p: trimesh.load(p, process=False, force="mesh"), trimesh_save)
    except ImportError:
        pass
    try:
        import meshlib.mrmeshpy as mr

        def meshlib_save(mesh, path, ascii):
            mr.saveMesh(mesh, str(path))

        tools["MeshLib"] = (lambda p: mr.loadMesh(str(p)), meshlib_save)
    except ImportError:
        pass
    return tools


def _import_seconds(statement: str, runs: int = 3) -> float:
    """Best wall time of ``python -c statement`` minus that of ``python -c pass``."""

    def once(code: str) -> float:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
        return time.perf_counter() - start

    base = min(once("pass") for _ in range(runs))
    return max(0.0, min(once(statement) for _ in range(runs)) - base)


def import_times() -> Dict[str, Optional[float]]:
    """Seconds to import holefill, trimesh and MeshLib, and to run ``holefill --help``."""
    out: Dict[str, Optional[float]] = {}
    for label, statement in (
        ("import holefill_rs", "import holefill_rs"),
        ("holefill --help", "import sys; sys.argv=['holefill','--help']\nfrom holefill_rs.cli import main\n"
                            "try:\n    main()\nexcept SystemExit:\n    pass"),
        ("import trimesh", "import trimesh"),
        ("import meshlib.mrmeshpy", "import meshlib.mrmeshpy"),
    ):
        try:
            out[label] = _import_seconds(statement)
        except subprocess.CalledProcessError:
            out[label] = None
    return out


def run_io(meshes: Sequence[Tuple[str, np.ndarray, np.ndarray]], repeats: int = 3, log=print) -> List[dict]:
    """Load and save times per mesh, format and tool: rows of ``model, faces, format, tool,
    load_s, save_s`` (``None`` where the tool failed, with ``error``)."""
    tools = _tools()
    rows: List[dict] = []
    with tempfile.TemporaryDirectory(prefix="holefill-bench-io-") as tmp:
        folder = Path(tmp)
        for model, vertices, faces in meshes:
            for label, ext, ascii in FORMATS:
                source = folder / f"{model}{'_ascii' if ascii else ''}{ext}"
                save_mesh(source, vertices, faces, ascii=ascii)
                for tool, (load, save) in tools.items():
                    row = dict(model=model, faces=len(faces), format=label, tool=tool, load_s=None, save_s=None)
                    try:
                        row["load_s"] = _best(lambda: load(source), repeats)
                        mesh = load(source)
                        target = folder / f"out_{tool}{ext}"
                        row["save_s"] = _best(lambda: save(mesh, target, ascii), repeats)
                    except Exception as exc:  # noqa: BLE001 - a peer's failure is a result
                        row["error"] = f"{type(exc).__name__}: {exc}"[:120]
                    rows.append(row)
                log(f"  io {model} {label}: " + ", ".join(
                    f"{r['tool']} {_ms(r['load_s'])}/{_ms(r['save_s'])} ms" for r in rows[-len(tools):]))
    return rows


def _ms(seconds: Optional[float]) -> str:
    return "–" if seconds is None else f"{seconds * 1e3:.1f}"


def section(rows: List[dict], imports: Dict[str, Optional[float]]) -> List[str]:
    """The report's "Load and save" section as markdown lines."""
    lines = ["## Load and save", ""]
    lines.append(
        "Load / save time in ms per file (best of three after a warm-up, in one process); every tool reads "
        "the same file, written by holefill. holefill keeps vertices as stored (trimesh and MeshLib may "
        "merge or split them), and its readers carry colours, normals, texture coordinates and PLY "
        "scalars. holefill's save is atomic and durable: it writes a temporary file, fsyncs it and the "
        "directory and renames it, which costs milliseconds on small files that the others do not spend. "
        "Import times in fresh interpreters, start of the interpreter itself subtracted: "
        + ", ".join(f"`{k}` {_ms(v)} ms" for k, v in imports.items()) + "."
    )
    lines.append("")
    tools = list(dict.fromkeys(r["tool"] for r in rows))
    lines.append("| model | faces | format | " + " | ".join(f"{t} load / save" for t in tools) + " |")
    lines.append("|---|---:|---|" + "---:|" * len(tools))
    keys = list(dict.fromkeys((r["model"], r["format"]) for r in rows))
    for model, label in keys:
        cells = {r["tool"]: r for r in rows if r["model"] == model and r["format"] == label}
        faces = next(iter(cells.values()))["faces"]
        shown = []
        for t in tools:
            r = cells.get(t)
            shown.append("–" if r is None else ("failed" if "error" in r else f"{_ms(r['load_s'])} / {_ms(r['save_s'])}"))
        lines.append(f"| {model} | {faces:,} | {label} | " + " | ".join(shown) + " |")
    errors = [r for r in rows if "error" in r]
    if errors:
        lines.append("")
        for r in errors:
            lines.append(f"- {r['tool']} on {r['model']} ({r['format']}): {r['error']}")
    lines.append("")
    return lines


def run_section(meshes: Sequence[Tuple[str, np.ndarray, np.ndarray]], log=print) -> List[str]:
    """Measures ``meshes`` and the imports; the section's markdown lines."""
    log(f"load and save: {len(meshes)} mesh(es) x {len(FORMATS)} formats")
    rows = run_io(meshes, log=log)
    return section(rows, import_times())
