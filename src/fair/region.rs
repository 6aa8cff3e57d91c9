//! The region a fairing solves over: the patch and the mesh around its loop in one local
//! numbering, and the distances and areas on it.

use std::collections::{HashMap, HashSet};

use glam::DVec3;

use super::operators::{lumped_areas, merge_edges, Graph};
use crate::holes::Hole;
use crate::mesh::HalfEdgeMesh;
use crate::patch::{Declined, Patch};

/// The patch and the mesh around its loop, in one local numbering: the loop vertices
/// first (as in the patch), then the new vertices, then the mesh vertices of a zone around
/// the loop that [`choose_fairing`](super::choose_fairing) predicts, then the mesh vertices held fixed (the rings
/// that complete the Laplacians of the others).
pub(super) struct Region {
    pub(super) points: Vec<DVec3>,
    pub(super) triangles: Vec<[u32; 3]>,
    pub(super) n_loop: usize,
    pub(super) n_free: usize,
    pub(super) n_zone: usize,
    /// Whether each vertex has every one of its faces in the region, so that its Laplacian
    /// is the mesh's (loop and new vertices always count as complete).
    pub(super) complete: Vec<bool>,
}

impl Region {
    /// The patch with the mesh vertices `zone` (those of [`zone_around`] the loop) as its
    /// zone, and `rings` rings of mesh faces around the loop and the zone.
    pub(super) fn new(
        mesh: &HalfEdgeMesh,
        hole: &Hole,
        patch: &Patch,
        rings: usize,
        zone: &[u32],
    ) -> Result<Region, Declined> {
        patch.check_belongs_to(mesh, hole, "fairing")?;
        let nb = patch.boundary.len();
        if hole.half_edges.len() != nb {
            return Err(Declined::new(
                "fairing: the patch does not belong to this hole",
            ));
        }
        let n_free = patch.interior.len();
        let nv = nb + n_free;
        if patch
            .triangles
            .iter()
            .any(|t| t.iter().any(|&v| v as usize >= nv))
        {
            return Err(Declined::new(
                "fairing: a patch triangle refers to a missing vertex",
            ));
        }
        let mut points: Vec<DVec3> = patch.boundary.iter().map(|&v| mesh.position(v)).collect();
        points.extend(patch.interior.iter().map(|p| DVec3::from_array(*p)));
        let mut triangles = patch.triangles.clone();
        let mut complete = vec![true; nv];
        let mut n_zone = 0;
        let loop_vertices = if rings > 0 {
            loop_vertices(mesh, hole)?
        } else {
            Vec::new()
        };
        // nothing to solve for (a patch without new vertices, such as a 3-edge hole's
        // triangle): every caller stops there, so the zone and the rings are not gathered
        if rings > 0 && n_free > 0 {
            let mut index: HashMap<u32, u32> = patch
                .boundary
                .iter()
                .enumerate()
                .map(|(i, &v)| (v, i as u32))
                .collect();
            for &v in zone {
                index.entry(mesh.original_vertex(v)).or_insert_with(|| {
                    points.push(mesh.position(v));
                    complete.push(true);
                    points.len() as u32 - 1
                });
            }
            n_zone = points.len() - nv;
            // faces around the loop and the zone, then around the vertices of those
            // faces, ...
            let mut centres: Vec<u32> = loop_vertices.iter().chain(zone).copied().collect();
            let mut visited: HashSet<u32> = centres.iter().copied().collect();
            let mut faces: Vec<u32> = Vec::new();
            for ring in 0..rings {
                let first = faces.len();
                for &c in &centres {
                    faces.extend(mesh.outgoing_half_edges(c).filter_map(|e| mesh.face(e)));
                }
                let mut next = Vec::new();
                if ring + 1 < rings {
                    for &f in &faces[first..] {
                        next.extend(
                            mesh.face_vertices(f)
                                .into_iter()
                                .filter(|&v| visited.insert(v)),
                        );
                    }
                }
                centres = next;
            }
            faces.sort_unstable();
            faces.dedup();
            let mut outside: Vec<u32> = Vec::new();
            for &f in &faces {
                let t = mesh.face_vertices(f).map(|v| {
                    *index.entry(mesh.original_vertex(v)).or_insert_with(|| {
                        points.push(mesh.position(v));
                        complete.push(true);
                        outside.push(v);
                        points.len() as u32 - 1
                    })
                });
                triangles.push(t);
            }
            // a fixed vertex with a face outside the region has a Laplacian of its own
            for &v in &outside {
                let all_in = mesh
                    .outgoing_half_edges(v)
                    .filter_map(|e| mesh.face(e))
                    .all(|f| faces.binary_search(&f).is_ok());
                if !all_in {
                    complete[index[&mesh.original_vertex(v)] as usize] = false;
                }
            }
        }
        Ok(Region {
            points,
            triangles,
            n_loop: nb,
            n_free,
            n_zone,
            complete,
        })
    }

    pub(super) fn is_free(&self, v: u32) -> bool {
        (v as usize) >= self.n_loop && (v as usize) < self.n_loop + self.n_free
    }
}

/// The origins of the hole's half-edges in `mesh`, or [`Declined`] where the hole is not
/// one of this mesh's.
fn loop_vertices(mesh: &HalfEdgeMesh, hole: &Hole) -> Result<Vec<u32>, Declined> {
    let nh = mesh.n_half_edges() as u32;
    if hole.half_edges.iter().any(|&h| h >= nh) {
        return Err(Declined::new(
            "fairing: the hole does not belong to this mesh",
        ));
    }
    Ok(hole.half_edges.iter().map(|&h| mesh.origin(h)).collect())
}

/// The mesh vertices off the loop of `hole` within `radius` of it along mesh edges,
/// nearest first: the zone of a [`Region`].
pub(super) fn zone_around(mesh: &HalfEdgeMesh, hole: &Hole, radius: f64) -> Result<Vec<u32>, Declined> {
    Ok(vertices_within(mesh, &loop_vertices(mesh, hole)?, radius))
}

/// The mesh vertices other than `sources` within `radius` of them along mesh edges
/// (Dijkstra), nearest first.
fn vertices_within(mesh: &HalfEdgeMesh, sources: &[u32], radius: f64) -> Vec<u32> {
    if !(radius > 0.0) {
        return Vec::new();
    }
    let mut distance: HashMap<u32, f64> = sources.iter().map(|&v| (v, 0.0)).collect();
    let mut queue: std::collections::BinaryHeap<(std::cmp::Reverse<u64>, u32)> =
        sources.iter().map(|&v| (std::cmp::Reverse(0u64), v)).collect();
    let mut out = Vec::new();
    // non-negative distances order like their bit patterns
    while let Some((std::cmp::Reverse(bits), v)) = queue.pop() {
        let d = f64::from_bits(bits);
        if d > distance[&v] {
            continue;
        }
        if d > 0.0 {
            out.push(v);
        }
        for u in mesh.one_ring(v) {
            let du = d + (mesh.position(u) - mesh.position(v)).length();
            if du <= radius && distance.get(&u).is_none_or(|&old| du < old) {
                distance.insert(u, du);
                queue.push((std::cmp::Reverse(du.to_bits()), u));
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out.sort_by(|a, b| distance[a].total_cmp(&distance[b]).then(a.cmp(b)));
    out
}

/// The distance of each free vertex of the region to the nearest fixed one (loop or ring),
/// along the region's edges (Dijkstra).
pub(super) fn distance_to_fixed(region: &Region) -> Vec<f64> {
    let nv = region.points.len();
    let edges: Vec<(u32, u32, f64)> = region
        .triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]), 0.0)))
        .collect();
    let graph = Graph::new(nv, &merge_edges(edges, None));
    let mut distance = vec![f64::INFINITY; nv];
    let mut queue = std::collections::BinaryHeap::new();
    for v in (0..nv as u32).filter(|&v| !region.is_free(v)) {
        distance[v as usize] = 0.0;
        queue.push((std::cmp::Reverse(0u64), v));
    }
    // non-negative distances order like their bit patterns
    while let Some((std::cmp::Reverse(bits), v)) = queue.pop() {
        let d = f64::from_bits(bits);
        if d > distance[v as usize] {
            continue;
        }
        for (u, _) in graph.row(v) {
            let du = d + (region.points[u as usize] - region.points[v as usize]).length();
            if du < distance[u as usize] {
                distance[u as usize] = du;
                queue.push((std::cmp::Reverse(du.to_bits()), u));
            }
        }
    }
    distance[region.n_loop..region.n_loop + region.n_free].to_vec()
}

/// Mixed Voronoi area of every vertex of the region (over its own triangles).
pub(super) fn vertex_areas(region: &Region) -> Vec<f64> {
    lumped_areas(&region.points, &region.triangles)
}
