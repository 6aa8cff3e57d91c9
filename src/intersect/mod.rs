//! Exact triangle–triangle intersection, a static bounding-volume hierarchy over the few
//! triangles of patches, a linear BVH over the faces of a whole mesh ([`TriangleIndex`]),
//! and the intersection queries of the fill stage: the self-intersections of a mesh and
//! the conflicts of a patch with itself and with the mesh around it.
//!
//! Every decision goes through Shewchuk's adaptive exact predicates (`orient3d`,
//! `orient2d` of the `robust` crate), so the answer is exact for the `f64` input: touching
//! counts as intersecting, and triangles that share vertices (by index) intersect only when
//! they meet beyond the shared vertex or edge.

mod bvh;
mod index;
mod predicates;
mod queries;
mod triangles;

pub use bvh::{Aabb, Bvh};
pub use index::TriangleIndex;
pub use predicates::orient3d_sign;
pub use queries::{patch_conflict, segment_crossings, segment_crosses, self_intersections, Conflict};
pub use triangles::{segment_meets_triangle, triangles_intersect, triangles_intersect_shared};
