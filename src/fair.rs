//! Fairing of a patch: its new vertices move to the smoothest surface that the fixed
//! vertices around it allow, by one sparse solve (a few for implicit fairing).
//!
//! Four energies, chosen by [`Fairing`]:
//!
//! - [`Fairing::Implicit`] — M. Desbrun, M. Meyer, P. Schröder, A. H. Barr, *Implicit
//!   fairing of irregular meshes using diffusion and curvature flow*, SIGGRAPH 1999: a few
//!   backward-Euler steps of the diffusion `∂x/∂t = λ L(x)` with the scale-dependent
//!   umbrella operator `L(x_i) = 2/E Σ_j (x_j − x_i)/|e_ij|`, `E = Σ_j |e_ij|` (the fairing
//!   of the water-tight paper of Liu, Burschka & Hirzinger);
//! - [`Fairing::Harmonic`] — the membrane energy `∫|∇x|²`: `L x = 0` at the new vertices,
//!   with the cotangent Laplacian of U. Pinkall, K. Polthier, *Computing discrete minimal
//!   surfaces and their conjugates*, Experimental Mathematics 2 (1993);
//! - [`Fairing::Biharmonic`] — the thin-plate energy `∫|Δx|²`: `L M⁻¹ L x = 0`
//!   at the new vertices, with the Voronoi mass matrix `M` of M. Meyer, M. Desbrun,
//!   P. Schröder, A. H. Barr, *Discrete differential-geometry operators for triangulated
//!   2-manifolds*, VisMath 2002. The Laplacian at the loop vertices sees the mesh faces
//!   around them, so the loop and the mesh's first ring around it are the boundary
//!   condition and the patch meets the surface tangent-continuously (M. Botsch,
//!   L. Kobbelt, *An intuitive framework for real-time freeform modeling*, SIGGRAPH 2004);
//! - [`Fairing::Triharmonic`] — the energy `∫|∇Δx|²`: `L M⁻¹ L M⁻¹ L x = 0` at the new
//!   vertices, with the loop and two rings of the mesh as the boundary condition, so the
//!   patch meets the surface curvature-continuously (Botsch & Kobbelt 2004, the `k = 3`
//!   case); where its stronger continuity overshoots into the mesh the engine falls back
//!   to the biharmonic patch ([`Fairing::fallbacks`]);
//! - [`Fairing::Auto`] (default) — the triharmonic or the thin-plate energy per hole,
//!   whichever predicts the mesh around the hole better ([`choose_fairing`]): on smooth
//!   meshes the triharmonic patch comes closest to the removed surface, on fine or noisy
//!   scans, whose rings next to the loop carry noise rather than the shape, it continues
//!   that noise and overshoots, and the thin plate is closer (docs/BENCHMARKS.md).
//!
//! The thin-plate and triharmonic systems are assembled as the normal equations of one
//! sparse least-squares form, which also serves the choice, where the
//! loop and a zone of the mesh around it are unknowns too.
//!
//! Cotangents are clamped to `[−cot 1°, cot 1°]` and edge weights to a small positive
//! floor, so thin triangles neither blow the system up nor make it indefinite: every
//! system is symmetric positive definite and is solved by faer's sparse Cholesky
//! factorisation (`LLᵀ`) after an approximate-minimum-degree fill-reducing ordering.
//!
//! [`cotangent_laplacian`] and [`voronoi_areas`] give the same operators on a whole mesh
//! (unclamped), for the Python side.

use std::collections::{HashMap, HashSet};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymmetricOrdering};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use glam::DVec3;

use crate::patch::{Declined, Patch};
use crate::holes::Hole;
use crate::mesh::{HalfEdgeMesh, Mesh};

/// The fairing energies of [`fair_patch`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Fairing {
    /// Keep the patch as the fill method made it.
    None,
    /// Desbrun et al.'s implicit fairing with the scale-dependent umbrella operator.
    Implicit,
    /// Membrane energy (cotangent Laplacian).
    Harmonic,
    /// Thin-plate energy, tangent-continuous across the loop.
    Biharmonic,
    /// Energy of the Laplacian's gradient, curvature-continuous across the loop.
    Triharmonic,
    /// The triharmonic or the thin-plate energy, whichever predicts the mesh around the
    /// hole better ([`choose_fairing`]).
    #[default]
    Auto,
}

/// A fairing serialises as its [`Fairing::name`].
impl serde::Serialize for Fairing {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl Fairing {
    /// Every fairing.
    pub const ALL: [Fairing; 6] = [
        Fairing::None,
        Fairing::Implicit,
        Fairing::Harmonic,
        Fairing::Biharmonic,
        Fairing::Triharmonic,
        Fairing::Auto,
    ];

    /// Lower-case name, as used by the CLI, Python and reports.
    ///
    /// ```
    /// use holefill::Fairing;
    /// assert_eq!(Fairing::Biharmonic.name(), "biharmonic");
    /// assert_eq!(Fairing::from_name("none"), Some(Fairing::None));
    /// assert_eq!(Fairing::from_name("bilaplace"), None);
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Fairing::None => "none",
            Fairing::Implicit => "implicit",
            Fairing::Harmonic => "harmonic",
            Fairing::Biharmonic => "biharmonic",
            Fairing::Triharmonic => "triharmonic",
            Fairing::Auto => "auto",
        }
    }

    /// The lower-order fairings to fall back on, best first, where a patch faired with
    /// this one is rejected (its stronger continuity can overshoot into the mesh); for
    /// [`Fairing::Auto`], the fairings it chooses from.
    ///
    /// ```
    /// use holefill::Fairing;
    /// assert_eq!(Fairing::Triharmonic.fallbacks(), &[Fairing::Biharmonic]);
    /// assert!(Fairing::Harmonic.fallbacks().is_empty());
    /// ```
    pub fn fallbacks(self) -> &'static [Fairing] {
        match self {
            Fairing::Triharmonic => &[Fairing::Biharmonic],
            Fairing::Auto => &[Fairing::Triharmonic, Fairing::Biharmonic],
            _ => &[],
        }
    }

    /// The fairing with this [`Fairing::name`].
    pub fn from_name(name: &str) -> Option<Fairing> {
        Fairing::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// Largest cotangent a fairing weight uses (the cotangent of 1°).
const COT_MAX: f64 = 57.289_961_630_759_42;

/// Smallest edge weight of the fairing Laplacian; keeps it an M-matrix.
const WEIGHT_MIN: f64 = 1e-6;

/// Backward-Euler steps of implicit fairing.
const IMPLICIT_STEPS: usize = 3;

/// Solves of the thin-plate and triharmonic fairings: the cotangent weights and masses of
/// each are those of the surface the one before made (the first, of the fill method's
/// patch), so that the operator is the faired surface's rather than that of a patch lying
/// elsewhere (a CDT patch lifted from its plane). Measured on an icosphere with 5, 12 and
/// 20 % cap holes at 1×, 4× and 16× the resolution: with one solve the default's Chamfer
/// doubled from 1× to 16× (5.75 to 11.5 ×1e-3 of the diagonal at 12 %), with two it varies
/// by under 7 %; a third gains under 3 %.
const WEIGHT_SOLVES: usize = 2;

/// The width of the zone around the loop that [`choose_fairing`] predicts, as a share of
/// the hole's radius.
const CHOICE_ZONE_SHARE: f64 = 0.25;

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
fn merge_edges(mut edges: Vec<(u32, u32, f64)>, floor: Option<f64>) -> Vec<(u32, u32, f64)> {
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
fn lumped_areas(points: &[DVec3], triangles: &[[u32; 3]]) -> Vec<f64> {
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

/// The patch and the mesh around its loop, in one local numbering: the loop vertices
/// first (as in the patch), then the new vertices, then the mesh vertices of a zone around
/// the loop that [`choose_fairing`] predicts, then the mesh vertices held fixed (the rings
/// that complete the Laplacians of the others).
struct Region {
    points: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    n_loop: usize,
    n_free: usize,
    n_zone: usize,
    /// Whether each vertex has every one of its faces in the region, so that its Laplacian
    /// is the mesh's (loop and new vertices always count as complete).
    complete: Vec<bool>,
}

impl Region {
    /// The patch with the mesh vertices within `zone_radius` of the loop (along mesh
    /// edges) as its zone, and `rings` rings of mesh faces around the loop and the zone.
    fn new(
        mesh: &HalfEdgeMesh,
        hole: &Hole,
        patch: &Patch,
        rings: usize,
        zone_radius: f64,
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
        if rings > 0 {
            let nh = mesh.n_half_edges() as u32;
            if hole.half_edges.iter().any(|&h| h >= nh) {
                return Err(Declined::new(
                    "fairing: the hole does not belong to this mesh",
                ));
            }
            let mut index: HashMap<u32, u32> = patch
                .boundary
                .iter()
                .enumerate()
                .map(|(i, &v)| (v, i as u32))
                .collect();
            let loop_vertices: Vec<u32> = hole.half_edges.iter().map(|&h| mesh.origin(h)).collect();
            let zone = vertices_within(mesh, &loop_vertices, zone_radius);
            for &v in &zone {
                index.entry(mesh.original_vertex(v)).or_insert_with(|| {
                    points.push(mesh.position(v));
                    complete.push(true);
                    points.len() as u32 - 1
                });
            }
            n_zone = points.len() - nv;
            // faces around the loop and the zone, then around the vertices of those
            // faces, ...
            let mut centres: Vec<u32> = loop_vertices.iter().chain(&zone).copied().collect();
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

    fn is_free(&self, v: u32) -> bool {
        (v as usize) >= self.n_loop && (v as usize) < self.n_loop + self.n_free
    }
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

/// A symmetric weighted graph in compressed rows: the off-diagonal part of a Laplacian.
struct Graph {
    start: Vec<usize>,
    neighbor: Vec<u32>,
    weight: Vec<f64>,
}

impl Graph {
    /// From merged edges `(i, j, w)`, `i < j`, over `n` vertices.
    fn new(n: usize, edges: &[(u32, u32, f64)]) -> Graph {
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

    fn row(&self, v: u32) -> impl Iterator<Item = (u32, f64)> + '_ {
        let r = self.start[v as usize]..self.start[v as usize + 1];
        self.neighbor[r.clone()]
            .iter()
            .copied()
            .zip(self.weight[r].iter().copied())
    }

    fn degree(&self, v: u32) -> f64 {
        self.row(v).map(|(_, w)| w).sum()
    }
}

/// A symmetric matrix being assembled column by column, lower triangle only.
pub(crate) struct LowerColumns {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

impl LowerColumns {
    pub(crate) fn with_capacity(n: usize, nnz: usize) -> LowerColumns {
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0);
        LowerColumns {
            col_ptr,
            row_idx: Vec::with_capacity(nnz),
            values: Vec::with_capacity(nnz),
        }
    }
    pub(crate) fn push(&mut self, row: usize, value: f64) {
        self.row_idx.push(row);
        self.values.push(value);
    }
    pub(crate) fn end_column(&mut self) {
        self.col_ptr.push(self.row_idx.len());
    }
}

/// Solves `A X = B` for a symmetric positive definite `A` given by its lower triangle and
/// the columns of `b` (column-major, `n × k`, three per right-hand side of points), in
/// place: one factorisation of faer's sparse Cholesky with an AMD ordering for all
/// columns, sequential (each hole is one task of the engine's pool).
pub(crate) fn solve_spd(a: &LowerColumns, b: &mut [f64]) -> Result<(), Declined> {
    let n = a.col_ptr.len() - 1;
    if n == 0 {
        return Ok(());
    }
    let columns = b.len() / n;
    if columns == 0 || b.len() != columns * n || a.col_ptr[n] != a.row_idx.len() || a.row_idx.iter().any(|&r| r >= n) {
        return Err(Declined::new("fairing: malformed system"));
    }
    if a.values.iter().any(|v| !v.is_finite()) || b.iter().any(|v| !v.is_finite()) {
        return Err(Declined::new("fairing: the system has a non-finite entry"));
    }
    let failed = |what: &str| Declined::new(format!("fairing: sparse Cholesky failed ({what})"));
    let symbolic =
        SymbolicSparseColMatRef::new_unsorted_checked(n, n, &a.col_ptr, None, &a.row_idx);
    let matrix = SparseColMatRef::new(symbolic, &a.values);
    let cholesky = factorize_symbolic_cholesky(
        symbolic,
        Side::Lower,
        SymmetricOrdering::Amd,
        Default::default(),
    )
    .map_err(|e| failed(&format!("{e:?}")))?;
    let mut l_values = vec![0.0f64; cholesky.len_val()];
    let mut work = MemBuffer::try_new(
        cholesky
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(cholesky.solve_in_place_scratch::<f64>(columns, Par::Seq)),
    )
    .map_err(|_| failed("out of memory"))?;
    let llt = cholesky
        .factorize_numeric_llt::<f64>(
            &mut l_values,
            matrix,
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut work),
            Default::default(),
        )
        .map_err(|_| failed("the system is not positive definite"))?;
    llt.solve_in_place_with_conj(
        Conj::No,
        MatMut::from_column_major_slice_mut(b, n, columns),
        Par::Seq,
        MemStack::new(&mut work),
    );
    if b.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(failed("non-finite solution"))
    }
}

/// Dense accumulator of one column (Gustavson's sparse product).
struct Accumulator {
    value: Vec<f64>,
    seen: Vec<bool>,
    rows: Vec<usize>,
}

impl Accumulator {
    fn new(n: usize) -> Accumulator {
        Accumulator {
            value: vec![0.0; n],
            seen: vec![false; n],
            rows: Vec::new(),
        }
    }
    fn add(&mut self, row: usize, v: f64) {
        if !self.seen[row] {
            self.seen[row] = true;
            self.rows.push(row);
        }
        self.value[row] += v;
    }
    /// The accumulated `(row, value)` pairs, clearing the accumulator.
    fn drain(&mut self) -> Vec<(usize, f64)> {
        let out = self.rows.iter().map(|&r| (r, self.value[r])).collect();
        for &r in &self.rows {
            self.value[r] = 0.0;
            self.seen[r] = false;
        }
        self.rows.clear();
        out
    }
}

/// Right-hand side layout: column-major `n × 3` per right-hand side of points, the
/// right-hand sides one after the other.
fn set_row(b: &mut [f64], n: usize, i: usize, p: DVec3) {
    b[i] = p.x;
    b[n + i] = p.y;
    b[2 * n + i] = p.z;
}

fn get_row(b: &[f64], n: usize, i: usize) -> DVec3 {
    DVec3::new(b[i], b[n + i], b[2 * n + i])
}

/// The points of each right-hand side of a solved `b` with `n` rows.
fn solutions(b: &[f64], n: usize) -> Vec<Vec<DVec3>> {
    b.chunks_exact(3 * n)
        .map(|x| (0..n).map(|i| get_row(x, n, i)).collect())
        .collect()
}

/// The distance of each free vertex of the region to the nearest fixed one (loop or ring),
/// along the region's edges (Dijkstra).
fn distance_to_fixed(region: &Region) -> Vec<f64> {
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
fn vertex_areas(region: &Region) -> Vec<f64> {
    lumped_areas(&region.points, &region.triangles)
}

/// `L x = 0` at the free vertices, clamped cotangent weights of the patch; with a
/// pressure `p` (force per unit area at each free vertex), `−L x = M p` — a membrane under
/// that load. The unloaded solution, then one per load of `loads`, from one factorisation.
fn harmonic(region: &Region, loads: &[Vec<DVec3>]) -> Result<Vec<Vec<DVec3>>, Declined> {
    let edges = cotangent_edges(&region.points, &region.triangles, true);
    let graph = Graph::new(region.points.len(), &edges);
    let (nb, n) = (region.n_loop, region.n_free);
    let mass = if loads.is_empty() {
        Vec::new()
    } else {
        vertex_areas(region)
    };
    let mut a = LowerColumns::with_capacity(n, 4 * n);
    let mut b = vec![0.0; 3 * n * (1 + loads.len())];
    for i in 0..n {
        let v = (nb + i) as u32;
        a.push(i, graph.degree(v));
        let mut fixed = DVec3::ZERO;
        for (u, w) in graph.row(v) {
            if region.is_free(u) {
                if u > v {
                    a.push(u as usize - nb, -w);
                }
            } else {
                fixed += w * region.points[u as usize];
            }
        }
        a.end_column();
        set_row(&mut b, n, i, fixed);
        for (k, pressure) in loads.iter().enumerate() {
            set_row(&mut b[3 * n * (k + 1)..], n, i, fixed + mass[v as usize] * pressure[i]);
        }
    }
    solve_spd(&a, &mut b)?;
    Ok(solutions(&b, n))
}

/// The minimum of the thin-plate (`order` 2, `∫|Δx|²`) or triharmonic (`order` 3,
/// `∫|∇Δx|²`) energy over the region, for the new vertices and the zone's (and the loop's,
/// with `loop_free`); the rest stays fixed.
///
/// Discretely, with `L` the clamped cotangent Laplacian and `M` the Voronoi masses of the
/// region and `R` the vertices whose faces are all in it (the rows where `L` is the
/// mesh's): the thin plate is `Σ_{r∈R} |(L x)_r|² / M_r` and the triharmonic energy
/// `Σ_{rs} w_rs |y_r − y_s|²` over the edges between vertices of `R`, `y = M⁻¹ L x`
/// (Botsch & Kobbelt's `L M⁻¹ L x = 0` and `L M⁻¹ L M⁻¹ L x = 0` at the unknowns). Both
/// are `|B x|²` for a sparse `B`, so the minimum solves `(Bᵀ B)_{uu} x_u = −(Bᵀ B)_{uf}
/// x_f` for the unknowns `u` and the fixed `f`, symmetric positive definite, assembled by
/// columns (Gustavson's product). With a pressure `p` per load (force per unit area at
/// each new vertex), `M p` joins the right-hand side (a thin plate under that load). The
/// unloaded solution, then one per load, from one factorisation: the positions of the
/// unknowns in the region's order.
fn polyharmonic(
    region: &Region,
    order: usize,
    loop_free: bool,
    loads: &[Vec<DVec3>],
) -> Result<Vec<Vec<DVec3>>, Declined> {
    let edges = cotangent_edges(&region.points, &region.triangles, true);
    let nv = region.points.len();
    let graph = Graph::new(nv, &edges);
    let (nb, n) = (region.n_loop, region.n_free);
    // the unknowns: the loop's vertices (with `loop_free`), the new ones and the zone's
    let first = if loop_free { 0 } else { nb };
    let unknowns = nb + n + region.n_zone - first;
    let is_unknown = |v: usize| v >= first && v < first + unknowns;
    let mass = vertex_areas(region);
    if mass[..nb + n].iter().any(|&m| !(m > 0.0)) {
        return Err(Declined::new("fairing: a vertex has no area"));
    }
    let is_row: Vec<bool> = (0..nv).map(|v| region.complete[v] && mass[v] > 0.0).collect();
    let degree: Vec<f64> = (0..nv as u32).map(|r| graph.degree(r)).collect();
    // the rows of B that involve an unknown, compressed
    let mut b_start = vec![0usize];
    let mut b_entries: Vec<(u32, f64)> = Vec::new();
    let mut acc = Accumulator::new(nv);
    let add_laplacian = |acc: &mut Accumulator, r: u32, scale: f64| {
        acc.add(r as usize, -degree[r as usize] * scale);
        for (u, w) in graph.row(r) {
            acc.add(u as usize, w * scale);
        }
    };
    let mut push_row = |acc: &mut Accumulator| {
        let row = acc.drain();
        if row.iter().any(|&(c, _)| is_unknown(c)) {
            b_entries.extend(row.into_iter().map(|(c, v)| (c as u32, v)));
            b_start.push(b_entries.len());
        }
    };
    if order == 2 {
        for r in (0..nv as u32).filter(|&r| is_row[r as usize]) {
            add_laplacian(&mut acc, r, 1.0 / mass[r as usize].sqrt());
            push_row(&mut acc);
        }
    } else {
        for &(r, s, w) in &edges {
            if is_row[r as usize] && is_row[s as usize] {
                let c = w.sqrt();
                add_laplacian(&mut acc, r, c / mass[r as usize]);
                add_laplacian(&mut acc, s, -c / mass[s as usize]);
                push_row(&mut acc);
            }
        }
    }
    // the rows of B at each unknown column
    let mut column_start = vec![0usize; unknowns + 1];
    for &(c, _) in &b_entries {
        if is_unknown(c as usize) {
            column_start[c as usize - first + 1] += 1;
        }
    }
    for i in 0..unknowns {
        column_start[i + 1] += column_start[i];
    }
    let mut column_rows = vec![(0u32, 0.0f64); column_start[unknowns]];
    let mut fill = column_start.clone();
    for row in 0..b_start.len() - 1 {
        for &(c, v) in &b_entries[b_start[row]..b_start[row + 1]] {
            if is_unknown(c as usize) {
                let k = &mut fill[c as usize - first];
                column_rows[*k] = (row as u32, v);
                *k += 1;
            }
        }
    }
    let mut a = LowerColumns::with_capacity(unknowns, 60 * unknowns);
    let mut b = vec![0.0; 3 * unknowns * (1 + loads.len())];
    let mut q = Accumulator::new(nv);
    for i in 0..unknowns {
        let v = first + i;
        // column v of BᵀB
        for &(row, b_rv) in &column_rows[column_start[i]..column_start[i + 1]] {
            let row = row as usize;
            for &(c, value) in &b_entries[b_start[row]..b_start[row + 1]] {
                q.add(c as usize, b_rv * value);
            }
        }
        let mut rhs = DVec3::ZERO;
        for (c, q_cv) in q.drain() {
            if is_unknown(c) {
                if c >= v {
                    a.push(c - first, q_cv);
                }
            } else {
                rhs -= q_cv * region.points[c];
            }
        }
        a.end_column();
        set_row(&mut b, unknowns, i, rhs);
        for (k, pressure) in loads.iter().enumerate() {
            let load = if region.is_free(v as u32) { mass[v] * pressure[v - nb] } else { DVec3::ZERO };
            set_row(&mut b[3 * unknowns * (k + 1)..], unknowns, i, rhs + load);
        }
    }
    solve_spd(&a, &mut b)?;
    Ok(solutions(&b, unknowns))
}

/// Desbrun et al.'s implicit fairing: `IMPLICIT_STEPS` steps of `(I − λdt L) x' = x` with
/// the scale-dependent umbrella operator, made symmetric by scaling row `i` by `E_i / 2`:
/// `(D + λdt K) x' = D x` with `K` the graph Laplacian of weights `1/|e_ij|` and `D_i =
/// E_i / 2`. The weights follow the mesh from step to step; `λdt` is chosen so that the
/// whole flow diffuses over the hole's radius (perimeter / 2π).
fn implicit(region: &Region) -> Result<Vec<DVec3>, Declined> {
    let (nb, n) = (region.n_loop, region.n_free);
    let perimeter: f64 = (0..nb)
        .map(|i| (region.points[(i + 1) % nb] - region.points[i]).length())
        .sum();
    let radius = perimeter / std::f64::consts::TAU;
    let lambda_dt = radius * radius / IMPLICIT_STEPS as f64;
    let mut points = region.points.clone();
    for _ in 0..IMPLICIT_STEPS {
        let mut edges: Vec<(u32, u32, f64)> = Vec::with_capacity(3 * region.triangles.len());
        for t in &region.triangles {
            for k in 0..3 {
                let (i, j) = (t[k], t[(k + 1) % 3]);
                edges.push((i.min(j), i.max(j), 0.0));
            }
        }
        let mut edges = merge_edges(edges, None);
        let mut lengths = Vec::with_capacity(edges.len());
        for e in &mut edges {
            let len = (points[e.1 as usize] - points[e.0 as usize]).length();
            if !(len > 0.0) {
                return Err(Declined::new(
                    "fairing: the patch has an edge of length zero",
                ));
            }
            e.2 = 1.0 / len;
            lengths.push((e.0, e.1, len));
        }
        let graph = Graph::new(points.len(), &edges);
        let half_length = Graph::new(points.len(), &lengths);
        let mut a = LowerColumns::with_capacity(n, 7 * n);
        let mut b = vec![0.0; 3 * n];
        for i in 0..n {
            let v = (nb + i) as u32;
            let d = 0.5 * half_length.degree(v);
            a.push(i, d + lambda_dt * graph.degree(v));
            let mut rhs = d * points[v as usize];
            for (u, w) in graph.row(v) {
                if region.is_free(u) {
                    if u > v {
                        a.push(u as usize - nb, -lambda_dt * w);
                    }
                } else {
                    rhs += lambda_dt * w * points[u as usize];
                }
            }
            a.end_column();
            set_row(&mut b, n, i, rhs);
        }
        solve_spd(&a, &mut b)?;
        for i in 0..n {
            points[nb + i] = get_row(&b, n, i);
        }
    }
    Ok(points[nb..nb + n].to_vec())
}

/// The radius of the disc with the area of `patch` (its loop vertices taken from `mesh`).
fn patch_radius(mesh: &HalfEdgeMesh, patch: &Patch) -> f64 {
    let nb = patch.boundary.len();
    let point = |v: u32| match patch.boundary.get(v as usize) {
        Some(&m) if (m as usize) < mesh.n_vertices() => mesh.position(m),
        Some(_) => DVec3::ZERO,
        None => patch
            .interior
            .get(v as usize - nb)
            .map_or(DVec3::ZERO, |p| DVec3::from_array(*p)),
    };
    let area: f64 = patch
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(point);
            0.5 * (b - a).cross(c - a).length()
        })
        .sum();
    (area / std::f64::consts::PI).sqrt()
}

/// The fairing that [`Fairing::Auto`] uses for `patch` (a patch of `hole` in `mesh`):
/// [`Fairing::Triharmonic`] or [`Fairing::Biharmonic`], whichever predicts the mesh
/// around the hole better. A cross-validation: the mesh within `CHOICE_ZONE_SHARE` of
/// the hole's radius around the loop is taken out too, the widened hole (the patch, the
/// loop and that zone) is faired with each energy from the rings beyond it, and the one
/// whose surface comes closer to the zone and the loop as they are (area-weighted squared
/// distance of their vertices) is chosen. The curvature continuity of the triharmonic
/// patch carries the curvature of the rings next to the loop into the hole: where the mesh
/// is smooth at the scale of the hole that continues its shape, where it is noisy or
/// detailed at a finer scale (a scan) it continues the noise, overshoots, and predicts the
/// zone worse than the thin plate. A patch without new vertices, or a hole without mesh
/// around it to predict, gets the triharmonic one; a solve that fails is [`Declined`].
pub fn choose_fairing(mesh: &HalfEdgeMesh, hole: &Hole, patch: &Patch) -> Result<Fairing, Declined> {
    let zone = CHOICE_ZONE_SHARE * patch_radius(mesh, patch);
    let mut best = (f64::INFINITY, Fairing::Triharmonic);
    for (order, rings, fairing) in [(3, 2, Fairing::Triharmonic), (2, 1, Fairing::Biharmonic)] {
        let region = Region::new(mesh, hole, patch, rings, zone)?;
        if region.n_free == 0 || region.n_zone == 0 {
            return Ok(Fairing::Triharmonic);
        }
        let predicted = polyharmonic(&region, order, true, &[])?.swap_remove(0);
        let mass = vertex_areas(&region);
        let (nb, n) = (region.n_loop, region.n_free);
        let error: f64 = (0..nb)
            .chain(nb + n..nb + n + region.n_zone)
            .map(|v| mass[v] * (predicted[v] - region.points[v]).length_squared())
            .sum();
        if error < best.0 {
            best = (error, fairing);
        }
    }
    Ok(best.1)
}

/// Fairs the new vertices of `patch` (a patch of `hole` in `mesh`) with the energy
/// `fairing`; the loop and the mesh never move, and the triangles stay as they are.
///
/// [`Fairing::Harmonic`], [`Fairing::Biharmonic`] and [`Fairing::Triharmonic`] solve one sparse symmetric positive
/// definite system (one factorisation, three right-hand sides), [`Fairing::Implicit`]
/// three; see the [module](self) for the energies, the papers and the clamping of the
/// weights. A patch without new vertices, or [`Fairing::None`], comes back unchanged. A
/// patch that does not belong to the hole, or a system the factorisation refuses, is
/// [`Declined`] with the reason.
///
/// ```
/// use holefill::{detect_holes, fair::{fair_patch, Fairing}, HalfEdgeMesh, Mesh, NonManifoldPolicy, Patch};
/// // a flat square ring around a square hole, and a patch with one new vertex off the plane
/// let mut positions = Vec::new();
/// for (x, y) in [(0., 0.), (3., 0.), (3., 3.), (0., 3.), (1., 1.), (2., 1.), (2., 2.), (1., 2.)] {
///     positions.push([x, y, 0.0]);
/// }
/// let triangles = vec![
///     [0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7],
/// ];
/// let mesh = Mesh::new(positions, triangles).unwrap();
/// let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap();
/// let hole = detect_holes(&he).into_iter().find(|h| !h.is_outer_border).unwrap();
/// let patch = Patch {
///     boundary: hole.vertices.clone(),
///     interior: vec![[1.5, 1.5, 0.7]],
///     triangles: vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]],
/// };
/// let faired = fair_patch(&he, &hole, &patch, Fairing::Biharmonic).unwrap();
/// assert!(faired.interior[0][2].abs() < 1e-12);
/// assert_eq!(faired.triangles, patch.triangles);
/// ```
pub fn fair_patch(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    patch: &Patch,
    fairing: Fairing,
) -> Result<Patch, Declined> {
    if fairing == Fairing::None {
        return Ok(patch.clone());
    }
    let fairing = if fairing == Fairing::Auto {
        choose_fairing(mesh, hole, patch)?
    } else {
        fairing
    };
    let rings = match fairing {
        Fairing::Biharmonic => 1,
        Fairing::Triharmonic => 2,
        _ => 0,
    };
    let mut region = Region::new(mesh, hole, patch, rings, 0.0)?;
    if region.n_free == 0 {
        return Ok(patch.clone());
    }
    let order = match fairing {
        Fairing::Biharmonic => 2,
        Fairing::Triharmonic => 3,
        _ => 0,
    };
    let interior = match fairing {
        Fairing::Harmonic => harmonic(&region, &[])?.swap_remove(0),
        Fairing::Biharmonic | Fairing::Triharmonic => {
            let nb = region.n_loop;
            for _ in 1..WEIGHT_SOLVES {
                let x = polyharmonic(&region, order, false, &[])?.swap_remove(0);
                region.points[nb..nb + region.n_free].copy_from_slice(&x[..region.n_free]);
            }
            polyharmonic(&region, order, false, &[])?.swap_remove(0)[..region.n_free].to_vec()
        }
        Fairing::Implicit => implicit(&region)?,
        Fairing::None | Fairing::Auto => return Ok(patch.clone()),
    };
    Ok(Patch {
        boundary: patch.boundary.clone(),
        interior: interior.iter().map(|p| p.to_array()).collect(),
        triangles: patch.triangles.clone(),
    })
}

/// Inflates the new vertices of `patch` (a patch of `hole` in `mesh`) to each of `heights`:
/// the surface of the membrane ([`Fairing::Harmonic`]) or thin plate
/// ([`Fairing::Biharmonic`]) energy under a pressure along `direction`, the load scaled so
/// that the largest displacement along `direction` from the unloaded surface (the one
/// [`fair_patch`] gives) is the height. The loop (and for the thin plate the mesh's first
/// ring) stays fixed, so the patch keeps meeting the mesh along its loop and bulges
/// between: a dome over a hole, a pillow over the outline of a flat sheet. A negative
/// height bulges the other way. One patch per height comes back, in order.
///
/// The energy is minimised with the load's work subtracted, `E(x) − ∫ p·x dA`: `−L x = M p`
/// for the membrane, `L M⁻¹ L x = M p` for the thin plate (the systems of the
/// [module](self) with a right-hand side; the pressured membrane and the clamped plate of
/// S. Timoshenko, S. Woinowsky-Krieger, *Theory of plates and shells*, 1959). The pressure
/// at each new vertex is inversely proportional to its distance to the fixed vertices
/// (along the patch's edges), not uniform: under a uniform pressure a membrane rises with
/// the square of the local width, so the narrow parts of a loop stay flat while the wide
/// ones bulge, and a pillow on a flat sheet's outline folds onto the sheet at its narrow
/// parts unless it is made very high (alligator's jaws: half its loop radius with a
/// uniform pressure, an eighth with this one). The systems are linear, so every height is
/// the unloaded surface plus the response to that load, scaled: one factorisation with two
/// right-hand sides. A patch without new vertices, another energy, a direction that is
/// zero, a height that is not finite or a load that raises no vertex along the direction
/// is [`Declined`].
///
/// ```
/// use holefill::{detect_holes, fair::{inflate_patch, Fairing}, HalfEdgeMesh, Mesh, NonManifoldPolicy, Patch};
/// // a flat square ring around a square hole, and a patch with one new vertex in the plane
/// let mut positions = Vec::new();
/// for (x, y) in [(0., 0.), (3., 0.), (3., 3.), (0., 3.), (1., 1.), (2., 1.), (2., 2.), (1., 2.)] {
///     positions.push([x, y, 0.0]);
/// }
/// let triangles = vec![
///     [0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7],
/// ];
/// let mesh = Mesh::new(positions, triangles).unwrap();
/// let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap();
/// let hole = detect_holes(&he).into_iter().find(|h| !h.is_outer_border).unwrap();
/// let patch = Patch {
///     boundary: hole.vertices.clone(),
///     interior: vec![[1.5, 1.5, 0.0]],
///     triangles: vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]],
/// };
/// let up = [0.0, 0.0, 1.0];
/// let domes = inflate_patch(&he, &hole, &patch, Fairing::Harmonic, up, &[0.25, -0.25]).unwrap();
/// assert!((domes[0].interior[0][2] - 0.25).abs() < 1e-12);
/// assert!((domes[1].interior[0][2] + 0.25).abs() < 1e-12);
/// assert_eq!(domes[0].triangles, patch.triangles);
/// ```
pub fn inflate_patch(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    patch: &Patch,
    energy: Fairing,
    direction: [f64; 3],
    heights: &[f64],
) -> Result<Vec<Patch>, Declined> {
    let solve = match energy {
        Fairing::Harmonic => harmonic,
        Fairing::Biharmonic => |region: &Region, loads: &[Vec<DVec3>]| polyharmonic(region, 2, false, loads),
        other => {
            return Err(Declined::new(format!(
                "inflation: the {} fairing has no pressure form",
                other.name()
            )))
        }
    };
    let direction = DVec3::from_array(direction).normalize_or_zero();
    if direction == DVec3::ZERO || !heights.iter().all(|h| h.is_finite()) {
        return Err(Declined::new(
            "inflation: the direction or a height is not usable",
        ));
    }
    let region = Region::new(mesh, hole, patch, usize::from(energy == Fairing::Biharmonic), 0.0)?;
    if region.n_free == 0 {
        return Err(Declined::new("inflation: the patch has no new vertex to move"));
    }
    // the pressure at each new vertex, inversely proportional to its distance to the
    // fixed vertices
    let pressure: Vec<DVec3> = distance_to_fixed(&region)
        .iter()
        .map(|&d| direction / d)
        .collect();
    let [unloaded, loaded]: [Vec<DVec3>; 2] = solve(&region, &[pressure])?
        .try_into()
        .map_err(|_| Declined::new("inflation: the solve lost a load"))?;
    let response: Vec<DVec3> = loaded
        .iter()
        .zip(&unloaded)
        .map(|(loaded, rest)| *loaded - *rest)
        .collect();
    let peak = response
        .iter()
        .map(|u| u.dot(direction))
        .fold(0.0, f64::max);
    if !(peak > 0.0 && peak.is_finite()) {
        return Err(Declined::new("inflation: the load raises no vertex"));
    }
    Ok(heights
        .iter()
        .map(|&height| Patch {
            boundary: patch.boundary.clone(),
            interior: unloaded
                .iter()
                .zip(&response)
                .map(|(rest, u)| (*rest + (height / peak) * *u).to_array())
                .collect(),
            triangles: patch.triangles.clone(),
        })
        .collect())
}
