//! Stitching: the patches appended to the mesh, after the conflicts between the patches of
//! neighbouring holes are resolved.

use glam::DVec3;

use super::context::Context;
use super::report::{HoleReport, HoleStatus};
use crate::intersect::{triangles_intersect_shared, Aabb, Bvh};
use crate::mesh::Mesh;
use crate::patch::Patch;

/// Appends the patches to `mesh`, each patch's new vertices after the mesh's; the room
/// for them is made once.
pub(super) fn stitch<'p>(mesh: &mut Mesh, patches: impl Iterator<Item = &'p Patch> + Clone) {
    let (vertices, triangles) = added_sizes(patches.clone());
    mesh.positions.reserve_exact(vertices);
    mesh.triangles.reserve_exact(triangles);
    for patch in patches {
        let base = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(&patch.interior);
        mesh.triangles
            .extend(patch.triangles.iter().map(|t| t.map(|v| patch.global_vertex(v, base))));
    }
}

/// The new vertices and triangles of the patches.
fn added_sizes<'p>(patches: impl Iterator<Item = &'p Patch>) -> (usize, usize) {
    patches.fold((0, 0), |(v, t), p| (v + p.interior.len(), t + p.triangles.len()))
}

/// The mesh followed by the patches ([`stitch`]), made in one allocation each for the
/// positions and the triangles (no copy of the mesh that then grows).
pub(super) fn stitched<'p>(mesh: &Mesh, patches: impl Iterator<Item = &'p Patch> + Clone) -> Mesh {
    let (vertices, triangles) = added_sizes(patches.clone());
    let mut out = Mesh {
        positions: Vec::with_capacity(mesh.positions.len() + vertices),
        triangles: Vec::with_capacity(mesh.triangles.len() + triangles),
    };
    out.positions.extend_from_slice(&mesh.positions);
    out.triangles.extend_from_slice(&mesh.triangles);
    stitch(&mut out, patches);
    out
}

/// The start of the reason of a hole whose patch intersects an earlier hole's patch.
pub(super) const PATCH_CONFLICT: &str = "patch intersects hole";
/// The start of the reason of a hole whose patch adds an edge an earlier hole's adds.
pub(super) const EDGE_CONFLICT: &str = "adds an edge that hole";

/// Drops the patches that conflict with a patch of higher priority: triangles that
/// intersect, or an edge between loop vertices that both add. Priority goes by `(round,
/// hole index)`, lower first (a patch of an earlier round was accepted before the later
/// ones were made), so the outcome does not depend on the thread count. Returns the holes
/// whose patches were dropped.
pub(super) fn resolve_cross_conflicts(
    ctx: &Context<'_>,
    patches: &mut [Option<Patch>],
    reports: &mut [HoleReport],
    round: &[u32],
) -> Vec<usize> {
    let before = |j: usize, k: usize| (round[j], j) < (round[k], k);
    let n_mesh = ctx.index.n_vertices() as u32;
    // global triangles and positions of every patch, with provisional ids for new vertices
    let mut owner: Vec<u32> = Vec::new();
    let mut tris: Vec<[u32; 3]> = Vec::new();
    let mut points: Vec<[DVec3; 3]> = Vec::new();
    let mut offset = n_mesh;
    let mut chords: Vec<(u32, u32, u32)> = Vec::new();
    for (k, p) in patches.iter().enumerate() {
        let Some(p) = p else { continue };
        let nb = p.boundary.len() as u32;
        let global = |v: u32| p.global_vertex(v, offset);
        let pos = |v: u32| {
            if v < nb {
                ctx.index.position(p.boundary[v as usize])
            } else {
                DVec3::from_array(p.interior[(v - nb) as usize])
            }
        };
        for t in &p.triangles {
            owner.push(k as u32);
            tris.push(t.map(global));
            points.push(t.map(pos));
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                if a < nb && b < nb && a < b && (a + 1) % nb != b && (b + 1) % nb != a {
                    let (x, y) = (p.boundary[a as usize], p.boundary[b as usize]);
                    chords.push((x.min(y), x.max(y), k as u32));
                }
            }
        }
        offset += p.interior.len() as u32;
    }
    if owner.is_empty() {
        return Vec::new();
    }
    let mut rejected = vec![None::<String>; patches.len()];
    chords.sort_unstable();
    for w in chords.windows(2) {
        if w[0].0 == w[1].0 && w[0].1 == w[1].1 && w[0].2 != w[1].2 {
            let (a, b) = (w[0].2 as usize, w[1].2 as usize);
            let (first, second) = if before(a, b) { (a, b) } else { (b, a) };
            rejected[second]
                .get_or_insert(format!("{EDGE_CONFLICT} {first}'s patch adds too"));
        }
    }
    // only the triangles of patches whose bounding boxes overlap another's can conflict
    let mut patch_box: Vec<Option<Aabb>> = vec![None; patches.len()];
    for (t, p) in points.iter().enumerate() {
        let b = Aabb::of_points(p);
        let pb = &mut patch_box[owner[t] as usize];
        *pb = Some(pb.map_or(b, |x| x.union(&b)));
    }
    // which patch boxes overlap another's, through a hierarchy over them (not every pair)
    let boxed: Vec<usize> = (0..patches.len()).filter(|&k| patch_box[k].is_some()).collect();
    let boxed_boxes: Vec<Aabb> = boxed.iter().filter_map(|&k| patch_box[k]).collect();
    let patch_bvh = Bvh::build(&boxed_boxes);
    let mut near = vec![false; patches.len()];
    for (i, &k) in boxed.iter().enumerate() {
        patch_bvh.query(&boxed_boxes[i], &boxed_boxes, |j| near[k] |= j as usize != i);
    }
    let candidates: Vec<usize> = (0..tris.len()).filter(|&t| near[owner[t] as usize]).collect();
    let boxes: Vec<Aabb> = candidates.iter().map(|&t| Aabb::of_points(&points[t])).collect();
    let bvh = Bvh::build(&boxes);
    for (i, &t) in candidates.iter().enumerate() {
        let k = owner[t] as usize;
        if rejected[k].is_some() {
            continue;
        }
        let mut hit = None;
        bvh.query(&boxes[i], &boxes, |u| {
            let u = candidates[u as usize];
            let j = owner[u] as usize;
            if hit.is_none()
                && before(j, k)
                && rejected[j].is_none()
                && triangles_intersect_shared(points[t], tris[t], points[u], tris[u])
            {
                hit = Some(j);
            }
        });
        if let Some(j) = hit {
            rejected[k] = Some(format!("{PATCH_CONFLICT} {j}'s patch"));
        }
    }
    let mut dropped = Vec::new();
    for (k, reason) in rejected.into_iter().enumerate() {
        if let Some(reason) = reason {
            dropped.push(k);
            patches[k] = None;
            let r = &mut reports[k];
            if let Some(last) = r.tried.last_mut() {
                last.declined = Some(reason.clone());
            }
            r.method = None;
            r.new_vertices = 0;
            r.new_faces = 0;
            r.status = HoleStatus::LeftOpen { reason };
        }
    }
    dropped
}
