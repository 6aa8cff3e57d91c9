//! Small geometric helpers shared by the stages: plane fitting and 2-D polygon tests.

use glam::{DVec2, DVec3};

/// A plane through `point` with unit `normal`, and an orthonormal basis `(u, v)` of it such
/// that `(u, v, normal)` is right-handed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// A point of the plane.
    pub point: DVec3,
    /// Unit normal.
    pub normal: DVec3,
    /// First unit vector of the basis.
    pub u: DVec3,
    /// Second unit vector of the basis, `normal × u`.
    pub v: DVec3,
}

impl Plane {
    /// The plane through `point` with normal `normal` (need not be unit length, must be non-zero).
    pub fn new(point: DVec3, normal: DVec3) -> Plane {
        let normal = normal.normalize();
        let u = normal.any_orthonormal_vector();
        let v = normal.cross(u);
        Plane { point, normal, u, v }
    }
    /// Coordinates of `p` in the plane's basis.
    #[inline]
    pub fn project(&self, p: DVec3) -> DVec2 {
        let d = p - self.point;
        DVec2::new(d.dot(self.u), d.dot(self.v))
    }
    /// Signed distance of `p` from the plane.
    #[inline]
    pub fn distance(&self, p: DVec3) -> f64 {
        (p - self.point).dot(self.normal)
    }
    /// The plane with the opposite normal.
    pub fn flipped(&self) -> Plane {
        Plane { point: self.point, normal: -self.normal, u: self.v, v: self.u }
    }
}

/// Least-squares plane of a closed polygon: through the centroid, with the normal of the
/// smallest principal axis, oriented so that the polygon winds counter-clockwise around it
/// (when the polygon has a winding; the Newell normal decides the sign).
///
/// ```
/// use glam::DVec3;
/// use holefill::geometry::fit_plane;
/// // a square in the plane z = 2, counter-clockwise seen from +z
/// let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]].map(|[x, y]| DVec3::new(x, y, 2.0));
/// let plane = fit_plane(&square);
/// assert!((plane.normal - DVec3::Z).length() < 1e-12);
/// assert!((plane.point - DVec3::new(0.5, 0.5, 2.0)).length() < 1e-12);
/// ```
pub fn fit_plane(points: &[DVec3]) -> Plane {
    let n = points.len().max(1) as f64;
    let centroid = points.iter().copied().sum::<DVec3>() / n;
    let mut cov = nalgebra::Matrix3::<f64>::zeros();
    for p in points {
        let d = *p - centroid;
        let d = nalgebra::Vector3::new(d.x, d.y, d.z);
        cov += d * d.transpose();
    }
    let eig = nalgebra::SymmetricEigen::new(cov);
    let mut imin = 0;
    for i in 1..3 {
        if eig.eigenvalues[i] < eig.eigenvalues[imin] {
            imin = i;
        }
    }
    let e = eig.eigenvectors.column(imin);
    let mut normal = DVec3::new(e[0], e[1], e[2]);
    if !normal.is_finite() || normal.length_squared() < 1e-24 {
        normal = DVec3::Z;
    }
    if newell_normal(points).dot(normal) < 0.0 {
        normal = -normal;
    }
    Plane::new(centroid, normal)
}

/// Newell's area-weighted normal of a closed polygon (twice the vector area).
///
/// ```
/// use glam::DVec3;
/// use holefill::geometry::newell_normal;
/// // the unit square, counter-clockwise seen from +z: twice its area along +z
/// let square = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
/// assert_eq!(newell_normal(&square), DVec3::new(0.0, 0.0, 2.0));
/// ```
pub fn newell_normal(points: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for i in 0..points.len() {
        let a = points[i];
        let b = points[(i + 1) % points.len()];
        n += a.cross(b);
    }
    n
}

/// Signed area of a closed 2-D polygon (positive when counter-clockwise).
///
/// ```
/// use glam::DVec2;
/// use holefill::geometry::signed_area;
/// let mut square = vec![DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y];
/// assert_eq!(signed_area(&square), 1.0);
/// square.reverse();
/// assert_eq!(signed_area(&square), -1.0);
/// ```
pub fn signed_area(poly: &[DVec2]) -> f64 {
    let mut s = 0.0;
    for i in 0..poly.len() {
        let a = poly[i];
        let b = poly[(i + 1) % poly.len()];
        s += a.perp_dot(b);
    }
    0.5 * s
}

#[inline]
fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

fn on_segment(a: DVec2, b: DVec2, p: DVec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Whether the closed segments `ab` and `cd` share a point.
///
/// ```
/// use glam::DVec2;
/// use holefill::geometry::segments_intersect;
/// // the diagonals of the unit square cross; touching at an end counts too
/// assert!(segments_intersect(DVec2::ZERO, DVec2::ONE, DVec2::X, DVec2::Y));
/// assert!(segments_intersect(DVec2::ZERO, DVec2::X, DVec2::X, DVec2::ONE));
/// assert!(!segments_intersect(DVec2::ZERO, DVec2::X, DVec2::Y, DVec2::ONE));
/// ```
pub fn segments_intersect(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let (o1, o2, o3, o4) = (orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b));
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0)) && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0)) {
        return true;
    }
    (o1 == 0.0 && on_segment(a, b, c))
        || (o2 == 0.0 && on_segment(a, b, d))
        || (o3 == 0.0 && on_segment(c, d, a))
        || (o4 == 0.0 && on_segment(c, d, b))
}

/// Whether a closed 2-D polygon is simple: no two edges meet except consecutive ones at
/// their shared corner, and no corner repeats.
///
/// A sweep along x keeps only the edges whose x-range overlaps, so typical loops cost
/// O(n log n) rather than O(n²).
///
/// ```
/// use glam::DVec2;
/// use holefill::geometry::is_simple_polygon;
/// assert!(is_simple_polygon(&[DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y]));
/// // a bow tie: its first and third edges cross
/// assert!(!is_simple_polygon(&[DVec2::ZERO, DVec2::X, DVec2::Y, DVec2::ONE]));
/// ```
pub fn is_simple_polygon(poly: &[DVec2]) -> bool {
    let n = poly.len();
    if n < 3 {
        return false;
    }
    let seg = |i: usize| (poly[i], poly[(i + 1) % n]);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| {
        let (a, b) = seg(i);
        let (c, d) = seg(j);
        a.x.min(b.x).total_cmp(&c.x.min(d.x))
    });
    let mut active: Vec<usize> = Vec::new();
    for &i in &order {
        let (a, b) = seg(i);
        let xmin = a.x.min(b.x);
        active.retain(|&j| {
            let (c, d) = seg(j);
            c.x.max(d.x) >= xmin
        });
        for &j in &active {
            let (c, d) = seg(j);
            let adjacent_next = (i + 1) % n == j;
            let adjacent_prev = (j + 1) % n == i;
            if adjacent_next || adjacent_prev {
                // consecutive edges may only share their common corner
                let (shared, p, q) = if adjacent_next { (b, a, d) } else { (a, b, c) };
                if n == 3 {
                    if orient(p, shared, q) == 0.0 {
                        return false;
                    }
                    continue;
                }
                if orient(p, shared, q) == 0.0 && (p - shared).dot(q - shared) > 0.0 {
                    return false; // folds back onto itself
                }
                continue;
            }
            if segments_intersect(a, b, c, d) {
                return false;
            }
        }
        active.push(i);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_is_simple_bowtie_is_not() {
        let sq = [DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0), DVec2::new(0.0, 1.0)];
        assert!(is_simple_polygon(&sq));
        assert!((signed_area(&sq) - 1.0).abs() < 1e-15);
        let bow = [DVec2::new(0.0, 0.0), DVec2::new(1.0, 1.0), DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0)];
        assert!(!is_simple_polygon(&bow));
    }

    #[test]
    fn repeated_corner_is_not_simple() {
        // a figure eight through the origin
        let p = [
            DVec2::new(0.0, 0.0), DVec2::new(1.0, 1.0), DVec2::new(1.0, -1.0),
            DVec2::new(0.0, 0.0), DVec2::new(-1.0, 1.0), DVec2::new(-1.0, -1.0),
        ];
        assert!(!is_simple_polygon(&p));
    }

    #[test]
    fn plane_of_tilted_square_winds_counter_clockwise() {
        let pts = [DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 1.0), DVec3::new(1.0, 1.0, 1.0), DVec3::new(0.0, 1.0, 0.0)];
        let plane = fit_plane(&pts);
        let expected = DVec3::new(-1.0, 0.0, 1.0).normalize();
        assert!((plane.normal - expected).length() < 1e-12);
        let poly: Vec<DVec2> = pts.iter().map(|&p| plane.project(p)).collect();
        assert!(signed_area(&poly) > 0.0);
        assert!(pts.iter().all(|&p| plane.distance(p).abs() < 1e-12));
    }
}
