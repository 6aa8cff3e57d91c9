//! The patch that closes one hole and what every stage says about it: the [`Patch`] a
//! fill method makes and refinement and fairing reshape, the [`Declined`] reason a stage
//! gives when it cannot, and the loop view (`HoleLoop`) the methods read. It sits below
//! the stages (fill methods, refinement, fairing, validation) so that each of them uses it
//! and none uses another to get it.

use glam::DVec3;

use crate::holes::Hole;
use crate::mesh::HalfEdgeMesh;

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


/// Why a method did not fill a hole; the engine then tries another method or leaves the
/// hole open and reports this reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Declined {
    /// One line that says why, for the report.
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
    pub(crate) neighbors: Vec<Vec<u32>>,
    /// Input ids of the loop vertices.
    pub(crate) ids: Vec<u32>,
}

/// The normal of face `f` scaled by twice its area.
pub(crate) fn face_normal(mesh: &HalfEdgeMesh, f: u32) -> DVec3 {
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
