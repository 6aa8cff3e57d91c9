//! The one error type of the crate.

/// Everything that can go wrong in holefill. Messages are one line, meant to be shown to a
/// user as they are (the CLI prints them, Python raises them as `holefill_rs.MeshError`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// The mesh has no triangles (a point cloud, or an empty file).
    #[error("mesh has no faces ({vertices} vertices, 0 triangles)")]
    NoFaces {
        /// Vertices of the mesh.
        vertices: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate ({x}, {y}, {z})")]
    NonFiniteVertex {
        /// The vertex.
        vertex: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
        /// Its z coordinate.
        z: f64,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("face {face} refers to vertex {index}, but the mesh has only {vertices} vertices")]
    IndexOutOfRange {
        /// The triangle.
        face: usize,
        /// The vertex index it holds.
        index: i64,
        /// Vertices of the mesh.
        vertices: usize,
    },
    /// More vertices than a `u32` index can address.
    #[error("mesh has {vertices} vertices; at most {max} are supported")]
    TooManyVertices {
        /// Vertices of the mesh.
        vertices: usize,
        /// The most supported.
        max: usize,
    },
    /// The input is not manifold and the caller asked for non-manifold input to be refused.
    #[error("mesh is not manifold: {edges} edge(s) with more than two faces or inconsistent orientation, {vertices} vertex(es) whose faces do not form one fan")]
    NonManifold {
        /// Edges with more than two faces or two faces running the same way.
        edges: usize,
        /// Vertices whose faces form more than one fan.
        vertices: usize,
    },
    /// An option has a value outside its range.
    #[error("invalid option {name}: {reason}")]
    InvalidOption {
        /// The option's name.
        name: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
    /// Attributes that cannot be carried or given to new vertices.
    #[error("attributes: {0}")]
    Attributes(String),
    /// A file that cannot be read or written; `path` is quoted, `action` is `read` or `write`.
    #[error("cannot {action} {path}: {reason}")]
    File {
        /// `read` or `write`.
        action: &'static str,
        /// The path, quoted.
        path: String,
        /// Why, in one line.
        reason: String,
    },
    /// Bytes that are not a valid mesh file of their format (the reason alone).
    #[error("{0}")]
    Parse(String),
    /// The caller cancelled the work ([`crate::cancel`]; Ctrl-C in Python).
    #[error("interrupted")]
    Cancelled,
    /// The input would need more memory than the limit allows (`--max-memory`).
    #[error("{0}")]
    TooLarge(String),
}

/// `Result` with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
