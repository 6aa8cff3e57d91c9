//! Repair: what a user who wants a clean solid runs. Clean, fill, resolve the
//! self-intersections, fill again, until the mesh is closed (but for the outer borders
//! kept on request), manifold, consistently oriented and has no self-intersecting face
//! pair at all, the input's own included.
//!
//! Intersections are resolved locally: faces of the intersecting pairs are removed (the
//! exact predicates of [`crate::intersect`]) — where a pair joins two pieces, only the face
//! of the smaller piece, and the repair is also run removing both faces of every pair and
//! the result that removes fewer faces kept — with the faces left isolated by that
//! removal and the pieces that then lie wholly inside another part of the mesh (a stray
//! shell, the tip of a tube pushed through a wall); the holes this opens are filled by the
//! engine like any other ([`crate::fill_holes`], whose patches never intersect the mesh or
//! each other). A hole the engine declines is widened by the faces across its loop and
//! retried. The rounds are capped ([`RepairOptions::max_rounds`]); what is still open or
//! intersecting then is reported with the reason.
//!
//! Original vertices never move, and every original face that takes no part in an
//! intersection is kept, but for those counted in [`RepairReport::faces_removed_widening`]
//! and [`RepairReport::faces_removed_inside`]. This follows the water-tight pipeline of
//! Liu, Burschka & Hirzinger ("Filling holes in triangular meshes in engineering"):
//! clean, then fill; the local resolution of intersections by removal and refilling is
//! the approach of Attene's MeshFix ("A lightweight approach to repairing digitized
//! polygon meshes", 2010), here with removal limited to the intersecting faces.

use std::time::Instant;

use glam::DVec3;
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

use crate::clean::{clean_with_maps, CleanOptions, CleanReport};
use crate::error::{Error, Result};
use crate::fill::{fill_holes, FillOptions, HoleStatus};
use crate::holes::detect_holes;
use crate::intersect::self_intersections;
use crate::mesh::{HalfEdgeMesh, Mesh, NonManifoldPolicy, INVALID};

/// What [`repair`] does.
#[derive(Debug, Clone, PartialEq)]
pub struct RepairOptions {
    /// Leave the outer border of each open surface open ([`crate::Hole::is_outer_border`]).
    pub keep_borders: bool,
    /// Most rounds of removing faces and filling again after the first fill.
    pub max_rounds: usize,
    /// Number of worker threads; `None`: rayon's global pool.
    pub threads: Option<usize>,
}

impl Default for RepairOptions {
    fn default() -> Self {
        RepairOptions {
            keep_borders: false,
            max_rounds: 8,
            threads: None,
        }
    }
}

/// What [`repair`] did.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct RepairReport {
    /// Vertices of the input.
    pub input_vertices: usize,
    /// Triangles of the input.
    pub input_faces: usize,
    /// Vertices of the output.
    pub output_vertices: usize,
    /// Triangles of the output.
    pub output_faces: usize,
    /// What the cleaning did (the full cleaning, [`CleanOptions::default`]).
    pub clean: CleanReport,
    /// Self-intersecting face pairs of the cleaned input.
    pub intersecting_pairs: usize,
    /// Faces of the cleaned input removed by the repair (the sum of the three below).
    pub faces_removed: usize,
    /// Of those, faces that intersect another face.
    pub faces_removed_intersecting: usize,
    /// Of those, faces removed to widen a hole the engine declined, or left isolated (no
    /// neighbour across any edge) by the other removals.
    pub faces_removed_widening: usize,
    /// Of those, faces of pieces left wholly inside another part of the mesh.
    pub faces_removed_inside: usize,
    /// Number of such pieces.
    pub pieces_removed_inside: usize,
    /// Area of the removed faces over the area of the cleaned input.
    pub area_removed_share: f64,
    /// Rounds of removal and refilling after the first fill.
    pub rounds: usize,
    /// Holes filled, over all rounds.
    pub holes_filled: usize,
    /// Holes still open at the end (outer borders kept on request not counted).
    pub holes_left: usize,
    /// Self-intersecting face pairs at the end.
    pub intersections_left: usize,
    /// Non-manifold edges and vertices at the end.
    pub nonmanifold_left: usize,
    /// What is left and why, one line each (empty when the result is clean).
    pub left: Vec<String>,
    /// Seconds per stage (`clean`, `fill`, `intersections`, `resolve`, `finish`), summed
    /// over the rounds, in the order first run.
    #[serde(serialize_with = "stage_seconds")]
    pub stages: Vec<(&'static str, f64)>,
    /// Wall time of the whole call.
    pub seconds: f64,
    /// For each output vertex, the input vertex it is (an original, or a copy split off a
    /// pinch), or [`INVALID`] for a vertex that a patch added.
    #[serde(skip)]
    pub vertex_map: Vec<u32>,
    /// For each output face, the input face it is, or [`INVALID`] for a face that a patch
    /// added.
    #[serde(skip)]
    pub face_map: Vec<u32>,
    /// For each output face, whether the cleaning flipped it: its corners are then the
    /// input face's corners 0, 2, 1.
    #[serde(skip)]
    pub face_flipped: Vec<bool>,
}

impl RepairReport {
    /// Whether the result is closed (but for kept borders), manifold and free of
    /// self-intersections.
    pub fn is_clean(&self) -> bool {
        self.left.is_empty()
    }

    fn time(&mut self, stage: &'static str, since: Instant) {
        let s = since.elapsed().as_secs_f64();
        match self.stages.iter_mut().find(|(n, _)| *n == stage) {
            Some((_, t)) => *t += s,
            None => self.stages.push((stage, s)),
        }
    }

    /// The report as a JSON object, without the maps (the schema of `docs/REPORTS.md`).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a report serialises")
    }
}

/// Why a face is removed.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Removal {
    Kept,
    Intersecting,
    Widening,
    Inside,
}

/// Share of a piece's vertices (sampled) that must lie inside the rest of the mesh for the
/// piece to count as wholly inside it.
const INSIDE_SHARE: f64 = 0.9;

/// Vertices of a piece sampled for the inside test.
const INSIDE_SAMPLES: usize = 64;

/// Repairs `mesh` into a closed, manifold, consistently oriented mesh without
/// self-intersections; see the [module documentation](self). The report says what was
/// removed, what was filled, what is left and why, and maps each output vertex to its
/// input vertex.
///
/// ```
/// use holefill::{repair, Mesh, RepairOptions};
/// // a tetrahedron without one face
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [1, 2, 3]],
/// ).unwrap();
/// let (out, report) = repair(&mesh, &RepairOptions::default()).unwrap();
/// assert!(report.is_clean());
/// assert_eq!((out.triangles.len(), report.holes_filled), (4, 1));
/// assert_eq!(&report.vertex_map[..], &[0, 1, 2, 3]);
/// ```
pub fn repair(mesh: &Mesh, options: &RepairOptions) -> Result<(Mesh, RepairReport)> {
    crate::threads::on_threads(options.threads, || repair_impl(mesh, options))
}

/// Which faces of the intersecting pairs a round removes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Resolution {
    /// Where the two faces of a pair lie in different pieces (an eye through a head, a
    /// sphere pushed through another), only the face of the smaller piece: the larger
    /// piece stays whole and the smaller one's cut is filled (or, wholly inside, removed).
    /// Both faces of a pair within one piece (a fold).
    SmallerPiece,
    /// Both faces of every pair.
    BothFaces,
}

/// Runs the repair with each [`Resolution`] where the cleaned input intersects itself and
/// keeps the better result: clean before not clean, then fewer faces removed (the smaller
/// piece's side is not always the one whose cut the engine can close: a patch across it
/// may meet the larger piece, and the rounds then widen it).
fn repair_impl(mesh: &Mesh, options: &RepairOptions) -> Result<(Mesh, RepairReport)> {
    let first = repair_with(mesh, options, Resolution::SmallerPiece)?;
    if first.1.intersecting_pairs == 0 {
        return Ok(first);
    }
    let second = repair_with(mesh, options, Resolution::BothFaces)?;
    let rank = |r: &RepairReport| (!r.is_clean(), r.faces_removed);
    let seconds = first.1.seconds + second.1.seconds;
    let (out, mut report) = if rank(&second.1) < rank(&first.1) { second } else { first };
    report.seconds = seconds;
    Ok((out, report))
}

fn repair_with(mesh: &Mesh, options: &RepairOptions, resolution: Resolution) -> Result<(Mesh, RepairReport)> {
    let started = Instant::now();
    let mut report = RepairReport {
        input_vertices: mesh.positions.len(),
        input_faces: mesh.triangles.len(),
        ..RepairReport::default()
    };
    let t = Instant::now();
    let (cleaned, clean_report, clean_maps) = clean_with_maps(mesh, &CleanOptions::default())?;
    let clean_origin = clean_maps.vertex;
    report.clean = clean_report;
    report.time("clean", t);
    let total_area: f64 = (0..cleaned.triangles.len()).map(|f| cleaned.triangle_area(f)).sum();
    let mut removed_area = 0.0;
    let fill_options = FillOptions {
        keep_borders: options.keep_borders,
        fill_pierced_loops: false,
        clean_first: false,
        ..FillOptions::default()
    };
    let mut vertex_origin = clean_origin;
    // the input face of each face, and whether the cleaning flipped it (only the first
    // cleaning orients; the rounds after it keep the orientation)
    let mut flipped_input = vec![false; mesh.triangles.len()];
    for (&f, &flip) in clean_maps.face.iter().zip(&clean_maps.flipped) {
        flipped_input[f as usize] = flip;
    }
    let mut face_origin: Vec<u32> = clean_maps.face;
    let mut current = cleaned.clone();
    let mut round = 0;
    let mut last_pairs;
    loop {
        let t = Instant::now();
        let (filled, fill_report) = fill_holes(&current, &fill_options)?;
        report.time("fill", t);
        report.holes_filled += fill_report.filled();
        let declined: Vec<usize> = fill_report
            .holes
            .iter()
            .filter(|h| matches!(h.status, HoleStatus::LeftOpen { .. }))
            .map(|h| h.index)
            .collect();
        vertex_origin.resize(filled.positions.len(), INVALID);
        face_origin.resize(filled.triangles.len(), INVALID);
        let before_fill = std::mem::replace(&mut current, filled);
        let t = Instant::now();
        let pairs = self_intersections(&current);
        report.time("intersections", t);
        if round == 0 {
            report.intersecting_pairs = pairs.len();
        }
        last_pairs = pairs.len();
        let pinched = pinch_vertices(&current)?;
        if (pairs.is_empty() && declined.is_empty() && pinched.is_empty()) || round == options.max_rounds {
            break;
        }
        round += 1;
        let t = Instant::now();
        let mut removal = vec![Removal::Kept; current.triangles.len()];
        mark_intersecting(&current, &pairs, resolution, &mut removal);
        if !declined.is_empty() {
            widen_declined(&before_fill, &declined, &mut removal)?;
        }
        if !pinched.is_empty() {
            for (f, t) in current.triangles.iter().enumerate() {
                if removal[f] == Removal::Kept && t.iter().any(|v| pinched.binary_search(v).is_ok()) {
                    removal[f] = Removal::Widening;
                }
            }
        }
        remove_isolated_faces(&current, &mut removal);
        remove_pieces_inside(&current, &mut removal, &mut report.pieces_removed_inside)?;
        let mut kept_tris = Vec::with_capacity(current.triangles.len());
        let mut kept_origin = Vec::with_capacity(current.triangles.len());
        for (f, &why) in removal.iter().enumerate() {
            if why == Removal::Kept {
                kept_tris.push(current.triangles[f]);
                kept_origin.push(face_origin[f]);
            } else if face_origin[f] != INVALID {
                removed_area += current.triangle_area(f);
                match why {
                    Removal::Intersecting => report.faces_removed_intersecting += 1,
                    Removal::Widening => report.faces_removed_widening += 1,
                    _ => report.faces_removed_inside += 1,
                }
            }
        }
        face_origin = kept_origin;
        current = Mesh {
            positions: std::mem::take(&mut current.positions),
            triangles: kept_tris,
        };
        report.time("resolve", t);
        if current.triangles.is_empty() {
            return Err(Error::NoFaces {
                vertices: current.positions.len(),
            });
        }
    }
    report.rounds = round;
    let t = Instant::now();
    let finish = CleanOptions {
        weld_tolerance: None,
        weld_only_joining_edges: false,
        remove_degenerate_faces: false,
        remove_duplicate_faces: false,
        resolve_illegal_edges: false,
        fix_orientation: false,
        remove_non_orientable: false,
        min_component_area_ratio: None,
        split_nonmanifold_vertices: true,
        remove_unreferenced_vertices: true,
    };
    let (out, finished, maps) = clean_with_maps(&current, &finish)?;
    let origin = maps.vertex;
    report.vertex_map = origin.iter().map(|&v| vertex_origin[v as usize]).collect();
    report.face_map = maps.face.iter().map(|&f| face_origin[f as usize]).collect();
    report.face_flipped = report.face_map.iter().map(|&f| f != INVALID && flipped_input[f as usize]).collect();
    report.faces_removed =
        report.faces_removed_intersecting + report.faces_removed_widening + report.faces_removed_inside;
    report.area_removed_share = if total_area > 0.0 { removed_area / total_area } else { 0.0 };
    // splitting a pinch vertex makes its fans' faces touch: count the pairs again
    let pairs_left = if finished.nonmanifold_vertices_split > 0 { self_intersections(&out).len() } else { last_pairs };
    describe_what_is_left(&out, options, pairs_left, &mut report)?;
    report.time("finish", t);
    report.output_vertices = out.positions.len();
    report.output_faces = out.triangles.len();
    report.seconds = started.elapsed().as_secs_f64();
    Ok((out, report))
}

/// Marks the faces of the intersecting `pairs` that `resolution` removes.
fn mark_intersecting(mesh: &Mesh, pairs: &[(u32, u32)], resolution: Resolution, removal: &mut [Removal]) {
    let mut marked = |f: u32| removal[f as usize] = Removal::Intersecting;
    if resolution == Resolution::BothFaces {
        for &(f, g) in pairs {
            marked(f);
            marked(g);
        }
        return;
    }
    let edges = kept_edges(mesh, &vec![Removal::Kept; mesh.triangles.len()]);
    let mut sets = crate::mesh::topology::DisjointSets::new(mesh.triangles.len());
    for w in edges.windows(2) {
        if (w[0].0, w[0].1) == (w[1].0, w[1].1) {
            sets.union(w[0].2, w[1].2);
        }
    }
    let mut size = vec![0usize; mesh.triangles.len()];
    for f in 0..mesh.triangles.len() as u32 {
        size[sets.find(f) as usize] += 1;
    }
    for &(f, g) in pairs {
        let (pf, pg) = (sets.find(f), sets.find(g));
        if pf == pg {
            marked(f);
            marked(g);
        } else if (size[pf as usize], pf) < (size[pg as usize], pg) {
            marked(f);
        } else {
            marked(g);
        }
    }
}

/// Marks for removal the faces across the loop edges of the holes (indices of
/// [`detect_holes`] of `mesh`) that the engine declined, so that the next round fills the
/// larger hole (a 3-edge hole whose one triangle would lie on a neighbouring face closes
/// once that neighbour is gone).
fn widen_declined(mesh: &Mesh, declined: &[usize], removal: &mut [Removal]) -> Result<()> {
    let he = HalfEdgeMesh::build(mesh, NonManifoldPolicy::Split)?;
    let holes = detect_holes(&he);
    for &k in declined {
        let Some(hole) = holes.get(k) else { continue };
        for &h in &hole.half_edges {
            if let Some(f) = he.face(he.twin(h)) {
                let f = he.input_face(f) as usize;
                if removal[f] == Removal::Kept {
                    removal[f] = Removal::Widening;
                }
            }
        }
    }
    Ok(())
}

/// The vertices of `mesh` whose faces form several fans (two parts touching at a point:
/// their faces meet there, which counts as an intersection once the vertex is split),
/// sorted.
fn pinch_vertices(mesh: &Mesh) -> Result<Vec<u32>> {
    let he = HalfEdgeMesh::build(mesh, NonManifoldPolicy::Split)?;
    let mut pinched: Vec<u32> = (0..he.n_vertices() as u32)
        .map(|v| he.original_vertex(v))
        .enumerate()
        .filter(|&(v, w)| v as u32 != w)
        .map(|(_, w)| w)
        .collect();
    pinched.sort_unstable();
    pinched.dedup();
    Ok(pinched)
}

/// For every directed edge `(a, b)` of the faces still kept, sorted, with its face.
fn kept_edges(mesh: &Mesh, removal: &[Removal]) -> Vec<(u32, u32, u32)> {
    let mut edges: Vec<(u32, u32, u32)> = Vec::with_capacity(3 * mesh.triangles.len());
    for (f, t) in mesh.triangles.iter().enumerate() {
        if removal[f] == Removal::Kept {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                edges.push((a.min(b), a.max(b), f as u32));
            }
        }
    }
    edges.sort_unstable();
    edges
}

/// Marks the kept faces that no longer have a kept neighbour across any edge (a lone
/// triangle between removed ones would be closed by its own flipped copy), until none is
/// left.
fn remove_isolated_faces(mesh: &Mesh, removal: &mut [Removal]) {
    loop {
        let edges = kept_edges(mesh, removal);
        let mut shared = vec![false; mesh.triangles.len()];
        for w in edges.windows(2) {
            if (w[0].0, w[0].1) == (w[1].0, w[1].1) {
                shared[w[0].2 as usize] = true;
                shared[w[1].2 as usize] = true;
            }
        }
        let mut changed = false;
        for f in 0..mesh.triangles.len() {
            if removal[f] == Removal::Kept && !shared[f] {
                removal[f] = Removal::Widening;
                changed = true;
            }
        }
        if !changed {
            return;
        }
    }
}

/// Marks the pieces (faces joined across edges) of the kept faces that border a removed
/// face and lie wholly inside the rest of the mesh: at least [`INSIDE_SHARE`] of their
/// sampled vertices have a generalized winding number above ½ with respect to the other
/// kept faces (Jacobson et al. 2013, "Robust inside-outside segmentation using generalized
/// winding numbers"). Such a piece (a stray inner shell, the tip of a part pushed through a
/// wall) only makes intersections; `pieces` counts them.
fn remove_pieces_inside(mesh: &Mesh, removal: &mut [Removal], pieces: &mut usize) -> Result<()> {
    let edges = kept_edges(mesh, removal);
    let n = mesh.triangles.len();
    let mut sets = crate::mesh::topology::DisjointSets::new(n);
    for w in edges.windows(2) {
        if (w[0].0, w[0].1) == (w[1].0, w[1].1) {
            sets.union(w[0].2, w[1].2);
        }
    }
    // pieces that touch a removed face (share a vertex with one)
    let mut near_removed = vec![false; mesh.positions.len()];
    for (f, t) in mesh.triangles.iter().enumerate() {
        if removal[f] != Removal::Kept {
            for &v in t {
                near_removed[v as usize] = true;
            }
        }
    }
    let mut piece_faces: std::collections::BTreeMap<u32, Vec<u32>> = Default::default();
    for f in 0..n {
        if removal[f] == Removal::Kept {
            piece_faces.entry(sets.find(f as u32)).or_default().push(f as u32);
        }
    }
    if piece_faces.len() < 2 {
        return Ok(());
    }
    let root: Vec<u32> = (0..n as u32).map(|f| sets.find(f)).collect();
    let point = |v: u32| DVec3::from_array(mesh.positions[v as usize]);
    let mut inside_pieces = Vec::new();
    for (&r, faces) in &piece_faces {
        let touches = faces
            .iter()
            .any(|&f| mesh.triangles[f as usize].iter().any(|&v| near_removed[v as usize]));
        if !touches {
            continue;
        }
        let mut vertices: Vec<u32> = faces.iter().flat_map(|&f| mesh.triangles[f as usize]).collect();
        vertices.sort_unstable();
        vertices.dedup();
        let step = vertices.len().div_ceil(INSIDE_SAMPLES).max(1);
        let samples: Vec<DVec3> = vertices.iter().step_by(step).map(|&v| point(v)).collect();
        let others = (0..n).filter(|&f| removal[f] == Removal::Kept && root[f] != r);
        let mut winding = vec![0.0f64; samples.len()];
        for f in others {
            let [a, b, c] = mesh.triangles[f].map(point);
            for (w, &p) in winding.iter_mut().zip(&samples) {
                *w += solid_angle(a - p, b - p, c - p);
            }
        }
        let inside = winding
            .iter()
            .filter(|&&w| w / (4.0 * std::f64::consts::PI) > 0.5)
            .count();
        if inside as f64 >= INSIDE_SHARE * samples.len() as f64 {
            inside_pieces.push(r);
        }
    }
    for r in &inside_pieces {
        for &f in &piece_faces[r] {
            removal[f as usize] = Removal::Inside;
        }
    }
    *pieces += inside_pieces.len();
    Ok(())
}

/// The signed solid angle of the triangle `(a, b, c)` seen from the origin (Van Oosterom
/// & Strackee 1983), positive where the triangle faces away from it.
fn solid_angle(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let numerator = a.dot(b.cross(c));
    let denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    2.0 * numerator.atan2(denominator)
}

/// Counts what the result still lacks (holes, non-manifold elements, the
/// `intersecting_pairs` found in it) into `report`, each with a line in
/// [`RepairReport::left`].
fn describe_what_is_left(
    out: &Mesh,
    options: &RepairOptions,
    intersecting_pairs: usize,
    report: &mut RepairReport,
) -> Result<()> {
    let he = HalfEdgeMesh::build(out, NonManifoldPolicy::Split)?;
    let found = he.report();
    report.nonmanifold_left = found.nonmanifold_edges + found.inconsistent_edges + found.nonmanifold_vertices;
    if report.nonmanifold_left > 0 {
        report.left.push(format!(
            "{} non-manifold edge(s), {} inconsistently oriented edge(s), {} vertex(es) with several fans",
            found.nonmanifold_edges, found.inconsistent_edges, found.nonmanifold_vertices
        ));
    }
    let holes: Vec<_> = detect_holes(&he)
        .into_iter()
        .filter(|h| !(options.keep_borders && h.is_outer_border))
        .collect();
    report.holes_left = holes.len();
    if !holes.is_empty() {
        let edges: Vec<String> = holes.iter().take(5).map(|h| h.edge_count().to_string()).collect();
        report.left.push(format!(
            "{} hole(s) still open after {} round(s) (the engine declined them; loops of {} edges{})",
            holes.len(),
            report.rounds,
            edges.join(", "),
            if holes.len() > 5 { ", …" } else { "" }
        ));
    }
    report.intersections_left = intersecting_pairs;
    if report.intersections_left > 0 {
        report.left.push(format!(
            "{} self-intersecting face pair(s) still there after {} round(s) (max_rounds)",
            report.intersections_left, report.rounds
        ));
    }
    Ok(())
}

/// [`RepairReport::stages`] as an object: stage name → seconds, in the order first run.
fn stage_seconds<S: Serializer>(stages: &[(&'static str, f64)], serializer: S) -> std::result::Result<S::Ok, S::Error> {
    let mut map = serializer.serialize_map(Some(stages.len()))?;
    for (name, seconds) in stages {
        map.serialize_entry(name, seconds)?;
    }
    map.end()
}
