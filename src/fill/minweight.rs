//! Minimum-weight triangulation of a hole's loop by dynamic programming (Liepa).

use glam::DVec3;

use crate::patch::{Declined, HoleLoop, Patch};
use crate::holes::Hole;
use crate::mesh::HalfEdgeMesh;

/// Loops up to this many edges are solved over every chord (O(n³)); longer ones over a
/// restricted candidate set.
pub const FULL_SEARCH_MAX_EDGES: usize = 100;

/// Loop-index neighbours within this distance are candidate partners of a vertex.
const INDEX_WINDOW: usize = 32;
/// Spatially nearest loop vertices that are candidate partners of a vertex.
const NEAREST: usize = 16;

/// Weight of a degenerate triangle's dihedral term: worse than any real fold (`1 - cos`
/// is at most 2), so such a triangle is used only where nothing else closes the loop.
const DEGENERATE: f64 = 3.0;

/// Lexicographic weight of a (partial) triangulation: the worst dihedral term, then area.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Weight {
    /// Largest `1 - cos(dihedral)` over the edges decided so far (0 flat, 2 folded back).
    angle: f64,
    area: f64,
}

impl Weight {
    const INFINITE: Weight = Weight {
        angle: f64::INFINITY,
        area: f64::INFINITY,
    };
    fn better(&self, other: &Weight) -> bool {
        self.angle < other.angle || (self.angle == other.angle && self.area < other.area)
    }
}

fn dihedral(a: DVec3, b: DVec3) -> f64 {
    if a == DVec3::ZERO || b == DVec3::ZERO {
        0.0
    } else {
        1.0 - a.dot(b)
    }
}

/// Candidate chords: for each vertex `i` the sorted partners `k > i`.
fn candidates(lp: &HoleLoop) -> Vec<Vec<u32>> {
    let n = lp.len();
    let mut succ: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut add = |a: usize, b: usize| {
        if a != b {
            succ[a.min(b)].push(a.max(b) as u32);
        }
    };
    if n <= FULL_SEARCH_MAX_EDGES {
        for i in 0..n {
            for k in i + 1..n {
                add(i, k);
            }
        }
    } else {
        // neighbours along the loop, both ways
        for i in 0..n {
            for d in 1..=INDEX_WINDOW.min(n - 1) {
                add(i, (i + d) % n);
            }
        }
        // nearest in space
        let mut order: Vec<(f64, u32)> = Vec::with_capacity(n);
        for i in 0..n {
            order.clear();
            order.extend(
                (0..n)
                    .filter(|&j| j != i)
                    .map(|j| ((lp.points[j] - lp.points[i]).length_squared(), j as u32)),
            );
            let k = NEAREST.min(order.len());
            if k < order.len() {
                order.select_nth_unstable_by(k, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            }
            for &(_, j) in &order[..k] {
                add(i, j as usize);
            }
        }
        // the chords of a balanced triangulation: one always exists in the candidate set
        let mut stack = vec![(0usize, n - 1)];
        while let Some((i, k)) = stack.pop() {
            if k - i >= 2 {
                let m = (i + k) / 2;
                add(i, m);
                add(m, k);
                stack.push((i, m));
                stack.push((m, k));
            }
        }
    }
    for s in &mut succ {
        s.sort_unstable();
        s.dedup();
    }
    succ
}

/// Fills `hole` with the triangulation of its loop (no new vertices) that minimises, in
/// this order, the largest dihedral angle between neighbouring triangles (mesh faces
/// beside the loop included) and the total area.
///
/// P. Liepa, "Filling holes in meshes", SGP 2003 (the weight of Barequet & Sharir,
/// dynamic programming over sub-polygons). Loops of up to [`FULL_SEARCH_MAX_EDGES`]
/// edges are solved exactly over all chords in O(n³). Longer loops search a restricted
/// set of chords — for each vertex its 32 neighbours along the loop each way, its 16
/// nearest loop vertices in space, and the chords of one balanced triangulation of the
/// loop (so a solution always exists) — in O(n·c²) time for c candidates per vertex; the
/// result is then the best triangulation over those chords, not necessarily the global
/// optimum. Chords that are already mesh edges are never used. Declines loops with fewer
/// than three edges or with a repeated vertex.
///
/// ```
/// use holefill::{detect_holes, fill::min_weight, HalfEdgeMesh, Mesh, NonManifoldPolicy};
/// // a square with one triangle: its hole is the other half
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.5, -1.0]],
///     vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]],
/// ).unwrap();
/// let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap();
/// let hole = &detect_holes(&he)[0];
/// let patch = min_weight(&he, hole).unwrap();
/// assert_eq!(patch.triangles.len(), 2);
/// assert!(patch.interior.is_empty());
/// ```
pub fn min_weight(mesh: &HalfEdgeMesh, hole: &Hole) -> Result<Patch, Declined> {
    let lp = HoleLoop::new(mesh, hole)?;
    let triangles = min_weight_loop(&lp)?;
    Ok(Patch {
        boundary: hole.vertices.clone(),
        interior: Vec::new(),
        triangles,
    })
}

/// The dynamic program over the loop; triangles over loop indices.
pub(crate) fn min_weight_loop(lp: &HoleLoop) -> Result<Vec<[u32; 3]>, Declined> {
    let n = lp.len();
    if n < 3 {
        return Err(Declined::new("a loop needs three edges"));
    }
    let succ = candidates(lp);
    // pair id of (i, k): offset[i] + position of k in succ[i]
    let mut offset = vec![0usize; n + 1];
    for i in 0..n {
        offset[i + 1] = offset[i] + succ[i].len();
    }
    let pair = |i: usize, k: usize| -> Option<usize> {
        succ[i]
            .binary_search(&(k as u32))
            .ok()
            .map(|p| offset[i] + p)
    };
    let total = offset[n];
    let mut weight = vec![Weight::INFINITE; total];
    let mut best_split = vec![u32::MAX; total];
    let mut normal = vec![DVec3::ZERO; total];
    // (span, i, k) of every chord to solve, shortest span first
    let mut order: Vec<(u32, u32, u32)> = Vec::with_capacity(total);
    for i in 0..n {
        for &k in &succ[i] {
            let k = k as usize;
            if k == i + 1 {
                weight[offset[i] + succ[i].binary_search(&(k as u32)).unwrap_or(0)] = Weight {
                    angle: 0.0,
                    area: 0.0,
                };
            } else {
                order.push(((k - i) as u32, i as u32, k as u32));
            }
        }
    }
    order.sort_unstable();
    let p = &lp.points;
    // normal of the neighbour across the chord or loop edge (i, k), i < k, inside (i..k)
    let inner_normal = |i: usize, k: usize, id: usize, normal: &[DVec3]| -> DVec3 {
        if k == i + 1 {
            lp.face_normals[i]
        } else {
            normal[id]
        }
    };
    for &(_, i, k) in &order {
        let (i, k) = (i as usize, k as usize);
        let Some(id) = pair(i, k) else { continue };
        let closes_loop = i == 0 && k == n - 1;
        if !closes_loop && lp.is_mesh_edge(i, k) {
            continue;
        }
        let mut best = Weight::INFINITE;
        let mut best_m = u32::MAX;
        let mut best_n = DVec3::ZERO;
        let start = succ[i].partition_point(|&m| m as usize <= i);
        for &m in &succ[i][start..] {
            let m = m as usize;
            if m >= k {
                break;
            }
            let (Some(im), Some(mk)) = (pair(i, m), pair(m, k)) else {
                continue;
            };
            let (wl, wr) = (weight[im], weight[mk]);
            if !wl.angle.is_finite() || !wr.angle.is_finite() {
                continue;
            }
            let cross = (p[m] - p[i]).cross(p[k] - p[i]);
            let area = 0.5 * cross.length();
            let longest = (p[m] - p[i])
                .length_squared()
                .max((p[k] - p[m]).length_squared())
                .max((p[k] - p[i]).length_squared());
            let tn = cross.normalize_or_zero();
            let mut angle = wl.angle.max(wr.angle);
            if cross.length() <= 1e-9 * longest || tn == DVec3::ZERO {
                angle = angle.max(DEGENERATE);
            } else {
                angle = angle.max(dihedral(tn, inner_normal(i, m, im, &normal)));
                angle = angle.max(dihedral(tn, inner_normal(m, k, mk, &normal)));
                if closes_loop {
                    angle = angle.max(dihedral(tn, lp.face_normals[n - 1]));
                }
            }
            let w = Weight {
                angle,
                area: wl.area + wr.area + area,
            };
            if w.better(&best) {
                best = w;
                best_m = m as u32;
                best_n = tn;
            }
        }
        weight[id] = best;
        best_split[id] = best_m;
        normal[id] = best_n;
    }
    let root = pair(0, n - 1).ok_or_else(|| Declined::new("no candidate chord closes the loop"))?;
    if !weight[root].angle.is_finite() {
        return Err(Declined::new(
            "no triangulation avoids the mesh's existing edges",
        ));
    }
    let mut triangles = Vec::with_capacity(n - 2);
    let mut stack = vec![(0usize, n - 1)];
    while let Some((i, k)) = stack.pop() {
        if k < i + 2 {
            continue;
        }
        let id = pair(i, k).ok_or_else(|| Declined::new("internal: missing chord"))?;
        let m = best_split[id] as usize;
        if m == u32::MAX as usize {
            return Err(Declined::new("internal: unsolved chord"));
        }
        triangles.push([i as u32, m as u32, k as u32]);
        stack.push((i, m));
        stack.push((m, k));
    }
    Ok(triangles)
}
