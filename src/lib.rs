//! holefill: hole filling and mesh repair for triangle meshes from 3D scans and CAD.
//!
//! The data flow is `Mesh → HalfEdgeMesh → clean → detect_holes → fill → repair → …`; each stage is
//! one module with one public function. See `README.md` for the whole pipeline.

// `!(x > 0.0)` is meant: it is true for NaN too, which is what the checks want
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// loops that index several arrays at once read better with the index
#![allow(clippy::needless_range_loop)]

pub mod attributes;
pub mod clean;
pub mod error;
pub mod fair;
pub mod fill;
pub mod geometry;
pub mod holes;
pub mod intersect;
pub mod io;
pub mod mesh;
pub mod points;
pub mod refine;
pub mod repair;
mod threads;

#[cfg(feature = "python")]
mod python;

pub use clean::{clean, clean_with_maps, CleanMaps, CleanOptions, CleanReport};
pub use error::{Error, Result};
pub use fair::{fair_patch, inflate_patch, Fairing};
pub use fill::{Declined, FillMethod, Patch};
pub use fill::{fill_holes, FillOptions, FillReport, HoleReport, HoleStatus, MethodAttempt};
pub use fill::afm::{advancing_front, advancing_front_planar};
pub use intersect::self_intersections;
pub use io::{read_mesh, write_mesh, Attributes, MeshFile};
pub use points::{farthest_point_sampling, k_nearest};
pub use refine::refine_patch;
pub use repair::{repair, RepairOptions, RepairReport};
pub use holes::{detect_holes, Hole, SizeClass};
pub use mesh::{HalfEdgeMesh, Mesh, NonManifoldPolicy, NonManifoldReport, INVALID};
