"""The adapters of the benchmark: this project and each peer (MeshLab, MeshFix, MeshLib,
CGAL, VTK, trimesh) behind one :class:`Tool` whose ``fill(vertices, faces)`` returns the
filled mesh and times the tool's own filling call. The registry of named tools is
:data:`holefill_rs.evaluate.TOOLS`.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import time
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Tuple

import numpy as np

from .metrics import as_arrays, edge_topology


@contextlib.contextmanager
def _quiet_fds():
    """Silences the C-level stdout and stderr (CGAL's SWIG layer and VTK print there)."""
    saved = []
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        for fd in (1, 2):
            saved.append((fd, os.dup(fd)))
            os.dup2(devnull, fd)
        os.close(devnull)
    except OSError:
        pass
    try:
        yield
    finally:
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)


@dataclass
class Tool:
    """A hole filler behind one interface. ``fill(vertices, faces)`` returns the filled
    ``(vertices, faces)`` and records in ``last_seconds`` the wall time of the tool's own
    filling call (conversions to and from its data structure excluded) and in
    ``last_total_seconds`` the time including them. ``module`` is what must import for
    the tool to run; ``settings`` says how it is called; ``last_notes`` lists what the tool
    reported about holes it did not fill (holefill's reasons)."""

    name: str
    module: str
    settings: str
    run: Callable = field(repr=False)
    group: str = ""
    last_seconds: float = float("nan")
    last_total_seconds: float = float("nan")
    last_notes: List[str] = field(default_factory=list)

    def available(self) -> Tuple[bool, str]:
        """``(True, version)`` when the tool's package imports, else ``(False, reason)``."""
        import importlib

        try:
            mod = importlib.import_module(self.module)
        except Exception as exc:  # noqa: BLE001 - any import failure means "skipped"
            return False, f"{type(exc).__name__}: {exc}"
        version = getattr(mod, "__version__", None)
        if version is None:
            try:
                from importlib.metadata import version as dist_version

                version = dist_version(_DISTRIBUTIONS.get(self.module, self.module))
            except Exception:  # noqa: BLE001
                version = "?"
        return True, str(version)

    def fill(self, vertices, faces) -> Tuple[np.ndarray, np.ndarray]:
        """Filled ``(vertices float64 (n,3), faces int64 (m,3))`` of the mesh."""
        v, f = as_arrays(vertices, faces)
        start = time.perf_counter()
        out_v, out_f, seconds, *notes = self.run(v, f)
        self.last_total_seconds = time.perf_counter() - start
        self.last_seconds = seconds
        self.last_notes = list(notes[0]) if notes else []
        return as_arrays(out_v, out_f)


_DISTRIBUTIONS = {"holefill_rs": "holefill", "CGAL": "cgal", "meshlib.mrmeshpy": "meshlib"}


def fill_holefill(method: Optional[str], **options):
    """The adapter of :func:`holefill_rs.fill_holes` with ``method`` (``None``: ``auto``) and
    ``options``; it lists the holes left open with their reasons."""
    def run(v, f):
        import holefill_rs as hf

        start = time.perf_counter()
        (ov, of), report = hf.fill_holes((v, f), method or "auto", **options)
        seconds = time.perf_counter() - start
        notes = [f"hole {h.index} ({h.boundary_edges} edges) {h.status.replace('_', ' ')}: {h.reason}"
                 for h in report.holes if h.status != "filled"]
        return ov, of, seconds, notes

    return run


def fill_meshlab(v, f):
    """MeshLab's ``meshing_close_holes`` on every hole (``maxholesize`` above the boundary)."""
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=v, face_matrix=f.astype(np.int32)))
    boundary = edge_topology(v, f)["boundary_edges"]
    start = time.perf_counter()
    ms.meshing_close_holes(maxholesize=max(30, boundary + 1))
    seconds = time.perf_counter() - start
    m = ms.current_mesh()
    return m.vertex_matrix(), m.face_matrix(), seconds


def fill_meshfix_repair(v, f):
    """MeshFix's ``repair()`` with its defaults."""
    import pymeshfix

    mf = pymeshfix.MeshFix(v, f.astype(np.int32))
    start = time.perf_counter()
    mf.repair()
    seconds = time.perf_counter() - start
    return np.asarray(mf.points), np.asarray(mf.faces), seconds


def fill_meshfix_holes(v, f):
    """MeshFix's hole-filling step alone (``fill_holes(0, refine=True)``)."""
    import pymeshfix

    mf = pymeshfix.MeshFix(v, f.astype(np.int32))
    start = time.perf_counter()
    mf.fill_holes(0, True)
    seconds = time.perf_counter() - start
    return np.asarray(mf.points), np.asarray(mf.faces), seconds


def fill_meshlib(nicely: bool):
    """The adapter of MeshLib's ``fillHoleNicely`` (``nicely``) or ``fillHole`` on every hole."""
    def run(v, f):
        import meshlib.mrmeshnumpy as mrn
        import meshlib.mrmeshpy as mr

        mesh = mrn.meshFromFacesVerts(f.astype(np.int32), v)
        start = time.perf_counter()
        edges = list(mesh.topology.findHoleRepresentiveEdges())
        if nicely:
            settings = mr.FillHoleNicelySettings()
            settings.subdivideSettings.maxEdgeLen = float(mesh.averageEdgeLength())
            settings.subdivideSettings.maxEdgeSplits = 10_000_000
            for e in edges:
                mr.fillHoleNicely(mesh, e, settings)
        else:
            params = mr.FillHoleParams()
            for e in edges:
                mr.fillHole(mesh, e, params)
        seconds = time.perf_counter() - start
        return mrn.getNumpyVerts(mesh), mrn.getNumpyFaces(mesh.topology), seconds

    return run


def _write_off(path: str, v: np.ndarray, f: np.ndarray) -> None:
    with open(path, "w") as out:
        out.write(f"OFF\n{len(v)} {len(f)} 0\n")
        np.savetxt(out, v, fmt="%.17g")
        np.savetxt(out, np.c_[np.full(len(f), 3), f], fmt="%d")


def cgal_border_loops(poly) -> list:
    """One border halfedge per border loop of a CGAL ``Polyhedron_3`` (each loop walked by
    ``next()``; the halfedges' ids are used as visited marks)."""
    border = [h for h in poly.halfedges() if h.is_border()]
    for h in border:
        h.set_id(0)
    starts = []
    for h in border:
        if h.id() == 1:
            continue
        starts.append(h)
        g = h
        while True:
            g.set_id(1)
            g = g.next()
            if g == h:
                break
    return starts


def cgal_arrays(poly):
    """The vertices and triangles of a CGAL ``Polyhedron_3``, read back at full precision
    (``write_to_file`` keeps 6 digits); the vertices' ids are set to their order. Raises
    ``RuntimeError`` on a face that is not a triangle."""
    points = []
    for i, vh in enumerate(poly.vertices()):
        vh.set_id(i)
        p = vh.point()
        points.append((p.x(), p.y(), p.z()))
    tris = []
    for fh in poly.facets():
        h = fh.halfedge()
        if fh.facet_degree() != 3:
            raise RuntimeError("CGAL produced a non-triangle face")
        tris.append((h.vertex().id(), h.next().vertex().id(), h.next().next().vertex().id()))
    return np.array(points, dtype=np.float64).reshape(-1, 3), np.array(tris, dtype=np.int64).reshape(-1, 3)


def fill_cgal(v, f):
    """CGAL's ``triangulate_refine_and_fair_hole`` on every border loop of a ``Polyhedron_3``."""
    from CGAL import CGAL_Polygon_mesh_processing as pmp
    from CGAL.CGAL_Polyhedron_3 import Polyhedron_3

    import holefill_rs as hf

    # Polyhedron_3 refuses unreferenced and non-manifold vertices: split the latter per fan
    # (what CGAL's duplicate_non_manifold_vertices does), changing nothing else
    (cv, cf), _ = hf.clean((v, f), weld_tolerance=None, remove_degenerate_faces=False,
                           remove_duplicate_faces=False, resolve_illegal_edges=False, fix_orientation=False,
                           remove_non_orientable=False, split_nonmanifold_vertices=True,
                           remove_unreferenced_vertices=True)
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "in.off")
        _write_off(src, cv, cf)
        with _quiet_fds():
            poly = Polyhedron_3(src)
            if poly.size_of_facets() != len(cf):
                raise RuntimeError(f"CGAL read {poly.size_of_facets()} of {len(cf)} faces (not a valid polyhedral surface)")
            start = time.perf_counter()
            facets, verts = [], []
            for h in cgal_border_loops(poly):
                pmp.triangulate_refine_and_fair_hole(poly, h, facets, verts)
            seconds = time.perf_counter() - start
            del facets, verts
            points, tris = cgal_arrays(poly)
        return points, tris, seconds


def fill_vtk(v, f):
    """VTK's ``vtkFillHolesFilter`` through pyvista, its polygons triangulated."""
    import pyvista as pv

    poly = pv.PolyData(v, np.c_[np.full(len(f), 3), f].reshape(-1))
    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    start = time.perf_counter()
    out = poly.fill_holes(10.0 * diag).triangulate()
    seconds = time.perf_counter() - start
    faces = np.asarray(out.faces).reshape(-1, 4)
    return np.asarray(out.points, dtype=np.float64), faces[:, 1:], seconds


def fill_trimesh(v, f):
    """``trimesh.repair.fill_holes`` (holes of 3 or 4 edges only)."""
    import trimesh

    mesh = trimesh.Trimesh(v, f, process=False)
    start = time.perf_counter()
    trimesh.repair.fill_holes(mesh)
    seconds = time.perf_counter() - start
    return np.asarray(mesh.vertices), np.asarray(mesh.faces), seconds
