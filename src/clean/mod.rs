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

use crate::error::{Error, Result};
use crate::mesh::{Mesh, INVALID};

mod checks;
mod connectivity;
mod faces;
mod report;
mod weld;

pub(crate) use checks::{shares_positions, unchanged_by_non_destructive};
pub use report::{CleanOptions, CleanReport};

use connectivity::{resolve_illegal_edges, Topology};
use faces::{duplicate_faces, repeats_vertex, retain_faces, triangle_area};
use weld::{merges_joining_edges, weld_identical, weld_within};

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
