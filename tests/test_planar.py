"""The planar workflow (holefill_rs.planar, `holefill image`) on images and points the
tests make themselves: boundary tracing, duplicate removal, constrained triangulation,
hole regions, AFM/EAFM fills through the Rust core, outputs and bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pytest.importorskip("skimage")
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import holefill_rs as hf  # noqa: E402
from holefill_rs import MeshError, planar  # noqa: E402

from conftest import run_cli  # noqa: E402


def save_png(path, gray):
    plt.imsave(str(path), np.asarray(gray, dtype=float), cmap="gray", vmin=0.0, vmax=1.0)
    return path


def spray_can(h=300, w=240, hole=((150, 200), (90, 130)), speck=False):
    """A dark spray can on white: a body with a rounded left side, an L-shaped top (stem
    and nozzle), light dots as control points, none in the `hole` box (rows, columns).
    Returns (image, object mask)."""
    rr, cc = np.mgrid[0:h, 0:w]
    body = (rr >= 90) & (rr <= 270) & (cc >= 70) & (cc <= 170)
    body |= ((cc - 70) ** 2 / 30.0 ** 2 + (rr - 180) ** 2 / 90.0 ** 2 <= 1) & (cc < 70)
    stem = (rr >= 50) & (rr < 90) & (cc >= 100) & (cc <= 125)
    nozzle = (rr >= 50) & (rr <= 66) & (cc > 125) & (cc <= 165)
    obj = body | stem | nozzle
    img = np.ones((h, w))
    img[obj] = 0.25
    for r in range(105, 265, 14):
        for c in range(60, 168, 14):
            if hole and hole[0][0] <= r <= hole[0][1] and hole[1][0] <= c <= hole[1][1]:
                continue
            m = (rr - r) ** 2 + (cc - c) ** 2 <= 4
            if obj[m].all():
                img[m] = 0.7
    if speck:
        img[20:23, 20:23] = 0.0  # a stray dark speck far from the object
    return img, obj


def edge_set(triangles):
    return {frozenset((int(t[k]), int(t[(k + 1) % 3]))) for t in triangles for k in range(3)}


def mask_at(mask, xy):
    """The mask at y-up pixel positions (nearest pixel)."""
    h = mask.shape[0]
    c = np.clip(np.rint(xy[:, 0]).astype(int), 0, mask.shape[1] - 1)
    r = np.clip(np.rint(h - 1 - xy[:, 1]).astype(int), 0, h - 1)
    return mask[r, c]


def min_angle(points, triangles):
    worst = 180.0
    for t in triangles:
        q = points[t]
        for k in range(3):
            u, v = q[(k + 1) % 3] - q[k], q[(k + 2) % 3] - q[k]
            cos = u @ v / (np.linalg.norm(u) * np.linalg.norm(v))
            worst = min(worst, math.degrees(math.acos(max(-1.0, min(1.0, cos)))))
    return worst


# ---------------------------------------------------------------------------------------
# the corner subjects of the EAFM paper, as holes whose loop is the given polygon

def room(theta_deg, lobe, ceiling):
    """A hole whose smallest angle, `theta_deg`, is at C = (0, 0), opening upwards to
    `ceiling` (points right to left), with rounded side lobes; with edge length 1 the AFM
    point PT at C is (0, 1) (the same subjects as the Rust rule tests)."""
    h = math.radians(theta_deg / 2)
    b = [math.sin(h), math.cos(h)]
    right = [[b[0] + 0.7, b[1] - 0.05], [b[0] + 1.3, b[1] + 0.25], [b[0] + 1.6, b[1] + 0.8],
             [b[0] + 1.5, lobe + 0.7], [b[0] + 1.0, lobe + 0.9], [b[0] + 0.5, lobe + 0.6]]
    return np.array([[0.0, 0.0], b] + right + list(ceiling) + [[-q[0], q[1]] for q in right[::-1]] + [[-b[0], b[1]]])


def notch_room():
    """Case 2: a 60° notch W above C closes first; its closing edge TR–TL passes 0.35 above
    PT with no active point within reach, so EAFM takes the edge's midpoint M = (0, 1.35)."""
    tr, tl = [1.1, 1.35], [-1.1, 1.35]
    w = [0.0, 1.35 + 1.1 * math.tan(math.radians(60))]
    h = math.radians(60)
    b = [math.sin(h), math.cos(h)]
    right = [[1.5, 0.65], [2.0, 0.95], [2.3, 1.4], [2.3, 1.9], [2.0, 2.25], [1.6, 2.2]]
    return np.array([[0.0, 0.0], b] + right + [tr, w, tl] + [[-q[0], q[1]] for q in right[::-1]] + [[-b[0], b[1]]])


SCALE = 40.0  # pixels per unit: the subjects at the size of an image's features
CASES = {
    # case 1: PT bisects the ceiling edge and the unused active point U = (0.25, 1.32) is near
    "active point near PT": (room(100, 1.32, [[0.9, 1.32], [0.25, 1.32], [-0.45, 1.32], [-0.9, 1.32]]),
                             "edge", [0.25, 1.32]),
    # case 2: no active point near PT: the midpoint of the nearest pair is taken
    "no active point near PT": (notch_room(), "point", [0.0, 1.35]),
    # case 3: PT does not bisect the pair (the ceiling dips to D = (0, 1.4)): its end D is taken
    "PT not bisecting": (room(100, 1.7, [[0.9, 1.7], [0.6, 1.7], [0.0, 1.4], [-0.6, 1.7], [-0.9, 1.7]]),
                         "edge", [0.0, 1.4]),
}


def fill_subject(polygon, method):
    """The workflow on a subject: the polygon is the object's boundary, with no interior
    points, so the whole object is the hole (a region the user gives) and its loop is the
    polygon itself."""
    poly = polygon * SCALE
    grown = poly * 1.02 + np.array([0.0, -0.5])
    return planar.mesh_from_points(np.zeros((0, 2)), poly, hole_rule="region", hole_region=grown, method=method,
                                   edge_length=SCALE, min_loop_vertices=3, duplicate_tolerance=0.0)


@pytest.mark.parametrize("name", list(CASES))
def test_corner_subjects_eafm_fills_the_hole_exactly_and_applies_its_corner_rule(name):
    polygon, kind, target = CASES[name]
    results = {m: fill_subject(polygon, m) for m in ("afm", "eafm")}
    true_area = planar.polygon_area(polygon * SCALE)
    for m, r in results.items():
        assert len(r.fills) == 1 and r.fills[0].status == "filled", (m, r.fills)
        f = r.fills[0]
        assert f.loop_vertices == len(polygon)
        assert abs(f.hole_area - true_area) < 1e-9 * true_area
        new = r.triangles[r.new_triangles]
        area = planar.triangle_areas(r.points, new)
        assert (area > 0).all(), f"{m}: every new triangle is counter-clockwise"
        # the hole's area is filled, within 1 % (the engine's fills are exact triangulations)
        assert abs(area.sum() - true_area) <= 0.01 * true_area, (m, area.sum(), true_area)
        assert abs(f.filled_area - area.sum()) < 1e-6 * true_area
    # the corner rule: AFM creates PT = (0, 1) at C, EAFM takes an active point or a midpoint
    pt = np.array([0.0, 1.0]) * SCALE
    target = np.asarray(target) * SCALE
    afm, eafm = results["afm"], results["eafm"]
    assert np.min(np.linalg.norm(afm.points - pt, axis=1)) < 1e-6, "AFM keeps PT"
    assert np.min(np.linalg.norm(eafm.points - pt, axis=1)) > 0.2 * SCALE, "EAFM does not create PT"
    c = int(np.argmin(np.linalg.norm(eafm.points, axis=1)))  # C = (0, 0)
    t = int(np.argmin(np.linalg.norm(eafm.points - target, axis=1)))
    assert np.linalg.norm(eafm.points[t] - target) < 1e-6, "EAFM's point exists"
    assert frozenset((c, t)) in edge_set(eafm.triangles[eafm.new_triangles]), "EAFM connects C to it"
    if kind == "edge":
        assert t < len(polygon), "an active point of the loop is taken"
    else:
        assert t >= len(polygon), "the midpoint is a new point"
    # and it spends fewer new points than plain AFM
    assert eafm.fills[0].new_points < afm.fills[0].new_points


def test_corner_subject_drawn_as_an_image_is_filled_to_its_area():
    """Case 1 drawn as an image (filled polygon, 40 px per unit), traced, and filled whole:
    the fill covers the traced hole exactly and the drawn shape within the pixel error."""
    from skimage.draw import polygon as draw_polygon

    polygon = CASES["active point near PT"][0] * SCALE
    h, w = 260, 260
    offset = np.array([130.0, 40.0])
    xy = polygon + offset
    img = np.ones((h, w))
    rr, cc = draw_polygon(h - 1 - xy[:, 1], xy[:, 0], shape=img.shape)
    img[rr, cc] = 0.2
    drawn = float(len(rr))
    for method in ("afm", "eafm"):
        region = [[0, 0], [w, 0], [w, h], [0, h]]
        r = planar.mesh_from_image(img, method=method, hole_rule="region", hole_region=region,
                                   interior_points=False, spacing=8.0, edge_length=SCALE / 2)
        assert len(r.fills) == 1 and r.fills[0].status == "filled"
        f = r.fills[0]
        new_area = planar.triangle_areas(r.points, r.triangles[r.new_triangles]).sum()
        assert abs(new_area - f.hole_area) <= 0.01 * f.hole_area
        assert abs(new_area - drawn) <= 0.03 * drawn, (method, new_area, drawn)
        assert len(r.triangles) == int(r.new_triangles.sum()), "the whole object was the hole"


@pytest.mark.parametrize("corner_point", [False, True])
def test_hole_at_an_object_corner_is_filled_to_its_loop_not_beyond(corner_point):
    """The known limit of issue #6's corner acceptance. The object is the square [0, 12]²
    with control points on a unit grid, none in the corner box [0, 4)² (its boundary points
    are missing too), so the boundary polygon cuts the corner with the chord (4, 0)–(0, 4).
    Both fills cover the hole's loop exactly and stay inside the boundary polygon: the
    triangle the chord cuts off the object stays uncovered, with AFM and with EAFM alike.
    A control point left in that triangle is outside the boundary polygon and dropped, so
    no active point is there for the corner rule to take."""
    n, gap = 12, 4
    missing = lambda x, y: x < gap and y < gap  # noqa: E731
    ring = ([(x, 0) for x in range(n)] + [(n, y) for y in range(n)] + [(x, n) for x in range(n, 0, -1)]
            + [(0, y) for y in range(n, 0, -1)])
    boundary = np.array([p for p in ring if not missing(*p)], dtype=float)
    inner = [(x, y) for x in range(1, n) for y in range(1, n) if not missing(x, y)]
    if corner_point:
        inner.append((0.5, 0.5))
    region = [[-0.1, -0.1], [gap + 0.2, -0.1], [gap + 0.2, gap + 0.2], [-0.1, gap + 0.2]]
    cut_off = 0.5 * gap * gap  # the triangle (0, 0), (gap, 0), (0, gap)
    areas = {}
    for method in ("afm", "eafm"):
        r = planar.mesh_from_points(np.array(inner, dtype=float), boundary, method=method, hole_rule="region",
                                    hole_region=region, edge_length=1.0, min_loop_vertices=3,
                                    duplicate_tolerance=0.0)
        assert r.counts["points_outside_removed"] == int(corner_point)
        assert len(r.fills) == 1 and r.fills[0].status == "filled"
        kept = r.triangles[~r.new_triangles]
        new = r.triangles[r.new_triangles]
        fill = planar.triangle_areas(r.points, new)
        assert (fill > 0).all() and (planar.triangle_areas(r.points, kept) > 0).all()
        # the object's area that no kept triangle covers: the hole region and the corner
        missing_area = n * n - planar.triangle_areas(r.points, kept).sum()
        assert abs(fill.sum() - r.holes[0].area) < 1e-9 * missing_area, "the fill tiles the loop"
        assert abs(missing_area - fill.sum() - cut_off) < 1e-9 * missing_area, "the corner stays uncovered"
        # every fill point lies in the boundary polygon (on or inside the chord), and the
        # result is one disc whose only border is the boundary polygon
        poly = r.points[r.boundary]
        inside = planar.points_in_polygon(r.points[np.unique(new)], poly)
        on_edge = planar.distance_to_segments(r.points[np.unique(new)], poly, np.roll(poly, -1, axis=0)) < 1e-9
        assert (inside | on_edge).all()
        report = hf.detect_holes((r.vertices, r.triangles))
        assert len(report.holes) == 1 and report.holes[0].edge_count == len(boundary)
        areas[method] = fill.sum()
    assert abs(areas["afm"] - areas["eafm"]) < 1e-9 * areas["afm"]


# ---------------------------------------------------------------------------------------
# the spray can: boundary respected, holes found and filled


@pytest.fixture(scope="module")
def can(tmp_path_factory):
    img, obj = spray_can()
    path = save_png(tmp_path_factory.mktemp("can") / "can.png", img)
    return path, img, obj


def check_boundary_respected(result, obj, check_edges=True):
    from scipy.ndimage import binary_dilation

    p, t = result.points, result.triangles
    poly = p[result.boundary]
    # no triangle outside the object: centroids, edge midpoints and corners on the object,
    # up to the traced boundary's pixels (Canny marks the pixels just outside a dark object
    # and rounds its concave corners)
    near = binary_dilation(obj, structure=np.ones((5, 5), bool))
    centroids = p[t].mean(axis=1)
    assert mask_at(obj, centroids).mean() > 0.99, "triangles lie outside the object"
    assert mask_at(near, p[t.ravel()]).all() and mask_at(near, centroids).all()
    assert planar.points_in_polygon(centroids, poly).all()
    area = planar.triangle_areas(p, t)
    assert (area > 0).all()
    if check_edges:
        # (the centroid rule keeps a triangle whose centroid is inside even where it cuts
        # across a concave part of the outline: only constraint edges guarantee this)
        mids = np.concatenate([(p[t[:, k]] + p[t[:, (k + 1) % 3]]) / 2 for k in range(3)])
        assert mask_at(near, mids).all()
        # every boundary edge is a mesh edge, the triangles tile the polygon exactly
        edges = edge_set(t)
        b = result.boundary
        missing = [(int(b[i]), int(b[(i + 1) % len(b)])) for i in range(len(b))
                   if frozenset((int(b[i]), int(b[(i + 1) % len(b)]))) not in edges]
        assert not missing, f"boundary edges missing: {missing[:5]}"
        assert abs(area.sum() - planar.polygon_area(poly)) < 1e-6 * area.sum()


def test_spray_can_boundary_is_traced_round_side_and_l_top(can):
    path, img, obj = can
    gray = planar.read_image(path)
    b = planar.trace_boundary(gray)
    poly = b.polygon
    assert planar.polygon_area(poly) > 0, "counter-clockwise"
    # on the object's outline: every point within 1.5 px of an object pixel on the border
    from scipy.ndimage import binary_erosion
    from scipy.spatial import cKDTree

    outline = obj & ~binary_erosion(obj)
    rc = np.argwhere(outline)
    xy = np.c_[rc[:, 1], obj.shape[0] - 1 - rc[:, 0]]
    d, _ = cKDTree(xy).query(poly)
    assert d.max() <= 1.5
    # ... and it follows the whole outline (the rounded side, the stem, the nozzle)
    d2 = planar.distance_to_segments(xy, poly, np.roll(poly, -1, axis=0))
    # (Canny marks the pixels just outside a dark object, and thinning keeps the polygon
    # within 1 px of the traced pixels)
    assert d2.max() <= 2.5, "every part of the outline is near the boundary polygon"
    # the L-shaped top: the nozzle's outer corners are boundary points, and the polygon
    # turns into the inner corner where the stem meets the nozzle's underside
    h = obj.shape[0]
    for col, row in [(165, 50), (165, 66), (100, 50)]:
        assert np.min(np.linalg.norm(poly - [col, h - 1 - row], axis=1)) <= 2.0, (col, row)
    inner = np.array([[125.0, h - 1 - 67.0]])
    assert planar.distance_to_segments(inner, poly, np.roll(poly, -1, axis=0))[0] <= 2.0
    area_px = obj.sum()
    assert abs(planar.polygon_area(poly) - area_px) < 0.03 * area_px


@pytest.mark.parametrize("constraint", ["edges", "centroid"])
def test_spray_can_triangulates_inside_its_boundary(can, constraint):
    path, img, obj = can
    r = planar.mesh_from_image(path, constraint=constraint)
    assert r.counts["interior_points"] > 50
    # before filling
    before = planar.PlanarResult(points=r.before_points, triangles=r.before_triangles,
                                 new_triangles=np.zeros(len(r.before_triangles), bool),
                                 boundary=np.arange(r.counts["boundary_points"]), before_points=r.before_points,
                                 before_triangles=r.before_triangles, holes=[], fills=[], options=r.options)
    check_boundary_respected(before, obj, check_edges=constraint == "edges")
    if constraint == "edges":
        check_boundary_respected(r, obj)
        # after filling the mesh is one disc: its only border is the boundary polygon
        report = hf.detect_holes((r.vertices, r.triangles))
        assert len(report.holes) == 1
        assert report.holes[0].edge_count == len(r.boundary)


def test_spray_can_hole_is_found_and_filled(can):
    path, img, obj = can
    for method in ("afm", "eafm"):
        r = planar.mesh_from_image(path, method=method, spacing=7.5)
        assert r.fills, "the dot-free patch is a hole"
        big = r.fills[0]
        assert big.status == "filled" and big.new_triangles > big.triangles_removed
        # the hole is where the dots are missing: rows 150..200, columns 90..130
        hole = r.holes[0]
        c = r.before_points[hole.loop].mean(axis=0)
        assert 90 <= c[0] <= 130 and 150 <= obj.shape[0] - 1 - c[1] <= 200
        t = r.table()
        assert t["vertices_after"] == t["vertices_before"] + sum(f.new_points for f in r.fills) - r.counts[
            "points_dropped_in_holes"]
        assert t["triangles_after"] == t["triangles_before"] + sum(f.new_triangles - f.triangles_removed
                                                                   for f in r.fills)
        assert abs(sum(f.filled_area for f in r.fills) - sum(f.hole_area for f in r.fills)) < 1e-6 * big.hole_area
        check_boundary_respected(r, obj)


def test_hole_rules_largest_and_region(can):
    path, img, obj = can
    r = planar.mesh_from_image(path, hole_rule="largest", min_loop_vertices=3)
    areas = np.abs(planar.triangle_areas(r.before_points, r.before_triangles))
    assert r.holes and int(np.argmax(areas)) in set(np.concatenate([h.triangles for h in r.holes]).tolist())
    # a region (pixel coordinates, rows down) around the lower body
    region = [[80, 210], [160, 210], [160, 260], [80, 260]]
    r = planar.mesh_from_image(path, hole_rule="region", hole_region=region)
    assert len(r.holes) == 1
    loop = r.before_points[r.holes[0].loop]
    assert (loop[:, 0] >= 60).all() and (obj.shape[0] - 1 - loop[:, 1] >= 195).all()
    assert r.fills[0].status == "filled"


def test_stray_speck_and_spikes_are_outliers():
    img, obj = spray_can(speck=True)
    b = planar.trace_boundary(img)
    assert b.outliers_removed > 0
    far = np.array([21.0, img.shape[0] - 1 - 21.0])
    assert np.min(np.linalg.norm(b.polygon - far, axis=1)) > 30, "the speck is not on the boundary"
    # the distance rule: a spike sticking out 6 px is removed at 2.5, kept at 10
    square = np.array([[x, 0.0] for x in range(0, 20)] + [[20.0, y] for y in range(0, 20)]
                      + [[x, 20.0] for x in range(20, 0, -1)] + [[0.0, y] for y in range(20, 0, -1)])
    spiky = np.insert(square, 10, [[10.0, -6.0]], axis=0)
    kept, removed = planar.image._remove_spikes(spiky, 2.5)
    assert removed == 1 and len(kept) == len(square)
    assert planar.image._remove_spikes(spiky, 10.0)[1] == 0


def test_threshold_finds_an_object_the_edges_miss():
    h = w = 120
    img = np.ones((h, w))
    img[30:90, 40:80] = 0.8  # a faint object
    with pytest.raises(MeshError, match="no object"):
        planar.trace_boundary(img, canny_low=0.4, canny_high=0.6)
    b = planar.trace_boundary(img, canny_low=0.4, canny_high=0.6, boundary_source="threshold")
    assert abs(planar.polygon_area(b.polygon) - 59 * 39) < 1
    both = planar.trace_boundary(img, boundary_source="both")
    # the union is the outermost of the two (Canny marks the pixels just outside a dark object)
    assert planar.polygon_area(b.polygon) - 1 <= planar.polygon_area(both.polygon) <= 1.1 * planar.polygon_area(b.polygon)


def test_duplicate_control_points_are_removed_and_counted(can):
    path, img, obj = can
    base = planar.mesh_from_image(path)
    n0 = base.counts["control_points_before"]
    # user points: 6 exact copies of control points, 3 within half a pixel of one, 4 new ones
    h = obj.shape[0]
    inner = base.before_points[base.counts["boundary_points"]:]
    pick = inner[[0, 5, 10, 15, 20, 25]]
    to_px = lambda xy: np.c_[xy[:, 0], h - 1 - xy[:, 1]]  # noqa: E731
    near = to_px(inner[[30, 35, 40]]) + np.array([0.3, -0.2])
    new = np.array([[110.0, 175.0], [100.0, 160.0], [120.0, 190.0], [105.0, 185.0]])
    user = np.concatenate([to_px(pick), near, new])
    r = planar.mesh_from_image(path, control_points=user)
    assert r.counts["control_points_before"] == n0 + len(user)
    assert r.counts["duplicates_removed"] == base.counts["duplicates_removed"] + 9
    assert r.counts["control_points_after"] == base.counts["control_points_after"] + 4
    # identical only: the near ones stay
    r0 = planar.mesh_from_image(path, control_points=user, duplicate_tolerance=0.0)
    assert r0.counts["control_points_after"] == base.counts["control_points_after"] + 7
    kept, index = planar.remove_duplicates(np.array([[0, 0], [0, 0], [1, 0], [1.05, 0], [3, 0.]]), 0.1)
    assert kept.tolist() == [0, 2, 4] and index.tolist() == [0, 0, 1, 1, 2]


def test_triangulation_errors_are_mesh_errors_not_panics():
    from holefill_rs import _core

    square = np.array([[0, 0], [4, 0], [4, 4], [0, 4], [2, 1.0]])
    with pytest.raises(MeshError, match="identical"):
        _core.planar_cdt(np.array([[0, 0], [1, 0], [1, 0], [0, 1.0]]), np.zeros((0, 2), np.int64))
    with pytest.raises(MeshError, match="cross"):
        _core.planar_cdt(square, np.array([[0, 2], [1, 3]]))
    with pytest.raises(MeshError, match="collinear"):
        _core.planar_cdt(np.array([[0, 0], [1, 1], [2, 2.0]]), np.zeros((0, 2), np.int64))
    with pytest.raises(MeshError, match="outside"):
        _core.planar_cdt(square, np.array([[0, 7]]))
    with pytest.raises(MeshError):
        _core.planar_cdt(np.array([[0, 0], [np.nan, 0], [0, 1.0]]), np.zeros((0, 2), np.int64))
    with pytest.raises(MeshError):
        _core.advancing_front_planar(np.array([[0, 0], [1, 0.0]]), 1.0, True)
    with pytest.raises(MeshError):
        _core.advancing_front_planar(np.array([[0, 0], [1, 0], [0, 1.0]]), -1.0, False)
    with pytest.raises(MeshError):  # a bow tie is not a simple polygon
        _core.advancing_front_planar(np.array([[0, 0], [1, 1], [1, 0], [0, 1.0]]), 0.3, True)
    t = _core.planar_cdt(square, np.array([[0, 1], [1, 2], [2, 3], [3, 0]]))
    assert t.shape == (4, 3) and (planar.triangle_areas(square, t) > 0).all()
    p, t = _core.advancing_front_planar(square[:4], 1.0, True)
    assert np.array_equal(p[:4], square[:4]) and abs(planar.triangle_areas(p, t).sum() - 16) < 1e-9


def test_bad_images_give_one_line_errors(tmp_path):
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    text = tmp_path / "text.png"
    text.write_text("not an image\n")
    noise = tmp_path / "noise.png"
    noise.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4)
    white = save_png(tmp_path / "white.png", np.ones((64, 64)))
    for bad, words in [(empty, "empty"), (text, "not an image"), (noise, "not an image"), (white, "uniform"),
                       (tmp_path / "missing.png", "no such file"), (tmp_path, "directory")]:
        with pytest.raises(MeshError, match=words):
            planar.mesh_from_image(bad)
        out = tmp_path / "out.ply"
        proc = run_cli("image", bad, "-o", out, "--figure", tmp_path / "f.png", "--report", tmp_path / "r.json")
        assert proc.returncode == 2, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("holefill: error: ") and words in lines[0], proc.stderr
        assert "Traceback" not in proc.stderr
        assert not out.exists() and not (tmp_path / "f.png").exists() and not (tmp_path / "r.json").exists()
    with pytest.raises(MeshError, match="too small"):
        planar.read_image(np.zeros((4, 4)))
    with pytest.raises(MeshError, match="invalid option"):
        planar.mesh_from_image(np.zeros((20, 20)), method="bogus")


def test_cli_writes_mesh_figure_and_report(can, tmp_path):
    path, img, obj = can
    out, fig, rep = tmp_path / "can.ply", tmp_path / "can_fig.png", tmp_path / "can.json"
    proc = run_cli("image", path, "-o", out, "--figure", fig, "--report", rep, "--method", "afm",
                   "--canny-low", "0.05", "--canny-high", "0.15")
    assert proc.returncode == 0, proc.stderr
    v, f = hf.load_mesh(out)
    assert v.shape[1] == 3 and np.all(v[:, 2] == 0) and len(f) > 100
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads(rep.read_text())
    assert data["method"] == "afm" and data["options"]["canny_low"] == 0.05
    for key in ("vertices_before", "triangles_before", "vertices_after", "triangles_after", "fill_time_s"):
        assert key in data["table"]
    assert data["table"]["vertices_after"] == len(v) and data["table"]["triangles_after"] == len(f)
    assert data["counts"]["control_points_before"] >= data["counts"]["control_points_after"]
    assert data["filled"] >= 1
    obj_out = tmp_path / "can.obj"
    assert run_cli("image", path, "-o", obj_out, "-q").returncode == 0 and obj_out.exists()
    helptext = run_cli("image", "--help")
    assert helptext.returncode == 0 and "--canny-low" in helptext.stdout and "--method" in helptext.stdout


def test_a_hole_around_a_small_triangle_takes_it_in_and_fills_one_loop():
    """Points on a 10-unit grid with a 50 × 50 gap, in whose middle three close points make
    one small triangle: the big triangles around it are the hole, the small one is a pocket
    of it, and the hole's border is one loop (its three points are dropped)."""
    xs = np.arange(0.0, 101.0, 10.0)
    grid_pts = np.array([[x, y] for x in xs for y in xs if not (20 < x < 80 and 20 < y < 80)])
    island = np.array([[49.0, 49.0], [52.0, 49.5], [50.5, 52.0]])
    boundary = np.array([[x, 0.0] for x in xs[:-1]] + [[100.0, y] for y in xs[:-1]]
                        + [[x, 100.0] for x in xs[::-1][:-1]] + [[0.0, y] for y in xs[::-1][:-1]])
    inner = np.array([p for p in grid_pts if 0 < p[0] < 100 and 0 < p[1] < 100])
    for method in ("afm", "eafm"):
        r = planar.mesh_from_points(np.concatenate([inner, island]), boundary, method=method, hole_factor=2.0)
        assert len(r.holes) == 1, [len(h.loop) for h in r.holes]
        loop = r.before_points[r.holes[0].loop]
        assert np.allclose(loop.min(axis=0), [20, 20]) and np.allclose(loop.max(axis=0), [80, 80])
        # the gap less the small triangles in its corners
        assert 2500 < r.holes[0].area < 3600
        assert r.counts["points_dropped_in_holes"] == 3
        assert r.fills[0].status == "filled"
        assert abs(r.fills[0].filled_area - r.holes[0].area) < 1e-6
        report = hf.detect_holes((r.vertices, r.triangles))
        assert len(report.holes) == 1 and report.holes[0].edge_count == len(boundary)
        json.dumps(r.report())
