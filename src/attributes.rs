//! Values for the vertices that a fill adds, so that what a scan carries besides its
//! positions (colours, scalars, normals, texture coordinates) covers the patches too.
//!
//! - [`harmonic_interpolation`] gives the free vertices of a mesh the harmonic extension of
//!   values held at the fixed ones, any number of channels at once: `L u = 0` at the free
//!   vertices with the cotangent Laplacian of U. Pinkall, K. Polthier, *Computing discrete
//!   minimal surfaces and their conjugates*, Experimental Mathematics 2 (1993), clamped as
//!   the fairing clamps it ([`crate::fair`]), so every weight is positive: each value is a
//!   convex combination of the fixed values (no colour leaves the range of the loop's) and
//!   the system is symmetric positive definite (one sparse Cholesky factorisation for all
//!   channels).
//! - [`area_weighted_normals`] gives vertex normals from the geometry.
//! - [`patch_borders`] finds the patches among the faces appended to a mesh and, for each,
//!   the corners of the original faces along its loop: where a patch's texture
//!   coordinates or face values come from.

use crate::error::{Error, Result};
use crate::fair::{cotangent_edges, solve_spd, LowerColumns};
use crate::mesh::topology::{DisjointSets, WordMap};
use crate::mesh::Mesh;
use glam::DVec3;

/// Values at every vertex of `mesh`: `values` (row-major, `channels` per vertex) at the
/// vertices where `fixed` is true, unchanged bit for bit, and at the others the harmonic
/// extension of those values over the faces (see the [module](self)). The free values in
/// `values` are ignored. Only the faces with a free vertex enter the system, so the cost
/// is that of the free part (the patches of a fill), not of the mesh.
///
/// Fails when the lengths do not match, a fixed value that the free vertices see (on a face
/// with a free vertex) is not finite, or a free vertex has no path along the faces to a
/// fixed one (it would have no value).
///
/// ```
/// use holefill::{attributes::harmonic_interpolation, Mesh};
/// // a square fan around a centre vertex 4; the corners hold a linear function
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 2.0, 0.0], [0.0, 2.0, 0.0], [1.0, 1.0, 0.0]],
///     vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]],
/// ).unwrap();
/// let fixed = [true, true, true, true, false];
/// // two channels: x + y and a constant 7
/// let values = [0.0, 7.0, 2.0, 7.0, 4.0, 7.0, 2.0, 7.0, f64::NAN, f64::NAN];
/// let out = harmonic_interpolation(&mesh, &fixed, &values, 2).unwrap();
/// assert!((out[8] - 2.0).abs() < 1e-12 && (out[9] - 7.0).abs() < 1e-12);
/// assert_eq!(&out[..8], &values[..8]);
/// ```
pub fn harmonic_interpolation(
    mesh: &Mesh,
    fixed: &[bool],
    values: &[f64],
    channels: usize,
) -> Result<Vec<f64>> {
    let n = mesh.positions.len();
    let bad = |reason: String| Err(Error::Attributes(reason));
    if fixed.len() != n || values.len() != n * channels {
        return bad(format!(
            "interpolation needs {n} fixed flags and {n} x {channels} values, got {} and {}",
            fixed.len(),
            values.len()
        ));
    }
    let mut out = values.to_vec();
    // the free vertices in order, and the faces around them, in a local numbering
    let mut free_index = vec![u32::MAX; n];
    let mut free: Vec<u32> = Vec::new();
    for v in (0..n).filter(|&v| !fixed[v]) {
        free_index[v] = free.len() as u32;
        free.push(v as u32);
    }
    if free.is_empty() || channels == 0 {
        return Ok(out);
    }
    let mut local = vec![u32::MAX; n];
    let mut points: Vec<DVec3> = Vec::new();
    let mut global: Vec<u32> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    for t in mesh.triangles.iter().filter(|t| t.iter().any(|&v| !fixed[v as usize])) {
        triangles.push(t.map(|v| {
            if local[v as usize] == u32::MAX {
                local[v as usize] = points.len() as u32;
                points.push(mesh.point(v));
                global.push(v);
            }
            local[v as usize]
        }));
    }
    let row = |v: usize| &values[v * channels..(v + 1) * channels];
    if let Some(&v) = global.iter().find(|&&v| fixed[v as usize] && row(v as usize).iter().any(|x| !x.is_finite())) {
        return bad(format!("vertex {v} holds a non-finite value"));
    }
    let edges = cotangent_edges(&points, &triangles, true);
    // each free vertex must reach a fixed one, or its row block is singular
    let mut reaches = DisjointSets::new(points.len() + 1);
    let anchor = points.len() as u32;
    for &(i, j, _) in &edges {
        reaches.union(i, j);
    }
    for (l, &g) in global.iter().enumerate() {
        if fixed[g as usize] {
            reaches.union(l as u32, anchor);
        }
    }
    let root = reaches.find(anchor);
    let stranded = free
        .iter()
        .filter(|&&v| local[v as usize] == u32::MAX || reaches.find(local[v as usize]) != root)
        .count();
    if stranded > 0 {
        return bad(format!(
            "{stranded} vertex(es) without a value have no path along the faces to a vertex with one"
        ));
    }
    let nf = free.len();
    let mut diagonal = vec![0.0; nf];
    let mut below: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nf];
    let mut b = vec![0.0; nf * channels];
    for &(i, j, w) in &edges {
        let (gi, gj) = (global[i as usize] as usize, global[j as usize] as usize);
        let (fi, fj) = (free_index[gi], free_index[gj]);
        for (f, other) in [(fi, gj), (fj, gi)] {
            if f == u32::MAX {
                continue;
            }
            diagonal[f as usize] += w;
            if fixed[other] {
                for c in 0..channels {
                    b[c * nf + f as usize] += w * values[other * channels + c];
                }
            }
        }
        if fi != u32::MAX && fj != u32::MAX {
            let (lo, hi) = (fi.min(fj) as usize, fi.max(fj) as usize);
            below[lo].push((hi, -w));
        }
    }
    let mut a = LowerColumns::with_capacity(nf, nf + edges.len());
    for (col, rows) in below.iter().enumerate() {
        a.push(col, diagonal[col]);
        for &(row, w) in rows {
            a.push(row, w);
        }
        a.end_column();
    }
    solve_spd(&a, &mut b)
        .map_err(|d| Error::Attributes(format!("interpolation failed: {}", d.reason)))?;
    for (f, &v) in free.iter().enumerate() {
        for c in 0..channels {
            out[v as usize * channels + c] = b[c * nf + f];
        }
    }
    Ok(out)
}

/// The unit normal of every vertex of `mesh`: the sum of its faces' normals weighted by
/// their areas (the cross products of their edges), normalised; `[0, 0, 0]` for a vertex
/// without a face of non-zero area.
///
/// ```
/// use holefill::{attributes::area_weighted_normals, Mesh};
/// let mesh = Mesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]]).unwrap();
/// assert_eq!(area_weighted_normals(&mesh)[0], [0.0, 0.0, 1.0]);
/// ```
pub fn area_weighted_normals(mesh: &Mesh) -> Vec<[f64; 3]> {
    let mut sum = vec![DVec3::ZERO; mesh.positions.len()];
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|v| mesh.point(v));
        let weighted = (b - a).cross(c - a);
        for &v in t {
            sum[v as usize] += weighted;
        }
    }
    sum.iter().map(|s| s.normalize_or_zero().to_array()).collect()
}

/// The patches among the faces appended to a mesh, and where each meets the mesh.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct PatchBorders {
    /// The patch of each appended face (faces `original_faces..`), numbered in the order
    /// of their first face.
    pub face_patch: Vec<u32>,
    /// `(patch, vertex, corner)` for each corner of an original face that lies at a loop
    /// vertex of a patch, at an end of a loop edge (an edge that the patch shares with that
    /// face); `corner` is `3 * face + k`. Sorted, without repeats.
    pub border: Vec<(u32, u32, u32)>,
}

/// The patches of a mesh whose first `original_faces` faces are the original surface and
/// whose other faces were appended by a fill: appended faces joined across shared edges
/// form one patch, and the border lists, for each patch, the original corners at the ends
/// of its loop edges (so that a patch's loop vertex can take the texture coordinates of
/// the faces beside it). Loop vertices are vertices below `original_vertices`.
///
/// ```
/// use holefill::{attributes::patch_borders, Mesh};
/// // a triangle (original) and one appended triangle across its edge 1-2
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
///     vec![[0, 1, 2], [2, 1, 3]],
/// ).unwrap();
/// let borders = patch_borders(&mesh, 4, 1).unwrap();
/// assert_eq!(borders.face_patch, vec![0]);
/// assert_eq!(borders.border, vec![(0, 1, 1), (0, 2, 2)]);
/// ```
pub fn patch_borders(mesh: &Mesh, original_vertices: usize, original_faces: usize) -> Result<PatchBorders> {
    let (n, m) = (mesh.positions.len(), mesh.triangles.len());
    if original_vertices > n || original_faces > m {
        return Err(Error::Attributes(format!(
            "{original_vertices} original vertices and {original_faces} original faces, but the mesh has {n} and {m}"
        )));
    }
    let appended = &mesh.triangles[original_faces..];
    let edge = |t: &[u32; 3], k: usize| {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        (a.min(b), a.max(b))
    };
    // patches: appended faces joined across shared edges
    let mut sets = DisjointSets::new(appended.len());
    let mut first_face: WordMap<(u32, u32), u32> = WordMap::default();
    let mut on_loop = vec![false; original_vertices];
    for (f, t) in appended.iter().enumerate() {
        for k in 0..3 {
            match first_face.entry(edge(t, k)) {
                std::collections::hash_map::Entry::Occupied(e) => sets.union(*e.get(), f as u32),
                std::collections::hash_map::Entry::Vacant(e) => {
                    e.insert(f as u32);
                }
            }
            if (t[k] as usize) < original_vertices {
                on_loop[t[k] as usize] = true;
            }
        }
    }
    let mut patch_of_root: WordMap<u32, u32> = WordMap::default();
    let face_patch: Vec<u32> = (0..appended.len() as u32)
        .map(|f| {
            let root = sets.find(f);
            let next = patch_of_root.len() as u32;
            *patch_of_root.entry(root).or_insert(next)
        })
        .collect();
    // original faces along the loops: an edge between two loop vertices that a patch has
    let mut border = Vec::new();
    for (f, t) in mesh.triangles[..original_faces].iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            if a >= original_vertices || b >= original_vertices || !on_loop[a] || !on_loop[b] {
                continue;
            }
            if let Some(&g) = first_face.get(&edge(t, k)) {
                let patch = face_patch[g as usize];
                border.push((patch, t[k], (3 * f + k) as u32));
                border.push((patch, t[(k + 1) % 3], (3 * f + (k + 1) % 3) as u32));
            }
        }
    }
    border.sort_unstable();
    border.dedup();
    Ok(PatchBorders { face_patch, border })
}
