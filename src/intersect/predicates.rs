//! Shewchuk's exact orientation predicates in 3-D and 2-D, and the 2-D tests built on them.

use glam::{DVec2, DVec3};

#[inline]
fn c3(p: DVec3) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// Exact sign of the orientation of `d` relative to the plane through `a`, `b`, `c`
/// (`1`, `0` or `-1`; zero when the four points are coplanar).
#[inline]
pub fn orient3d_sign(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> i32 {
    let o = robust::orient3d(c3(a), c3(b), c3(c), c3(d));
    (o > 0.0) as i32 - (o < 0.0) as i32
}

#[inline]
pub(super) fn orient2d_sign(a: DVec2, b: DVec2, c: DVec2) -> i32 {
    let o = robust::orient2d(
        robust::Coord { x: a.x, y: a.y },
        robust::Coord { x: b.x, y: b.y },
        robust::Coord { x: c.x, y: c.y },
    );
    (o > 0.0) as i32 - (o < 0.0) as i32
}

/// Drops the coordinate along the dominant axis of `normal`: an exact projection of
/// coplanar points that keeps their 2-D arrangement (up to a reflection).
#[inline]
pub(super) fn drop_axis(normal: DVec3) -> impl Fn(DVec3) -> DVec2 {
    let a = normal.abs();
    let axis = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    };
    move |p: DVec3| match axis {
        0 => DVec2::new(p.y, p.z),
        1 => DVec2::new(p.z, p.x),
        _ => DVec2::new(p.x, p.y),
    }
}

fn on_segment_2d(a: DVec2, b: DVec2, p: DVec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Whether the closed 2-D segments share a point (exact).
pub(super) fn segments_meet_2d(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let (o1, o2) = (orient2d_sign(a, b, c), orient2d_sign(a, b, d));
    let (o3, o4) = (orient2d_sign(c, d, a), orient2d_sign(c, d, b));
    if o1 * o2 < 0 && o3 * o4 < 0 {
        return true;
    }
    (o1 == 0 && on_segment_2d(a, b, c))
        || (o2 == 0 && on_segment_2d(a, b, d))
        || (o3 == 0 && on_segment_2d(c, d, a))
        || (o4 == 0 && on_segment_2d(c, d, b))
}

/// Whether the 2-D point lies in the closed triangle (any orientation; exact).
pub(super) fn point_in_triangle_2d(p: DVec2, a: DVec2, b: DVec2, c: DVec2) -> bool {
    let (s1, s2, s3) = (
        orient2d_sign(a, b, p),
        orient2d_sign(b, c, p),
        orient2d_sign(c, a, p),
    );
    (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0)
}
