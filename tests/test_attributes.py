"""Attributes through fill and clean: original vertices keep theirs bit for bit, patch
vertices get interpolated colours and scalars, normals from the geometry, and texture
coordinates inside the chart of their loop."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import holefill_rs as hf
from holefill_rs import Attributes

from conftest import shared_model_path


def sphere_with_holes(centres, radius=0.35, subdivisions=4):
    """An icosphere with the faces whose centroid lies within ``radius`` of each centre
    removed (unreferenced vertices dropped): ``(vertices, faces)``."""
    s = trimesh.creation.icosphere(subdivisions=subdivisions)
    centroids = s.triangles_center
    keep = np.ones(len(s.faces), dtype=bool)
    for c in centres:
        keep &= np.linalg.norm(centroids - np.asarray(c, dtype=float) / np.linalg.norm(c), axis=1) > radius
    faces = s.faces[keep]
    used = np.unique(faces)
    new_id = np.full(len(s.vertices), -1)
    new_id[used] = np.arange(len(used))
    return np.asarray(s.vertices[used], dtype=np.float64), new_id[faces].astype(np.int64)


def same_bits(a, b) -> bool:
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def closed_after_welding(vertices, faces) -> bool:
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    mesh.merge_vertices(merge_tex=True, merge_norm=True)
    return mesh.is_watertight and mesh.is_winding_consistent


DIRECTIONS = np.array([[0.6, 0.8, 0.0], [0.0, 0.6, -0.8], [0.48, -0.36, 0.8]])


def linear_colour(points):
    """A smooth colour field in [0, 1]: a linear function of position on the unit sphere."""
    return 0.5 + 0.5 * points @ DIRECTIONS.T


def test_fill_keeps_every_attribute_and_interpolates_colours():
    # caps of radius 0.25 on the unit sphere: the harmonic extension of a colour linear in
    # position departs from it by about (1 - cos r) / 2 where the patch follows the sphere
    # (max 1.3 % here, 1.9 % at 0.3, 2.5 % at 0.35 with the default triharmonic fairing)
    v, f = sphere_with_holes([(1, 0.2, 0.1), (-0.3, -1, 0.4)], radius=0.25)
    n, m = len(v), len(f)
    rng = np.random.default_rng(3)
    attrs = Attributes(
        vertex={
            "color": np.c_[np.rint(255 * linear_colour(v)), np.full(n, 200)].astype(np.uint8),
            "color_float": linear_colour(v).astype(np.float32),
            "normal": (v / np.linalg.norm(v, axis=1)[:, None]).astype(np.float32),
            "quality": rng.random(n).astype(np.float32),
            "confidence": rng.integers(0, 60000, n).astype(np.uint16),
        },
        face={"color": rng.integers(0, 256, (m, 4)).astype(np.uint8), "label": rng.integers(0, 9, m).astype(np.int32)},
        source_names={"color": ("red", "green", "blue", "alpha")},
    )
    (out_v, out_f, out), report = hf.fill_holes((v, f, attrs))
    assert report.filled == 2 and closed_after_welding(out_v, out_f)
    assert same_bits(out_v[:n], v) and np.array_equal(out_f[:m], f)
    new = slice(n, None)
    assert len(out_v) > n
    for name, values in attrs.vertex.items():
        assert same_bits(out.vertex[name][:n], values), name
        assert out.vertex[name].shape == (len(out_v),) + values.shape[1:] and out.vertex[name].dtype == values.dtype
    for name, values in attrs.face.items():
        assert same_bits(out.face[name][:m], values), name
        assert out.face[name].shape == (len(out_f),) + values.shape[1:]
    assert out.source_names == attrs.source_names
    # patch colours: within 2 % of the analytic colour at the new vertex
    analytic = linear_colour(out_v[new])
    assert np.max(np.abs(out.vertex["color_float"][new] - analytic)) < 0.02
    assert np.max(np.abs(out.vertex["color"][new][:, :3] / 255.0 - analytic)) < 0.02
    assert np.all(out.vertex["color"][new][:, 3] == 200)
    # scalars stay within the range of the loop's (harmonic: convex combinations)
    for name in ("quality", "confidence"):
        values = out.vertex[name]
        assert values[new].min() >= values[:n].min() and values[new].max() <= values[:n].max()
    # normals of new vertices come from the new faces: unit, pointing outward
    normals = out.vertex["normal"][new].astype(np.float64)
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-6)
    assert np.all(np.einsum("ij,ij->i", normals, out_v[new] / np.linalg.norm(out_v[new], axis=1)[:, None]) > 0.9)
    # new faces take values of the faces along their loop
    assert np.all(np.isin(out.face["label"][m:], np.arange(9)))
    a = report.attributes
    assert "vertex color (harmonic)" in a.interpolated and "vertex normal (area-weighted, from the new faces)" in a.interpolated
    assert "face color (mean of the faces along the loop)" in a.interpolated
    out.check(len(out_v), len(out_f))
    assert a.dropped == [] and "vertex quality" in a.carried
    assert report.to_dict()["attributes"]["carried"] == a.carried


def test_attributes_keyword_and_pair_without_attributes():
    v, f = sphere_with_holes([(0, 0, 1)])
    colours = np.rint(255 * linear_colour(v)).astype(np.uint8)
    result, report = hf.fill_holes((v, f), attributes=Attributes(vertex={"color": colours}))
    assert len(result) == 3 and same_bits(result[2].vertex["color"][: len(v)], colours)
    plain, plain_report = hf.fill_holes((v, f))
    assert len(plain) == 2 and plain_report.attributes is None
    assert np.array_equal(plain[1], result[1])
    with pytest.raises(hf.MeshError, match="rows"):
        hf.fill_holes((v, f), attributes=Attributes(vertex={"color": colours[:-1]}))
    with pytest.raises(hf.MeshError, match="Attributes"):
        hf.fill_holes((v, f, {"color": colours}))


def test_trimesh_vertex_colours_come_back():
    v, f = sphere_with_holes([(1, 1, 0)], radius=0.25)
    colours = np.c_[np.rint(255 * linear_colour(v)), np.full(len(v), 255)].astype(np.uint8)
    mesh = trimesh.Trimesh(v, f, vertex_colors=colours, process=False)
    filled, report = hf.fill_holes(mesh)
    assert isinstance(filled, trimesh.Trimesh) and filled.is_watertight
    out = np.asarray(filled.visual.vertex_colors)
    assert same_bits(out[: len(v)], colours)
    assert np.max(np.abs(out[len(v):, :3] / 255.0 - linear_colour(filled.vertices[len(v):]))) < 0.02
    cleaned, clean_report = hf.clean(mesh)
    assert same_bits(np.asarray(cleaned.visual.vertex_colors), colours)
    assert "vertex color" in clean_report.attributes.carried
    # values given with attributes= beside a trimesh come back in its vertex_attributes
    quality = np.linspace(0, 1, len(v))
    with_quality, _ = hf.fill_holes(mesh, attributes=Attributes(vertex={"color": colours, "quality": quality}))
    assert same_bits(np.asarray(with_quality.visual.vertex_colors)[: len(v)], colours)
    assert same_bits(with_quality.vertex_attributes["quality"][: len(v)], quality)
    assert len(with_quality.vertex_attributes["quality"]) == len(with_quality.vertices)


def test_clean_attributes_follow_the_vertex_map():
    # a square whose second triangle is flipped with its shared corners duplicated, a bow
    # tie at vertex 0, a degenerate face and an unreferenced vertex
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0],
                  [9, 9, 9]], dtype=np.float64)
    f = np.array([[0, 1, 2], [4, 5, 3], [0, 6, 7], [0, 0, 1]])
    colours = np.arange(9 * 3, dtype=np.uint8).reshape(9, 3)
    colours[4] = colours[1]  # the duplicate at 4 agrees with vertex 1, the one at 5 does not
    quality = np.linspace(0.0, 1.0, 9).astype(np.float32)
    face_ids = np.array([10, 11, 12, 13], dtype=np.int32)
    uv = np.c_[np.arange(9.0), -np.arange(9.0)]
    attrs = Attributes(vertex={"color": colours, "quality": quality, "uv": uv}, face={"id": face_ids})
    (out_v, out_f, out), report = hf.clean((v, f, attrs))
    assert report.vertices_welded == 2 and report.faces_flipped == 1 and report.vertices_added_by_split == 1
    # every output vertex is an input vertex with its values, bit for bit
    for i, p in enumerate(out_v):
        sources = [j for j in range(len(v)) if same_bits(v[j], p) and same_bits(colours[j], out.vertex["color"][i])
                   and same_bits(quality[j], out.vertex["quality"][i])]
        assert sources, f"output vertex {i} has no input vertex with its position and values"
    assert sorted(out.face["id"].tolist()) == [10, 11, 12]
    # welding joined vertices with different uvs: they became per-corner, every corner
    # keeps the uv of the input corner it comes from
    assert "uv" not in out.vertex and out.texcoords is not None
    for face, corners in zip(out.face["id"], out.face_texcoords):
        source = f[face - 10]
        assert sorted(map(tuple, out.texcoords[corners])) == sorted(map(tuple, uv[source]))
    a = report.attributes
    assert any(d.startswith("vertex quality: 2 welded") for d in a.dropped)
    assert any(d.startswith("vertex color: 1 welded") for d in a.dropped)
    assert "face id" in a.carried


def test_per_vertex_uv_inside_one_chart():
    v, f = sphere_with_holes([(0.2, 0.3, 1)], radius=0.3)
    uv = (0.5 + 0.5 * v[:, :2]).astype(np.float32)
    (out_v, out_f, out), report = hf.fill_holes((v, f, Attributes(vertex={"uv": uv})))
    assert report.filled == 1 and same_bits(out.vertex["uv"][: len(v)], uv)
    new_uv = out.vertex["uv"][len(v):]
    assert new_uv.dtype == np.float32 and np.all(np.isfinite(new_uv)) and len(new_uv) > 0
    assert np.max(np.abs(new_uv - (0.5 + 0.5 * out_v[len(v):, :2]))) < 0.02
    assert report.attributes.dropped == []


def two_chart_sphere():
    """A sphere whose texture has two charts, split at x = 0: per corner, chart A maps a
    point to (y, z), chart B to (y + 5, z). Returns ``(vertices, faces, attributes)``."""
    s = trimesh.creation.icosphere(subdivisions=4)
    v, f = np.asarray(s.vertices, dtype=np.float64), np.asarray(s.faces, dtype=np.int64)
    chart = (s.triangles_center[:, 0] > 0).astype(np.int64)  # 1: chart A
    pairs = np.unique(np.c_[f.ravel(), np.repeat(chart, 3)], axis=0)
    key = {(int(a), int(b)): i for i, (a, b) in enumerate(pairs)}
    face_tc = np.array([[key[(int(x), int(c))] for x in t] for t, c in zip(f, chart)], dtype=np.int64)
    texcoords = v[pairs[:, 0]][:, 1:3] + np.where(pairs[:, 1:2] == 1, 0.0, [5.0, 0.0])
    return v, f, Attributes(texcoords=texcoords, face_texcoords=face_tc), chart


def cut(v, f, attrs, chart, centres, radius):
    centroids = v[f].mean(axis=1)
    keep = np.ones(len(f), dtype=bool)
    for c in centres:
        keep &= np.linalg.norm(centroids - np.asarray(c, dtype=float), axis=1) > radius
    return f[keep], Attributes(texcoords=attrs.texcoords, face_texcoords=attrs.face_texcoords[keep]), chart[keep]


def test_texture_seam_two_charts():
    v, f, attrs, chart = two_chart_sphere()
    # one hole inside chart A (around +x), one across the seam (around +y)
    f, attrs, chart = cut(v, f, attrs, chart, [(1, 0, 0), (0, 1, 0)], 0.3)
    m = len(f)
    (out_v, out_f, out), report = hf.fill_holes((v, f, attrs))
    assert report.filled == 2
    out.check(len(out_v), len(out_f))
    assert same_bits(out.texcoords[: len(attrs.texcoords)], attrs.texcoords)
    assert np.array_equal(out.face_texcoords[:m], attrs.face_texcoords)
    new_faces = out_f[m:]
    corners = out.face_texcoords[m:]
    inside = out_v[new_faces].mean(axis=1)[:, 0] > 0.5
    # the patch inside chart A: every corner has chart A's coordinates of its point, to 2 %
    assert np.all(corners[inside] >= 0)
    uv = out.texcoords[corners[inside]]
    assert np.max(np.abs(uv - out_v[new_faces[inside]][:, :, 1:3])) < 0.02
    # the patch across the seam: no coordinates, and the report says so
    assert np.all(corners[~inside] == -1) and np.any(~inside)
    assert any("1 patch(es) whose loop crosses a texture seam" in d for d in report.attributes.dropped)
    assert any("1 patch(es)" in i for i in report.attributes.interpolated)


def test_texture_seam_as_trimesh():
    v, f, attrs, chart = two_chart_sphere()
    f, attrs, chart = cut(v, f, attrs, chart, [(1, 0, 0), (0, 1, 0)], 0.3)
    # trimesh keeps one uv per vertex: a vertex per (vertex, texture coordinate) pair
    pairs, split_faces = np.unique(np.c_[f.ravel(), attrs.face_texcoords.ravel()], axis=0, return_inverse=True)
    mesh = trimesh.Trimesh(v[pairs[:, 0]], split_faces.reshape(-1, 3),
                           visual=trimesh.visual.TextureVisuals(uv=attrs.texcoords[pairs[:, 1]]), process=False)
    n, m = len(mesh.vertices), len(mesh.faces)
    filled, report = hf.fill_holes(mesh)
    assert report.filled == 2
    assert same_bits(np.asarray(filled.vertices[:n]), np.asarray(mesh.vertices))
    assert same_bits(np.asarray(filled.visual.uv[:n]), np.asarray(mesh.visual.uv))
    assert np.array_equal(filled.faces[:m], mesh.faces)
    assert closed_after_welding(filled.vertices, filled.faces)
    new_uv = np.asarray(filled.visual.uv[n:])
    new_points = np.asarray(filled.vertices[n:])
    in_chart = new_points[:, 0] > 0.5
    assert np.all(np.isfinite(new_uv[in_chart])) and np.all(np.isnan(new_uv[~in_chart]))
    assert np.max(np.abs(new_uv[in_chart] - new_points[in_chart][:, 1:3])) < 0.02


def test_shared_obj_keeps_texture_coordinates_through_fill():
    path = shared_model_path("spot.obj")
    mesh = trimesh.load(path, process=False)
    assert isinstance(mesh.visual, trimesh.visual.TextureVisuals)
    # cut three holes of two rings or so around vertices spread over the model
    centroids = mesh.triangles_center
    scale = np.mean(mesh.edges_unique_length)
    keep = np.ones(len(mesh.faces), dtype=bool)
    for seed in (100, 1700, 2600):
        keep &= np.linalg.norm(centroids - mesh.vertices[mesh.faces[seed, 0]], axis=1) > 2.5 * scale
    holed = trimesh.Trimesh(mesh.vertices, mesh.faces[keep], visual=trimesh.visual.TextureVisuals(
        uv=mesh.visual.uv, material=mesh.visual.material), process=False)
    holed.remove_unreferenced_vertices()
    n, m = len(holed.vertices), len(holed.faces)
    filled, report = hf.fill_holes(holed)
    assert report.filled == 3
    assert isinstance(filled.visual, trimesh.visual.TextureVisuals) and filled.visual.material is not None
    assert same_bits(np.asarray(filled.vertices[:n]), np.asarray(holed.vertices))
    assert same_bits(np.asarray(filled.visual.uv[:n]), np.asarray(holed.visual.uv))
    assert np.array_equal(filled.faces[:m], holed.faces)
    assert closed_after_welding(filled.vertices, filled.faces)
    new_uv = np.asarray(filled.visual.uv[n:])
    charted = np.all(np.isfinite(new_uv), axis=1)
    dropped = [d for d in report.attributes.dropped if "texture seam" in d]
    # a patch inside one chart: coordinates within the range of its loop's
    assert np.any(charted)
    assert np.all((new_uv[charted] >= -1e-12) & (new_uv[charted] <= 1 + 1e-12))
    assert bool(dropped) == (not np.all(charted))


def test_cli_fill_and_clean_keep_colours_of_a_ply_file(tmp_path):
    """Tried as a user would: a binary PLY with per-vertex RGBA colours through
    ``holefill fill`` and ``holefill clean`` keeps every original colour bit for bit and
    gives the new vertices interpolated ones."""
    import json

    from holefill_rs import cli, io

    v, f = sphere_with_holes([(0, 1, 1), (1, 0, 0)], radius=0.25)
    colours = np.c_[np.rint(255 * linear_colour(v)).astype(np.uint8), np.full(len(v), 200, np.uint8)]
    source = tmp_path / "col.ply"
    io.save_mesh(source, v, f, attributes=Attributes(vertex={"color": colours}))
    out, report = tmp_path / "out.ply", tmp_path / "fill.json"
    assert cli.main(["fill", str(source), "-o", str(out), "--report", str(report), "-q"]) == 0
    vertices, faces, attrs = io.load_mesh(out, attributes=True)
    assert attrs.vertex["color"].dtype == np.uint8 and attrs.vertex["color"].shape == (len(vertices), 4)
    assert len(vertices) > len(v) and same_bits(attrs.vertex["color"][: len(v)], colours)
    data = json.loads(report.read_text())
    assert data["attributes"]["interpolated"] == ["vertex color (harmonic)"]
    cleaned = tmp_path / "clean.ply"
    assert cli.main(["clean", str(source), "-o", str(cleaned), "-q"]) == 0
    assert same_bits(io.load_mesh(cleaned, attributes=True)[2].vertex["color"], colours)


def test_per_vertex_uv_on_welded_seams_becomes_per_corner():
    # the two-chart sphere stored as a PLY stores it: vertices split along the seam, one
    # uv each; the fill's welding joins the split vertices, so the uvs become per corner
    v, f, attrs, chart = two_chart_sphere()
    f, attrs, chart = cut(v, f, attrs, chart, [(1, 0, 0), (0, 1, 0)], 0.3)
    pairs, split_faces = np.unique(np.c_[f.ravel(), attrs.face_texcoords.ravel()], axis=0, return_inverse=True)
    split_faces = split_faces.reshape(-1, 3)
    uv = attrs.texcoords[pairs[:, 1]]
    (out_v, out_f, out), report = hf.fill_holes((v[pairs[:, 0]], split_faces, Attributes(vertex={"uv": uv})))
    assert report.filled == 2 and report.clean.vertices_welded > 0
    assert "uv" not in out.vertex and report.attributes.carried[0].startswith("vertex uv (as per-corner")
    out.check(len(out_v), len(out_f))
    m = len(split_faces)
    # every original corner keeps its vertex's uv, bit for bit
    assert same_bits(out.texcoords[out.face_texcoords[:m]], uv[split_faces])
    inside = out_v[out_f[m:]].mean(axis=1)[:, 0] > 0.5
    assert np.all(out.face_texcoords[m:][inside] >= 0) and np.all(out.face_texcoords[m:][~inside] == -1)


def test_harmonic_interpolation_function():
    v, f = sphere_with_holes([(1, 0, 0)], radius=0.25)
    (out_v, out_f), _ = hf.fill_holes((v, f))
    fixed = np.arange(len(out_v)) < len(v)
    values = np.where(fixed, out_v[:, 2], np.nan)
    result = hf.harmonic_interpolation((out_v, out_f), fixed, values)
    assert result.shape == values.shape and same_bits(result[fixed], values[fixed])
    assert np.all(np.isfinite(result)) and result[~fixed].min() >= values[fixed].min()
    two = hf.harmonic_interpolation((out_v, out_f), fixed, np.c_[values, 2 * values])
    assert np.allclose(two[:, 1], 2 * result)
    with pytest.raises(hf.MeshError, match="boolean"):
        hf.harmonic_interpolation((out_v, out_f), fixed.astype(int), values)
    with pytest.raises(hf.MeshError, match="shape"):
        hf.harmonic_interpolation((out_v, out_f), fixed, values[:-1])
    with pytest.raises(hf.MeshError, match="no path"):
        hf.harmonic_interpolation((out_v, out_f), np.zeros(len(out_v), dtype=bool), values)


def test_repair_keeps_colours_of_kept_vertices_and_colours_new_ones(tmp_path):
    """``repair`` on a coloured mesh with a planted intersection (two spheres, one pushed
    into the other): every kept vertex keeps its colour bit for bit, every kept face its
    value, and the new vertices get interpolated colours; also through ``holefill repair``."""
    from holefill_rs import cli, io

    v1, f1 = sphere_with_holes([], subdivisions=3)
    v2 = v1 * 0.6 + [0.9, 0.0, 0.0]
    v, f = np.r_[v1, v2], np.r_[f1, f1 + len(v1)]
    colour = lambda p: 255 * (0.5 + 0.25 * p @ DIRECTIONS.T)  # noqa: E731 (in [0, 255] on both spheres)
    colours = np.c_[np.rint(colour(v)).astype(np.uint8), np.full(len(v), 255, np.uint8)]
    face_id = np.arange(len(f), dtype=np.int32)
    attrs = Attributes(vertex={"color": colours}, face={"id": face_id})
    (out_v, out_f, out), report = hf.repair((v, f, attrs))
    assert report.is_clean and report.faces_removed > 0, report.left
    out.check(len(out_v), len(out_f))
    kept = report.vertex_map >= 0
    assert kept.any() and (~kept).any()
    assert np.array_equal(out_v[kept], v[report.vertex_map[kept]])
    assert same_bits(out.vertex["color"][kept], colours[report.vertex_map[kept]])
    # a kept face keeps its value: the id of the input face it is
    original = report.face_map >= 0
    assert same_bits(out.face["id"][original], face_id[report.face_map[original]])
    assert np.array_equal(np.sort(report.vertex_map[out_f[original]], axis=1),
                          np.sort(f[report.face_map[original]], axis=1))
    # new vertices: colours between the loop's (the maximum principle of the harmonic
    # interpolation, within the rounding to uint8), and on average close to the linear
    # colour (not everywhere: the removed region may be wide, and a linear colour of the
    # position is not harmonic on a curved surface)
    new = ~kept
    rgb = out.vertex["color"][:, :3].astype(float)
    touching = out_f[new[out_f].any(axis=1)].ravel()
    loop = np.unique(touching[kept[touching]])
    assert loop.size >= 3
    assert np.all(rgb[new] >= rgb[loop].min(axis=0) - 1) and np.all(rgb[new] <= rgb[loop].max(axis=0) + 1)
    assert np.mean(np.abs(rgb[new] - colour(out_v[new]))) < 0.1 * 255
    assert "vertex color (harmonic)" in report.attributes.interpolated
    # the command keeps them in the file
    source, target = tmp_path / "two.ply", tmp_path / "solid.ply"
    io.save_mesh(source, v, f, attributes=Attributes(vertex={"color": colours}))
    assert cli.main(["repair", str(source), "-o", str(target), "-q"]) == 0
    rv, rf, ra = io.load_mesh(target, attributes=True)
    assert len(ra.vertex["color"]) == len(rv) and ra.vertex["color"].dtype == np.uint8
