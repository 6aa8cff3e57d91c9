//! Cleaning: the pre-processing of the water-tight repair pipeline of Liu, Burschka &
//! Hirzinger — connected components, illegal (non-manifold) edges, flipped triangles and
//! small pieces by area — plus welding and the removal of degenerate, duplicate and
//! unreferenced elements, so that the result is a manifold, consistently oriented surface
//! that [`HalfEdgeMesh::build`](crate::HalfEdgeMesh::build) accepts with
//! [`NonManifoldPolicy::Reject`](crate::NonManifoldPolicy::Reject).
//!
//! [`clean`] runs these steps in this order, each selected by [`CleanOptions`] and counted
//! in [`CleanReport`]:
//!
//! 1. **Weld** vertices within [`CleanOptions::weld_tolerance`] (`0`: identical positions,
//!    `-0.0 == 0.0`; above `0`: a spatial hash grid with cells of the tolerance's size and
//!    a union-find over close pairs, so chains of close vertices weld into one). Each group
//!    keeps its smallest vertex id and that vertex's position; faces are remapped. With
//!    [`CleanOptions::weld_only_joining_edges`] only vertices at the ends of edges that
//!    become one edge are welded, so surfaces that meet at a point stay apart.
//! 2. **Degenerate faces** (a vertex repeated) and **duplicate faces** (the same three
//!    vertices as an earlier face, in any order or orientation) are removed; the first of
//!    each set of duplicates stays.
//! 3. **Components**: faces joined across shared edges (a piece that touches the rest at a
//!    single vertex is a component of its own). Also counted: the *manifold components*,
//!    faces joined only across edges with exactly two faces.
//! 4. **Illegal edges** (more than two faces) are counted and resolved by removing faces:
//!    an edge with `k` faces keeps two. The two kept are those on the fewest illegal edges,
//!    then those of the larger manifold component, then a pair that runs the edge in
//!    opposite directions, then the earliest faces.
//! 5. **Orientation**: within each component (faces joined across two-face edges) a
//!    breadth-first search flips triangles so that every shared edge is traversed in
//!    opposite directions. A closed component is then turned to a positive signed volume
//!    (outward normals); an open one to the orientation of the majority of its faces
//!    (fewest flips). Where no consistent orientation exists (a Möbius band), the edges
//!    where the search meets itself are counted and, if asked, one face per such edge is
//!    removed (preferring faces on several of them), which makes the rest orientable.
//! 6. **Small components**: components (recomputed after steps 4 and 5) whose total area
//!    is below [`CleanOptions::min_component_area_ratio`] times the largest one's.
//! 7. **Non-manifold vertices**, whose faces form several edge-connected fans (a bow-tie
//!    or pinch), are split into one vertex per fan; the copies are appended.
//! 8. **Unreferenced vertices** are dropped; the others keep their order.
//!
//! Faces that repeat a vertex and are kept (step 2 off) take no part in steps 3–7: they
//! are carried through with their vertex ids.
//!
//! Everything runs in expected O(n): edges are grouped by a counting sort on their smaller
//! vertex, components and fans by union-find.

use std::hash::{BuildHasher, BuildHasherDefault};

use glam::DVec3;

use crate::error::{Error, Result};
use crate::mesh::topology::{bucket_by_key, DisjointSets, EdgeGroups, WordHasher, WordMap};
use crate::mesh::{Mesh, INVALID};

/// Which cleaning steps run. [`CleanOptions::default`] runs every step except the removal
/// of small components; [`CleanOptions::non_destructive`] runs only steps that lose no data.
///
/// ```
/// use holefill::CleanOptions;
/// let options = CleanOptions { min_component_area_ratio: Some(0.01), ..CleanOptions::default() };
/// assert!(options.validate().is_ok());
/// assert!(CleanOptions { weld_tolerance: Some(-1.0), ..options }.validate().is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CleanOptions {
    /// Weld vertices closer than this distance (`Some(0.0)`: identical positions only;
    /// `None`: no welding). Must be finite and not negative.
    pub weld_tolerance: Option<f64>,
    /// Weld only the vertices at the ends of edges that welding makes one edge (the seams
    /// of a file), so that welding never joins surfaces at a single point (a pinch vertex,
    /// such as those [`CleanOptions::split_nonmanifold_vertices`] makes).
    pub weld_only_joining_edges: bool,
    /// Remove faces that repeat a vertex (after welding).
    pub remove_degenerate_faces: bool,
    /// Remove faces with the same three vertices as an earlier face.
    pub remove_duplicate_faces: bool,
    /// Resolve edges with more than two faces by removing the fewest faces.
    pub resolve_illegal_edges: bool,
    /// Flip triangles whose orientation disagrees with their component.
    pub fix_orientation: bool,
    /// Remove faces that keep a component from being orientable (a Möbius band).
    pub remove_non_orientable: bool,
    /// Remove components whose area is below this fraction of the largest component's.
    /// Must lie in `[0, 1]`.
    pub min_component_area_ratio: Option<f64>,
    /// Duplicate vertices whose faces form several fans (pinch vertices), once per fan.
    pub split_nonmanifold_vertices: bool,
    /// Drop vertices that no face uses.
    pub remove_unreferenced_vertices: bool,
}

impl Default for CleanOptions {
    /// Every step, with welding of identical positions, except the removal of small
    /// components.
    fn default() -> Self {
        CleanOptions {
            weld_tolerance: Some(0.0),
            weld_only_joining_edges: false,
            remove_degenerate_faces: true,
            remove_duplicate_faces: true,
            resolve_illegal_edges: true,
            fix_orientation: true,
            remove_non_orientable: true,
            min_component_area_ratio: None,
            split_nonmanifold_vertices: true,
            remove_unreferenced_vertices: true,
        }
    }
}

impl CleanOptions {
    /// Only the steps that lose no data: welding of identical positions where that joins
    /// edges, removal of degenerate and duplicate faces, and orientation fixing. No face is
    /// removed for illegal edges, non-orientability or size, no vertex is dropped or split,
    /// and no two surfaces are joined at a point.
    ///
    /// ```
    /// use holefill::{clean, CleanOptions, Mesh};
    /// // three triangles on the edge 0-1: the default resolves it, this keeps all three
    /// let mesh = Mesh::new(
    ///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]],
    ///     vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    /// ).unwrap();
    /// let (out, report) = clean(&mesh, &CleanOptions::non_destructive()).unwrap();
    /// assert_eq!((out.triangles.len(), report.illegal_edges), (3, 1));
    /// assert_eq!(clean(&mesh, &CleanOptions::default()).unwrap().0.triangles.len(), 2);
    /// ```
    pub fn non_destructive() -> Self {
        CleanOptions {
            weld_tolerance: Some(0.0),
            weld_only_joining_edges: true,
            remove_degenerate_faces: true,
            remove_duplicate_faces: true,
            resolve_illegal_edges: false,
            fix_orientation: true,
            remove_non_orientable: false,
            min_component_area_ratio: None,
            split_nonmanifold_vertices: false,
            remove_unreferenced_vertices: false,
        }
    }

    /// Checks the ranges: a finite, non-negative weld tolerance and an area ratio in
    /// `[0, 1]`; anything else is [`Error::InvalidOption`].
    pub fn validate(&self) -> Result<()> {
        if let Some(t) = self.weld_tolerance {
            if !(t.is_finite() && t >= 0.0) {
                return Err(Error::InvalidOption {
                    name: "weld_tolerance",
                    reason: format!("{t} is not a finite distance >= 0"),
                });
            }
        }
        if let Some(r) = self.min_component_area_ratio {
            if !(0.0..=1.0).contains(&r) {
                return Err(Error::InvalidOption {
                    name: "min_component_area_ratio",
                    reason: format!("{r} is not in [0, 1]"),
                });
            }
        }
        Ok(())
    }
}

/// What [`clean`] did; every count is of elements changed, removed or added, except
/// `illegal_edges`, `non_orientable_edges`, `components` and `manifold_components`, which
/// count what was found.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct CleanReport {
    /// Vertices of the input.
    pub input_vertices: usize,
    /// Faces of the input.
    pub input_faces: usize,
    /// Vertices of the result.
    pub output_vertices: usize,
    /// Faces of the result.
    pub output_faces: usize,
    /// Vertices welded onto another vertex (step 1).
    pub vertices_welded: usize,
    /// Faces removed because they repeat a vertex (step 2).
    pub degenerate_faces_removed: usize,
    /// Faces removed because an earlier face has the same vertices (step 2).
    pub duplicate_faces_removed: usize,
    /// Edges with more than two faces, found after step 2 (counted even when they are not
    /// resolved).
    pub illegal_edges: usize,
    /// Faces removed to resolve them (step 4).
    pub faces_removed_for_illegal_edges: usize,
    /// Faces whose orientation was reversed (step 5).
    pub faces_flipped: usize,
    /// Edges where the orientation search met itself with the wrong direction: one per
    /// cut that a non-orientable component needs (step 5; counted before any removal, and
    /// only when orientation fixing or non-orientable removal runs).
    pub non_orientable_edges: usize,
    /// Faces removed to make the components orientable (step 5).
    pub faces_removed_non_orientable: usize,
    /// Connected components after step 2, faces joined across every shared edge.
    pub components: usize,
    /// Connected components after step 2 with faces joined only across edges that have
    /// exactly two faces (so pieces glued on by an illegal edge count on their own; this
    /// is how trimesh counts components).
    pub manifold_components: usize,
    /// Components removed for their small area (step 6).
    pub components_removed: usize,
    /// Faces of those components.
    pub faces_removed_small_components: usize,
    /// Vertices whose faces formed several fans, split in step 7.
    pub nonmanifold_vertices_split: usize,
    /// Vertices added by that split.
    pub vertices_added_by_split: usize,
    /// Vertices dropped because no face used them (step 8).
    pub unreferenced_vertices_removed: usize,
}

/// Whether two vertices of `positions` have the same position (what welding with
/// tolerance 0 merges). The vertices are sorted by a hash of their position and only
/// those of equal hash compared: a sort of small pairs, several times quicker on millions
/// of vertices than the hash map of [`weld_identical`], which also finds the first vertex
/// of each position.
pub(crate) fn shares_positions(positions: &[[f64; 3]]) -> bool {
    // adding 0.0 turns -0.0 into 0.0, as welding does
    let key = |v: u32| positions[v as usize].map(|c| (c + 0.0).to_bits());
    let hasher = BuildHasherDefault::<WordHasher>::default();
    let mut hashed: Vec<(u64, u32)> =
        (0..positions.len() as u32).map(|v| (hasher.hash_one(key(v)), v)).collect();
    hashed.sort_unstable();
    hashed.chunk_by(|a, b| a.0 == b.0).any(|run| {
        run.iter()
            .enumerate()
            .any(|(i, a)| run[i + 1..].iter().any(|b| key(a.1) == key(b.1)))
    })
}

/// The report of `clean(mesh, &CleanOptions::non_destructive())` when that cleaning
/// would give `mesh` back unchanged, told from its half-edge view `he` (built with any
/// policy) and [`shares_positions`] of its positions (`shared`); `None` when it would
/// change something.
///
/// The cleaning changes nothing exactly when no two vertices share a position, no face
/// repeats a vertex or the vertices of another face, and no closed component faces
/// inward. Without degenerate faces, edges of more than two faces and edge pairs run the
/// same way (which the view counts), the faces are consistently oriented, the two-face
/// edges are the view's twins, and a face with the vertices of another one is paired with
/// it on all three edges: a component of two faces. The volume of a closed component is
/// summed as the cleaning sums it, so the sign test is the same.
pub(crate) fn unchanged_by_non_destructive(
    mesh: &Mesh,
    he: &crate::mesh::HalfEdgeMesh,
    shared: bool,
) -> Option<CleanReport> {
    let (face_component, n_components) = he.face_components();
    let found = he.report();
    if shared || found.degenerate_faces > 0 || found.nonmanifold_edges > 0 || found.inconsistent_edges > 0 {
        return None;
    }
    let tris = &mesh.triangles;
    let mut faces = vec![0u32; n_components];
    let mut seed = vec![u32::MAX; n_components];
    for (f, &c) in face_component.iter().enumerate() {
        faces[c as usize] += 1;
        seed[c as usize] = seed[c as usize].min(f as u32);
    }
    let same_vertices = |f: u32, g: u32| {
        let (mut a, mut b) = (tris[f as usize], tris[g as usize]);
        a.sort_unstable();
        b.sort_unstable();
        a == b
    };
    if (0..n_components).any(|c| faces[c] == 2 && {
        let f = seed[c];
        he.face(he.twin(3 * f)).is_some_and(|g| same_vertices(f, g))
    }) {
        return None;
    }
    let mut closed = vec![true; n_components];
    for h in 3 * he.n_faces() as u32..he.n_half_edges() as u32 {
        if let Some(f) = he.face(he.twin(h)) {
            closed[face_component[f as usize] as usize] = false;
        }
    }
    let origin: Vec<DVec3> = seed
        .iter()
        .map(|&s| DVec3::from_array(mesh.positions[tris[s as usize][0] as usize]))
        .collect();
    let mut volume = vec![0.0f64; n_components];
    for (t, &c) in tris.iter().zip(face_component) {
        let c = c as usize;
        if closed[c] {
            let [a, b, d] = t.map(|v| DVec3::from_array(mesh.positions[v as usize]) - origin[c]);
            volume[c] += a.dot(b.cross(d));
        }
    }
    if volume.iter().any(|&v| v < 0.0) {
        return None;
    }
    Some(CleanReport {
        input_vertices: mesh.positions.len(),
        input_faces: tris.len(),
        output_vertices: mesh.positions.len(),
        output_faces: tris.len(),
        components: n_components,
        manifold_components: n_components,
        ..CleanReport::default()
    })
}

/// Cleans `mesh` by the steps `options` selects; see the [module documentation](self).
///
/// Fails with [`Error::InvalidOption`] for options outside their range, with the errors of
/// [`Mesh::validate`] for an invalid mesh, and with [`Error::NoFaces`] when cleaning
/// removes every face. The result satisfies the invariants of [`Mesh::new`].
///
/// ```
/// use holefill::{clean, CleanOptions, HalfEdgeMesh, Mesh, NonManifoldPolicy};
/// // a square of two triangles; the second is flipped and its shared corners duplicated
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0],
///          [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
///     vec![[0, 1, 2], [4, 5, 3]],
/// ).unwrap();
/// let (out, report) = clean(&mesh, &CleanOptions::default()).unwrap();
/// assert_eq!((report.vertices_welded, report.faces_flipped), (2, 1));
/// assert_eq!(out.positions.len(), 4);
/// assert!(HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject).is_ok());
/// ```
pub fn clean(mesh: &Mesh, options: &CleanOptions) -> Result<(Mesh, CleanReport)> {
    clean_with_maps(mesh, options).map(|(cleaned, report, _)| (cleaned, report))
}

/// Where each vertex and face of a cleaned mesh comes from, so that what the input
/// carries per vertex, face or corner can follow ([`clean_with_maps`]).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CleanMaps {
    /// For each output vertex, the input vertex it is: the kept vertex of a welded group
    /// (its smallest id), also for the copies that splitting a pinch vertex appends.
    pub vertex: Vec<u32>,
    /// For each output face, the input face it is.
    pub face: Vec<u32>,
    /// For each output face, whether it was flipped: its corners are then the input
    /// face's corners 0, 2, 1.
    pub flipped: Vec<bool>,
}

/// [`clean`], also returning the [`CleanMaps`] from the output's vertices and faces to the
/// input's.
///
/// ```
/// use holefill::{clean::clean_with_maps, CleanOptions, Mesh};
/// // the second triangle is flipped and its shared corners duplicated
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0],
///          [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
///     vec![[0, 1, 2], [4, 5, 3]],
/// ).unwrap();
/// let (_, _, maps) = clean_with_maps(&mesh, &CleanOptions::default()).unwrap();
/// assert_eq!(maps.vertex, vec![0, 1, 2, 3]);
/// assert_eq!((maps.face, maps.flipped), (vec![0, 1], vec![false, true]));
/// ```
pub fn clean_with_maps(mesh: &Mesh, options: &CleanOptions) -> Result<(Mesh, CleanReport, CleanMaps)> {
    options.validate()?;
    mesh.validate()?;
    let mut report = CleanReport {
        input_vertices: mesh.positions.len(),
        input_faces: mesh.triangles.len(),
        ..CleanReport::default()
    };
    let mut positions = mesh.positions.clone();

    // 1. Weld.
    let mut tris = mesh.triangles.clone();
    if let Some(tolerance) = options.weld_tolerance {
        let mut representative = if tolerance == 0.0 {
            weld_identical(&positions)
        } else {
            weld_within(&positions, tolerance)
        };
        if options.weld_only_joining_edges {
            representative = merges_joining_edges(&tris, &representative);
        }
        report.vertices_welded = representative
            .iter()
            .enumerate()
            .filter(|&(v, &r)| r as usize != v)
            .count();
        for t in &mut tris {
            for v in t.iter_mut() {
                *v = representative[*v as usize];
            }
        }
    }

    // 2. Degenerate and duplicate faces.
    let mut face_origin: Vec<u32> = (0..tris.len() as u32).collect();
    if options.remove_degenerate_faces {
        let before = tris.len();
        retain_faces(&mut tris, &mut face_origin, |_, t| !repeats_vertex(t));
        report.degenerate_faces_removed = before - tris.len();
    }
    if options.remove_duplicate_faces {
        let duplicate = duplicate_faces(positions.len(), &tris);
        let before = tris.len();
        retain_faces(&mut tris, &mut face_origin, |f, _| !duplicate[f]);
        report.duplicate_faces_removed = before - tris.len();
    }

    let mut topo = Topology::new(positions.len(), &tris)?;

    // 3. Components: faces joined across two-face edges (`manifold_components`) and across
    // any shared edge (`components`). Without illegal edges both are the sets that the
    // orientation search finds, which counts them when it runs.
    let illegal: Vec<usize> = (0..topo.edges.count())
        .filter(|&e| topo.live[e] > 2)
        .collect();
    report.illegal_edges = illegal.len();
    let orientation_wanted = options.fix_orientation || options.remove_non_orientable;
    if !illegal.is_empty() || !orientation_wanted {
        let (patch, patches) = topo.face_sets(|live| live == 2);
        report.components = if illegal.is_empty() {
            patches
        } else {
            topo.face_sets(|live| live >= 2).1
        };
        report.manifold_components = patches;

        // 4. Illegal edges.
        if options.resolve_illegal_edges && !illegal.is_empty() {
            let mut patch_size = vec![0u32; patches];
            for &p in patch.iter().filter(|&&p| p != INVALID) {
                patch_size[p as usize] += 1;
            }
            let size_of = |f: usize| patch_size[patch[f] as usize];
            report.faces_removed_for_illegal_edges =
                resolve_illegal_edges(&mut topo, &illegal, size_of);
        }
    }

    // 5. Orientation.
    let mut flipped = vec![false; tris.len()];
    if options.fix_orientation || options.remove_non_orientable {
        let mut orientation = topo.orient();
        if illegal.is_empty() {
            report.components = orientation.seeds.len();
            report.manifold_components = orientation.seeds.len();
        }
        report.non_orientable_edges = orientation.conflicts.len();
        // One round suffices (what remains has a consistent orientation, which the next
        // search finds); the loop only guards that claim.
        while options.remove_non_orientable && !orientation.conflicts.is_empty() {
            let removed = topo.cut_conflicts(&orientation.conflicts);
            if removed == 0 {
                break;
            }
            report.faces_removed_non_orientable += removed;
            orientation = topo.orient();
        }
        if options.fix_orientation {
            flipped = topo.choose_orientation(&orientation, &positions);
            report.faces_flipped = flipped.iter().filter(|&&f| f).count();
        }
    }

    // 6. Small components.
    if let Some(ratio) = options.min_component_area_ratio {
        let (component, count) = topo.face_sets(|live| live >= 2);
        let mut area = vec![0.0f64; count];
        for (f, &c) in component.iter().enumerate() {
            if c != INVALID {
                area[c as usize] += triangle_area(&positions, &tris[f]);
            }
        }
        let largest = area.iter().copied().fold(0.0, f64::max);
        let small: Vec<bool> = area.iter().map(|&a| a < ratio * largest).collect();
        report.components_removed = small.iter().filter(|&&s| s).count();
        for (f, &c) in component.iter().enumerate() {
            if c != INVALID && small[c as usize] {
                topo.remove(f);
                report.faces_removed_small_components += 1;
            }
        }
    }

    // 7. Split non-manifold vertices; assemble the faces that remain.
    let mut vertex_origin: Vec<u32> = (0..positions.len() as u32).collect();
    let corner_vertex = if options.split_nonmanifold_vertices {
        let split = topo.split_fans(&mut positions, &flipped);
        vertex_origin.resize(positions.len(), INVALID);
        for (c, &v) in split.corner_vertex.iter().enumerate() {
            if v != INVALID {
                vertex_origin[v as usize] = tris[c / 3][c % 3];
            }
        }
        report.nonmanifold_vertices_split = split.vertices_split;
        report.vertices_added_by_split = split.vertices_added;
        Some(split.corner_vertex)
    } else {
        None
    };
    let mut out_tris = Vec::with_capacity(tris.len());
    let mut maps = CleanMaps::default();
    for (f, t) in tris.iter().enumerate() {
        if !topo.alive[f] {
            continue;
        }
        maps.face.push(face_origin[f]);
        maps.flipped.push(flipped[f]);
        let mut t = match &corner_vertex {
            Some(cv) if topo.proper(f) => [cv[3 * f], cv[3 * f + 1], cv[3 * f + 2]],
            _ => *t,
        };
        if flipped[f] {
            t.swap(1, 2);
        }
        out_tris.push(t);
    }
    drop(topo);

    // 8. Unreferenced vertices.
    if options.remove_unreferenced_vertices {
        let mut new_id = vec![INVALID; positions.len()];
        for t in &out_tris {
            for &v in t {
                new_id[v as usize] = 0;
            }
        }
        let mut kept = 0u32;
        let mut compact = Vec::with_capacity(positions.len());
        let mut compact_origin = Vec::with_capacity(positions.len());
        for (v, id) in new_id.iter_mut().enumerate() {
            if *id != INVALID {
                *id = kept;
                kept += 1;
                compact.push(positions[v]);
                compact_origin.push(vertex_origin[v]);
            }
        }
        report.unreferenced_vertices_removed = positions.len() - compact.len();
        vertex_origin = compact_origin;
        positions = compact;
        for t in &mut out_tris {
            for v in t.iter_mut() {
                *v = new_id[*v as usize];
            }
        }
    }

    if out_tris.is_empty() {
        return Err(Error::NoFaces {
            vertices: positions.len(),
        });
    }
    report.output_vertices = positions.len();
    report.output_faces = out_tris.len();
    maps.vertex = vertex_origin;
    Ok((Mesh::new(positions, out_tris)?, report, maps))
}

/// Keeps the faces `keep(index, face)` accepts, and their input ids in `origin`.
fn retain_faces(tris: &mut Vec<[u32; 3]>, origin: &mut Vec<u32>, keep: impl Fn(usize, &[u32; 3]) -> bool) {
    let mut kept = 0;
    for f in 0..tris.len() {
        if keep(f, &tris[f]) {
            tris[kept] = tris[f];
            origin[kept] = origin[f];
            kept += 1;
        }
    }
    tris.truncate(kept);
    origin.truncate(kept);
}

fn repeats_vertex(t: &[u32; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[2] == t[0]
}

fn triangle_area(positions: &[[f64; 3]], t: &[u32; 3]) -> f64 {
    let [a, b, c] = t.map(|v| DVec3::from_array(positions[v as usize]));
    0.5 * (b - a).cross(c - a).length()
}

/// Of the weld `representative` (of each vertex, the vertex it welds onto), only the merges
/// that join edges: the two ends of edges that the weld makes one edge are merged (a
/// union-find, each set keeping its smallest vertex), and no other vertex.
fn merges_joining_edges(tris: &[[u32; 3]], representative: &[u32]) -> Vec<u32> {
    let n = representative.len();
    if representative.iter().enumerate().all(|(v, &r)| r as usize == v) {
        return representative.to_vec();
    }
    let mut sets = DisjointSets::new(n);
    // the first edge met with each welded pair of ends, its ends in the pair's order
    let mut first: WordMap<(u32, u32), (u32, u32)> = WordMap::default();
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let (ra, rb) = (representative[a as usize], representative[b as usize]);
            if ra == rb {
                continue;
            }
            let (key, ends) = if ra < rb { ((ra, rb), (a, b)) } else { ((rb, ra), (b, a)) };
            match first.entry(key) {
                std::collections::hash_map::Entry::Vacant(e) => {
                    e.insert(ends);
                }
                std::collections::hash_map::Entry::Occupied(e) => {
                    let (x, y) = *e.get();
                    sets.union(x, ends.0);
                    sets.union(y, ends.1);
                }
            }
        }
    }
    (0..n as u32).map(|v| sets.find(v)).collect()
}

/// For each vertex, the first vertex with the identical position (`-0.0 == 0.0`).
fn weld_identical(positions: &[[f64; 3]]) -> Vec<u32> {
    let mut first: WordMap<[u64; 3], u32> = WordMap::default();
    first.reserve(positions.len());
    positions
        .iter()
        .enumerate()
        // adding 0.0 turns -0.0 into 0.0 and leaves every other value as it is
        .map(|(v, p)| {
            *first
                .entry(p.map(|c| (c + 0.0).to_bits()))
                .or_insert(v as u32)
        })
        .collect()
}

/// For each vertex, the smallest vertex joined to it by a chain of vertices at most
/// `tolerance` (> 0) apart: a hash grid of cells of that size, so that close pairs lie in
/// the same or neighbouring cells (up to the rounding of the division, for pairs almost
/// exactly `tolerance` apart), and a union-find over those pairs.
fn weld_within(positions: &[[f64; 3]], tolerance: f64) -> Vec<u32> {
    // saturating float-to-int casts keep far-out points in the extreme cells: slower
    // there, never wrong, since every candidate pair is checked by distance
    let cell = |p: &[f64; 3]| p.map(|c| (c / tolerance).floor() as i64);
    let mut head: WordMap<[i64; 3], u32> = WordMap::default();
    head.reserve(positions.len());
    let mut next = vec![INVALID; positions.len()];
    for (v, p) in positions.iter().enumerate() {
        let slot = head.entry(cell(p)).or_insert(INVALID);
        next[v] = *slot;
        *slot = v as u32;
    }
    let limit = tolerance * tolerance;
    let close = |v: u32, w: u32| {
        let (a, b) = (positions[v as usize], positions[w as usize]);
        DVec3::from_array(a).distance_squared(DVec3::from_array(b)) <= limit
    };
    let mut sets = DisjointSets::new(positions.len());
    // Each pair of neighbouring cells is visited once: a cell with itself and with the 13
    // neighbours that come after it in (x, y, z) order.
    let forward: Vec<[i64; 3]> = (-1..=1i64)
        .flat_map(|x| (-1..=1i64).flat_map(move |y| (-1..=1i64).map(move |z| [x, y, z])))
        .filter(|&d| d > [0, 0, 0])
        .collect();
    let chain = |first: u32| {
        std::iter::successors((first != INVALID).then_some(first), |&v| {
            (next[v as usize] != INVALID).then_some(next[v as usize])
        })
    };
    for (c, &first) in &head {
        for v in chain(first) {
            for w in chain(next[v as usize]) {
                if close(v, w) {
                    sets.union(v, w);
                }
            }
        }
        for d in &forward {
            let key = [0, 1, 2].map(|k| c[k].wrapping_add(d[k]));
            let Some(&other) = head.get(&key) else {
                continue;
            };
            for v in chain(first) {
                for w in chain(other) {
                    if close(v, w) {
                        sets.union(v, w);
                    }
                }
            }
        }
    }
    (0..positions.len() as u32).map(|v| sets.find(v)).collect()
}

/// Whether each face has the same vertex set as an earlier face: faces are bucketed by
/// their smallest vertex, and each bucket sorted by the other two (packed with the face id
/// into one word).
fn duplicate_faces(n_vertices: usize, tris: &[[u32; 3]]) -> Vec<bool> {
    let sorted = |f: usize| {
        let mut t = tris[f];
        t.sort_unstable();
        t
    };
    let (start, faces) = bucket_by_key(n_vertices, tris.len(), |f| {
        Some(tris[f].iter().copied().min().unwrap_or(0))
    });
    let mut duplicate = vec![false; tris.len()];
    let mut keys: Vec<u128> = Vec::new();
    for v in 0..n_vertices {
        let bucket = &faces[start[v] as usize..start[v + 1] as usize];
        if bucket.len() < 2 {
            continue;
        }
        keys.clear();
        keys.extend(bucket.iter().map(|&f| {
            let t = sorted(f as usize);
            (t[1] as u128) << 64 | (t[2] as u128) << 32 | f as u128
        }));
        keys.sort_unstable();
        for i in 1..keys.len() {
            if keys[i] >> 32 == keys[i - 1] >> 32 {
                duplicate[keys[i] as u32 as usize] = true;
            }
        }
    }
    duplicate
}

/// Resolves every illegal edge in `illegal` (edge ids, in order) so that it keeps two
/// faces; returns the number of faces removed. `patch_size(f)` is the face count of the
/// manifold component of face `f`.
fn resolve_illegal_edges(
    topo: &mut Topology<'_>,
    illegal: &[usize],
    patch_size: impl Fn(usize) -> u32,
) -> usize {
    let mut removed = 0;
    let mut candidates: Vec<u32> = Vec::new();
    for &e in illegal {
        if topo.live[e] <= 2 {
            continue;
        }
        candidates.clear();
        candidates.extend(topo.live_half_edges(e));
        // how strongly a face should be kept: on few illegal edges, in a large patch
        let keep_key = |h: u32| {
            let f = h as usize / 3;
            let on_illegal = (0..3)
                .filter(|&k| topo.live[topo.edge_of[3 * f + k] as usize] > 2)
                .count();
            (on_illegal, std::cmp::Reverse(patch_size(f)))
        };
        let first = candidates.iter().copied().min_by_key(|&h| (keep_key(h), h));
        let Some(first) = first else { continue };
        let forward = topo.forward(first);
        let second = candidates
            .iter()
            .copied()
            .filter(|&h| h != first)
            .min_by_key(|&h| (keep_key(h), topo.forward(h) == forward, h));
        for &h in &candidates {
            if h != first && Some(h) != second {
                topo.remove(h as usize / 3);
                removed += 1;
            }
        }
    }
    removed
}

/// The result of a breadth-first orientation of the faces.
struct Orientation {
    /// Whether each face must be flipped to agree with the first face of its component.
    parity: Vec<bool>,
    /// Component of each face (joined across two-face edges), INVALID for inactive faces.
    component: Vec<u32>,
    /// The first face of each component.
    seeds: Vec<u32>,
    /// Two-face edges whose faces still run them in the same direction.
    conflicts: Vec<u32>,
}

/// What splitting the fans did.
struct FanSplit {
    /// The vertex of each corner `3 f + k`.
    corner_vertex: Vec<u32>,
    vertices_split: usize,
    vertices_added: usize,
}

/// Edge connectivity of the faces, with faces removed by marking them dead. Faces keep
/// their input orientation here; flips are applied when the result is assembled.
struct Topology<'a> {
    tris: &'a [[u32; 3]],
    edges: EdgeGroups,
    /// Edge of each half-edge; INVALID for the half-edges of faces that repeat a vertex.
    edge_of: Vec<u32>,
    /// Number of live faces on each edge.
    live: Vec<u32>,
    /// Whether each face is still in the mesh.
    alive: Vec<bool>,
}

impl<'a> Topology<'a> {
    fn new(n_vertices: usize, tris: &'a [[u32; 3]]) -> Result<Topology<'a>> {
        let edges = EdgeGroups::build(n_vertices, tris)?;
        let mut edge_of = vec![INVALID; 3 * tris.len()];
        let mut live = vec![0u32; edges.count()];
        for (e, count) in live.iter_mut().enumerate() {
            let group = edges.group(e);
            for &h in group {
                edge_of[h as usize] = e as u32;
            }
            *count = group.len() as u32;
        }
        Ok(Topology {
            tris,
            edges,
            edge_of,
            live,
            alive: vec![true; tris.len()],
        })
    }

    /// Whether face `f` has three distinct vertices (and so takes part in the topology).
    fn proper(&self, f: usize) -> bool {
        self.edge_of[3 * f] != INVALID
    }

    fn active(&self, f: usize) -> bool {
        self.alive[f] && self.proper(f)
    }

    fn remove(&mut self, f: usize) {
        if !self.alive[f] {
            return;
        }
        self.alive[f] = false;
        for h in 3 * f..3 * f + 3 {
            if let Some(count) = self.live.get_mut(self.edge_of[h] as usize) {
                *count -= 1;
            }
        }
    }

    fn live_half_edges(&self, e: usize) -> impl Iterator<Item = u32> + '_ {
        self.edges
            .group(e)
            .iter()
            .copied()
            .filter(|&h| self.alive[h as usize / 3])
    }

    /// Whether half-edge `h` runs from its smaller to its larger vertex in the input.
    fn forward(&self, h: u32) -> bool {
        let (f, k) = (h as usize / 3, h as usize % 3);
        self.tris[f][k] < self.tris[f][(k + 1) % 3]
    }

    /// For each half-edge on an edge with exactly two live faces, the other one of them;
    /// INVALID elsewhere.
    fn partners(&self) -> Vec<u32> {
        let mut partner = vec![INVALID; self.edge_of.len()];
        for e in (0..self.edges.count()).filter(|&e| self.live[e] == 2) {
            let mut hs = self.live_half_edges(e);
            if let (Some(a), Some(b)) = (hs.next(), hs.next()) {
                partner[a as usize] = b;
                partner[b as usize] = a;
            }
        }
        partner
    }

    /// Active faces grouped by union-find across the edges whose live face count passes
    /// `join`: the set of each face (INVALID for inactive faces), numbered in order of
    /// their first face, and the number of sets.
    fn face_sets(&self, join: impl Fn(u32) -> bool) -> (Vec<u32>, usize) {
        let n = self.tris.len();
        let mut sets = DisjointSets::new(n);
        for e in 0..self.edges.count() {
            if join(self.live[e]) {
                let mut faces = self.live_half_edges(e).map(|h| h / 3);
                if let Some(first) = faces.next() {
                    faces.for_each(|f| sets.union(first, f));
                }
            }
        }
        let mut label = vec![INVALID; n];
        let mut count = 0u32;
        for f in 0..n {
            if self.active(f) {
                let root = sets.find(f as u32) as usize;
                if label[root] == INVALID {
                    label[root] = count;
                    count += 1;
                }
                label[f] = label[root];
            }
        }
        (label, count as usize)
    }

    /// Breadth-first orientation across two-face edges, each component relative to its
    /// first face.
    fn orient(&self) -> Orientation {
        let n = self.tris.len();
        let partner = self.partners();
        let mut parity = vec![false; n];
        let mut component = vec![INVALID; n];
        let mut seeds = Vec::new();
        let mut queue: Vec<u32> = Vec::new();
        for seed in 0..n {
            if !self.active(seed) || component[seed] != INVALID {
                continue;
            }
            let c = seeds.len() as u32;
            seeds.push(seed as u32);
            component[seed] = c;
            queue.clear();
            queue.push(seed as u32);
            let mut head = 0;
            while head < queue.len() {
                let f = queue[head] as usize;
                head += 1;
                for (k, &other) in partner[3 * f..3 * f + 3].iter().enumerate() {
                    let h = 3 * f + k;
                    if other == INVALID {
                        continue;
                    }
                    let g = other as usize / 3;
                    if component[g] == INVALID {
                        component[g] = c;
                        // opposite directions after flipping: same input direction, other parity
                        parity[g] = parity[f] ^ (self.forward(h as u32) == self.forward(other));
                        queue.push(g as u32);
                    }
                }
            }
        }
        let conflicts = (0..partner.len())
            .filter(|&h| partner[h] != INVALID && (h as u32) < partner[h])
            .filter(|&h| {
                let other = partner[h];
                (self.forward(h as u32) ^ parity[h / 3])
                    == (self.forward(other) ^ parity[other as usize / 3])
            })
            .map(|h| self.edge_of[h])
            .collect();
        Orientation {
            parity,
            component,
            seeds,
            conflicts,
        }
    }

    /// Removes one face of each conflicting edge that still has both: the one on more
    /// conflicting edges, then the later one. Returns the number removed.
    fn cut_conflicts(&mut self, conflicts: &[u32]) -> usize {
        let mut on_conflicts = vec![0u32; self.tris.len()];
        for &e in conflicts {
            for h in self.live_half_edges(e as usize) {
                on_conflicts[h as usize / 3] += 1;
            }
        }
        let mut removed = 0;
        for &e in conflicts {
            if self.live[e as usize] != 2 {
                continue;
            }
            let victim = self
                .live_half_edges(e as usize)
                .map(|h| h as usize / 3)
                .max_by_key(|&f| (on_conflicts[f], f));
            if let Some(f) = victim {
                self.remove(f);
                removed += 1;
            }
        }
        removed
    }

    /// Which faces to flip: each component's parity, inverted where that gives a closed
    /// component a positive volume, or an open one fewer flips.
    fn choose_orientation(&self, o: &Orientation, positions: &[[f64; 3]]) -> Vec<bool> {
        let count = o.seeds.len();
        let mut faces = vec![0usize; count];
        let mut flips = vec![0usize; count];
        let mut closed = vec![true; count];
        let mut volume = vec![0.0f64; count];
        let origin: Vec<DVec3> = o
            .seeds
            .iter()
            .map(|&s| DVec3::from_array(positions[self.tris[s as usize][0] as usize]))
            .collect();
        for &e in &o.conflicts {
            if let Some(h) = self.live_half_edges(e as usize).next() {
                closed[o.component[h as usize / 3] as usize] = false;
            }
        }
        for (f, t) in self.tris.iter().enumerate() {
            let c = o.component[f];
            if c == INVALID {
                continue;
            }
            let c = c as usize;
            faces[c] += 1;
            flips[c] += o.parity[f] as usize;
            if (0..3).any(|k| self.live[self.edge_of[3 * f + k] as usize] != 2) {
                closed[c] = false;
            }
            let [a, b, d] = t.map(|v| DVec3::from_array(positions[v as usize]) - origin[c]);
            let six_volume = a.dot(b.cross(d));
            volume[c] += if o.parity[f] { -six_volume } else { six_volume };
        }
        let invert: Vec<bool> = (0..count)
            .map(|c| {
                if closed[c] && volume[c] != 0.0 {
                    volume[c] < 0.0
                } else {
                    2 * flips[c] > faces[c]
                }
            })
            .collect();
        (0..self.tris.len())
            .map(|f| {
                let c = o.component[f];
                c != INVALID && (o.parity[f] ^ invert[c as usize])
            })
            .collect()
    }

    /// Gives every fan of faces around a vertex (faces joined across edges with at least
    /// two live faces) its own vertex. Fans are met in the order of the corners of the
    /// result (faces in order, each face's corners as oriented by `flipped`): the first fan
    /// of a vertex keeps it, the others get copies appended to `positions` in the order
    /// they are met, which makes cleaning a clean mesh give it back unchanged.
    fn split_fans(&self, positions: &mut Vec<[f64; 3]>, flipped: &[bool]) -> FanSplit {
        let n_corners = 3 * self.tris.len();
        let next = |h: u32| 3 * (h / 3) + (h % 3 + 1) % 3;
        let mut fans = DisjointSets::new(n_corners);
        for e in 0..self.edges.count() {
            if self.live[e] < 2 {
                continue;
            }
            let mut hs = self.live_half_edges(e);
            let Some(first) = hs.next() else { continue };
            let first_origin = self.tris[first as usize / 3][first as usize % 3];
            for h in hs {
                // corner `h` sits at the origin of half-edge `h`, corner `next(h)` at its head
                if self.tris[h as usize / 3][h as usize % 3] == first_origin {
                    fans.union(first, h);
                    fans.union(next(first), next(h));
                } else {
                    fans.union(first, next(h));
                    fans.union(next(first), h);
                }
            }
        }
        let n_vertices = positions.len();
        let mut corner_vertex = vec![INVALID; n_corners];
        let mut fan_vertex = vec![INVALID; n_corners];
        let mut claimed = vec![false; n_vertices];
        let mut split = vec![false; n_vertices];
        let corners = (0..self.tris.len())
            .filter(|&f| self.active(f))
            .flat_map(|f| {
                let order = if flipped[f] { [0, 2, 1] } else { [0, 1, 2] };
                order.map(|k| 3 * f + k)
            });
        for c in corners {
            let v = self.tris[c / 3][c % 3];
            let root = fans.find(c as u32) as usize;
            if fan_vertex[root] == INVALID {
                fan_vertex[root] = if claimed[v as usize] {
                    split[v as usize] = true;
                    positions.push(positions[v as usize]);
                    (positions.len() - 1) as u32
                } else {
                    claimed[v as usize] = true;
                    v
                };
            }
            corner_vertex[c] = fan_vertex[root];
        }
        FanSplit {
            corner_vertex,
            vertices_split: split.iter().filter(|&&s| s).count(),
            vertices_added: positions.len() - n_vertices,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{shares_positions, weld_identical};

    #[test]
    fn shares_positions_agrees_with_welding() {
        let grid: Vec<[f64; 3]> = (0..2000).map(|i| [(i % 37) as f64 * 0.1, (i / 37) as f64 * 0.3, 1.0]).collect();
        assert!(!shares_positions(&grid));
        let mut repeated = grid.clone();
        repeated.push(grid[1234]);
        assert!(shares_positions(&repeated));
        // -0.0 and 0.0 are one position to welding, and to the check
        let signed = vec![[0.0, 1.0, 2.0], [-0.0, 1.0, 2.0], [3.0, 4.0, 5.0]];
        assert!(shares_positions(&signed));
        for points in [&grid, &repeated, &signed] {
            let welded = weld_identical(points).iter().enumerate().any(|(v, &r)| r as usize != v);
            assert_eq!(shares_positions(points), welded);
        }
    }
}
