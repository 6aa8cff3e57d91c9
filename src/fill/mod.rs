//! Hole filling: one independent [`Patch`](crate::Patch) per hole, computed from a
//! read-only mesh, then validated and stitched by [`fill_holes`].
//!
//! The engine (`engine.rs`) runs the methods ([`cdt`](mod@cdt), [`split`](mod@split), [`afm`], [`minweight`])
//! on every hole (`methods.rs`), shapes each patch (`shape.rs`: refinement and fairing),
//! validates it (`validate.rs`), retries inflated patches (`inflate.rs`), fills pierced
//! loops (`pierced.rs`) and stitches the patches in (`stitch.rs`), all over the read-only
//! view of `context.rs`; `report.rs` holds the options and the report.

pub mod afm;
pub mod cdt;
mod context;
mod engine;
mod inflate;
mod methods;
pub mod minweight;
mod pierced;
mod report;
mod shape;
pub mod split;
mod stitch;
mod validate;

pub use cdt::cdt;
pub use engine::{fill_holes, CROSSES_OTHER_PART};
pub use inflate::{FLAT_SHEET, SHEET};
pub use minweight::min_weight;
pub use pierced::LOOP_PASSES_THROUGH_MESH;
pub use report::{FillMethod, FillOptions, FillReport, HoleReport, HoleStatus, MethodAttempt};
pub use split::split;
pub use validate::LOOP_EDGE_NOT_BOUNDARY;
