"""holefill: hole filling and mesh repair for triangle meshes from 3D scans and CAD.

>>> import holefill_rs as hf
>>> report = hf.detect_holes((vertices, faces))          # doctest: +SKIP
>>> cleaned, clean_report = hf.clean(trimesh_mesh)       # doctest: +SKIP
>>> filled, fill_report = hf.fill_holes(trimesh_mesh)     # doctest: +SKIP
>>> solid, repair_report = hf.repair(trimesh_mesh)        # doctest: +SKIP
"""

from ._core import __version__
from .api import (
    FAIRINGS,
    FILL_METHODS,
    CleanReport,
    FillReport,
    Hole,
    HoleFill,
    HoleReport,
    NonManifoldSummary,
    RepairReport,
    clean,
    detect_holes,
    fill_holes,
    laplacian,
    mass_matrix,
    repair,
)
from .errors import MeshError
from .io import load_mesh, save_mesh

__all__ = [
    "__version__",
    "CleanReport",
    "FAIRINGS",
    "FILL_METHODS",
    "FillReport",
    "HoleFill",
    "Hole",
    "HoleReport",
    "MeshError",
    "NonManifoldSummary",
    "RepairReport",
    "clean",
    "detect_holes",
    "fill_holes",
    "laplacian",
    "load_mesh",
    "mass_matrix",
    "repair",
    "save_mesh",
]
