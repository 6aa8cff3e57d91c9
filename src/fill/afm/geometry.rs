//! What the front rules measure in: the tangent frame of a front point, the geometry that
//! gives it, and the 2-D predicates of the checks.

use glam::{DVec2, DVec3};

/// An orthonormal frame of a tangent plane: `u × v = normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentFrame {
    /// The point the frame is at.
    pub origin: DVec3,
    /// First unit tangent.
    pub u: DVec3,
    /// Second unit tangent, `normal × u`.
    pub v: DVec3,
    /// Unit normal of the plane.
    pub normal: DVec3,
}

impl TangentFrame {
    /// The frame at `origin` with unit `normal` and any tangent basis.
    pub fn from_normal(origin: DVec3, normal: DVec3) -> TangentFrame {
        let u = normal.any_orthonormal_vector();
        TangentFrame {
            origin,
            u,
            v: normal.cross(u),
            normal,
        }
    }
    /// Coordinates of `p` projected on the plane.
    #[inline]
    pub fn project(&self, p: DVec3) -> DVec2 {
        let d = p - self.origin;
        DVec2::new(d.dot(self.u), d.dot(self.v))
    }
}

/// The geometry the front advances on: where the tangent plane of a front point is, and
/// where a point given in that plane ends up.
///
/// The front rules only ever measure angles and place points in a tangent plane, so a
/// geometry is two functions. [`SurfaceGeometry`](crate::fill::afm::SurfaceGeometry) and [`PlanarGeometry`](crate::fill::afm::PlanarGeometry) are the two in use.
pub trait FrontGeometry {
    /// The tangent frame at a front point `origin` whose estimated unit normal is `normal`
    /// (the side the patch faces).
    fn tangent_frame(&self, origin: DVec3, normal: DVec3) -> TangentFrame;
    /// The point at tangent-plane coordinates `uv` of `frame`, placed on the geometry.
    fn lift(&self, frame: &TangentFrame, uv: DVec2) -> DVec3;
    /// The normal estimate of a point created in `frame` by a step at a front vertex whose
    /// front runs along `front_direction` there (from its predecessor to its successor).
    fn new_point_normal(&self, frame: &TangentFrame, front_direction: DVec3) -> DVec3;
    /// Where a point stands for proximity (the grid, merging, the corner rule): the point
    /// itself, or its projection where the patch must be a graph over a plane.
    fn footprint(&self, p: DVec3) -> DVec3 {
        p
    }
    /// The frame a step's triangles are checked in (shape, crossings, containment), given
    /// the step's tangent frame: that frame itself unless the patch must be a graph over
    /// a plane.
    fn check_frame(&self, frame: &TangentFrame) -> TangentFrame {
        *frame
    }
}

/// Counter-clockwise angle from `from` to `to`, in `[0, 2π)`.
pub(super) fn ccw_angle(from: DVec2, to: DVec2) -> f64 {
    let a = from.perp_dot(to).atan2(from.dot(to));
    if a < 0.0 {
        a + std::f64::consts::TAU
    } else {
        a
    }
}

/// Whether triangle `abc` is counter-clockwise with every angle's sine at least `min_sin`.
pub(super) fn well_shaped(a: DVec2, b: DVec2, c: DVec2, min_sin: f64) -> bool {
    let twice_area = (b - a).perp_dot(c - a);
    let (ab, bc, ca) = ((b - a).length(), (c - b).length(), (a - c).length());
    twice_area > 0.0
        && twice_area >= min_sin * ab * ca
        && twice_area >= min_sin * ab * bc
        && twice_area >= min_sin * bc * ca
}

/// Smallest angle of triangle `abc` (radians).
pub(super) fn min_angle(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    let corner = |p: DVec2, q: DVec2, r: DVec2| (q - p).angle_to(r - p).abs();
    corner(a, b, c).min(corner(b, c, a)).min(corner(c, a, b))
}

/// Whether `p` lies in the closed counter-clockwise triangle `abc`.
pub(super) fn in_closed_triangle(a: DVec2, b: DVec2, c: DVec2, p: DVec2) -> bool {
    (b - a).perp_dot(p - a) >= 0.0
        && (c - b).perp_dot(p - b) >= 0.0
        && (a - c).perp_dot(p - c) >= 0.0
}
