//! The discrete operators of the fairing: cotangent weights (clamped or not), mixed
//! Voronoi areas, and the weighted graph of a Laplacian's off-diagonal part.

use glam::DVec3;

use crate::mesh::Mesh;

/// Largest cotangent a fairing weight uses (the cotangent of 1°).
const COT_MAX: f64 = 57.289_961_630_759_42;

/// Smallest edge weight of the fairing Laplacian; keeps it an M-matrix.
const WEIGHT_MIN: f64 = 1e-6;

/// Cotangent of the angle at `a` in the triangle `a, b, c`; zero for a degenerate one.
fn cot_at(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (u, v) = (b - a, c - a);
    let sin = u.cross(v).length();
    let cos = u.dot(v);
    if sin > f64::MIN_POSITIVE * 1e8 && sin.is_finite() {
        cos / sin
    } else {
        0.0
    }
}

/// Mixed Voronoi areas of the corners of one triangle (Meyer et al. 2002): the Voronoi
/// region inside the triangle when no angle is obtuse, else half the area at the obtuse
/// corner and a quarter at the others. They sum to the triangle's area.
fn corner_areas(p: [DVec3; 3]) -> [f64; 3] {
    let area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
    if !(area > 0.0) || !area.is_finite() {
        return [0.0; 3];
    }
    let dots = [0, 1, 2].map(|k| (p[(k + 1) % 3] - p[k]).dot(p[(k + 2) % 3] - p[k]));
    if let Some(obtuse) = (0..3).find(|&k| dots[k] < 0.0) {
        let mut out = [0.25 * area; 3];
        out[obtuse] = 0.5 * area;
        return out;
    }
    let cots = [0, 1, 2].map(|k| cot_at(p[k], p[(k + 1) % 3], p[(k + 2) % 3]));
    [0, 1, 2].map(|k| {
        let (j, l) = ((k + 1) % 3, (k + 2) % 3);
        0.125
            * ((p[j] - p[k]).length_squared() * cots[l] + (p[l] - p[k]).length_squared() * cots[j])
    })
}

/// Symmetric edge weights `(i, j, w)` with `i < j`, merged and sorted, of the cotangent
/// Laplacian `w_ij = (cot α + cot β) / 2`; clamped as the module describes when `clamp`.
pub(crate) fn cotangent_edges(points: &[DVec3], triangles: &[[u32; 3]], clamp: bool) -> Vec<(u32, u32, f64)> {
    let mut edges: Vec<(u32, u32, f64)> = Vec::with_capacity(3 * triangles.len());
    for t in triangles {
        let p = t.map(|v| points[v as usize]);
        for k in 0..3 {
            let (i, j) = (t[(k + 1) % 3], t[(k + 2) % 3]);
            let mut c = cot_at(p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
            if clamp {
                c = c.clamp(-COT_MAX, COT_MAX);
            }
            edges.push((i.min(j), i.max(j), 0.5 * c));
        }
    }
    merge_edges(edges, if clamp { Some(WEIGHT_MIN) } else { None })
}

/// Sorts `(i, j, w)` by `(i, j)`, sums repeated pairs and drops loops; raises weights to
/// `floor` where given.
pub(super) fn merge_edges(mut edges: Vec<(u32, u32, f64)>, floor: Option<f64>) -> Vec<(u32, u32, f64)> {
    edges.sort_unstable_by_key(|a| (a.0, a.1));
    let mut out: Vec<(u32, u32, f64)> = Vec::with_capacity(edges.len() / 2 + 1);
    for (i, j, w) in edges {
        if i == j {
            continue;
        }
        match out.last_mut() {
            Some(last) if last.0 == i && last.1 == j => last.2 += w,
            _ => out.push((i, j, w)),
        }
    }
    if let Some(floor) = floor {
        for e in &mut out {
            e.2 = e.2.max(floor);
        }
    }
    out
}

/// The cotangent Laplacian of a mesh as sorted `(row, column, value)` triplets: `L_ij =
/// (cot α_ij + cot β_ij) / 2` for every edge (both `(i, j)` and `(j, i)`), and `L_ii =
/// −Σ_j L_ij`, so rows sum to zero and `L` is negative semi-definite; `M⁻¹ L x` is the
/// mean curvature normal `2H n` (pointing to the concave side; [`voronoi_areas`] gives
/// `M`). Angles of degenerate triangles count as zero cotangent. Vertices no face uses
/// get a zero diagonal entry.
///
/// Pinkall & Polthier 1993; Meyer, Desbrun, Schröder & Barr 2002.
///
/// ```
/// use holefill::{fair::cotangent_laplacian, Mesh};
/// let square = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
///     vec![[0, 1, 2], [2, 1, 3]],
/// ).unwrap();
/// let l = cotangent_laplacian(&square);
/// // the diagonal edge 1-2 is opposite two right angles: weight 0
/// assert!(l.iter().any(|&(i, j, w)| (i, j) == (1, 2) && w.abs() < 1e-12));
/// assert!(l.iter().any(|&(i, j, w)| (i, j) == (0, 1) && (w - 0.5).abs() < 1e-12));
/// ```
pub fn cotangent_laplacian(mesh: &Mesh) -> Vec<(u32, u32, f64)> {
    let points: Vec<DVec3> = mesh
        .positions
        .iter()
        .map(|p| DVec3::from_array(*p))
        .collect();
    let valid: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .copied()
        .filter(|t| t.iter().all(|&v| (v as usize) < points.len()))
        .collect();
    let edges = cotangent_edges(&points, &valid, false);
    let mut diag = vec![0.0; points.len()];
    let mut out = Vec::with_capacity(2 * edges.len() + points.len());
    for &(i, j, w) in &edges {
        out.push((i, j, w));
        out.push((j, i, w));
        diag[i as usize] -= w;
        diag[j as usize] -= w;
    }
    out.extend(
        diag.iter()
            .enumerate()
            .map(|(v, &d)| (v as u32, v as u32, d)),
    );
    out.sort_unstable_by_key(|a| (a.0, a.1));
    out
}

/// The lumped mass matrix of a mesh: the mixed Voronoi area of each vertex (Meyer et al.
/// 2002: Voronoi regions inside non-obtuse triangles, half / quarter splits of obtuse
/// ones). The areas sum to the surface area.
///
/// ```
/// use holefill::{fair::voronoi_areas, Mesh};
/// let square = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
///     vec![[0, 1, 2], [2, 1, 3]],
/// ).unwrap();
/// let a = voronoi_areas(&square);
/// assert!((a.iter().sum::<f64>() - 1.0).abs() < 1e-12);
/// assert!((a[0] - 0.25).abs() < 1e-12);
/// ```
pub fn voronoi_areas(mesh: &Mesh) -> Vec<f64> {
    let points: Vec<DVec3> = mesh
        .positions
        .iter()
        .map(|p| DVec3::from_array(*p))
        .collect();
    lumped_areas(&points, &mesh.triangles)
}

/// The mixed Voronoi area of each point over `triangles` ([`corner_areas`] summed);
/// triangles with an index out of range are skipped.
pub(super) fn lumped_areas(points: &[DVec3], triangles: &[[u32; 3]]) -> Vec<f64> {
    let mut area = vec![0.0; points.len()];
    for t in triangles {
        if t.iter().any(|&v| v as usize >= points.len()) {
            continue;
        }
        let a = corner_areas(t.map(|v| points[v as usize]));
        for k in 0..3 {
            area[t[k] as usize] += a[k];
        }
    }
    area
}

/// A symmetric weighted graph in compressed rows: the off-diagonal part of a Laplacian.
pub(super) struct Graph {
    start: Vec<usize>,
    neighbor: Vec<u32>,
    weight: Vec<f64>,
}

impl Graph {
    /// From merged edges `(i, j, w)`, `i < j`, over `n` vertices.
    pub(super) fn new(n: usize, edges: &[(u32, u32, f64)]) -> Graph {
        let mut start = vec![0usize; n + 1];
        for &(i, j, _) in edges {
            start[i as usize + 1] += 1;
            start[j as usize + 1] += 1;
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut neighbor = vec![0u32; start[n]];
        let mut weight = vec![0.0; start[n]];
        for &(i, j, w) in edges {
            for (a, b) in [(i, j), (j, i)] {
                let k = fill[a as usize];
                neighbor[k] = b;
                weight[k] = w;
                fill[a as usize] += 1;
            }
        }
        Graph {
            start,
            neighbor,
            weight,
        }
    }

    pub(super) fn row(&self, v: u32) -> impl Iterator<Item = (u32, f64)> + '_ {
        let r = self.start[v as usize]..self.start[v as usize + 1];
        self.neighbor[r.clone()]
            .iter()
            .copied()
            .zip(self.weight[r].iter().copied())
    }

    pub(super) fn degree(&self, v: u32) -> f64 {
        self.row(v).map(|(_, w)| w).sum()
    }
}
