//! holefill: hole filling and mesh repair for triangle meshes from 3D scans and CAD.
//!
//! The data flow is `read_mesh → clean → detect_holes → fill_holes (a method, refine,
//! fair, validate, stitch per hole) → repair → write_mesh`; each stage is one module with
//! one public function, and the types they share ([`Mesh`], [`Hole`], [`Patch`],
//! [`Declined`]) live below them. `docs/ARCHITECTURE.md` maps the files, `docs/REPORTS.md`
//! the reports' JSON.
//!
//! ```
//! use holefill::{detect_holes, fill_holes, FillOptions, HalfEdgeMesh, Mesh, NonManifoldPolicy};
//! // a tetrahedron with one face missing
//! let mesh = Mesh::new(
//!     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
//!     vec![[0, 2, 1], [0, 1, 3], [1, 2, 3]],
//! ).unwrap();
//! let view = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Reject).unwrap();
//! assert_eq!(detect_holes(&view).len(), 1);
//! let (closed, report) = fill_holes(&mesh, &FillOptions::default()).unwrap();
//! assert_eq!(report.filled(), 1);
//! let view = HalfEdgeMesh::build(&closed, NonManifoldPolicy::Reject).unwrap();
//! assert!(detect_holes(&view).is_empty());
//! ```

#![warn(missing_docs)]
// `!(x > 0.0)` is meant: it is true for NaN too, which is what the checks want
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// loops that index several arrays at once read better with the index
#![allow(clippy::needless_range_loop)]

pub mod attributes;
pub mod cancel;
pub mod clean;
pub mod error;
pub mod fair;
pub mod fill;
pub mod geometry;
pub mod holes;
pub mod intersect;
pub mod io;
pub mod limits;
pub mod mesh;
pub mod patch;
pub mod points;
pub mod refine;
pub mod render;
pub mod repair;
mod threads;

#[cfg(feature = "python")]
mod python;

pub use clean::{clean, clean_with_maps, CleanMaps, CleanOptions, CleanReport};
pub use error::{Error, Result};
pub use fair::{fair_patch, inflate_patch, Fairing};
pub use fill::FillMethod;
pub use patch::{Declined, Patch};
pub use fill::{fill_holes, FillOptions, FillReport, HoleReport, HoleStatus, MethodAttempt};
pub use fill::afm::{advancing_front, advancing_front_planar};
pub use intersect::self_intersections;
pub use io::{read_mesh, write_mesh, Attributes, MeshFile};
pub use points::{farthest_point_sampling, k_nearest, k_smallest_per_row};
pub use refine::refine_patch;
pub use render::{render_faces, View};
pub use repair::{repair, RepairOptions, RepairReport};
pub use holes::{detect_holes, Hole, SizeClass};
pub use mesh::{HalfEdgeMesh, Mesh, NonManifoldPolicy, NonManifoldReport, INVALID};
