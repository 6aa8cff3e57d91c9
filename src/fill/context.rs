//! The read-only view of the mesh that every hole's fill and validation shares.

use rayon::prelude::*;

use super::pierced::{pierced_loop, Pierced};
use super::report::FillOptions;
use crate::holes::Hole;
use crate::intersect::TriangleIndex;
use crate::mesh::topology::WordMap;
use crate::mesh::{HalfEdgeMesh, Mesh, INVALID};

/// Sorted neighbour lists of the holes' loop vertices (CSR), for the edge tests of
/// validation: one pass over the mesh triangles, keeping only the corners at loop vertices.
/// Each row holds the vertex's successors in its triangles (the directed edges out of it)
/// and then its predecessors (the directed edges into it), each half sorted.
pub(super) struct LoopAdjacency {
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
        // successors fill each row from its start, predecessors from its middle
        let mut out_fill = start.clone();
        let mut in_fill: Vec<u32> = (0..rows as usize).map(|r| (start[r] + start[r + 1]) / 2).collect();
        let mut neighbors = vec![0u32; start[rows as usize] as usize];
        for t in &mesh.triangles {
            for k in 0..3 {
                let r = row[t[k] as usize];
                if r != INVALID {
                    let r = r as usize;
                    neighbors[out_fill[r] as usize] = t[(k + 1) % 3];
                    out_fill[r] += 1;
                    neighbors[in_fill[r] as usize] = t[(k + 2) % 3];
                    in_fill[r] += 1;
                }
            }
        }
        for r in 0..rows as usize {
            let mid = ((start[r] + start[r + 1]) / 2) as usize;
            neighbors[start[r] as usize..mid].sort_unstable();
            neighbors[mid..start[r + 1] as usize].sort_unstable();
        }
        LoopAdjacency {
            row,
            start,
            neighbors,
        }
    }

    /// The successors and predecessors of loop vertex `a` (empty for other vertices).
    fn halves(&self, a: u32) -> (&[u32], &[u32]) {
        match self.row.get(a as usize) {
            Some(&r) if r != INVALID => {
                let (s, e) = (self.start[r as usize] as usize, self.start[r as usize + 1] as usize);
                self.neighbors[s..e].split_at((e - s) / 2)
            }
            _ => (&[], &[]),
        }
    }

    /// Whether a mesh triangle holds both `a` and `b` (`a` a loop vertex, `b != a`).
    pub(super) fn has_edge(&self, a: u32, b: u32) -> bool {
        let (succ, pred) = self.halves(a);
        succ.binary_search(&b).is_ok() || pred.binary_search(&b).is_ok()
    }

    /// How many mesh triangles run `a → b` and how many `b → a` (`a` a loop vertex).
    pub(super) fn directed_faces(&self, a: u32, b: u32) -> (usize, usize) {
        let count = |list: &[u32]| list.partition_point(|&w| w <= b) - list.partition_point(|&w| w < b);
        let (succ, pred) = self.halves(a);
        (count(succ), count(pred))
    }
}

/// The read-only view of the mesh that every hole's fill and validation shares.
pub(super) struct Context<'a> {
    pub(super) he: &'a HalfEdgeMesh,
    pub(super) index: TriangleIndex<'a>,
    pub(super) adjacency: LoopAdjacency,
    /// Component (of [`HalfEdgeMesh::face_components`]) of each input face; `u32::MAX`
    /// for faces the half-edge view skipped.
    pub(super) face_component: Vec<u32>,
    /// The holes whose own loop passes through the mesh, by their first half-edge.
    pub(super) pierced: WordMap<u32, Pierced>,
}

impl<'a> Context<'a> {
    /// The view shared by the fills of `holes` (found in `he`, the half-edge view of
    /// `mesh`; `index` over `mesh`'s faces): each face's component and the holes whose
    /// own loop passes through the mesh.
    pub(super) fn new(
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
        // the loops' adjacency (one pass over the mesh) is built beside the pierced-loop tests
        let (adjacency, pierced) = rayon::join(
            || LoopAdjacency::new(mesh, holes),
            || {
                holes
                    .par_iter()
                    .filter(|_| !cancel.is_cancelled())
                    .filter_map(|h| {
                        pierced_loop(&index, &face_component, &component_faces, h, options.fill_pierced_loops)
                            .map(|p| (h.half_edges[0], p))
                    })
                    .collect::<Vec<_>>()
                    .into_iter()
                    .collect()
            },
        );
        Context {
            he,
            index,
            adjacency,
            face_component,
            pierced,
        }
    }
}
