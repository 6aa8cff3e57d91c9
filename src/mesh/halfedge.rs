//! Half-edge connectivity built from an indexed triangle mesh in expected O(n).
//!
//! Interior half-edges are numbered `3 f + k` (edge `k` of face `f`, from corner `k` to
//! corner `k + 1`); boundary half-edges follow them and link the boundary loops through
//! explicit `next`/`prev` pointers, so boundary loops and one-ring circulation need no
//! special cases.

use std::borrow::Cow;

use super::topology::{DisjointSets, EdgeGroups};
use super::Mesh;
use crate::error::{Error, Result};

/// Marks a missing half-edge, face or vertex.
pub const INVALID: u32 = u32::MAX;

/// What the builder does with non-manifold input.
///
/// An edge with more than two faces, or two faces that traverse it in the same direction,
/// cannot be represented by a pair of twins; a vertex whose faces form several fans cannot
/// have a single one-ring.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NonManifoldPolicy {
    /// Leave such edges unpaired (they become boundary) and duplicate every vertex once
    /// per fan of faces around it. Nothing is lost: [`HalfEdgeMesh::original_vertex`] maps
    /// each duplicate back to the input vertex.
    #[default]
    Split,
    /// Refuse the mesh with [`Error::NonManifold`].
    Reject,
}

/// What the builder found and did about non-manifold input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct NonManifoldReport {
    /// Edges with more than two faces.
    pub nonmanifold_edges: usize,
    /// Edges with two faces that traverse them in the same direction.
    pub inconsistent_edges: usize,
    /// Input vertices whose faces form more than one fan (pinch vertices included).
    pub nonmanifold_vertices: usize,
    /// Vertices added by splitting those.
    pub added_vertices: usize,
    /// Input faces skipped because they repeat a vertex (`[a, a, b]`).
    pub degenerate_faces: usize,
}

impl NonManifoldReport {
    /// True when the input was a manifold (possibly with boundary) surface.
    pub fn is_manifold(&self) -> bool {
        self.nonmanifold_edges == 0 && self.inconsistent_edges == 0 && self.nonmanifold_vertices == 0
    }
}

/// Half-edge view of a triangle mesh.
///
/// ```
/// use holefill::{HalfEdgeMesh, Mesh, NonManifoldPolicy};
/// // two triangles sharing the edge 1-2: one interior edge, one boundary loop of 4 edges
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
///     vec![[0, 1, 2], [2, 1, 3]],
/// ).unwrap();
/// let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap();
/// assert_eq!(he.boundary_loops().len(), 1);
/// assert_eq!(he.boundary_loops()[0].len(), 4);
/// assert!(he.check_invariants().is_ok());
/// ```
#[derive(Debug, Clone)]
pub struct HalfEdgeMesh {
    positions: Vec<[f64; 3]>,
    /// Origin vertex of each half-edge (interior and boundary).
    origin: Vec<u32>,
    /// Twin of each half-edge; every half-edge has one (boundary twins included).
    twin: Vec<u32>,
    /// `next` and `prev` of the boundary half-edges, indexed by `h - 3 * n_faces`.
    boundary_next: Vec<u32>,
    boundary_prev: Vec<u32>,
    /// One outgoing half-edge per vertex (the boundary one where the vertex is on a
    /// boundary), INVALID for vertices without faces.
    vertex_half_edge: Vec<u32>,
    /// Input vertex of each vertex (differs only for vertices added by splitting).
    original_vertex: Vec<u32>,
    /// Input face of each face (differs only where degenerate faces were skipped).
    input_face: Vec<u32>,
    /// Component of each face ([`HalfEdgeMesh::face_components`]) and their number.
    face_component: Vec<u32>,
    n_components: usize,
    report: NonManifoldReport,
}

/// Labels the fans of corners (each identified with its outgoing half-edge `h`, whose
/// vertex is `origin[h]`) joined across `twin`, and sets `origin` to the labels. The corners
/// of a fan form a chain or a cycle: from corner `h`, `twin(prev(h))` is the next corner
/// round the vertex one way and `next(twin(h))` the other. Fans are labelled in order of
/// their first corner; a vertex's first fan keeps it, later fans get new vertices. Returns
/// the input vertex of every vertex and which input vertices were split.
fn label_fans(origin: &mut [u32], twin: &[u32], n_vertices: usize) -> (Vec<u32>, Vec<bool>) {
    let next_in_face = |h: usize| 3 * (h / 3) + (h % 3 + 1) % 3;
    let prev_in_face = |h: usize| 3 * (h / 3) + (h % 3 + 2) % 3;
    let mut original_vertex: Vec<u32> = (0..n_vertices as u32).collect();
    let mut fan_vertex = vec![INVALID; origin.len()];
    let mut vertex_claimed = vec![false; n_vertices];
    let mut split_vertex = vec![false; n_vertices];
    for first in 0..origin.len() {
        if fan_vertex[first] != INVALID {
            continue;
        }
        let v = origin[first] as usize;
        let label = if !vertex_claimed[v] {
            vertex_claimed[v] = true;
            v as u32
        } else {
            split_vertex[v] = true;
            original_vertex.push(v as u32);
            original_vertex.len() as u32 - 1
        };
        fan_vertex[first] = label;
        // one way round until the fan closes or ends at the boundary, then the other
        let mut h = first;
        let mut closed = false;
        loop {
            let t = twin[prev_in_face(h)];
            if t == INVALID {
                break;
            }
            h = t as usize;
            if h == first {
                closed = true;
                break;
            }
            fan_vertex[h] = label;
        }
        if !closed {
            let mut h = first;
            while twin[h] != INVALID {
                h = next_in_face(twin[h] as usize);
                fan_vertex[h] = label;
            }
        }
    }
    origin.copy_from_slice(&fan_vertex);
    (original_vertex, split_vertex)
}

/// Components of the faces joined across `twin` (of the interior half-edges, INVALID where
/// unpaired): the component of each face, numbered in order of their smallest face, and
/// their number. A union-find over the faces in order (the smallest member is a set's
/// root), so the twins are read in order and not in the scattered order of a search.
fn components_across_twins(twin: &[u32]) -> (Vec<u32>, usize) {
    let n = twin.len() / 3;
    let mut sets = DisjointSets::new(n);
    for (h, &t) in twin.iter().enumerate() {
        if t != INVALID && (t as usize) < h {
            sets.union((h / 3) as u32, t / 3);
        }
    }
    // a root comes before the other members of its set: one pass numbers the roots in
    // order of their smallest face and gives every face its root's number
    let mut component = vec![INVALID; n];
    let mut count = 0u32;
    for f in 0..n {
        let root = sets.find(f as u32) as usize;
        if root == f {
            component[f] = count;
            count += 1;
        } else {
            component[f] = component[root];
        }
    }
    (component, count as usize)
}

impl HalfEdgeMesh {
    /// Builds the half-edge structure of `mesh`; non-manifold input is handled by `policy`.
    ///
    /// Faces that repeat a vertex are skipped (counted in [`NonManifoldReport::degenerate_faces`]).
    /// Runs in expected O(n): half-edges are grouped by undirected edge with a counting sort
    /// (and a sort of each vertex's few edges), vertex fans are found by walking round each
    /// vertex, and the face components (found beside the fans) are kept for
    /// [`HalfEdgeMesh::face_components`].
    pub fn build(mesh: &Mesh, policy: NonManifoldPolicy) -> Result<HalfEdgeMesh> {
        mesh.validate()?;
        let n_vertices = mesh.positions.len();
        let mut report = NonManifoldReport::default();

        // Faces that enter the structure (the input's own list when none repeats a
        // vertex, the usual case), and the input face of each.
        let repeats = |t: &[u32; 3]| t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
        report.degenerate_faces = mesh.triangles.iter().filter(|t| repeats(t)).count();
        let (input_face, tris): (Vec<u32>, Cow<'_, [[u32; 3]]>) = if report.degenerate_faces == 0 {
            ((0..mesh.triangles.len() as u32).collect(), Cow::Borrowed(&mesh.triangles[..]))
        } else {
            let (faces, kept): (Vec<u32>, Vec<[u32; 3]>) = mesh
                .triangles
                .iter()
                .enumerate()
                .filter(|(_, t)| !repeats(t))
                .map(|(f, t)| (f as u32, *t))
                .unzip();
            (faces, Cow::Owned(kept))
        };
        let n_faces = tris.len();
        let n_interior = 3 * n_faces;
        let edges = EdgeGroups::build(n_vertices, &tris)?;

        // Pair half-edges of the same undirected edge that run in opposite directions.
        let mut twin = vec![INVALID; n_interior];
        for e in 0..edges.count() {
            let (group, forward) = (edges.group(e), edges.forward(e));
            if let ([ha, hb], [fa, fb]) = (group, forward) {
                if fa != fb {
                    twin[*ha as usize] = *hb;
                    twin[*hb as usize] = *ha;
                } else {
                    report.inconsistent_edges += 1;
                }
                continue;
            }
            if group.len() > 2 {
                report.nonmanifold_edges += 1;
            }
            for a in 0..group.len() {
                if twin[group[a] as usize] != INVALID {
                    continue;
                }
                let partner = (a + 1..group.len())
                    .find(|&b| twin[group[b] as usize] == INVALID && forward[a] != forward[b]);
                if let Some(b) = partner {
                    twin[group[a] as usize] = group[b];
                    twin[group[b] as usize] = group[a];
                }
            }
        }
        drop(edges);
        // origin and twin get room for the boundary half-edges (one per unpaired one) once
        let unpaired = twin.iter().filter(|&&t| t == INVALID).count();
        twin.reserve_exact(unpaired);
        let mut origin: Vec<u32> = Vec::with_capacity(n_interior + unpaired);
        origin.extend_from_slice(tris.as_flattened());
        drop(tris);

        // the fans of the vertices, and beside them the components (both need only twins)
        let ((original_vertex, split_vertex), (face_component, n_components)) = rayon::join(
            || label_fans(&mut origin, &twin, n_vertices),
            || components_across_twins(&twin),
        );
        report.nonmanifold_vertices = split_vertex.iter().filter(|&&s| s).count();
        report.added_vertices = original_vertex.len() - n_vertices;
        if policy == NonManifoldPolicy::Reject && !report.is_manifold() {
            return Err(Error::NonManifold {
                edges: report.nonmanifold_edges + report.inconsistent_edges,
                vertices: report.nonmanifold_vertices,
            });
        }
        let positions: Vec<[f64; 3]> =
            original_vertex.iter().map(|&v| mesh.positions[v as usize]).collect();

        // Boundary half-edges: one twin for every unpaired interior half-edge.
        let next_in_face = |h: usize| 3 * (h / 3) + (h % 3 + 1) % 3;
        let total_vertices = positions.len();
        let mut vertex_half_edge = vec![INVALID; total_vertices];
        for h in 0..n_interior {
            vertex_half_edge[origin[h] as usize] = h as u32;
        }
        let mut boundary_out = vec![INVALID; total_vertices];
        for h in 0..n_interior {
            if twin[h] == INVALID {
                let b = origin.len() as u32;
                let from = origin[next_in_face(h)];
                twin[h] = b;
                twin.push(h as u32);
                origin.push(from);
                boundary_out[from as usize] = b;
                vertex_half_edge[from as usize] = b;
            }
        }
        let n_boundary = origin.len() - n_interior;
        let mut boundary_next = vec![INVALID; n_boundary];
        let mut boundary_prev = vec![INVALID; n_boundary];
        for i in 0..n_boundary {
            let b = n_interior + i;
            let to = origin[twin[b] as usize];
            let nb = boundary_out[to as usize];
            boundary_next[i] = nb;
            boundary_prev[nb as usize - n_interior] = b as u32;
        }

        Ok(HalfEdgeMesh {
            positions,
            origin,
            twin,
            boundary_next,
            boundary_prev,
            vertex_half_edge,
            original_vertex,
            input_face,
            face_component,
            n_components,
            report,
        })
    }

    /// What the builder found about non-manifold input.
    pub fn report(&self) -> &NonManifoldReport {
        &self.report
    }
    /// Number of vertices, split duplicates included.
    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }
    /// Number of faces (degenerate input faces excluded).
    pub fn n_faces(&self) -> usize {
        self.input_face.len()
    }
    /// Number of half-edges, boundary ones included.
    pub fn n_half_edges(&self) -> usize {
        self.origin.len()
    }
    /// Position of vertex `v`.
    #[inline]
    pub fn position(&self, v: u32) -> glam::DVec3 {
        glam::DVec3::from_array(self.positions[v as usize])
    }
    /// All vertex positions, split duplicates included.
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }
    /// Input vertex that vertex `v` stands for.
    #[inline]
    pub fn original_vertex(&self, v: u32) -> u32 {
        self.original_vertex[v as usize]
    }
    /// Input face that face `f` stands for.
    #[inline]
    pub fn input_face(&self, f: u32) -> u32 {
        self.input_face[f as usize]
    }
    /// Origin vertex of half-edge `h`.
    #[inline]
    pub fn origin(&self, h: u32) -> u32 {
        self.origin[h as usize]
    }
    /// Destination vertex of half-edge `h`.
    #[inline]
    pub fn dest(&self, h: u32) -> u32 {
        self.origin[self.twin[h as usize] as usize]
    }
    /// The opposite half-edge of `h`.
    #[inline]
    pub fn twin(&self, h: u32) -> u32 {
        self.twin[h as usize]
    }
    /// Whether `h` is a boundary half-edge (it has no face).
    #[inline]
    pub fn is_boundary(&self, h: u32) -> bool {
        h as usize >= 3 * self.n_faces()
    }
    /// The half-edge after `h` in its face or boundary loop.
    #[inline]
    pub fn next(&self, h: u32) -> u32 {
        let n = 3 * self.n_faces() as u32;
        if h < n {
            3 * (h / 3) + (h % 3 + 1) % 3
        } else {
            self.boundary_next[(h - n) as usize]
        }
    }
    /// The half-edge before `h` in its face or boundary loop.
    #[inline]
    pub fn prev(&self, h: u32) -> u32 {
        let n = 3 * self.n_faces() as u32;
        if h < n {
            3 * (h / 3) + (h % 3 + 2) % 3
        } else {
            self.boundary_prev[(h - n) as usize]
        }
    }
    /// Face of half-edge `h`, `None` on the boundary.
    #[inline]
    pub fn face(&self, h: u32) -> Option<u32> {
        if self.is_boundary(h) { None } else { Some(h / 3) }
    }
    /// The three vertices of face `f`, in order.
    #[inline]
    pub fn face_vertices(&self, f: u32) -> [u32; 3] {
        let h = 3 * f as usize;
        [self.origin[h], self.origin[h + 1], self.origin[h + 2]]
    }
    /// An outgoing half-edge of `v` (the boundary one if `v` is on a boundary).
    #[inline]
    pub fn outgoing(&self, v: u32) -> Option<u32> {
        let h = self.vertex_half_edge[v as usize];
        (h != INVALID).then_some(h)
    }
    /// Whether vertex `v` lies on a boundary.
    #[inline]
    pub fn is_boundary_vertex(&self, v: u32) -> bool {
        self.outgoing(v).is_some_and(|h| self.is_boundary(h))
    }
    /// The outgoing half-edges of `v` around its fan, starting with the boundary one.
    pub fn outgoing_half_edges(&self, v: u32) -> OutgoingHalfEdges<'_> {
        let start = self.outgoing(v).unwrap_or(INVALID);
        OutgoingHalfEdges { mesh: self, start, current: start }
    }
    /// The neighbouring vertices of `v`, in fan order.
    pub fn one_ring(&self, v: u32) -> impl Iterator<Item = u32> + '_ {
        self.outgoing_half_edges(v).map(move |h| self.dest(h))
    }
    /// Connected components of faces joined across interior edges: the component of each
    /// face (numbered in order of their smallest face) and the number of components.
    ///
    /// Pieces that touch the rest only at a vertex are components of their own.
    pub fn face_components(&self) -> (&[u32], usize) {
        (&self.face_component, self.n_components)
    }
    /// All boundary loops, each as its half-edges in order, in a deterministic order.
    pub fn boundary_loops(&self) -> Vec<Vec<u32>> {
        let n = 3 * self.n_faces();
        let mut seen = vec![false; self.origin.len() - n];
        let mut loops = Vec::new();
        for start in n..self.origin.len() {
            if seen[start - n] {
                continue;
            }
            let mut lp = Vec::new();
            let mut h = start as u32;
            while !seen[h as usize - n] {
                seen[h as usize - n] = true;
                lp.push(h);
                h = self.next(h);
            }
            loops.push(lp);
        }
        loops
    }

    /// Checks the structural invariants; returns the first violation found.
    ///
    /// Twin of twin is the identity, twins run in opposite directions, `next` cycles of
    /// faces have length three, `prev` inverts `next`, boundary loops close, and every
    /// vertex's outgoing half-edges form one fan that visits each of its faces once.
    pub fn check_invariants(&self) -> std::result::Result<(), String> {
        let nh = self.n_half_edges() as u32;
        for h in 0..nh {
            let t = self.twin(h);
            if t >= nh || self.twin(t) != h {
                return Err(format!("twin(twin({h})) != {h}"));
            }
            if self.is_boundary(h) && self.is_boundary(t) {
                return Err(format!("half-edge {h} and its twin are both boundary"));
            }
            if self.origin(t) != self.dest(h) || self.dest(t) != self.origin(h) {
                return Err(format!("twin of {h} does not run the opposite way"));
            }
            if self.origin(h) == self.dest(h) {
                return Err(format!("half-edge {h} is a loop"));
            }
            if self.prev(self.next(h)) != h {
                return Err(format!("prev(next({h})) != {h}"));
            }
            if self.origin(self.next(h)) != self.dest(h) {
                return Err(format!("next({h}) does not start where {h} ends"));
            }
            if !self.is_boundary(h) && self.next(self.next(self.next(h))) != h {
                return Err(format!("face cycle of {h} is not three long"));
            }
            if self.is_boundary(h) != self.is_boundary(self.next(h)) {
                return Err(format!("next({h}) leaves its loop kind"));
            }
        }
        let mut visits = vec![0u32; self.n_half_edges()];
        for v in 0..self.n_vertices() as u32 {
            let mut count = 0usize;
            for h in self.outgoing_half_edges(v) {
                if self.origin(h) != v {
                    return Err(format!("circulator of vertex {v} left it"));
                }
                visits[h as usize] += 1;
                count += 1;
                if count > self.n_half_edges() {
                    return Err(format!("circulator of vertex {v} does not close"));
                }
            }
        }
        if let Some(h) = visits.iter().position(|&c| c != 1) {
            return Err(format!(
                "half-edge {h} is reached {} times by the fan of its origin (vertex not one fan)",
                visits[h]
            ));
        }
        Ok(())
    }
}

/// Iterator over the outgoing half-edges of a vertex; see [`HalfEdgeMesh::outgoing_half_edges`].
pub struct OutgoingHalfEdges<'a> {
    mesh: &'a HalfEdgeMesh,
    start: u32,
    current: u32,
}

impl Iterator for OutgoingHalfEdges<'_> {
    type Item = u32;
    fn next(&mut self) -> Option<u32> {
        if self.current == INVALID {
            return None;
        }
        let h = self.current;
        let rotated = self.mesh.twin(self.mesh.prev(h));
        self.current = if rotated == self.start { INVALID } else { rotated };
        Some(h)
    }
}
