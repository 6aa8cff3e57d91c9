"""holefill: hole filling and mesh repair for triangle meshes from 3D scans and CAD.

>>> import holefill_rs as hf
>>> report = hf.detect_holes((vertices, faces))          # doctest: +SKIP
>>> cleaned, clean_report = hf.clean(trimesh_mesh)       # doctest: +SKIP
>>> filled, fill_report = hf.fill_holes(trimesh_mesh)     # doctest: +SKIP
>>> solid, repair_report = hf.repair(trimesh_mesh)        # doctest: +SKIP

The names below are loaded on first use (PEP 562), so that ``import holefill_rs`` and
``holefill --help`` stay fast: numpy comes with the first function, trimesh only when a
``trimesh.Trimesh`` is passed in, scipy with ``laplacian``/``mass_matrix``.
"""

from ._core import __version__
from .errors import MeshError

#: public name -> the submodule that defines it
_LAZY = {
    **{name: "api" for name in (
        "FAIRINGS", "FILL_METHODS", "CleanReport", "FillReport", "Hole", "HoleFill", "HoleReport",
        "NonManifoldSummary", "RepairReport", "clean", "detect_holes", "fill_holes", "harmonic_interpolation", "laplacian",
        "mass_matrix", "repair",
    )},
    "Attributes": "attributes",
    "AttributeReport": "carry",
    "load_mesh": "io",
    "save_mesh": "io",
}

__all__ = ["__version__", "MeshError", *sorted(_LAZY)]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'holefill_rs' has no attribute {name!r}")
    value = getattr(__import__(f"{__name__}.{module}", fromlist=[name]), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


TYPE_CHECKING = False  # (not typing's: importing typing would cost more than this module)
if TYPE_CHECKING:  # for type checkers and IDEs: the same names, imported eagerly
    from .api import (  # noqa: F401
        FAIRINGS, FILL_METHODS, CleanReport, FillReport, Hole, HoleFill, HoleReport, NonManifoldSummary,
        RepairReport, clean, detect_holes, fill_holes, harmonic_interpolation, laplacian, mass_matrix, repair,
    )
    from .attributes import Attributes  # noqa: F401
    from .carry import AttributeReport  # noqa: F401
    from .io import load_mesh, save_mesh  # noqa: F401
