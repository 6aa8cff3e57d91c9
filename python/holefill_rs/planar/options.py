"""The options of the planar workflow (:class:`PlanarOptions`) and the checks of what a
user gives (option values, point lists).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Optional, Sequence

import numpy as np

from ..errors import MeshError


BOUNDARY_SOURCES = ("canny", "threshold", "both")
CONSTRAINT_RULES = ("edges", "centroid")
HOLE_RULES = ("median", "largest", "region")
METHODS = ("afm", "eafm")


@dataclass
class PlanarOptions:
    """Options of the planar workflow (all lengths in pixels).

    Attributes
    ----------
    sigma : float
        Gaussian width of the Canny detector.
    canny_low, canny_high : float or None
        Canny's double threshold on the gradient magnitude of the grey image in [0, 1]
        (``None``: scikit-image's defaults, 0.1 and 0.2 of the range); strong edges are
        above ``canny_high``, weak ones above ``canny_low`` are kept where they join a
        strong one.
    boundary_source : str
        ``"canny"`` (edges), ``"threshold"`` (Otsu binarisation: the object is the side that
        touches the image border less) or ``"both"`` (the union: the outermost of either).
    outlier_distance : float
        A boundary point farther than this from the chord of its two neighbours is an
        outlier (a spike of noise, a stray edge) and is removed; repeated until none is left.
    spacing : float or None
        Target distance between boundary points and between interior control points
        (``None``: the image's larger side / 40, at least 3).
    corner_tolerance : float
        Boundary points needed to keep the polygon within this distance of the traced
        outline (Douglas–Peucker) are kept whatever the spacing: the corners.
    duplicate_tolerance : float
        Control points closer than this to an earlier one (or, inside the object, to a
        boundary edge) are near-identical and removed; 0 removes identical points only.
    interior_points : bool
        Take edge pixels inside the object as control points (one per ``spacing`` cell).
    constraint : str
        ``"edges"``: the boundary is a set of constraint edges of the Delaunay
        triangulation; ``"centroid"``: the paper's rule, an unconstrained Delaunay
        triangulation whose triangles with a centroid outside the boundary are deleted.
    hole_rule : str
        ``"median"``: triangles with area above ``hole_factor`` × the median are holes;
        ``"largest"``: the largest triangle and those of at least ``largest_fraction`` of its
        area; ``"region"``: the triangles whose centroid lies in ``hole_region``.
    hole_factor : float
        See ``hole_rule``.
    largest_fraction : float
        See ``hole_rule``.
    min_loop_vertices : int
        Regions whose border has fewer vertices are not holes (a single triangle is its own
        advancing-front fill); 3 keeps them.
    hole_region : sequence of (x, y) or None
        A polygon (``(column, row)`` pixels) for ``hole_rule="region"``.
    method : str
        ``"afm"`` or ``"eafm"`` (AFM with the corner rule).
    edge_length : float or None
        Target edge length of the fill (``None``: the median edge length of the triangles
        that are not holes).
    """

    sigma: float = 1.0
    canny_low: Optional[float] = None
    canny_high: Optional[float] = None
    boundary_source: str = "canny"
    outlier_distance: float = 2.5
    spacing: Optional[float] = None
    corner_tolerance: float = 1.0
    duplicate_tolerance: float = 1.0
    interior_points: bool = True
    constraint: str = "edges"
    hole_rule: str = "median"
    hole_factor: float = 4.0
    largest_fraction: float = 0.5
    min_loop_vertices: int = 4
    hole_region: Optional[Sequence[Sequence[float]]] = None
    method: str = "eafm"
    edge_length: Optional[float] = None

    def check(self) -> "PlanarOptions":
        """Raises ``MeshError`` for a value out of range; returns ``self``."""
        def positive(name, value, allow_zero=False, allow_none=False):
            if value is None and allow_none:
                return
            ok = isinstance(value, (int, float)) and math.isfinite(value) and (value >= 0 if allow_zero else value > 0)
            if not ok:
                raise MeshError(f"invalid option {name}: {value!r} (expected a {'non-negative' if allow_zero else 'positive'} number)")

        positive("sigma", self.sigma, allow_zero=True)
        positive("canny_low", self.canny_low, allow_zero=True, allow_none=True)
        positive("canny_high", self.canny_high, allow_zero=True, allow_none=True)
        if self.canny_low is not None and self.canny_high is not None and self.canny_low > self.canny_high:
            raise MeshError(f"invalid option canny_low: {self.canny_low} is above canny_high {self.canny_high}")
        positive("outlier_distance", self.outlier_distance)
        positive("spacing", self.spacing, allow_none=True)
        positive("corner_tolerance", self.corner_tolerance)
        positive("duplicate_tolerance", self.duplicate_tolerance, allow_zero=True)
        positive("hole_factor", self.hole_factor)
        positive("edge_length", self.edge_length, allow_none=True)
        if not (isinstance(self.min_loop_vertices, int) and self.min_loop_vertices >= 3):
            raise MeshError(f"invalid option min_loop_vertices: {self.min_loop_vertices!r} (expected an integer >= 3)")
        if not (isinstance(self.largest_fraction, (int, float)) and 0 < self.largest_fraction <= 1):
            raise MeshError(f"invalid option largest_fraction: {self.largest_fraction!r} (expected 0 < f <= 1)")
        for name, value, choices in [("boundary_source", self.boundary_source, BOUNDARY_SOURCES),
                                     ("constraint", self.constraint, CONSTRAINT_RULES),
                                     ("hole_rule", self.hole_rule, HOLE_RULES),
                                     ("method", self.method, METHODS)]:
            if value not in choices:
                raise MeshError(f"invalid option {name}: {value!r} (choose from {', '.join(choices)})")
        if self.hole_rule == "region":
            region = as_points(self.hole_region, "hole_region") if self.hole_region is not None else None
            if region is None or len(region) < 3:
                raise MeshError("invalid option hole_region: hole_rule 'region' needs a polygon of at least 3 points")
        return self


def make_options(options: Optional[PlanarOptions], overrides: dict) -> PlanarOptions:
    """A checked copy of ``options`` (default: :class:`PlanarOptions`) with ``overrides`` set;
    an unknown name or a bad value raises :class:`holefill_rs.MeshError`."""
    opts = PlanarOptions() if options is None else PlanarOptions(**{f.name: getattr(options, f.name) for f in fields(options)})
    names = {f.name for f in fields(PlanarOptions)}
    for key, value in overrides.items():
        if key not in names:
            raise MeshError(f"unknown planar option '{key}'")
        setattr(opts, key, value)
    return opts.check()


def as_points(values, what: str) -> np.ndarray:
    """``values`` as a finite ``float (n, 2)`` array; anything else raises
    :class:`holefill_rs.MeshError` naming ``what``."""
    try:
        array = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise MeshError(f"{what} must be a list of (x, y) points") from None
    if array.size == 0:
        return np.zeros((0, 2))
    if array.ndim != 2 or array.shape[1] != 2:
        raise MeshError(f"{what} must have shape (n, 2), got {array.shape}")
    if not np.isfinite(array).all():
        raise MeshError(f"{what} has a non-finite coordinate")
    return array
