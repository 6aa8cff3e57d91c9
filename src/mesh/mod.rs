//! The indexed triangle mesh that enters and leaves every stage, and its half-edge view.

mod halfedge;
pub(crate) mod topology;

pub use halfedge::{HalfEdgeMesh, NonManifoldPolicy, NonManifoldReport, INVALID};

use crate::error::{Error, Result};

/// An indexed triangle mesh: the exchange format between all stages.
///
/// Invariants, checked by [`Mesh::new`]: at least one triangle, every coordinate finite,
/// every index `< positions.len()`.
///
/// ```
/// use holefill::Mesh;
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
///     vec![[0, 1, 2]],
/// ).unwrap();
/// assert_eq!(mesh.triangles.len(), 1);
/// assert!(Mesh::new(vec![[0.0; 3]], vec![[0, 1, 2]]).is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<[f64; 3]>,
    /// Triangles as indices into `positions`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Checks the invariants and builds the mesh.
    pub fn new(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Result<Mesh> {
        let mesh = Mesh { positions, triangles };
        mesh.validate()?;
        Ok(mesh)
    }

    /// Builds a mesh from indices of any integer width, refusing negative or too-large ones.
    pub fn from_indices(positions: Vec<[f64; 3]>, triangles: &[[i64; 3]]) -> Result<Mesh> {
        Mesh::from_index_rows(positions, triangles.iter().copied())
    }

    /// [`Mesh::from_indices`] on triangles handed one at a time (read straight from an
    /// array, without a copy of all of them first).
    pub fn from_index_rows(
        positions: Vec<[f64; 3]>,
        triangles: impl ExactSizeIterator<Item = [i64; 3]>,
    ) -> Result<Mesh> {
        let n = positions.len();
        if n > u32::MAX as usize {
            return Err(Error::TooManyVertices { vertices: n, max: u32::MAX as usize });
        }
        let mut tris = Vec::with_capacity(triangles.len());
        for (face, t) in triangles.enumerate() {
            let mut out = [0u32; 3];
            for k in 0..3 {
                if t[k] < 0 || t[k] as u64 >= n as u64 {
                    return Err(Error::IndexOutOfRange { face, index: t[k], vertices: n });
                }
                out[k] = t[k] as u32;
            }
            tris.push(out);
        }
        Mesh::new(positions, tris)
    }

    /// Checks the invariants of [`Mesh::new`] on a mesh built by hand.
    pub fn validate(&self) -> Result<()> {
        let n = self.positions.len();
        if n > u32::MAX as usize {
            return Err(Error::TooManyVertices { vertices: n, max: u32::MAX as usize });
        }
        if self.triangles.is_empty() {
            return Err(Error::NoFaces { vertices: n });
        }
        if let Some((vertex, p)) =
            self.positions.iter().enumerate().find(|(_, p)| !p.iter().all(|c| c.is_finite()))
        {
            return Err(Error::NonFiniteVertex { vertex, x: p[0], y: p[1], z: p[2] });
        }
        for (face, t) in self.triangles.iter().enumerate() {
            if let Some(&index) = t.iter().find(|&&i| i as usize >= n) {
                return Err(Error::IndexOutOfRange { face, index: index as i64, vertices: n });
            }
        }
        Ok(())
    }

    /// Position of vertex `v` as a glam vector.
    #[inline]
    pub fn point(&self, v: u32) -> glam::DVec3 {
        glam::DVec3::from_array(self.positions[v as usize])
    }

    /// Area of triangle `f`.
    pub fn triangle_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.triangles[f];
        let (a, b, c) = (self.point(a), self.point(b), self.point(c));
        0.5 * (b - a).cross(c - a).length()
    }

    /// Length of the diagonal of the axis-aligned bounding box.
    pub fn bounding_diagonal(&self) -> f64 {
        let mut lo = glam::DVec3::splat(f64::INFINITY);
        let mut hi = glam::DVec3::splat(f64::NEG_INFINITY);
        for p in &self.positions {
            let p = glam::DVec3::from_array(*p);
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if self.positions.is_empty() { 0.0 } else { (hi - lo).length() }
    }
}
