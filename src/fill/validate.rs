//! Validation of a patch before it is used: its topology (an oriented disc on the loop
//! that adds no edge the mesh has), its placement (finite, no degenerate or folded
//! triangle) and its intersections with itself and the mesh.

use glam::DVec3;

use super::context::Context;
use crate::holes::Hole;
use crate::intersect::{patch_conflict, Conflict};
use crate::patch::{face_normal, Declined, Patch};

/// The start of the reason of a hole left open because a patch's triangle on one of its
/// loop edges would make that edge non-manifold or break its orientation: the half-edge
/// view made the edge a boundary edge only because the input is non-manifold or
/// inconsistently oriented there (two faces running it the same way), or the loop does
/// not run along an input edge at all.
pub const LOOP_EDGE_NOT_BOUNDARY: &str = "loop edge is not a boundary edge of the input";

/// Checks that a triangle on every edge `a → b` of `hole`'s loop keeps that edge as the
/// input left it: more mesh triangles run it `b → a` than `a → b` (the patch's triangle
/// pairs with one of them), and the edge does not have exactly two faces already (a third
/// would make it non-manifold). An edge with three or more faces in the input is
/// non-manifold already; a patch that pairs its odd face is allowed. The loops of a
/// non-manifold input (split by the half-edge view) may run along edges that have two
/// faces already.
pub(super) fn check_loop_edges(ctx: &Context<'_>, hole: &Hole) -> std::result::Result<(), Declined> {
    let n = hole.vertices.len();
    for i in 0..n {
        let (a, b) = (hole.vertices[i], hole.vertices[(i + 1) % n]);
        let (along, against) = ctx.adjacency.directed_faces(a, b);
        if against <= along || along + against == 2 {
            return Err(Declined::new(format!(
                "{LOOP_EDGE_NOT_BOUNDARY} (edge {a}-{b} has {along} face(s) running it the loop's way and {against} the other)"
            )));
        }
    }
    Ok(())
}

/// Why a patch failed validation, and the mesh face it hit if it intersects the mesh.
pub(super) struct Rejection {
    pub(super) declined: Declined,
    pub(super) mesh_face: Option<u32>,
}

impl From<Declined> for Rejection {
    fn from(declined: Declined) -> Rejection {
        Rejection {
            declined,
            mesh_face: None,
        }
    }
}

/// Largest dihedral angle (degrees) between a patch triangle and a neighbour that the
/// validation accepts; beyond it the surface folds back onto itself.
const MAX_FOLD_DEGREES: f64 = 175.0;

/// Checks that `patch` closes `hole` cleanly: indices in range, no degenerate triangle,
/// glued along the loop it forms a consistently oriented topological disc with no edge the
/// mesh already has, no fold, and it intersects neither itself nor the mesh.
pub(super) fn validate_patch(
    ctx: &Context<'_>,
    hole: &Hole,
    patch: &Patch,
) -> std::result::Result<(), Rejection> {
    let topology = PatchTopology::check(ctx, hole, patch)?;
    validate_placement(ctx, hole, patch, &topology)
}

/// The checks of [`validate_patch`] that depend on where the patch's new vertices are, for
/// a patch whose triangles passed [`PatchTopology::check`]: finite, no degenerate
/// triangle, no fold (the cheap checks first), then no intersection with itself or the
/// mesh.
pub(super) fn validate_placement(
    ctx: &Context<'_>,
    hole: &Hole,
    patch: &Patch,
    topology: &PatchTopology,
) -> std::result::Result<(), Rejection> {
    check_shape(ctx, hole, patch, topology)?;
    let n_mesh = ctx.index.n_vertices() as u32;
    let global = |v: u32| patch.global_vertex(v, n_mesh);
    let extra: Vec<DVec3> = patch
        .interior
        .iter()
        .map(|p| DVec3::from_array(*p))
        .collect();
    let triangles: Vec<[u32; 3]> = patch.triangles.iter().map(|t| t.map(global)).collect();
    let crossable = ctx
        .pierced
        .get(&hole.half_edges[0])
        .map_or(&[][..], |p| &p.crossable[..]);
    match patch_conflict(&ctx.index, &extra, &triangles, crossable) {
        None => Ok(()),
        Some(Conflict::WithMesh { face, .. }) => Err(Rejection {
            declined: Declined::new(format!("patch intersects mesh face {face}")),
            mesh_face: Some(face),
        }),
        Some(Conflict::WithItself(..)) => Err(Declined::new("patch intersects itself").into()),
    }
}

/// The checks of [`validate_patch`] on a patch's triangles alone (not on its positions):
/// the directed edges of a patch that is an oriented disc on the hole's loop, adding no
/// edge the mesh has. Patches that differ only in where their new vertices are (the
/// inflated patches of one triangulation) share one.
pub(super) struct PatchTopology {
    /// `(from, to, triangle)` of every directed patch edge, sorted.
    directed: Vec<(u32, u32, u32)>,
}

impl PatchTopology {
    pub(super) fn check(
        ctx: &Context<'_>,
        hole: &Hole,
        patch: &Patch,
    ) -> std::result::Result<PatchTopology, Declined> {
        let nb = hole.vertices.len();
        if patch.boundary != hole.vertices {
            return Err(Declined::new("patch boundary is not the hole's loop"));
        }
        if patch.triangles.is_empty() {
            return Err(Declined::new("patch has no triangles"));
        }
        let nv = nb + patch.interior.len();
        if patch
            .triangles
            .iter()
            .any(|t| t.iter().any(|&v| v as usize >= nv))
        {
            return Err(Declined::new("patch triangle refers to a missing vertex"));
        }
        if patch
            .triangles
            .iter()
            .any(|t| t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
        {
            return Err(Declined::new("patch has a triangle with a repeated vertex"));
        }
        let n_mesh = ctx.index.n_vertices() as u32;
        let global = |v: u32| patch.global_vertex(v, n_mesh);
        let mut directed: Vec<(u32, u32, u32)> = Vec::with_capacity(3 * patch.triangles.len());
        for (f, t) in patch.triangles.iter().enumerate() {
            for k in 0..3 {
                directed.push((t[k], t[(k + 1) % 3], f as u32));
            }
        }
        directed.sort_unstable();
        if directed
            .windows(2)
            .any(|w| w[0].0 == w[1].0 && w[0].1 == w[1].1)
        {
            return Err(Declined::new(
                "patch uses a directed edge twice (not manifold or not oriented)",
            ));
        }
        let topology = PatchTopology { directed };
        let nbu = nb as u32;
        let is_loop_edge = |a: u32, b: u32| a < nbu && b < nbu && (a + 1) % nbu == b;
        let mut interior_edges = 0usize;
        for &(a, b, _) in &topology.directed {
            if is_loop_edge(a, b) {
                continue;
            }
            if is_loop_edge(b, a) {
                return Err(Declined::new(
                    "patch runs a loop edge the wrong way (orientation)",
                ));
            }
            if topology.find(b, a).is_none() {
                return Err(Declined::new("patch has an open edge inside the hole"));
            }
            if a < b {
                interior_edges += 1;
                if a < nbu && b < nbu && ctx.adjacency.has_edge(global(a), global(b)) {
                    return Err(Declined::new(
                        "patch adds an edge the mesh already has (non-manifold)",
                    ));
                }
            }
        }
        for i in 0..nbu {
            if topology.find(i, (i + 1) % nbu).is_none() {
                return Err(Declined::new("patch does not cover every loop edge"));
            }
        }
        let mut used = vec![false; nv];
        for t in &patch.triangles {
            for &v in t {
                used[v as usize] = true;
            }
        }
        if used.iter().any(|&u| !u) {
            return Err(Declined::new("patch has an unused vertex"));
        }
        let euler = nv as i64 - (nb + interior_edges) as i64 + patch.triangles.len() as i64;
        if euler != 1 {
            return Err(Declined::new(format!(
                "patch is not a disc (Euler characteristic {euler})"
            )));
        }
        check_fans(patch, nbu)?;
        Ok(topology)
    }

    /// The position in [`PatchTopology::directed`] of the directed edge `a → b`.
    fn find(&self, a: u32, b: u32) -> Option<usize> {
        self.directed
            .binary_search_by(|e| (e.0, e.1).cmp(&(a, b)))
            .ok()
    }
}

/// Checks that every vertex of `patch` (`nbu` loop vertices) is one fan: the links b → c
/// of its corners form one path (loop vertex) or one cycle (new vertex).
fn check_fans(patch: &Patch, nbu: u32) -> std::result::Result<(), Declined> {
    let mut corners: Vec<(u32, u32, u32)> = Vec::with_capacity(3 * patch.triangles.len());
    for t in &patch.triangles {
        for k in 0..3 {
            corners.push((t[k], t[(k + 1) % 3], t[(k + 2) % 3]));
        }
    }
    corners.sort_unstable();
    let mut s = 0;
    while s < corners.len() {
        let v = corners[s].0;
        let mut e = s;
        while e < corners.len() && corners[e].0 == v {
            e += 1;
        }
        let group = &corners[s..e];
        let link = |b: u32| {
            group
                .binary_search_by(|c| c.1.cmp(&b))
                .ok()
                .map(|k| group[k].2)
        };
        let (start, stop) = if v < nbu {
            ((v + 1) % nbu, (v + nbu - 1) % nbu)
        } else {
            (group[0].1, group[0].1)
        };
        let mut cur = start;
        let mut steps = 0;
        loop {
            let Some(next) = link(cur) else {
                return Err(Declined::new("patch vertex is not one fan"));
            };
            steps += 1;
            cur = next;
            if cur == stop || steps > group.len() {
                break;
            }
        }
        if steps != group.len() || cur != stop {
            return Err(Declined::new("patch vertex is not one fan"));
        }
        s = e;
    }
    Ok(())
}

/// The checks of [`validate_placement`] before the intersection tests: finite new
/// vertices, no degenerate triangle, and no dihedral angle beyond [`MAX_FOLD_DEGREES`]
/// across a patch edge or a loop edge.
fn check_shape(
    ctx: &Context<'_>,
    hole: &Hole,
    patch: &Patch,
    topology: &PatchTopology,
) -> std::result::Result<(), Declined> {
    if patch
        .interior
        .iter()
        .any(|p| !p.iter().all(|c| c.is_finite()))
    {
        return Err(Declined::new("patch has a non-finite vertex"));
    }
    let nb = hole.vertices.len();
    let pos = |v: u32| {
        if (v as usize) < nb {
            ctx.index.position(patch.boundary[v as usize])
        } else {
            DVec3::from_array(patch.interior[v as usize - nb])
        }
    };
    for t in &patch.triangles {
        let [a, b, c] = t.map(pos);
        let longest = (b - a)
            .length_squared()
            .max((c - b).length_squared())
            .max((a - c).length_squared());
        if (b - a).cross(c - a).length() <= 1e-9 * longest || longest == 0.0 {
            return Err(Declined::new("patch has a degenerate triangle"));
        }
    }
    let nbu = nb as u32;
    let is_loop_edge = |a: u32, b: u32| a < nbu && b < nbu && (a + 1) % nbu == b;
    let cos_fold = MAX_FOLD_DEGREES.to_radians().cos();
    let normal = |t: &[u32; 3]| {
        let [a, b, c] = t.map(pos);
        (b - a).cross(c - a).normalize_or_zero()
    };
    for &(a, b, f) in &topology.directed {
        let nf = normal(&patch.triangles[f as usize]);
        let other = if is_loop_edge(a, b) {
            hole.half_edges
                .get(a as usize)
                .and_then(|&h| ctx.he.face(ctx.he.twin(h)))
                .map(|g| face_normal(ctx.he, g).normalize_or_zero())
        } else if a < b {
            topology
                .find(b, a)
                .map(|k| normal(&patch.triangles[topology.directed[k].2 as usize]))
        } else {
            None
        };
        if let Some(ng) = other {
            if nf.dot(ng) < cos_fold {
                let at = if is_loop_edge(a, b) {
                    format!("mesh face at loop edge {a}")
                } else {
                    "patch triangle".to_string()
                };
                return Err(Declined::new(format!(
                    "patch folds back onto a neighbouring {at} (dihedral {:.1}°)",
                    nf.dot(ng).clamp(-1.0, 1.0).acos().to_degrees()
                )));
            }
        }
    }
    Ok(())
}
