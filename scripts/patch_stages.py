#!/usr/bin/env python3
"""Which stage of the patch holds the fill-accuracy gap between holefill's thin plate and
CGAL's ``triangulate_refine_and_fair_hole`` (docs/FIDELITY.md, "The patch itself").

On each cut hole (the benchmark's cutter and seeds, as ``holefill_rs.bench.fidelity``) the
stages are swapped between the two tools and every combination is scored by the same
two-sided Chamfer distance (×1e-3 of the diagonal, 2048 samples):

- ``cgal``: CGAL triangulate_refine_and_fair_hole (minimum-weight triangulation, Liepa's
  refinement, fairing), defaults;
- ``cgal_tr``: CGAL triangulate_and_refine_hole, not faired;
- ``cgal_tr+tp1`` / ``+tp2``: that patch faired by the thin plate written here (the whole
  mesh's unclamped cotangent Laplacian and mixed Voronoi areas from holefill's
  ``laplacian_triplets`` / ``voronoi_areas``, ``L M⁻¹ L x = 0`` at the new vertices), with the
  weights of the patch as given (1 solve) or of the first solve's surface (2 solves, as
  holefill's fairing);
- ``hf_bi``: holefill ``fair="biharmonic"``; ``hf_refined``: holefill refined, not faired;
  ``hf_refined+tp1`` / ``+tp2``: that patch faired as above; ``hf_refined+cgal_fair``:
  faired by CGAL's ``fair()``; ``hf_mw_*``: the same with ``method="minweight"``.

Also per patch: new vertices, mean patch edge length, and the mean distance of the removed
surface's samples to the patch near the loop (within 0.35 of the farthest sample's distance
to the loop) and in the middle. CGAL (its SWIG bindings) and scipy must be installed.

    python scripts/patch_stages.py --models armadillo spot --ratios 0.005 0.1 --seeds 2 > stages.jsonl
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile

import numpy as np


def _polyhedron(v, f):
    from CGAL.CGAL_Polyhedron_3 import Polyhedron_3

    from holefill_rs.bench.peers import _quiet_fds, _write_off

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "mesh.off")
        _write_off(path, v, f)
        with _quiet_fds():
            return Polyhedron_3(path)


def cgal_patch(v, f, fair: bool):
    """CGAL's triangulate(_refine_and_fair)_hole on every loop: vertices, faces, new-vertex mask."""
    from CGAL import CGAL_Polygon_mesh_processing as pmp

    from holefill_rs.bench.peers import _quiet_fds, cgal_arrays, cgal_border_loops

    poly = _polyhedron(v, f)
    new = []
    with _quiet_fds():
        for h in cgal_border_loops(poly):
            facets, verts = [], []
            if fair:
                pmp.triangulate_refine_and_fair_hole(poly, h, facets, verts)
            else:
                pmp.triangulate_and_refine_hole(poly, h, facets, verts)
            new.extend(verts)
    vo, fo = cgal_arrays(poly)
    mask = np.zeros(len(vo), dtype=bool)
    mask[[vh.id() for vh in new]] = True
    return vo, fo, mask


def cgal_fair(v, f, mask):
    """CGAL's ``fair()`` of the masked vertices (defaults)."""
    from CGAL import CGAL_Polygon_mesh_processing as pmp

    from holefill_rs.bench.peers import _quiet_fds, cgal_arrays

    poly = _polyhedron(v, f)
    handles = list(poly.vertices())
    with _quiet_fds():
        pmp.fair(poly, [handles[i] for i in np.nonzero(mask)[0]])
    return cgal_arrays(poly)


def thin_plate(v, f, mask, solves: int):
    """``L M⁻¹ L x = 0`` at the masked vertices, the rest fixed; the weights of each solve are
    those of the surface the one before made (the first, of ``v``)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spl

    from holefill_rs import _core

    near = mask.copy()
    for _ in range(3):  # the faces within three rings of the patch hold every row that matters
        near[f[near[f].any(axis=1)].ravel()] = True
    sub = f[near[f].any(axis=1)]
    used = np.unique(sub)
    remap = np.full(len(v), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    sf, free = remap[sub], mask[used]
    y = v[used].copy()
    for _ in range(solves):
        r, c, w = _core.laplacian_triplets(y, sf)
        lap = sp.csr_matrix((w, (r, c)), shape=(len(y), len(y)))
        inv_mass = sp.diags(1.0 / np.asarray(_core.voronoi_areas(y, sf)))
        a = (lap @ inv_mass @ lap).tocsr()
        y[free] = spl.spsolve(a[free][:, free].tocsc(), -(a[free][:, ~free] @ y[~free]))
    out = v.copy()
    out[used] = y
    return out


def patch_stats(case, v, f, mask):
    """New vertices, mean patch edge length, mean distance of the removed surface to the patch
    near the loop and in the middle (×1e-3 of the diagonal; a sample within 0.35 of the
    largest distance to the loop counts as near)."""
    from scipy.spatial import cKDTree

    from holefill_rs.bench.metrics import sample_surface

    diag = float(np.linalg.norm(case.vertices.max(0) - case.vertices.min(0)))
    pf = f[mask[f].any(axis=1)]
    e = np.concatenate([pf[:, [0, 1]], pf[:, [1, 2]], pf[:, [2, 0]]])
    truth = sample_surface(case.vertices, case.removed, 4000, seed=2)
    d = cKDTree(sample_surface(v, pf, 20000, seed=1)).query(truth)[0]
    kept = np.zeros(len(case.vertices), dtype=bool)
    kept[case.faces.ravel()] = True
    loop = np.unique(case.removed.ravel()[kept[case.removed.ravel()]])
    to_loop = cKDTree(case.vertices[loop]).query(truth)[0]
    near = to_loop < 0.35 * to_loop.max()
    return dict(new_vertices=int(mask.sum()), edge=float(np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1).mean()),
                near=1e3 * float(d[near].mean()) / diag, middle=1e3 * float(d[~near].mean()) / diag)


def stages(case):
    """Every stage combination of one case: ``{name: {chamfer, new_vertices, edge, near, middle}}``."""
    import holefill_rs as hf
    from holefill_rs.bench.fidelity import chamfer_of

    n = int(case.faces.max()) + 1
    v, f = case.vertices[:n], case.faces
    out = {}

    def score(name, vo, fo, mask):
        out[name] = dict(chamfer=chamfer_of(case, vo, fo, 2048)["chamfer"], **patch_stats(case, vo, fo, mask))

    score("cgal", *cgal_patch(v, f, fair=True))
    vo, fo, mask = cgal_patch(v, f, fair=False)
    score("cgal_tr", vo, fo, mask)
    for solves in (1, 2):
        score(f"cgal_tr+tp{solves}", thin_plate(vo, fo, mask, solves), fo, mask)
    for method, tag in (("auto", "hf"), ("minweight", "hf_mw")):
        (vo, fo), _ = hf.fill_holes((v, f), method=method, fair="biharmonic")
        mask = np.arange(len(vo)) >= n
        score(f"{tag}_bi", vo, fo, mask)
        (vo, fo), _ = hf.fill_holes((v, f), method=method, fair="none")
        mask = np.arange(len(vo)) >= n
        score(f"{tag}_refined", vo, fo, mask)
        for solves in (1, 2):
            score(f"{tag}_refined+tp{solves}", thin_plate(vo, fo, mask, solves), fo, mask)
        if method == "auto":
            vf, ff = cgal_fair(vo, fo, mask)
            score(f"{tag}_refined+cgal_fair", vf, ff, np.arange(len(vf)) >= n)
    return out


def main() -> int:
    """The command line: one JSON line per case on stdout."""
    from holefill_rs.bench.cases import case_seed, cut_case
    from holefill_rs.bench.meshes import default_models_dir, load_model

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--models", nargs="+", default=["armadillo", "armadillo-noisy", "spot"])
    p.add_argument("--ratios", nargs="+", type=float, default=[0.005, 0.01, 0.1])
    p.add_argument("--seeds", type=int, default=2)
    a = p.parse_args()
    for model in a.models:
        v, f = load_model(model, default_models_dir())
        for ratio in a.ratios:
            for s in range(a.seeds):
                seed = case_seed(ratio, s)
                case = cut_case(model, v, f, ratio, seed)
                print(json.dumps(dict(model=model, ratio=ratio, seed=seed, stages=stages(case))), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
