"""Evaluation of hole filling: disc-shaped holes cut from closed meshes, accuracy metrics
against the removed ground truth, breakage checks, and adapters for this project and its
peers (MeshLab, MeshFix, MeshLib, CGAL, VTK, trimesh) behind one ``fill(vertices, faces)``.

The accuracy metrics follow the MU-GAN hole-filling paper that issue 5 cites (its
evaluation cuts holes of 3/5/10/15 % of the area and reports CD and EMD): the two-sided
Chamfer distance (CD) and the Earth Mover's distance (EMD) between equal-size point
samples of the filled patch and of the removed ground-truth surface.

>>> v, f = hf.load_mesh("spot.obj"); (v, f), _ = hf.clean((v, f), non_destructive=True)  # doctest: +SKIP
>>> kept, removed = cut_disc_hole(v, f, 0.05, seed=1)                                    # doctest: +SKIP
>>> out_v, out_f = get_tool("holefill").fill(v, kept)                                    # doctest: +SKIP
>>> evaluate_fill(v, kept, removed, out_v, out_f)["chamfer"]                              # doctest: +SKIP

Every function takes ``vertices`` as ``float (n, 3)`` and ``faces`` as ``int (m, 3)``
arrays. Nothing here changes its inputs.

This module is the public face of the benchmark's parts: the metrics live in
:mod:`holefill_rs.bench.metrics`, the adapters in :mod:`holefill_rs.bench.peers`; the
registry of named tools (:data:`TOOLS`, :func:`get_tool`) is here.
"""

from __future__ import annotations

from typing import Dict, List, Optional, Sequence, Tuple

from .bench.metrics import (
    boundary_loops,
    chamfer,
    compact,
    cut_disc_hole,
    edge_topology,
    emd,
    evaluate_fill,
    face_areas,
    face_normals,
    hausdorff,
    match_faces,
    min_angles,
    normal_deviation,
    sample_surface,
    self_intersections,
    topology,
    weld,
)
from .bench.peers import (
    Tool,
    fill_cgal,
    fill_holefill,
    fill_meshfix_holes,
    fill_meshfix_repair,
    fill_meshlab,
    fill_meshlib,
    fill_trimesh,
    fill_vtk,
)

__all__ = [
    "TOOLS",
    "Tool",
    "available_tools",
    "boundary_loops",
    "chamfer",
    "compact",
    "cut_disc_hole",
    "edge_topology",
    "emd",
    "evaluate_fill",
    "face_areas",
    "face_normals",
    "get_tool",
    "hausdorff",
    "match_faces",
    "min_angles",
    "normal_deviation",
    "sample_surface",
    "self_intersections",
    "topology",
    "weld",
]


#: Every tool the benchmark knows, in the order of its tables.
TOOLS: List[Tool] = [
    Tool("holefill", "holefill_rs", "fill_holes(mesh) with the defaults (method auto, refined and faired as the "
         "defaults say; a hole whose own loop passes through the mesh is closed, its patch crossing only what the "
         "loop crosses, which counts as created self-intersections)", fill_holefill(None), "holefill"),
    Tool("holefill unfaired", "holefill_rs", "fill_holes(mesh, fair='none', refine=False): the fill alone",
         fill_holefill(None, fair="none", refine=False), "holefill"),
    *[Tool(f"holefill {m}", "holefill_rs", f"fill_holes(mesh, method='{m}')", fill_holefill(m), "holefill")
      for m in ("cdt", "split", "afm", "eafm", "minweight")],
    Tool("MeshLab close_holes", "pymeshlab",
         "MeshSet.meshing_close_holes(maxholesize = boundary edges + 1), other options default",
         fill_meshlab, "meshlab"),
    Tool("MeshFix repair", "pymeshfix", "MeshFix(v, f).repair() (defaults: also removes all but the largest "
         "component, degenerate and intersecting faces)", fill_meshfix_repair, "meshfix"),
    Tool("MeshFix fill_holes", "pymeshfix", "MeshFix(v, f).fill_holes(0, refine=True)", fill_meshfix_holes, "meshfix"),
    Tool("MeshLib fillHole", "meshlib.mrmeshpy", "fillHole(mesh, e, FillHoleParams()) per hole", fill_meshlib(False),
         "meshlib"),
    Tool("MeshLib fillHoleNicely", "meshlib.mrmeshpy",
         "fillHoleNicely per hole, subdivideSettings.maxEdgeLen = mesh.averageEdgeLength(), maxEdgeSplits 1e7, "
         "other settings default (curvature smoothing on)", fill_meshlib(True), "meshlib"),
    Tool("CGAL triangulate_refine_and_fair_hole", "CGAL",
         "Polygon_mesh_processing.triangulate_refine_and_fair_hole on a Polyhedron_3, per border loop, defaults "
         "(non-manifold vertices split per fan first, as Polyhedron_3 refuses them)",
         fill_cgal, "cgal"),
    Tool("VTK fill_holes", "pyvista", "pyvista PolyData.fill_holes(10 x bbox diagonal).triangulate() "
         "(vtkFillHolesFilter)", fill_vtk, "vtk"),
    Tool("trimesh fill_holes", "trimesh", "trimesh.repair.fill_holes(mesh) (fills holes of 3 or 4 edges only)",
         fill_trimesh, "trimesh"),
]


def get_tool(name: str) -> Tool:
    """The tool of that name (see ``TOOLS``)."""
    for t in TOOLS:
        if t.name == name:
            return t
    raise KeyError(f"unknown tool '{name}' (known: {', '.join(t.name for t in TOOLS)})")


def available_tools(names: Optional[Sequence[str]] = None) -> Dict[str, Tuple[bool, str]]:
    """``{name: (available, version or reason)}`` for the named tools (default: all)."""
    return {t.name: t.available() for t in TOOLS if names is None or t.name in names}
