"""Training and evaluation patches for learned completion (Ren et al. 2022, Sec. 3.1).

A *patch* is ``n`` points spread uniformly (farthest-point sampling of a dense surface
sample) over a connected piece of a closed surface; a *hole* removes the ``ratio * n``
points nearest a centre near the patch's middle. The complete patch is stored in
farthest-point order, so its prefixes of ``n``, ``n/2`` and ``n/4`` points are the ground
truths of the three scales; the inputs P1, P2, P3 (``n/2``, ``n/4``, ``n/8`` points) are
random subsets of the holed patch, drawn anew for every batch (the paper's random
selection).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, List, Sequence, Tuple

import numpy as np

from .. import _core
from ..errors import MeshError

#: missing ratios of the training holes (the paper's 3 % to 15 %)
HOLE_RATIOS = (0.03, 0.15)
#: a patch covers this share of its surface's area (drawn log-uniformly per patch)
PATCH_AREA_SHARE = (0.01, 0.08)
MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off")


def sample_surface(vertices: np.ndarray, faces: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` points uniformly distributed by area over the triangles."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    if not np.isfinite(area).all() or area.sum() <= 0:
        raise MeshError("the mesh has no area to sample")
    tri = rng.choice(len(faces), size=count, p=area / area.sum())
    u, v = rng.random((2, count))
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    return a[tri] + u[:, None] * (b[tri] - a[tri]) + v[:, None] * (c[tri] - a[tri])


def _grid_mesh(points: np.ndarray, wrap_u: bool, wrap_v: bool) -> Tuple[np.ndarray, np.ndarray]:
    """Triangles of a ``(nu, nv, 3)`` parameter grid, closed across wrapped directions."""
    nu, nv, _ = points.shape
    idx = np.arange(nu * nv).reshape(nu, nv)
    iu = np.arange(nu if wrap_u else nu - 1)
    iv = np.arange(nv if wrap_v else nv - 1)
    a = idx[iu[:, None], iv[None, :]]
    b = idx[(iu[:, None] + 1) % nu, iv[None, :]]
    c = idx[(iu[:, None] + 1) % nu, (iv[None, :] + 1) % nv]
    d = idx[iu[:, None], (iv[None, :] + 1) % nv]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return points.reshape(-1, 3), faces


def generated_shape(kind: str, rng: np.random.Generator) -> Tuple[np.ndarray, np.ndarray]:
    """A random closed or periodic surface of ``kind`` (``sphere``, ``ellipsoid``, ``torus``,
    ``superquadric``, ``bumpy``, ``waves``) as a fine triangle mesh."""
    u = np.linspace(0, 2 * np.pi, 160, endpoint=False)
    v = np.linspace(1e-3, np.pi - 1e-3, 80)
    U, V = np.meshgrid(u, v, indexing="ij")
    if kind == "torus":
        R, r = 1.0, rng.uniform(0.25, 0.6)
        V2 = np.linspace(0, 2 * np.pi, 80, endpoint=False)[None, :].repeat(160, 0)
        p = np.stack([(R + r * np.cos(V2)) * np.cos(U), (R + r * np.cos(V2)) * np.sin(U), r * np.sin(V2)], -1)
        return _grid_mesh(p, True, True)
    if kind == "waves":
        x = np.linspace(-1, 1, 120)
        X, Y = np.meshgrid(x, x, indexing="ij")
        fx, fy = rng.uniform(1, 4, 2)
        z = rng.uniform(0.05, 0.25) * np.sin(fx * np.pi * X + rng.uniform(0, 6)) * np.cos(fy * np.pi * Y)
        return _grid_mesh(np.stack([X, Y, z], -1), False, False)
    direction = np.stack([np.sin(V) * np.cos(U), np.sin(V) * np.sin(U), np.cos(V)], -1)
    if kind == "sphere":
        radius = np.ones_like(U)
    elif kind == "ellipsoid":
        axes = rng.uniform(0.4, 1.0, 3)
        p = direction * axes
        return _grid_mesh(p, True, False)
    elif kind == "superquadric":
        e = rng.uniform(0.3, 1.6)
        f = lambda w: np.sign(w) * np.abs(w) ** e  # noqa: E731
        p = np.stack([f(np.sin(V)) * f(np.cos(U)), f(np.sin(V)) * f(np.sin(U)), f(np.cos(V))], -1)
        return _grid_mesh(p, True, False)
    elif kind == "bumpy":
        k1, k2 = rng.integers(2, 7, 2)
        radius = 1 + rng.uniform(0.03, 0.15) * np.sin(k1 * U) * np.sin(k2 * V)
    else:
        raise MeshError(f"unknown generated shape '{kind}'")
    return _grid_mesh(direction * radius[..., None], True, False)


GENERATED_KINDS = ("sphere", "ellipsoid", "torus", "superquadric", "bumpy", "waves")


def patches_of_surface(dense: np.ndarray, count: int, n: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` complete patches ``(count, n, 3)`` of the dense surface sample ``dense``,
    each in farthest-point order around a random centre."""
    out = np.empty((count, n, 3))
    for k in range(count):
        share = np.exp(rng.uniform(*np.log(PATCH_AREA_SHARE)))
        region = max(int(share * len(dense)), 2 * n)
        centre = dense[rng.integers(len(dense))]
        d = np.einsum("ij,ij->i", dense - centre, dense - centre)
        nearest = np.argpartition(d, region - 1)[:region]
        points = np.ascontiguousarray(dense[nearest])
        order = _core.farthest_point_sampling(points, n, int(rng.integers(region)))
        out[k] = points[order]
    return out


def hole_mask(patch: np.ndarray, ratio: float, rng: np.random.Generator) -> np.ndarray:
    """Boolean ``(n,)``: the ``ratio * n`` points nearest a centre drawn among the quarter of
    the points nearest the patch's centroid."""
    n = len(patch)
    middle = np.argsort(np.linalg.norm(patch - patch.mean(0), axis=1))[: max(n // 4, 1)]
    centre = patch[rng.choice(middle)]
    missing = np.zeros(n, dtype=bool)
    missing[np.argsort(np.linalg.norm(patch - centre, axis=1))[: max(int(round(ratio * n)), 1)]] = True
    return missing


@dataclass
class PatchSet:
    """Complete patches in farthest-point order and their holes."""

    complete: np.ndarray   # (m, n, 3) float32
    missing: np.ndarray    # (m, n) bool
    source: List[str]      # per patch, the model or generated shape it came from

    def save(self, path: Path) -> None:
        """Writes the patches to ``path`` (compressed ``.npz``)."""
        np.savez_compressed(path, complete=self.complete, missing=self.missing, source=np.array(self.source))

    @classmethod
    def load(cls, path: Path) -> "PatchSet":
        """The patches :meth:`save` wrote to ``path``."""
        with np.load(path) as z:
            return cls(z["complete"], z["missing"], [str(s) for s in z["source"]])


def mesh_files(folder: Path, only: Sequence[str] = ()) -> List[Path]:
    """The mesh files of ``folder`` (by suffix), restricted to the stems in ``only`` if given."""
    if not folder.is_dir():
        raise MeshError(f"training data folder '{folder}' does not exist")
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in MESH_SUFFIXES)
    if only:
        missing = sorted(set(only) - {p.stem for p in files})
        if missing:
            raise MeshError(f"no mesh named {', '.join(missing)} in '{folder}'")
        files = [p for p in files if p.stem in only]
    return files


def make_patch_set(surfaces: Iterable[Tuple[str, np.ndarray, np.ndarray]], patches_per_surface: int, n: int,
                   seed: int, ratios: Tuple[float, float] = HOLE_RATIOS, dense_points: int = 60_000) -> PatchSet:
    """Patches with holes (missing ratio uniform in ``ratios``) from named ``(name, vertices,
    faces)`` surfaces; the same seed gives the same set."""
    rng = np.random.default_rng(seed)
    complete, missing, source = [], [], []
    for name, vertices, faces in surfaces:
        dense = sample_surface(np.asarray(vertices, float), np.asarray(faces), dense_points, rng)
        for patch in patches_of_surface(dense, patches_per_surface, n, rng):
            complete.append(patch.astype(np.float32))
            missing.append(hole_mask(patch, rng.uniform(*ratios), rng))
            source.append(name)
    if not complete:
        raise MeshError("no training surfaces")
    return PatchSet(np.stack(complete), np.stack(missing), source)


def training_surfaces(files: Sequence[Path], generated: int, seed: int):
    """``(name, vertices, faces)`` of the mesh files, then of ``generated`` random shapes."""
    from ..io import load_mesh

    for path in files:
        vertices, faces = load_mesh(path)
        yield path.stem, vertices, faces
    rng = np.random.default_rng(seed + 1)
    for k in range(generated):
        kind = GENERATED_KINDS[k % len(GENERATED_KINDS)]
        vertices, faces = generated_shape(kind, rng)
        yield f"generated-{kind}-{k}", vertices, faces


def training_and_validation(files: Sequence[Path], generated: int, patches_per_mesh: int, patches_per_shape: int,
                            n: int, seed: int) -> Tuple[PatchSet, PatchSet, int]:
    """The patches of a training run (``holefill learn train``): ``patches_per_mesh`` from
    each mesh file and ``patches_per_shape`` from each of ``generated`` generated shapes,
    of ``n`` points, split at random into training and validation (a twentieth):
    ``(training, validation, generated shapes used)``."""
    surfaces = list(training_surfaces(files, generated, seed))
    meshes = [s for s in surfaces if not s[0].startswith("generated-")]
    shapes = [s for s in surfaces if s[0].startswith("generated-")]
    patches = make_patch_set(meshes, patches_per_mesh, n, seed)
    if shapes:
        extra = make_patch_set(shapes, patches_per_shape, n, seed + 2)
        patches = PatchSet(np.concatenate([patches.complete, extra.complete]),
                           np.concatenate([patches.missing, extra.missing]), patches.source + extra.source)
    order = np.random.default_rng(seed).permutation(len(patches.complete))
    cut = max(len(order) // 20, 1)
    pick = lambda idx: PatchSet(patches.complete[idx], patches.missing[idx], [patches.source[i] for i in idx])  # noqa: E731
    return pick(order[cut:]), pick(order[:cut]), len(shapes)


def random_rotations(count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` uniformly random rotation matrices (QR of Gaussian matrices)."""
    q, r = np.linalg.qr(rng.standard_normal((count, 3, 3)))
    q = q * np.sign(np.diagonal(r, axis1=1, axis2=2))[:, None, :]
    det = np.linalg.det(q)
    q[det < 0, :, 0] *= -1
    return q


def normalise(points: np.ndarray) -> Tuple[np.ndarray, np.ndarray, float]:
    """``points`` moved to their centroid and scaled into the unit sphere: ``(normalised,
    centre, scale)`` with ``points = normalised * scale + centre``."""
    centre = points.mean(0)
    scale = float(np.linalg.norm(points - centre, axis=1).max())
    if not scale > 0:
        raise MeshError("the points are all at one position")
    return (points - centre) / scale, centre, scale


def training_batch(patches: PatchSet, index: np.ndarray, rng: np.random.Generator):
    """Inputs and ground truths of the three scales for the patches ``index``:
    ``([P1, P2, P3], [GT1, GT2, GT3])`` float32 arrays ``(b, n/2^(k+1), 3)`` and
    ``(b, n/2^k, 3)``, each patch rotated at random and normalised by its holed points."""
    n = patches.complete.shape[1]
    rotations = random_rotations(len(index), rng)
    inputs = [np.empty((len(index), n // 2 ** (k + 1), 3), np.float32) for k in range(3)]
    truths = [np.empty((len(index), n // 2 ** k, 3), np.float32) for k in range(3)]
    for row, (i, rotation) in enumerate(zip(index, rotations)):
        complete = patches.complete[i] @ rotation.T
        holed = complete[~patches.missing[i]]
        _, centre, scale = normalise(holed)
        complete = (complete - centre) / scale
        holed = (holed - centre) / scale
        current = holed
        for k in range(3):
            current = current[rng.choice(len(current), n // 2 ** (k + 1), replace=False)]
            inputs[k][row] = current
            truths[k][row] = complete[: n // 2 ** k]
    return inputs, truths
