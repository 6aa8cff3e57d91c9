//! Advancing front mesh (AFM) hole filling and its corner enhancement (EAFM).
//!
//! The front starts as the hole's loop and advances inwards: the front vertex with the
//! smallest interior angle θ is treated first, with the rules of
//!
//! - W. Zhao, S. Gao, H. Lin, *A robust hole-filling algorithm for triangular mesh*, The
//!   Visual Computer 23 (2007) 987–997 — the advancing front mesh with its angle rules:
//!   θ ≤ 75° closes the gap with one triangle, 75° < θ < 135° adds one point and two
//!   triangles, θ ≥ 135° adds two points and three triangles; a new point closer than a
//!   threshold to a front point is merged into it;
//! - N. Awang, R. W. Rahmat, P. S. Sulaiman, A. Jaafar, S. B. Ng, *Filling simple holes of
//!   triangular mesh by using Enhanced Advancing Front Mesh (EAFM) method*, International
//!   Journal of Engineering & Technology 7 (2.15) (2018) 81–85 — the corner enhancement: a
//!   new point PT near a corner that is beyond the threshold of every active point is
//!   compared with the midpoint of the nearest active pair, and an unused active point is
//!   taken when one is near; see [`CornerChoice`] for the concrete rule used here.
//!
//! The rules are written once, in [`AdvancingFront`], over a small [`FrontGeometry`] trait;
//! [`SurfaceGeometry`] places points in the local tangent plane of a mesh and
//! [`PlanarGeometry`] in the plane z = 0. [`advancing_front`] fills a mesh hole and
//! [`advancing_front_planar`] a 2-D polygon.
//!
//! Each step is one fan of triangles around the chosen vertex C: `[C, B, new or merged
//! points…, A]` for C's front neighbours A → C → B. A merged point that is not a
//! neighbour of C splits the front in two, and both fronts advance; a front of three
//! vertices becomes its final triangle. A binary heap keyed by angle with lazy
//! invalidation picks the vertex and a hash grid over the front answers proximity
//! queries, so a loop of h edges costs about O(h log h) per ring of the patch.
//!
//! Safety: every step is checked before it is applied, in the geometry's check plane
//! ([`FrontGeometry::check_frame`]): each triangle is counter-clockwise and not degenerate
//! (and does not fold against the local front normal), the fan sweeps C's interior angle
//! once and stays inside the front's angle at every existing point it uses, no new edge
//! crosses a front edge, no front point lies inside a new triangle, and a front of three
//! vertices the step would leave has a valid final triangle. A step that fails falls back
//! to the next smaller rule, then to a bridge to another front point, then to an ear
//! ([`Applied`]). A front that gets stuck, runs away from the hole (more area than the
//! loop can enclose, several times over) or exceeds a triangle bound derived from the
//! hole's area is reported as [`Declined`](crate::Declined) instead of giving a bad patch; no input hangs.
//!
//! The files: `rules.rs` (the angle rules and what a step reports), `geometry.rs` (the
//! tangent frames the rules measure in), `front/` (the front itself: its state and steps,
//! `fan.rs` the fans the rules build, `checks.rs` the checks of a step), `grid.rs` (the
//! proximity grid), `surface.rs` (the driver on a mesh hole) and `planar.rs` (the driver
//! on a 2-D polygon).

mod front;
mod geometry;
mod grid;
mod planar;
mod rules;
mod surface;

pub use front::{AdvancingFront, CORNER_FRACTION, SMALL_FRONT};
pub use geometry::{FrontGeometry, TangentFrame};
pub use planar::{advancing_front_planar, planar_front, PlanarGeometry};
pub use rules::{
    front_step_rule, Applied, CornerChoice, FrontOptions, FrontRule, StepReport, MERGE_FRACTION,
    ONE_TRIANGLE_MAX_DEGREES, THREE_TRIANGLES_MIN_DEGREES,
};
pub use surface::{advancing_front, surface_front, SurfaceGeometry};
