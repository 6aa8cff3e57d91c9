//! Hole filling: one independent [`Patch`] per hole, computed from a read-only mesh, then
//! validated and stitched by [`fill_holes`].

pub mod afm;
pub mod cdt;
pub mod minweight;
pub mod split;

use std::time::Instant;

use glam::DVec3;
use rayon::prelude::*;

use crate::clean::{shares_positions, unchanged_by_non_destructive, CleanOptions, CleanReport};
use crate::error::{Error, Result};
use crate::mesh::topology::WordMap;
use crate::refine::{refine_patch_with, Passes};
use crate::fair::Fairing;
use crate::holes::{detect_holes_by_component, Hole};
use crate::intersect::{
    patch_conflict, segment_crossings, triangles_intersect_shared, Aabb, Bvh, Conflict,
    TriangleIndex,
};
use crate::mesh::{HalfEdgeMesh, Mesh, NonManifoldPolicy, INVALID};

pub use cdt::cdt;
pub use minweight::min_weight;
pub use split::split;

/// The triangles that close one hole, computed without touching the mesh.
///
/// Vertex index `i` of a triangle refers to `boundary[i]` (a vertex of the input mesh) when
/// `i < boundary.len()`, and to `interior[i - boundary.len()]` (a new vertex) otherwise.
/// Triangles are oriented like the mesh around the hole: they follow the loop order of
/// [`crate::Hole::vertices`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Patch {
    /// Input-mesh vertex ids of the hole's loop, in loop order ([`crate::Hole::vertices`]).
    pub boundary: Vec<u32>,
    /// Positions of the vertices the patch adds.
    pub interior: Vec<[f64; 3]>,
    /// Triangles over the local numbering described above.
    pub triangles: Vec<[u32; 3]>,
}

impl Patch {
    /// The id of local vertex `v` in the stitched mesh, where the patch's new vertices are
    /// numbered from `first_new` on.
    #[inline]
    pub fn global_vertex(&self, v: u32, first_new: u32) -> u32 {
        let nb = self.boundary.len() as u32;
        if v < nb {
            self.boundary[v as usize]
        } else {
            first_new + v - nb
        }
    }

    /// Checks, before a stage reshapes the patch, that its loop is `hole`'s, that its
    /// boundary ids exist in `mesh` and that its new vertices are finite; the reason names
    /// the `stage`.
    pub fn check_belongs_to(&self, mesh: &HalfEdgeMesh, hole: &Hole, stage: &str) -> std::result::Result<(), Declined> {
        if self.boundary != hole.vertices {
            return Err(Declined::new(format!("{stage}: the patch does not belong to this hole")));
        }
        if self.boundary.iter().any(|&v| v as usize >= mesh.n_vertices()) {
            return Err(Declined::new(format!("{stage}: the patch does not belong to this mesh")));
        }
        if self.interior.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(Declined::new(format!("{stage}: the patch has a non-finite vertex")));
        }
        Ok(())
    }
}

/// The fill methods; `Auto` chooses one per hole.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum FillMethod {
    /// Constrained Delaunay triangulation of the loop projected on its plane.
    Cdt,
    /// Recursive splitting of a non-planar loop into planar ones (water-tight paper).
    Split,
    /// Advancing front mesh with the 75°/135° rules.
    Afm,
    /// Advancing front with the corner enhancement.
    Eafm,
    /// Minimum-weight triangulation (area and dihedral angle).
    MinWeight,
    /// Choose per hole.
    #[default]
    Auto,
}

impl FillMethod {
    /// Every method, `Auto` last.
    pub const ALL: [FillMethod; 6] = [
        FillMethod::Cdt,
        FillMethod::Split,
        FillMethod::Afm,
        FillMethod::Eafm,
        FillMethod::MinWeight,
        FillMethod::Auto,
    ];

    /// Lower-case name, as used by the CLI, Python and reports.
    ///
    /// ```
    /// use holefill::FillMethod;
    /// assert_eq!(FillMethod::MinWeight.name(), "minweight");
    /// assert_eq!(FillMethod::from_name("cdt"), Some(FillMethod::Cdt));
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            FillMethod::Cdt => "cdt",
            FillMethod::Split => "split",
            FillMethod::Afm => "afm",
            FillMethod::Eafm => "eafm",
            FillMethod::MinWeight => "minweight",
            FillMethod::Auto => "auto",
        }
    }
    /// The method with this [`FillMethod::name`].
    pub fn from_name(name: &str) -> Option<FillMethod> {
        FillMethod::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Why a method did not fill a hole; the engine then tries another method or leaves the
/// hole open and reports this reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Declined {
    pub reason: String,
}

impl Declined {
    /// A decline with the given reason.
    pub fn new(reason: impl Into<String>) -> Declined {
        Declined {
            reason: reason.into(),
        }
    }
}

/// What [`fill_holes`] fills and how.
#[derive(Debug, Clone, PartialEq)]
pub struct FillOptions {
    /// The method for every hole; `Auto` chooses per hole and falls back to the others.
    pub method: FillMethod,
    /// Leave holes with more boundary edges than this open.
    pub max_hole_edges: Option<usize>,
    /// Leave holes whose diameter (largest distance between two loop vertices) exceeds
    /// this open.
    pub max_hole_diameter: Option<f64>,
    /// Leave the outer border of each component open ([`Hole::is_outer_border`]).
    pub keep_borders: bool,
    /// Fill only the holes with these indices (in [`detect_holes`](crate::detect_holes) order); `None`: all.
    pub holes: Option<Vec<usize>>,
    /// Number of worker threads; `None`: rayon's global pool. The output does not depend
    /// on it.
    pub threads: Option<usize>,
    /// Fairing of each patch's new vertices ([`crate::fair::fair_patch`]).
    pub fairing: Fairing,
    /// Refine each patch to the density of the mesh around its hole
    /// ([`crate::refine::refine_patch`]).
    pub refine: bool,
    /// Target edge length of refinement relative to the ring's mean edge length.
    pub density: f64,
    /// Clean the mesh first with [`CleanOptions::non_destructive`] (weld identical
    /// positions along seams, drop degenerate and duplicate faces, orient), so that the
    /// seams of a file are not taken for holes; the result then starts with the cleaned
    /// mesh. The Python
    /// and command-line interfaces do this by default.
    pub clean_first: bool,
    /// Fill the holes whose own loop passes through the mesh ([`LOOP_PASSES_THROUGH_MESH`])
    /// too (the default). Every patch of such a hole intersects the faces its loop passes
    /// through (the input already intersects itself there), so its patches may cross the
    /// other parts (components) that the loop passes through and the faces of its own part
    /// that the loop passes through, and nothing else; the hole's
    /// [`HoleReport::crossing`] says so. `false` leaves those holes open with that reason.
    pub fill_pierced_loops: bool,
}

impl Default for FillOptions {
    fn default() -> Self {
        FillOptions {
            method: FillMethod::Auto,
            max_hole_edges: None,
            max_hole_diameter: None,
            keep_borders: false,
            holes: None,
            threads: None,
            fairing: Fairing::Auto,
            refine: true,
            density: 1.0,
            clean_first: false,
            fill_pierced_loops: true,
        }
    }
}

/// What happened to one hole.
#[derive(Debug, Clone, PartialEq)]
pub enum HoleStatus {
    /// A patch closes it.
    Filled,
    /// No method filled it cleanly; the reason of the last try.
    LeftOpen { reason: String },
    /// The options excluded it.
    Excluded { reason: String },
}

/// One method tried on a hole, and why it was not used (`None`: it was).
#[derive(Debug, Clone, PartialEq)]
pub struct MethodAttempt {
    pub method: FillMethod,
    /// Whether this was the inflated retry of the method ([`crate::fair::inflate_patch`])
    /// rather than its plain patch.
    pub inflated: bool,
    pub declined: Option<String>,
}

impl MethodAttempt {
    /// `"inflated"` or `"plain"`, as reports write it.
    pub fn kind(&self) -> &'static str {
        if self.inflated {
            "inflated"
        } else {
            "plain"
        }
    }
}

/// The report of one hole.
#[derive(Debug, Clone, PartialEq)]
pub struct HoleReport {
    /// Index of the hole in [`detect_holes`](crate::detect_holes) order.
    pub index: usize,
    /// Number of edges of the loop.
    pub boundary_edges: usize,
    pub perimeter: f64,
    /// The method whose patch was stitched.
    pub method: Option<FillMethod>,
    /// Every method tried, in order.
    pub tried: Vec<MethodAttempt>,
    pub new_vertices: usize,
    pub new_faces: usize,
    /// Wall time spent on this hole (methods and validation).
    pub seconds: f64,
    pub status: HoleStatus,
    /// Whether the stitched patch was refined.
    pub refined: bool,
    /// The fairing of the stitched patch ([`Fairing::None`] where it was not faired).
    pub fairing: Fairing,
    /// Why the stitched patch is less refined or faired than the options asked for.
    pub shape_note: Option<String>,
    /// For a hole whose loop passes through the mesh, tried with
    /// [`FillOptions::fill_pierced_loops`]: where its loop passes through the mesh and what
    /// its patches were allowed to cross.
    pub crossing: Option<String>,
}

/// What [`fill_holes`] did, hole by hole.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FillReport {
    pub holes: Vec<HoleReport>,
    pub input_vertices: usize,
    pub input_faces: usize,
    pub output_vertices: usize,
    pub output_faces: usize,
    /// Wall time of the whole call.
    pub seconds: f64,
    /// What the cleaning did, with [`FillOptions::clean_first`]; the input counts above
    /// are then those of the cleaned mesh.
    pub clean: Option<CleanReport>,
}

impl FillReport {
    /// Number of holes filled.
    pub fn filled(&self) -> usize {
        self.holes
            .iter()
            .filter(|h| h.status == HoleStatus::Filled)
            .count()
    }
    /// Number of holes that no method filled cleanly.
    pub fn left_open(&self) -> usize {
        self.holes
            .iter()
            .filter(|h| matches!(h.status, HoleStatus::LeftOpen { .. }))
            .count()
    }
    /// Number of holes the options excluded.
    pub fn excluded(&self) -> usize {
        self.holes
            .iter()
            .filter(|h| matches!(h.status, HoleStatus::Excluded { .. }))
            .count()
    }

    /// The report as a JSON object (`holes` is a list with one object per hole).
    pub fn to_json(&self) -> String {
        let mut s = String::new();
        s.push_str(&format!(
            "{{\"input_vertices\":{},\"input_faces\":{},\"output_vertices\":{},\"output_faces\":{},\"seconds\":{},\"filled\":{},\"left_open\":{},\"excluded\":{},\"holes\":[",
            self.input_vertices,
            self.input_faces,
            self.output_vertices,
            self.output_faces,
            json_number(self.seconds),
            self.filled(),
            self.left_open(),
            self.excluded()
        ));
        for (k, h) in self.holes.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            let (status, reason) = match &h.status {
                HoleStatus::Filled => ("filled", None),
                HoleStatus::LeftOpen { reason } => ("left_open", Some(reason)),
                HoleStatus::Excluded { reason } => ("excluded", Some(reason)),
            };
            let tried: Vec<String> = h
                .tried
                .iter()
                .map(|t| {
                    format!(
                        "{{\"method\":\"{}\",\"attempt\":\"{}\",\"declined\":{}}}",
                        t.method.name(),
                        t.kind(),
                        t.declined.as_deref().map_or("null".to_string(), json_string)
                    )
                })
                .collect();
            s.push_str(&format!(
                "{{\"index\":{},\"boundary_edges\":{},\"perimeter\":{},\"method\":{},\"tried\":[{}],\"new_vertices\":{},\"new_faces\":{},\"seconds\":{},\"status\":\"{}\",\"reason\":{},\"refined\":{},\"fairing\":\"{}\",\"shape_note\":{},\"crossing\":{}}}",
                h.index,
                h.boundary_edges,
                json_number(h.perimeter),
                h.method.map_or("null".to_string(), |m| format!("\"{}\"", m.name())),
                tried.join(","),
                h.new_vertices,
                h.new_faces,
                json_number(h.seconds),
                status,
                reason.map_or("null".to_string(), |r| json_string(r)),
                h.refined,
                h.fairing.name(),
                h.shape_note.as_deref().map_or("null".to_string(), json_string),
                h.crossing.as_deref().map_or("null".to_string(), json_string),
            ));
        }
        s.push_str("],\"clean\":");
        match &self.clean {
            Some(c) => {
                let fields: Vec<String> = c.counts().iter().map(|(k, v)| format!("\"{k}\":{v}")).collect();
                s.push_str(&format!("{{{}}}", fields.join(",")));
            }
            None => s.push_str("null"),
        }
        s.push('}');
        s
    }
}

fn json_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".to_string()
    }
}

pub(crate) fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The loop of a hole as the methods see it: positions, the mesh faces across its edges
/// and the mesh neighbours of its vertices. Built from a [`Hole`] after checking that it
/// belongs to the mesh, so the methods never index out of range.
pub(crate) struct HoleLoop {
    /// Loop vertex positions, in loop order.
    pub points: Vec<DVec3>,
    /// Unit normal of the mesh face across loop edge `i → i + 1` (zero where degenerate).
    pub face_normals: Vec<DVec3>,
    /// Unit normal of the surface at loop vertex `i` (area-weighted over its faces).
    pub vertex_normals: Vec<DVec3>,
    /// Sorted input ids of the mesh neighbours of loop vertex `i`.
    neighbors: Vec<Vec<u32>>,
    /// Input ids of the loop vertices.
    ids: Vec<u32>,
}

fn face_normal(mesh: &HalfEdgeMesh, f: u32) -> DVec3 {
    let [a, b, c] = mesh.face_vertices(f).map(|v| mesh.position(v));
    (b - a).cross(c - a)
}

impl HoleLoop {
    pub(crate) fn new(mesh: &HalfEdgeMesh, hole: &Hole) -> std::result::Result<HoleLoop, Declined> {
        let n = hole.vertices.len();
        if n < 3 {
            return Err(Declined::new(format!(
                "a loop of {n} edges cannot be triangulated"
            )));
        }
        if hole.half_edges.len() != n {
            return Err(Declined::new(
                "hole's half-edges and vertices differ in number",
            ));
        }
        let nh = mesh.n_half_edges() as u32;
        let mut copies: Vec<Vec<u32>> = vec![Vec::new(); n];
        for i in 0..n {
            let h = hole.half_edges[i];
            if h >= nh || !mesh.is_boundary(h) {
                return Err(Declined::new("hole does not belong to this mesh"));
            }
            let next_v = hole.vertices[(i + 1) % n];
            if mesh.original_vertex(mesh.origin(h)) != hole.vertices[i]
                || mesh.original_vertex(mesh.dest(h)) != next_v
            {
                return Err(Declined::new("hole does not belong to this mesh"));
            }
            copies[i].push(mesh.origin(h));
        }
        let mut sorted = hole.vertices.clone();
        sorted.sort_unstable();
        if sorted.windows(2).any(|w| w[0] == w[1]) {
            return Err(Declined::new("the loop passes a vertex twice"));
        }
        if !hole.pinch_vertices.is_empty() {
            // neighbours through every fan of a pinch vertex: the split copies of the
            // loop's vertices
            let mut at: Vec<(u32, usize)> = hole
                .vertices
                .iter()
                .enumerate()
                .map(|(i, &v)| (v, i))
                .collect();
            at.sort_unstable();
            for c in 0..mesh.n_vertices() as u32 {
                let v = mesh.original_vertex(c);
                if v != c {
                    if let Ok(k) = at.binary_search_by_key(&v, |e| e.0) {
                        copies[at[k].1].push(c);
                    }
                }
            }
        }
        let points: Vec<DVec3> = hole.vertices.iter().map(|&v| mesh.position(v)).collect();
        let face_normals = hole
            .half_edges
            .iter()
            .map(|&h| {
                mesh.face(mesh.twin(h))
                    .map_or(DVec3::ZERO, |f| face_normal(mesh, f).normalize_or_zero())
            })
            .collect();
        let mut neighbors = Vec::with_capacity(n);
        let mut vertex_normals = Vec::with_capacity(n);
        for cs in &copies {
            let mut nb = Vec::new();
            let mut normal = DVec3::ZERO;
            for &c in cs {
                for h in mesh.outgoing_half_edges(c) {
                    nb.push(mesh.original_vertex(mesh.dest(h)));
                    if let Some(f) = mesh.face(h) {
                        normal += face_normal(mesh, f);
                    }
                }
            }
            nb.sort_unstable();
            nb.dedup();
            neighbors.push(nb);
            vertex_normals.push(normal.normalize_or_zero());
        }
        Ok(HoleLoop {
            points,
            face_normals,
            vertex_normals,
            neighbors,
            ids: hole.vertices.clone(),
        })
    }

    /// Number of loop vertices.
    pub fn len(&self) -> usize {
        self.points.len()
    }
    /// Whether the mesh already has an edge between loop vertices `i` and `k`.
    pub fn is_mesh_edge(&self, i: usize, k: usize) -> bool {
        self.neighbors[i].binary_search(&self.ids[k]).is_ok()
    }
    /// Mean length of the loop's edges.
    pub fn mean_edge_length(&self) -> f64 {
        let n = self.len();
        (0..n)
            .map(|i| (self.points[(i + 1) % n] - self.points[i]).length())
            .sum::<f64>()
            / n as f64
    }
}

/// Sorted neighbour lists of the holes' loop vertices (CSR), for the edge test of
/// stitching: one pass over the mesh triangles, keeping only the corners at loop vertices.
struct LoopAdjacency {
    /// Row of each input vertex (INVALID for vertices on no loop).
    row: Vec<u32>,
    start: Vec<u32>,
    neighbors: Vec<u32>,
}

impl LoopAdjacency {
    fn new(mesh: &Mesh, holes: &[Hole]) -> LoopAdjacency {
        let mut row = vec![INVALID; mesh.positions.len()];
        let mut rows = 0u32;
        for v in holes.iter().flat_map(|h| &h.vertices) {
            if row[*v as usize] == INVALID {
                row[*v as usize] = rows;
                rows += 1;
            }
        }
        let mut start = vec![0u32; rows as usize + 1];
        for t in &mesh.triangles {
            for &v in t {
                if row[v as usize] != INVALID {
                    start[row[v as usize] as usize + 1] += 2;
                }
            }
        }
        for r in 0..rows as usize {
            start[r + 1] += start[r];
        }
        let mut fill = start.clone();
        let mut neighbors = vec![0u32; start[rows as usize] as usize];
        for t in &mesh.triangles {
            for k in 0..3 {
                let r = row[t[k] as usize];
                if r != INVALID {
                    for w in [t[(k + 1) % 3], t[(k + 2) % 3]] {
                        neighbors[fill[r as usize] as usize] = w;
                        fill[r as usize] += 1;
                    }
                }
            }
        }
        for r in 0..rows as usize {
            neighbors[start[r] as usize..start[r + 1] as usize].sort_unstable();
        }
        LoopAdjacency {
            row,
            start,
            neighbors,
        }
    }

    /// Whether a mesh triangle holds both `a` and `b` (`a` a loop vertex, `b != a`).
    fn has_edge(&self, a: u32, b: u32) -> bool {
        match self.row.get(a as usize) {
            Some(&r) if r != INVALID => {
                let r = r as usize;
                self.neighbors[self.start[r] as usize..self.start[r + 1] as usize]
                    .binary_search(&b)
                    .is_ok()
            }
            _ => false,
        }
    }
}

/// The read-only view of the mesh that every hole's fill and validation shares.
struct Context<'a> {
    he: &'a HalfEdgeMesh,
    index: TriangleIndex<'a>,
    adjacency: LoopAdjacency,
    /// Component (of [`HalfEdgeMesh::face_components`]) of each input face; `u32::MAX`
    /// for faces the half-edge view skipped.
    face_component: Vec<u32>,
    /// The holes whose own loop passes through the mesh, by their first half-edge.
    pierced: WordMap<u32, Pierced>,
}

impl<'a> Context<'a> {
    /// The view shared by the fills of `holes` (found in `he`, the half-edge view of
    /// `mesh`; `index` over `mesh`'s faces): each face's component and the holes whose
    /// own loop passes through the mesh.
    fn new(
        mesh: &Mesh,
        he: &'a HalfEdgeMesh,
        holes: &[Hole],
        index: TriangleIndex<'a>,
        options: &FillOptions,
    ) -> Context<'a> {
        let mut face_component = vec![u32::MAX; mesh.triangles.len()];
        for (f, &c) in he.face_components().0.iter().enumerate() {
            face_component[he.input_face(f as u32) as usize] = c;
        }
        let component_faces: Vec<Vec<u32>> = if options.fill_pierced_loops {
            let mut faces = vec![Vec::new(); he.face_components().1];
            for (f, &c) in face_component.iter().enumerate() {
                if c != u32::MAX {
                    faces[c as usize].push(f as u32);
                }
            }
            faces
        } else {
            Vec::new()
        };
        // a cancelled fill skips the rest (fill_impl then stops: crate::cancel)
        let cancel = crate::cancel::current().unwrap_or_default();
        let pierced = holes
            .par_iter()
            .filter(|_| !cancel.is_cancelled())
            .filter_map(|h| {
                pierced_loop(&index, &face_component, &component_faces, h, options.fill_pierced_loops)
                    .map(|p| (h.half_edges[0], p))
            })
            .collect::<Vec<_>>()
            .into_iter()
            .collect();
        Context {
            he,
            index,
            adjacency: LoopAdjacency::new(mesh, holes),
            face_component,
            pierced,
        }
    }
}

/// Appends the patches to `mesh`, each patch's new vertices after the mesh's.
fn stitch<'p>(mesh: &mut Mesh, patches: impl Iterator<Item = &'p Patch>) {
    for patch in patches {
        let base = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(&patch.interior);
        mesh.triangles
            .extend(patch.triangles.iter().map(|t| t.map(|v| patch.global_vertex(v, base))));
    }
}

/// Rounds of [`refill_against_stitched`] at most.
const STITCHED_ROUNDS: usize = 4;

/// Whether a hole was left open because its patch conflicted with another hole's.
fn lost_conflict(report: &HoleReport) -> bool {
    matches!(&report.status, HoleStatus::LeftOpen { reason }
        if reason.starts_with(PATCH_CONFLICT) || reason.starts_with(EDGE_CONFLICT))
}

/// Fills again the holes (of `holes`, found in the mesh before stitching) whose patches
/// lost a conflict with a neighbouring hole's, now against `out` with the winners
/// stitched in: the loser's loop is still a hole of `out`, and its new patch is validated
/// against the winners' triangles like against any mesh face. Losers that conflict among
/// themselves go on to the next round, up to [`STITCHED_ROUNDS`]; the patches are
/// appended to `out` and each refilled hole's note says so.
fn refill_against_stitched(
    out: &mut Mesh,
    options: &FillOptions,
    holes: &[Hole],
    reports: &mut [HoleReport],
) -> Result<()> {
    for _ in 0..STITCHED_ROUNDS {
        let losers: Vec<usize> = (0..reports.len()).filter(|&k| lost_conflict(&reports[k])).collect();
        if losers.is_empty() {
            return Ok(());
        }
        let view = View::build(out, false)?;
        // a loop is known by the directed edge from its smallest vertex, in input vertex
        // ids (the stitched view may start it elsewhere)
        let key = |h: &Hole| {
            let n = h.vertices.len();
            let (i, &v) = h.vertices.iter().enumerate().min_by_key(|e| e.1).expect("a loop has vertices");
            (v, h.vertices[(i + 1) % n])
        };
        let mut by_key: Vec<((u32, u32), usize)> =
            view.holes.iter().enumerate().map(|(i, h)| (key(h), i)).collect();
        by_key.sort_unstable();
        let found: Vec<(usize, usize)> = losers
            .iter()
            .filter_map(|&k| {
                by_key
                    .binary_search_by(|e| e.0.cmp(&key(&holes[k])))
                    .ok()
                    .map(|i| (k, by_key[i].1))
            })
            .collect();
        let View {
            he, holes: now, index, ..
        } = view;
        let ctx = Context::new(out, &he, &now, index, options);
        let (mut round_reports, mut round_patches): (Vec<HoleReport>, Vec<Option<Patch>>) = found
            .par_iter()
            .map(|&(k, i)| fill_one(&ctx, options, k, &now[i]))
            .collect::<Vec<_>>()
            .into_iter()
            .unzip();
        resolve_cross_conflicts(&ctx, &mut round_patches, &mut round_reports, &vec![0; found.len()]);
        drop(ctx);
        let mut progress = false;
        for ((&(k, _), mut report), patch) in found.iter().zip(round_reports).zip(&round_patches) {
            let why = match &reports[k].status {
                HoleStatus::LeftOpen { reason } => reason.clone(),
                _ => String::new(),
            };
            report.seconds += reports[k].seconds;
            if patch.is_some() {
                progress = true;
                let note = format!("refilled after its neighbours' patches were stitched: the first patch {why}");
                report.shape_note = Some(match report.shape_note.take() {
                    Some(n) => format!("{note}; {n}"),
                    None => note,
                });
            }
            reports[k] = report;
        }
        stitch(out, round_patches.iter().flatten());
        if !progress {
            return Ok(());
        }
    }
    Ok(())
}

/// The start of the reason of a hole whose patch intersects an earlier hole's patch.
const PATCH_CONFLICT: &str = "patch intersects hole";
/// The start of the reason of a hole whose patch adds an edge an earlier hole's adds.
const EDGE_CONFLICT: &str = "adds an edge that hole";

/// Why a patch failed validation, and the mesh face it hit if it intersects the mesh.
struct Rejection {
    declined: Declined,
    mesh_face: Option<u32>,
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
fn validate_patch(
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
fn validate_placement(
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
struct PatchTopology {
    /// `(from, to, triangle)` of every directed patch edge, sorted.
    directed: Vec<(u32, u32, u32)>,
}

impl PatchTopology {
    fn check(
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

/// Largest distance between two loop vertices (exact, quadratic; only asked for when an
/// option needs it).
fn loop_diameter_exceeds(points: &[DVec3], limit: f64) -> bool {
    let l2 = limit * limit;
    points.iter().enumerate().any(|(i, p)| {
        points[i + 1..]
            .iter()
            .any(|q| (*q - *p).length_squared() > l2)
    })
}

/// Whether the faces beside the loop face the way of the hole's plane normal or stand
/// across it: the test of `auto` for a loop that CDT can fill by projection.
fn ring_agrees_with_plane(lp: &HoleLoop, normal: DVec3) -> bool {
    // faces standing across the plane (the rim of a tube) agree; facing against it not
    let mean = lp.face_normals.iter().map(|n| n.dot(normal)).sum::<f64>() / lp.len() as f64;
    mean > -0.2
}

/// Why no flat patch is tried on a loop that [`bounds_flat_sheet`] (only inflated ones).
pub const FLAT_SHEET: &str =
    "the faces beside the loop lie in its plane over the hole (it bounds a flat sheet): any flat patch would fold onto them";

/// The start of the reason of a hole left open because patches crossed another
/// component: its loop lies inside or against another part of the mesh.
pub const CROSSES_OTHER_PART: &str =
    "every patch tried crosses another part of the mesh, component";

/// The start of the reason of a hole left open because an edge of its own loop passes
/// through a mesh face (the loop runs through another part of the mesh, as the teapot's
/// handle end through its body): every patch contains that edge, so every patch would
/// intersect that face.
pub const LOOP_PASSES_THROUGH_MESH: &str = "the loop itself passes through the mesh";

/// A hole whose own loop passes through mesh faces ([`LOOP_PASSES_THROUGH_MESH`]).
struct Pierced {
    /// Why it is left open (with [`FillOptions::fill_pierced_loops`] off).
    reason: String,
    /// What its report says when it is filled anyway.
    crossing: String,
    /// The faces its patches may intersect when it is filled anyway, in increasing order:
    /// every face of the other components that the loop passes through and the faces of
    /// its own component that the loop passes through.
    crossable: Vec<u32>,
}

/// Whether an edge of `hole`'s loop passes through a mesh face, and if so what that allows
/// with `fill_pierced_loops` (`component_faces`: the faces of each component, in order).
fn pierced_loop(
    index: &TriangleIndex<'_>,
    face_component: &[u32],
    component_faces: &[Vec<u32>],
    hole: &Hole,
    fill_pierced_loops: bool,
) -> Option<Pierced> {
    let n = hole.vertices.len();
    let mut crossed: Vec<(u32, u32, u32)> = Vec::new();
    for i in 0..n {
        let (a, b) = (hole.vertices[i], hole.vertices[(i + 1) % n]);
        crossed.extend(segment_crossings(index, a, b).into_iter().map(|f| (a, b, f)));
    }
    let &(a, b, f) = crossed.first()?;
    let part = |f: u32| face_component.get(f as usize).copied().filter(|&c| c != u32::MAX);
    let other = match part(f) {
        Some(c) if c as usize != hole.component => format!(" (another part, component {c})"),
        _ => String::new(),
    };
    let reason = format!(
        "{LOOP_PASSES_THROUGH_MESH}: its edge {a}–{b} crosses mesh face {f}{other}, so every patch would intersect that face"
    );
    let mut parts: Vec<u32> = crossed
        .iter()
        .filter_map(|&(_, _, f)| part(f))
        .filter(|&c| c as usize != hole.component)
        .collect();
    parts.sort_unstable();
    parts.dedup();
    let mut own: Vec<u32> = crossed
        .iter()
        .map(|&(_, _, f)| f)
        .filter(|&f| part(f).is_none_or(|c| c as usize == hole.component))
        .collect();
    own.sort_unstable();
    own.dedup();
    let mut allowed = Vec::new();
    if !parts.is_empty() {
        allowed.push(format!("the other part(s) {parts:?}"));
    }
    if !own.is_empty() {
        allowed.push(format!("{} face(s) of its own part that the loop passes through", own.len()));
    }
    let crossing = format!(
        "its loop passes through {} mesh face(s), the first at its edge {a}–{b}; its patch may cross {} (fill_pierced_loops)",
        crossed.len(),
        allowed.join(" and ")
    );
    let crossable = if fill_pierced_loops {
        let mut faces: Vec<u32> = parts
            .iter()
            .flat_map(|&c| component_faces[c as usize].iter().copied())
            .chain(own)
            .collect();
        faces.sort_unstable();
        faces
    } else {
        Vec::new()
    };
    Some(Pierced {
        reason,
        crossing,
        crossable,
    })
}

/// Whether every face beside the loop lies in the hole's plane facing against the patch
/// normal: the loop is the border of a flat sheet, and a patch could only cover the
/// sheet's back.
fn bounds_flat_sheet(lp: &HoleLoop, normal: DVec3) -> bool {
    lp.face_normals.iter().all(|n| n.dot(normal) < -0.999)
}

/// Why the inflated patches of a loop that [`bounds_sheet`] are tried before its plain ones.
pub const SHEET: &str =
    "the faces beside the loop face away from the patch over the hole (it bounds a sheet): a plain patch would have to turn back onto them";

/// Whether every face beside the loop faces against the patch normal to within
/// [`SHEET_DEGREES`]: the surface turns back over the hole at every loop edge, as along
/// the outline of a sheet (a height field, flat or curved), where a plain patch lies on or
/// across the sheet and a pillow behind it is the likely fill.
fn bounds_sheet(lp: &HoleLoop, normal: DVec3) -> bool {
    let cos = SHEET_DEGREES.to_radians().cos();
    lp.face_normals.iter().all(|n| n.dot(normal) < -cos)
}

/// Largest angle between a face beside a sheet's outline and the reverse of the patch
/// normal. Measured: the faces beside the outline of a wavy height-field grid (z = 0.05
/// sin 6x cos 5y over the unit square) are within 17.4° of it, and its plain patches all
/// fold onto the sheet or cross it; the open ends of the teapot and suzanne, closed by
/// plain patches, have faces at 52° to 68°.
const SHEET_DEGREES: f64 = 25.0;

/// Loops up to this many edges are filled by minimum weight first.
const SMALL_HOLE_EDGES: usize = 16;

/// The methods `auto` tries on a hole, in order: minimum weight first for small holes,
/// CDT for flat projectable ones, the advancing front for curved projectable ones, and
/// splitting for loops that do not project; the others follow as fallbacks. The outline
/// of a sheet counts as flat and projectable (its patch is inflated behind the sheet, and
/// a CDT pillow is the lowest and quickest to validate).
/// `lp` is the hole's loop (`None` where it has none) and `sheet` whether it bounds a
/// sheet ([`bounds_sheet`]).
fn auto_methods(hole: &Hole, lp: Option<&HoleLoop>, sheet: bool) -> Vec<FillMethod> {
    use FillMethod::*;
    let normal = DVec3::from_array(hole.normal);
    let projectable = hole.projection_is_simple
        && (sheet || lp.is_some_and(|lp| ring_agrees_with_plane(lp, normal)));
    if hole.edge_count() <= SMALL_HOLE_EDGES {
        vec![MinWeight, Cdt, Afm, Split]
    } else if projectable && (sheet || hole.planarity <= FLAT_PLANARITY) {
        vec![Cdt, Afm, Split, MinWeight]
    } else if projectable {
        vec![Afm, Cdt, Eafm, Split, MinWeight]
    } else {
        vec![Split, Afm, Eafm, MinWeight, Cdt]
    }
}

/// Loops whose [`Hole::planarity`] is at most this are flat enough for CDT first.
const FLAT_PLANARITY: f64 = 0.01;

fn run_method(
    ctx: &Context<'_>,
    method: FillMethod,
    hole: &Hole,
) -> std::result::Result<Patch, Declined> {
    match method {
        FillMethod::Cdt => cdt(ctx.he, hole),
        FillMethod::Split => split::split_with_index(ctx.he, hole, &ctx.index),
        FillMethod::MinWeight => min_weight(ctx.he, hole),
        FillMethod::Afm => afm::advancing_front(ctx.he, hole, false),
        FillMethod::Eafm => afm::advancing_front(ctx.he, hole, true),
        FillMethod::Auto => Err(Declined::new("auto is not a method of its own")),
    }
}

/// Fills one hole: the methods in order until one's patch validates.
fn fill_one(
    ctx: &Context<'_>,
    options: &FillOptions,
    index: usize,
    hole: &Hole,
) -> (HoleReport, Option<Patch>) {
    let started = Instant::now();
    let mut report = HoleReport {
        index,
        boundary_edges: hole.edge_count(),
        perimeter: hole.perimeter,
        method: None,
        tried: Vec::new(),
        new_vertices: 0,
        new_faces: 0,
        seconds: 0.0,
        status: HoleStatus::Filled,
        refined: false,
        fairing: Fairing::None,
        shape_note: None,
        crossing: None,
    };
    let excluded = if options
        .holes
        .as_ref()
        .is_some_and(|sel| !sel.contains(&index))
    {
        Some("not selected".to_string())
    } else if options.keep_borders && hole.is_outer_border {
        Some("outer border kept (keep_borders)".to_string())
    } else if let Some(max) = options.max_hole_edges.filter(|&m| hole.edge_count() > m) {
        Some(format!(
            "{} boundary edges exceed max_hole_edges {max}",
            hole.edge_count()
        ))
    } else {
        options
            .max_hole_diameter
            .filter(|&d| {
                let points: Vec<DVec3> = hole.vertices.iter().map(|&v| ctx.he.position(v)).collect();
                loop_diameter_exceeds(&points, d)
            })
            .map(|d| format!("diameter exceeds max_hole_diameter {d}"))
    };
    if let Some(reason) = excluded {
        report.status = HoleStatus::Excluded { reason };
        report.seconds = started.elapsed().as_secs_f64();
        return (report, None);
    }
    if hole.edge_count() > crate::limits::LARGEST_HOLE_EDGES {
        report.status = HoleStatus::LeftOpen {
            reason: crate::limits::largest_hole_reason(hole.edge_count()),
        };
        return (report, None);
    }
    if let Some(pierced) = ctx.pierced.get(&hole.half_edges[0]) {
        if !options.fill_pierced_loops {
            report.status = HoleStatus::LeftOpen {
                reason: pierced.reason.clone(),
            };
            report.seconds = started.elapsed().as_secs_f64();
            return (report, None);
        }
        report.crossing = Some(pierced.crossing.clone());
    }
    let lp = HoleLoop::new(ctx.he, hole).ok();
    let normal = DVec3::from_array(hole.normal);
    // the flat patches of a flat sheet's outline would lie on the sheet: only inflated ones
    let flat_sheet = lp.as_ref().is_some_and(|lp| bounds_flat_sheet(lp, normal));
    // the outline of a curved sheet: inflated ones first, the plain ones after them
    let sheet = !flat_sheet && lp.as_ref().is_some_and(|lp| bounds_sheet(lp, normal));
    let methods = if options.method == FillMethod::Auto {
        auto_methods(hole, lp.as_ref(), flat_sheet || sheet)
    } else {
        vec![options.method]
    };
    let mut raw = RawPatches::default();
    // the method, its patch, how it is shaped and whether it is inflated
    let mut result: Option<(FillMethod, Patch, Shaping, bool)> = None;
    let mut last_reason = String::new();
    let mut crossed_part = None;
    let mut inflated_failure = None;
    if flat_sheet || sheet {
        last_reason = if flat_sheet { FLAT_SHEET } else { SHEET }.to_string();
        match fill_inflated(ctx, options, hole, &methods, &mut raw, &mut report.tried) {
            Ok(found) => result = Some(found),
            Err(reason) => inflated_failure = Some(reason),
        }
    }
    if result.is_none() && !flat_sheet {
        let plain = fill_plain(ctx, options, hole, &methods, &mut raw, &mut report.tried);
        match plain {
            Ok((method, patch, shaping)) => result = Some((method, patch, shaping, false)),
            Err((reason, part)) => {
                last_reason = reason;
                crossed_part = part;
            }
        }
    }
    if result.is_none() && inflated_failure.is_none() {
        match fill_inflated(ctx, options, hole, &methods, &mut raw, &mut report.tried) {
            Ok(found) => result = Some(found),
            Err(reason) => inflated_failure = Some(reason),
        }
    }
    let result = match (result, inflated_failure) {
        (Some((method, patch, mut shaping, inflated)), _) => {
            if inflated {
                shaping.note = shaping
                    .note
                    .map(|note| format!("{note}; without inflation: {last_reason}"));
            }
            report.record_fill(method, inflated, &patch, shaping);
            Some(patch)
        }
        (None, inflated) => {
            let inflated = inflated.unwrap_or_default();
            let reason = match crossed_part {
                Some(c) => format!("{CROSSES_OTHER_PART} {c} ({last_reason}; {inflated})"),
                None => format!("{last_reason}; {inflated}"),
            };
            report.status = HoleStatus::LeftOpen { reason };
            None
        }
    };
    report.seconds = started.elapsed().as_secs_f64();
    (report, result)
}

/// The patch of each method for one hole, made on first use and shared by its plain and
/// inflated attempts.
#[derive(Default)]
struct RawPatches {
    made: Vec<(FillMethod, std::result::Result<Patch, Declined>)>,
}

impl RawPatches {
    fn get(
        &mut self,
        ctx: &Context<'_>,
        method: FillMethod,
        hole: &Hole,
    ) -> std::result::Result<Patch, Declined> {
        if let Some((_, made)) = self.made.iter().find(|(m, _)| *m == method) {
            return made.clone();
        }
        let made = run_method(ctx, method, hole);
        self.made.push((method, made.clone()));
        made
    }

    /// The first of `earlier` whose patch is `method`'s (both made): every attempt on it
    /// ends as that one's did (all methods give a 3-edge loop its one triangle).
    fn same_as(&self, method: FillMethod, earlier: &[FillMethod]) -> Option<FillMethod> {
        let patch = |m: FillMethod| {
            self.made
                .iter()
                .find(|(made, _)| *made == m)
                .and_then(|(_, p)| p.as_ref().ok())
        };
        let own = patch(method)?;
        earlier.iter().copied().find(|&e| e != method && patch(e) == Some(own))
    }

    /// Whether `method`'s patch repeats one of the `earlier` methods' ([`Self::same_as`]);
    /// if so the attempt is recorded in `tried` as declined for that, and need not run.
    fn repeats_earlier(
        &self,
        method: FillMethod,
        earlier: &[FillMethod],
        inflated: bool,
        tried: &mut Vec<MethodAttempt>,
    ) -> bool {
        let Some(twin) = self.same_as(method, earlier) else {
            return false;
        };
        tried.push(MethodAttempt {
            method,
            inflated,
            declined: Some(format!("the same patch as {}'s", twin.name())),
        });
        true
    }
}

/// The plain attempts of [`fill_one`]: each method's patch refined and faired
/// ([`shape_patch`]) in order until one validates finished; else the first that validates
/// less finished; a method whose patch is an earlier method's is passed over, its attempt
/// would end the same. A patch rejected for crossing another part of the mesh ends the plain
/// attempts: fairing decides where a patch lies, not the method's triangulation, so the
/// other methods' patches across the same opening cross that part too (the inflated
/// attempts may clear it). Every declined attempt is added to `tried`; a failure is the
/// reason of the last try and the part crossed.
fn fill_plain(
    ctx: &Context<'_>,
    options: &FillOptions,
    hole: &Hole,
    methods: &[FillMethod],
    raw: &mut RawPatches,
    tried: &mut Vec<MethodAttempt>,
) -> std::result::Result<(FillMethod, Patch, Shaping), (String, Option<u32>)> {
    let mut fallback: Option<(FillMethod, Patch, Shaping)> = None;
    let mut last_reason = String::new();
    let mut crossed_part = None;
    for (i, &method) in methods.iter().enumerate() {
        let patch = raw.get(ctx, method, hole);
        if raw.repeats_earlier(method, &methods[..i], false, tried) {
            continue;
        }
        let outcome = patch
            .map_err(Rejection::from)
            .and_then(|patch| shape_patch(ctx, options, hole, patch));
        match outcome {
            Ok((patch, shaping)) if shaping.is_finished(options) => {
                return Ok((method, patch, shaping));
            }
            Ok((patch, shaping)) => {
                // a less finished patch of this method; a later method may shape fully
                tried.push(MethodAttempt {
                    method,
                    inflated: false,
                    declined: Some(format!(
                        "{} (kept as a fallback)",
                        shaping.note.as_deref().unwrap_or("not fully shaped")
                    )),
                });
                fallback.get_or_insert((method, patch, shaping));
            }
            Err(Rejection {
                declined,
                mesh_face,
            }) => {
                last_reason = format!("{}: {}", method.name(), declined.reason);
                tried.push(MethodAttempt {
                    method,
                    inflated: false,
                    declined: Some(declined.reason),
                });
                let part = mesh_face.and_then(|f| ctx.face_component.get(f as usize).copied());
                if let Some(c) = part.filter(|&c| c as usize != hole.component && c != u32::MAX) {
                    crossed_part = Some(c);
                    break;
                }
            }
        }
    }
    match fallback {
        Some((method, patch, shaping)) => {
            // the kept fallback becomes the last attempt, the one used
            if let Some(k) = tried.iter().position(|a| a.method == method && !a.inflated) {
                tried.remove(k);
            }
            Ok((method, patch, shaping))
        }
        None => Err((last_reason, crossed_part)),
    }
}

/// Heights of the inflated patches of [`fill_inflated`], as shares of the loop's radius
/// (that of the disc with the loop's projected area), tried from the lowest. The lowest
/// that validates is used: on the outline of a flat sheet (woody, alligator), the membrane
/// needs enough height that its triangles leave the sheet at its narrowest parts (woody
/// 1/16, alligator 1/8).
const INFLATION_HEIGHTS: [f64; 5] = [0.0625, 0.125, 0.25, 0.5, 1.0];

/// The inflated attempts of [`fill_one`] for a hole whose plain patches all failed
/// validation, typically because they cross something that sits in the hole (an object in
/// the opening), or whose loop is a sheet's outline ([`bounds_sheet`]): each method's
/// patch, refined, is inflated by [`crate::fair::inflate_patch`] — the fairing energy
/// under a pressure along the hole's normal, outward (the way the patch faces) and
/// inward — to the heights of [`INFLATION_HEIGHTS`] from the lowest, the thin plate before
/// the membrane where the options fair with the thin plate, until one validates. The
/// inflated patches of a method share its triangles, so their topology is checked once (a
/// method whose triangulation fails it is dropped before any solve), each candidate only
/// for its shape and intersections, the membrane is solved only when a thin plate
/// candidate fails, and a method whose patch is an earlier one's is passed over. When every candidate of a method intersects the mesh, the other
/// methods are not tried: the energy and the load, not the triangulation, decide where an
/// inflated patch lies, so theirs would intersect it too. The note says the patch was
/// inflated, which way, with which energy and how high; each method that gives no
/// candidate that validates is added to `tried` as an inflated attempt with the reason of
/// its last candidate, and a failure is the reason of the last try.
fn fill_inflated(
    ctx: &Context<'_>,
    options: &FillOptions,
    hole: &Hole,
    methods: &[FillMethod],
    raw: &mut RawPatches,
    tried: &mut Vec<MethodAttempt>,
) -> std::result::Result<(FillMethod, Patch, Shaping, bool), String> {
    let energies: &[Fairing] = if matches!(options.fairing, Fairing::Biharmonic | Fairing::Triharmonic | Fairing::Auto) {
        &[Fairing::Biharmonic, Fairing::Harmonic]
    } else {
        &[Fairing::Harmonic]
    };
    let radius = if hole.projected_area > 0.0 {
        (hole.projected_area / std::f64::consts::PI).sqrt()
    } else {
        hole.perimeter / std::f64::consts::TAU
    };
    let sides = [("outward", 1.0), ("inward", -1.0)];
    let heights: Vec<f64> = INFLATION_HEIGHTS
        .iter()
        .flat_map(|&share| sides.map(|(_, sign)| sign * share * radius))
        .collect();
    let mut last = "inflation: no method gave a patch".to_string();
    for (i, &method) in methods.iter().enumerate() {
        let patch = raw.get(ctx, method, hole);
        if raw.repeats_earlier(method, &methods[..i], true, tried) {
            continue;
        }
        let mut decline = |reason: String, last: &mut String| {
            *last = format!("inflation: {}: {reason}", method.name());
            tried.push(MethodAttempt {
                method,
                inflated: true,
                declined: Some(reason),
            });
        };
        let raw = match patch {
            Ok(p) => p,
            Err(d) => {
                decline(d.reason, &mut last);
                continue;
            }
        };
        let (base, refined) = match options
            .refine
            .then(|| crate::refine::refine_patch(ctx.he, hole, &raw, options.density))
        {
            Some(Ok(p)) => (p, true),
            _ => (raw, false),
        };
        let base = split_loop_triangles(ctx.he, base);
        let topology = match PatchTopology::check(ctx, hole, &base) {
            Ok(t) => t,
            Err(d) => {
                decline(d.reason, &mut last);
                continue;
            }
        };
        // each energy's candidates, solved when first needed (`None`: not yet)
        let mut inflated: Vec<Option<std::result::Result<Vec<Patch>, Declined>>> =
            vec![None; energies.len()];
        let mut failure = String::new();
        let mut only_mesh_hits = true;
        for (k, &height) in heights.iter().enumerate() {
            let (share, side) = (INFLATION_HEIGHTS[k / 2], sides[k % 2].0);
            for (e, &energy) in energies.iter().enumerate() {
                let candidates = inflated[e].get_or_insert_with(|| {
                    crate::fair::inflate_patch(ctx.he, hole, &base, energy, hole.normal, &heights)
                });
                let patches = match candidates {
                    Ok(patches) => patches,
                    Err(d) => {
                        failure = d.reason.clone();
                        only_mesh_hits = false;
                        continue;
                    }
                };
                match validate_placement(ctx, hole, &patches[k], &topology) {
                    Ok(()) => {
                        let shaping = Shaping {
                            refined,
                            fairing: energy,
                            note: Some(format!(
                                "inflated {side}: {} under pressure, height {share} × loop radius ({:.4})",
                                if energy == Fairing::Biharmonic { "thin plate" } else { "membrane" },
                                height.abs()
                            )),
                        };
                        return Ok((method, patches.swap_remove(k), shaping, true));
                    }
                    Err(r) => {
                        only_mesh_hits &= r.mesh_face.is_some();
                        failure = format!(
                            "every candidate up to {share} × loop radius rejected, the last: {}",
                            r.declined.reason
                        )
                    }
                }
            }
        }
        decline(failure, &mut last);
        if only_mesh_hits {
            break;
        }
    }
    Err(last)
}

/// `patch` with every triangle whose three corners are loop vertices split, so that each
/// triangle has a vertex that inflation moves (a triangle on the loop alone stays where the
/// loop is, and on a flat sheet's outline it lies on the sheet): at the midpoint of its
/// longest edge inside the patch, which splits the triangle beyond that edge too, or, for a
/// triangle whose three edges are loop edges, at its centroid.
fn split_loop_triangles(mesh: &HalfEdgeMesh, mut patch: Patch) -> Patch {
    let nb = patch.boundary.len() as u32;
    let is_loop_edge = |a: u32, b: u32| (a + 1) % nb == b || (b + 1) % nb == a;
    while let Some(k) = patch.triangles.iter().position(|t| t.iter().all(|&v| v < nb)) {
        let pos = |v: u32| {
            if v < nb {
                mesh.position(patch.boundary[v as usize])
            } else {
                DVec3::from_array(patch.interior[(v - nb) as usize])
            }
        };
        let t = patch.triangles[k];
        let m = nb + patch.interior.len() as u32;
        let chord = (0..3)
            .filter(|&e| !is_loop_edge(t[e], t[(e + 1) % 3]))
            .max_by(|&e, &f| {
                let len = |e: usize| (pos(t[(e + 1) % 3]) - pos(t[e])).length_squared();
                len(e).total_cmp(&len(f))
            });
        let across = chord.and_then(|e| {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            patch
                .triangles
                .iter()
                .position(|u| (0..3).any(|i| u[i] == b && u[(i + 1) % 3] == a))
                .map(|j| (e, j))
        });
        match across {
            Some((e, j)) => {
                let (a, b, c) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
                let u = patch.triangles[j];
                let i = (0..3).find(|&i| u[i] == b).unwrap_or(0);
                let d = u[(i + 2) % 3];
                patch.interior.push((0.5 * (pos(a) + pos(b))).to_array());
                patch.triangles[k] = [a, m, c];
                patch.triangles[j] = [b, m, d];
                patch.triangles.push([m, b, c]);
                patch.triangles.push([m, a, d]);
            }
            None => {
                let [a, b, c] = t;
                patch.interior.push(((pos(a) + pos(b) + pos(c)) / 3.0).to_array());
                patch.triangles[k] = [a, b, m];
                patch.triangles.push([b, c, m]);
                patch.triangles.push([c, a, m]);
            }
        }
    }
    patch
}

/// What [`shape_patch`] kept of the refinement and fairing the options asked for.
struct Shaping {
    refined: bool,
    fairing: Fairing,
    note: Option<String>,
}

impl Shaping {
    /// Whether the patch is as refined as the options asked and faired with the asked
    /// fairing or one of its [`Fairing::fallbacks`] (a patch that is not faired while the
    /// options fair sends `auto` on to its other methods).
    fn is_finished(&self, options: &FillOptions) -> bool {
        self.refined == options.refine
            && (self.fairing == options.fairing || options.fairing.fallbacks().contains(&self.fairing))
    }
}

impl HoleReport {
    /// Records that `method`'s `patch` (`inflated` or plain), shaped as `shaping` says,
    /// fills the hole.
    fn record_fill(&mut self, method: FillMethod, inflated: bool, patch: &Patch, shaping: Shaping) {
        self.refined = shaping.refined;
        self.fairing = shaping.fairing;
        self.shape_note = shaping.note;
        self.tried.push(MethodAttempt {
            method,
            inflated,
            declined: None,
        });
        self.method = Some(method);
        self.new_vertices = patch.interior.len();
        self.new_faces = patch.triangles.len();
    }
}

/// Refines and fairs a method's patch as the options ask (refine, fair, then the
/// refinement's flips and tangential relaxation once more on the faired surface), and
/// returns the most finished version that validates: refined and faired with the asked
/// fairing, then with each lower-order fairing of [`Fairing::fallbacks`], then refined
/// only, then the method's own patch. Each version is made only when the ones before it
/// fail. The note says why a finished version was dropped.
fn shape_patch(
    ctx: &Context<'_>,
    options: &FillOptions,
    hole: &Hole,
    raw: Patch,
) -> std::result::Result<(Patch, Shaping), Rejection> {
    let mut notes: Vec<String> = Vec::new();
    // a patch that will be faired is refined fully after fairing, and lightly before
    let faired_later = options.fairing != Fairing::None;
    let refined = if options.refine {
        let passes = if faired_later {
            Passes::BEFORE_FAIRING
        } else {
            Passes::FULL
        };
        match refine_patch_with(ctx.he, hole, &raw, options.density, passes) {
            Ok(p) => Some(p),
            Err(d) => {
                notes.push(d.reason);
                None
            }
        }
    } else {
        None
    };
    let shaping = |fairing: Fairing, notes: &[String]| Shaping {
        refined: false,
        fairing,
        note: (!notes.is_empty()).then(|| notes.join("; ")),
    };
    let base = refined.as_ref().unwrap_or(&raw);
    let asked = match options.fairing {
        Fairing::Auto => crate::fair::choose_fairing(ctx.he, hole, base).unwrap_or(Fairing::Triharmonic),
        fairing => fairing,
    };
    let fairings = std::iter::once(asked)
        .chain(asked.fallbacks().iter().copied())
        .filter(|&f| f != Fairing::None);
    for fairing in fairings {
        let faired = match crate::fair::fair_patch(ctx.he, hole, base, fairing) {
            Ok(faired) => faired,
            Err(d) => {
                notes.push(d.reason);
                continue;
            }
        };
        let finished = match &refined {
            Some(_) => {
                match refine_patch_with(ctx.he, hole, &faired, options.density, Passes::AFTER_FAIRING) {
                    Ok(p) => p,
                    Err(d) => {
                        notes.push(format!("{} patch rejected: {}", fairing.name(), d.reason));
                        continue;
                    }
                }
            }
            None => faired,
        };
        match validate_patch(ctx, hole, &finished) {
            Ok(()) => {
                let mut done = shaping(fairing, &notes);
                done.refined = refined.is_some();
                return Ok((finished, done));
            }
            Err(rejection) => notes.push(format!(
                "{} patch rejected: {}",
                fairing.name(),
                rejection.declined.reason
            )),
        }
    }
    if let Some(p) = refined {
        // refined lightly for fairing: finished here as when it is not faired
        let p = if faired_later {
            crate::refine::refine_patch(ctx.he, hole, &p, options.density).unwrap_or(p)
        } else {
            p
        };
        match validate_patch(ctx, hole, &p) {
            Ok(()) => {
                let mut done = shaping(Fairing::None, &notes);
                done.refined = true;
                return Ok((p, done));
            }
            Err(rejection) => notes.push(format!(
                "refined patch rejected: {}",
                rejection.declined.reason
            )),
        }
    }
    validate_patch(ctx, hole, &raw)?;
    Ok((raw, shaping(Fairing::None, &notes)))
}

/// Drops the patches that conflict with a patch of higher priority: triangles that
/// intersect, or an edge between loop vertices that both add. Priority goes by `(round,
/// hole index)`, lower first (a patch of an earlier round was accepted before the later
/// ones were made), so the outcome does not depend on the thread count. Returns the holes
/// whose patches were dropped.
fn resolve_cross_conflicts(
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
    let near: Vec<bool> = (0..patches.len())
        .map(|k| {
            patch_box[k].is_some_and(|a| {
                (0..patches.len()).any(|j| j != k && patch_box[j].is_some_and(|b| a.overlaps(&b)))
            })
        })
        .collect();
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

/// Refills the holes whose patches conflicted with another hole's patch, with the weaker
/// fairings of [`Fairing::fallbacks`] and then none, one round each, until no conflict is
/// left or no weaker fairing is; the patches accepted in earlier rounds keep priority.
fn refill_conflicts(
    ctx: &Context<'_>,
    options: &FillOptions,
    holes: &[Hole],
    patches: &mut [Option<Patch>],
    reports: &mut [HoleReport],
    mut conflicted: Vec<usize>,
) {
    let mut round = vec![0u32; holes.len()];
    let weaker = options
        .fairing
        .fallbacks()
        .iter()
        .copied()
        .chain((options.fairing != Fairing::None).then_some(Fairing::None));
    for (r, fairing) in weaker.enumerate() {
        if conflicted.is_empty() {
            break;
        }
        let retry = FillOptions {
            fairing,
            ..options.clone()
        };
        let refilled: Vec<(usize, HoleReport, Option<Patch>)> = conflicted
            .par_iter()
            .map(|&k| {
                let (report, patch) = fill_one(ctx, &retry, k, &holes[k]);
                (k, report, patch)
            })
            .collect();
        let mut unfilled = Vec::new();
        for (k, mut report, patch) in refilled {
            let Some(patch) = patch else {
                unfilled.push(k);
                continue;
            };
            let why = match &reports[k].status {
                HoleStatus::LeftOpen { reason } => reason.clone(),
                _ => String::new(),
            };
            let note = format!("refilled with fairing {}: the first patch {why}", fairing.name());
            report.shape_note = Some(match report.shape_note.take() {
                Some(n) => format!("{note}; {n}"),
                None => note,
            });
            report.seconds += reports[k].seconds;
            reports[k] = report;
            patches[k] = Some(patch);
            round[k] = r as u32 + 1;
        }
        conflicted = resolve_cross_conflicts(ctx, patches, reports, &round);
        conflicted.extend(unfilled);
        conflicted.sort_unstable();
    }
}

/// A rough measure of the work of filling `hole`: its boundary edges plus the number of
/// triangles of the ring's size that cover its projected area.
fn expected_work(hole: &Hole) -> f64 {
    let size = hole.ring_mean_edge_length;
    let covered = if size > 0.0 { hole.projected_area / (size * size) } else { 0.0 };
    hole.edge_count() as f64 + if covered.is_finite() { covered } else { 0.0 }
}

/// The half-edge view of a mesh, its face components and holes, the face index, and
/// whether two vertices share a position (when asked).
struct View<'a> {
    he: HalfEdgeMesh,
    holes: Vec<Hole>,
    index: TriangleIndex<'a>,
    shares_positions: Option<bool>,
}

impl<'a> View<'a> {
    /// The face index and the position check need only the mesh: they run beside the
    /// half-edge view.
    fn build(mesh: &'a Mesh, check_positions: bool) -> Result<View<'a>> {
        let (view, (index, shares_positions)) = rayon::join(
            || {
                HalfEdgeMesh::build(mesh, NonManifoldPolicy::Split).map(|he| {
                    let holes = detect_holes_by_component(&he, he.face_components().0);
                    (he, holes)
                })
            },
            || {
                let index = TriangleIndex::new(&mesh.positions, &mesh.triangles);
                (index, check_positions.then(|| shares_positions(&mesh.positions)))
            },
        );
        let (he, holes) = view?;
        Ok(View {
            he,
            holes,
            index,
            shares_positions,
        })
    }
}

fn fill_impl(mesh: &Mesh, options: &FillOptions) -> Result<(Mesh, FillReport)> {
    let started = Instant::now();
    let cleaned: Mesh;
    let mut mesh = mesh;
    let mut view = View::build(mesh, options.clean_first)?;
    let mut clean_report = None;
    if let Some(shared) = view.shares_positions {
        // the view of the input serves when cleaning would not change it (the usual case)
        let unchanged = unchanged_by_non_destructive(mesh, &view.he, shared);
        clean_report = Some(match unchanged {
            Some(report) => report,
            None => {
                let (c, report) = crate::clean::clean(mesh, &CleanOptions::non_destructive())?;
                // the quick test is conservative (shared positions need not weld): a
                // cleaning that changed nothing keeps the view of the input
                if c != *mesh {
                    cleaned = c;
                    mesh = &cleaned;
                    view = View::build(mesh, false)?;
                }
                report
            }
        });
    }
    let View {
        he, holes, index, ..
    } = view;
    let ctx = Context::new(mesh, &he, &holes, index, options);
    crate::cancel::check()?;
    // the largest holes first, each taken by the next free thread (longest first keeps
    // the threads evenly loaded); results go back to hole order
    let mut order: Vec<usize> = (0..holes.len()).collect();
    order.sort_by(|&a, &b| expected_work(&holes[b]).total_cmp(&expected_work(&holes[a])));
    // a cancelled fill stops between holes (crate::cancel)
    let cancel = crate::cancel::current().unwrap_or_default();
    let mut results: Vec<(usize, (HoleReport, Option<Patch>))> = order
        .into_iter()
        .par_bridge()
        .map(|k| {
            if cancel.is_cancelled() {
                return Err(Error::Cancelled);
            }
            Ok((k, fill_one(&ctx, options, k, &holes[k])))
        })
        .collect::<Result<_>>()?;
    results.sort_unstable_by_key(|r| r.0);
    let (mut reports, mut patches): (Vec<HoleReport>, Vec<Option<Patch>>) =
        results.into_iter().map(|r| r.1).unzip();
    let conflicted =
        resolve_cross_conflicts(&ctx, &mut patches, &mut reports, &vec![0; holes.len()]);
    crate::cancel::check()?;
    refill_conflicts(&ctx, options, &holes, &mut patches, &mut reports, conflicted);
    drop(ctx);
    crate::cancel::check()?;
    // stitch: originals keep their indices and order
    let mut out = mesh.clone();
    stitch(&mut out, patches.iter().flatten());
    refill_against_stitched(&mut out, options, &holes, &mut reports)?;
    let report = FillReport {
        holes: reports,
        input_vertices: mesh.positions.len(),
        input_faces: mesh.triangles.len(),
        output_vertices: out.positions.len(),
        output_faces: out.triangles.len(),
        seconds: started.elapsed().as_secs_f64(),
        clean: clean_report,
    };
    Ok((out, report))
}

/// Fills the holes of `mesh` and reports what happened to each.
///
/// The mesh is viewed as a [`HalfEdgeMesh`] (non-manifold parts split, see
/// [`NonManifoldPolicy::Split`]), its boundary loops found by [`detect_holes`](crate::detect_holes), and every
/// hole that the options select filled in parallel into an independent [`Patch`] from
/// the read-only mesh, then refined to the density of the mesh around its hole and faired
/// ([`FillOptions::refine`], [`FillOptions::density`], [`FillOptions::fairing`]; see
/// [`crate::refine`] and [`crate::fair`]). Each patch is validated before it is used (a
/// refined or faired patch that fails is replaced by the less finished one that passes, and
/// [`HoleReport::shape_note`] says why): it must form an oriented
/// disc on the loop, add no edge the mesh already has, have no degenerate or folded
/// triangle, and intersect neither itself, nor the mesh, nor an earlier hole's patch. With
/// [`FillMethod::Auto`] the next method is tried when one declines or fails validation.
/// When every patch fails (it crosses something in the hole, or the loop is the outline of
/// a flat sheet), the patches are retried inflated — the fairing energy under a pressure
/// along the hole's normal (stronger near the loop), both ways, to heights of up to the loop's radius
/// ([`crate::fair::inflate_patch`]) — and the note says how much. A hole that no patch
/// fills cleanly stays open and its report says why; one whose loop itself passes through
/// a mesh face ([`LOOP_PASSES_THROUGH_MESH`]) is filled crossing only what its loop crosses
/// ([`FillOptions::fill_pierced_loops`], the default), or left open at once without that
/// option. A hole whose patch loses a conflict with a neighbouring hole's patch (they
/// intersect, or add the same edge) is refilled with weaker fairings and, if it still
/// conflicts, against the mesh with the winners stitched in (its note says so). The
/// patches are stitched in hole order, those refilled against stitched ones after them:
/// the output starts with the input's vertices and triangles, unchanged, followed by the
/// new ones. The output is the same for any thread count.
///
/// Pipeline of Liu, Burschka & Hirzinger, "Filling holes in triangular meshes in
/// engineering" (water-tight repair); methods cited in their modules.
///
/// ```
/// use holefill::{fill::{fill_holes, FillOptions}, Mesh};
/// // a tetrahedron without one face: one triangular hole
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [1, 2, 3]],
/// ).unwrap();
/// let (filled, report) = fill_holes(&mesh, &FillOptions::default()).unwrap();
/// assert_eq!(report.filled(), 1);
/// assert_eq!(filled.triangles.len(), 4);
/// assert_eq!(&filled.triangles[..3], &mesh.triangles[..]);
/// ```
pub fn fill_holes(mesh: &Mesh, options: &FillOptions) -> Result<(Mesh, FillReport)> {
    if !(options.density > 0.0 && options.density.is_finite()) {
        return Err(Error::InvalidOption {
            name: "density",
            reason: format!("{} is not a positive number", options.density),
        });
    }
    if let Some(d) = options.max_hole_diameter {
        if !(d >= 0.0) {
            return Err(Error::InvalidOption {
                name: "max_hole_diameter",
                reason: format!("{d} is not a length"),
            });
        }
    }
    crate::threads::on_threads(options.threads, || fill_impl(mesh, options))
}
