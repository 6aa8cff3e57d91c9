//! The intersection queries of the fill stage and of repair: the self-intersections of a
//! mesh, the conflicts of a patch with itself and with the mesh around it, and segments
//! through the mesh.

use glam::DVec3;
use rayon::prelude::*;

use super::bvh::{Aabb, Bvh};
use super::index::TriangleIndex;
use super::predicates::{drop_axis, orient2d_sign, orient3d_sign};
use super::triangles::{segment_meets_triangle, triangles_intersect_shared};

/// Pairs `(f, g)`, `f < g`, of faces of `mesh` that intersect beyond the vertices they
/// share (see [`triangles_intersect_shared`]), sorted. Faces that repeat a vertex are
/// skipped. O(n log n) for meshes without clustered intersections; parallel with rayon.
///
/// ```
/// use holefill::{intersect::self_intersections, Mesh};
/// // two triangles crossing each other
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0],
///          [0.5, 0.5, -1.0], [0.5, 0.5, 1.0], [3.0, 3.0, 0.0]],
///     vec![[0, 1, 2], [3, 4, 5]],
/// ).unwrap();
/// assert_eq!(self_intersections(&mesh), vec![(0, 1)]);
/// ```
pub fn self_intersections(mesh: &crate::Mesh) -> Vec<(u32, u32)> {
    let index = TriangleIndex::new(&mesh.positions, &mesh.triangles);
    (0..mesh.triangles.len() as u32)
        .into_par_iter()
        .flat_map_iter(|f| {
            let mut found = Vec::new();
            if let Some(bbox) = index.face_box(f) {
                let (pf, tf) = (index.points(f), index.triangle(f));
                index.query(&bbox, |g| {
                    if g > f
                        && triangles_intersect_shared(pf, tf, index.points(g), index.triangle(g))
                    {
                        found.push((f, g));
                    }
                });
                found.sort_unstable();
            }
            found
        })
        .collect()
}

/// Why a set of new triangles cannot be added to a mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Conflict {
    /// Two of the new triangles intersect.
    WithItself(usize, usize),
    /// A new triangle intersects a mesh face.
    WithMesh {
        /// The new triangle.
        triangle: usize,
        /// The mesh face.
        face: u32,
    },
}

/// Tests new triangles against each other and against the faces of `index` near them;
/// returns the first conflict (in triangle order; of the mesh faces a triangle meets, the
/// smallest id), `None` when there is none.
///
/// Vertex id `v` of a new triangle is `index`'s vertex `v` when `v < index.n_vertices()`,
/// and `extra[v - index.n_vertices()]` otherwise; shared ids are shared vertices. A face id
/// in `ignore_faces` (sorted) is not tested against.
pub fn patch_conflict(
    index: &TriangleIndex,
    extra: &[DVec3],
    triangles: &[[u32; 3]],
    ignore_faces: &[u32],
) -> Option<Conflict> {
    let n = index.n_vertices();
    let pos = |v: u32| {
        if (v as usize) < n {
            index.position(v)
        } else {
            extra[v as usize - n]
        }
    };
    let points: Vec<[DVec3; 3]> = triangles.iter().map(|t| t.map(pos)).collect();
    let boxes: Vec<Aabb> = points.iter().map(|p| Aabb::of_points(p)).collect();
    // against the mesh, then against itself; in parallel, reporting the first conflict in
    // triangle order so the answer does not depend on the thread count
    let with_mesh = (0..points.len()).into_par_iter().find_map_first(|k| {
        let mut hit = None;
        index.query(&boxes[k], |f| {
            if hit.is_none_or(|h| f < h)
                && ignore_faces.binary_search(&f).is_err()
                && triangles_intersect_shared(
                    points[k],
                    triangles[k],
                    index.points(f),
                    index.triangle(f),
                )
            {
                hit = Some(f);
            }
        });
        hit.map(|face| Conflict::WithMesh { triangle: k, face })
    });
    if with_mesh.is_some() {
        return with_mesh;
    }
    let bvh = Bvh::build(&boxes);
    (0..points.len()).into_par_iter().find_map_first(|k| {
        let mut hit = None;
        bvh.query(&boxes[k], &boxes, |j| {
            let j = j as usize;
            if j > k
                && hit.is_none_or(|h| j < h)
                && triangles_intersect_shared(points[k], triangles[k], points[j], triangles[j])
            {
                hit = Some(j);
            }
        });
        hit.map(|j| Conflict::WithItself(k, j))
    })
}

/// Whether the closed segment between vertices `a` and `b` of `index` passes through a
/// face of `index` other than at `a` or `b` themselves (faces that contain `a` or `b` are
/// tested beyond that vertex).
pub fn segment_crosses(index: &TriangleIndex, a: u32, b: u32) -> bool {
    !segment_crossings(index, a, b).is_empty()
}

/// The faces that the segment `a`–`b` passes through as [`segment_crosses`] tests it, in
/// increasing order.
pub fn segment_crossings(index: &TriangleIndex, a: u32, b: u32) -> Vec<u32> {
    let (pa, pb) = (index.position(a), index.position(b));
    let bbox = Aabb::of_points(&[pa, pb]);
    let mut crossed = Vec::new();
    index.query(&bbox, |f| {
        let t = index.triangle(f);
        let p = index.points(f);
        let has_a = t.contains(&a);
        let has_b = t.contains(&b);
        let crosses = match (has_a, has_b) {
            (false, false) => segment_meets_triangle(pa, pb, p),
            (true, true) => false,
            // the segment leaves a vertex of the face: it meets the face elsewhere only when
            // it meets the opposite edge, or runs inside the face's plane into its corner
            (true, false) | (false, true) => {
                let (from, to) = if has_a { (a, pb) } else { (b, pa) };
                let k = t.iter().position(|&v| v == from).unwrap_or(0);
                let (e1, e2) = (p[(k + 1) % 3], p[(k + 2) % 3]);
                let apex = p[k];
                if orient3d_sign(p[0], p[1], p[2], to) != 0 {
                    false
                } else {
                    let normal = (e1 - apex).cross(e2 - apex);
                    if normal == DVec3::ZERO {
                        false
                    } else {
                        let pr = drop_axis(normal);
                        let (o, x, y, q) = (pr(apex), pr(e1), pr(e2), pr(to));
                        // inside the corner's wedge (closed), or on it beyond the apex
                        let s1 = orient2d_sign(o, x, q);
                        let s2 = orient2d_sign(o, q, y);
                        let orientation = orient2d_sign(o, x, y);
                        (s1 * orientation >= 0 && s2 * orientation >= 0)
                            && !(s1 == 0 && s2 == 0)
                            && (q - o).dot((x - o) + (y - o)) > 0.0
                    }
                }
            }
        };
        if crosses {
            crossed.push(f);
        }
    });
    crossed.sort_unstable();
    crossed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_through_a_face() {
        let index = TriangleIndex::new(
            &[
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [0.0, 2.0, 0.0],
                [0.5, 0.5, -1.0],
                [0.5, 0.5, 1.0],
                [5.0, 5.0, 5.0],
            ],
            &[[0, 1, 2]],
        );
        assert!(segment_crosses(&index, 3, 4));
        assert!(!segment_crosses(&index, 4, 5));
        // from a vertex of the face, out of its plane: no crossing
        assert!(!segment_crosses(&index, 0, 4));
    }
}
