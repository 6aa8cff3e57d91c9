//! The exact tests of a segment or a triangle against a triangle, with the vertices two
//! triangles share by id taken into account.

use glam::{DVec2, DVec3};

use super::predicates::{drop_axis, orient2d_sign, orient3d_sign, point_in_triangle_2d, segments_meet_2d};

/// Whether the closed segment `pq` meets the closed triangle `t` (exact). A degenerate
/// (zero-area) triangle meets nothing: degenerate triangles are caught elsewhere.
///
/// ```
/// use glam::DVec3;
/// use holefill::intersect::segment_meets_triangle;
/// let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
/// let (below, above) = (DVec3::new(0.2, 0.2, -1.0), DVec3::new(0.2, 0.2, 1.0));
/// assert!(segment_meets_triangle(below, above, t));
/// // ending on the triangle counts (closed segment), stopping short does not
/// assert!(segment_meets_triangle(below, DVec3::new(0.2, 0.2, 0.0), t));
/// assert!(!segment_meets_triangle(below, DVec3::new(0.2, 0.2, -0.5), t));
/// ```
pub fn segment_meets_triangle(p: DVec3, q: DVec3, t: [DVec3; 3]) -> bool {
    let [a, b, c] = t;
    let s1 = orient3d_sign(a, b, c, p);
    let s2 = orient3d_sign(a, b, c, q);
    if s1 * s2 > 0 {
        return false;
    }
    if s1 == 0 && s2 == 0 {
        let normal = (b - a).cross(c - a);
        if normal == DVec3::ZERO {
            return false;
        }
        let pr = drop_axis(normal);
        let (p2, q2, a2, b2, c2) = (pr(p), pr(q), pr(a), pr(b), pr(c));
        return point_in_triangle_2d(p2, a2, b2, c2)
            || point_in_triangle_2d(q2, a2, b2, c2)
            || segments_meet_2d(p2, q2, a2, b2)
            || segments_meet_2d(p2, q2, b2, c2)
            || segments_meet_2d(p2, q2, c2, a2);
    }
    let t1 = orient3d_sign(p, q, a, b);
    let t2 = orient3d_sign(p, q, b, c);
    let t3 = orient3d_sign(p, q, c, a);
    if t1 == 0 && t2 == 0 && t3 == 0 {
        return false;
    }
    (t1 >= 0 && t2 >= 0 && t3 >= 0) || (t1 <= 0 && t2 <= 0 && t3 <= 0)
}

/// Whether two closed triangles with no vertex in common share a point (exact).
///
/// ```
/// use glam::DVec3;
/// use holefill::intersect::triangles_intersect;
/// let flat = [DVec3::ZERO, DVec3::new(2.0, 0.0, 0.0), DVec3::new(0.0, 2.0, 0.0)];
/// // a triangle standing through the flat one, and the same lifted above it
/// let standing = [DVec3::new(0.5, 0.5, -1.0), DVec3::new(0.5, 0.5, 1.0), DVec3::new(3.0, 3.0, 1.0)];
/// let above = standing.map(|p| p + DVec3::Z * 2.0);
/// assert!(triangles_intersect(flat, standing));
/// assert!(!triangles_intersect(flat, above));
/// ```
pub fn triangles_intersect(p: [DVec3; 3], q: [DVec3; 3]) -> bool {
    // early out: all of one triangle strictly on one side of the other's plane
    let side = |t: &[DVec3; 3], u: &[DVec3; 3]| {
        let s: [i32; 3] = std::array::from_fn(|k| orient3d_sign(t[0], t[1], t[2], u[k]));
        (s[0] > 0 && s[1] > 0 && s[2] > 0) || (s[0] < 0 && s[1] < 0 && s[2] < 0)
    };
    if side(&p, &q) || side(&q, &p) {
        return false;
    }
    // the intersection of two triangles, when not empty, contains a point of an edge of
    // one of them (coplanar or not)
    (0..3).any(|k| segment_meets_triangle(p[k], p[(k + 1) % 3], q))
        || (0..3).any(|k| segment_meets_triangle(q[k], q[(k + 1) % 3], p))
}

/// Whether two triangles intersect beyond the vertices they share by index.
///
/// `pi` and `qi` are the vertex ids of `p` and `q`. Without a shared id this is
/// [`triangles_intersect`]; with one shared vertex the triangles must meet elsewhere; with
/// a shared edge they intersect only when coplanar and on the same side of it (folded onto
/// each other); three shared ids are the same face twice, which overlaps.
///
/// ```
/// use glam::DVec3;
/// use holefill::intersect::triangles_intersect_shared;
/// let a = DVec3::ZERO;
/// let b = DVec3::X;
/// let c = DVec3::Y;
/// // two triangles on the shared edge a-b: flat continuation does not intersect …
/// assert!(!triangles_intersect_shared([a, b, c], [0, 1, 2], [b, a, -DVec3::Y], [1, 0, 3]));
/// // … folded onto each other does
/// assert!(triangles_intersect_shared([a, b, c], [0, 1, 2], [b, a, DVec3::new(0.5, 0.5, 0.0)], [1, 0, 3]));
/// ```
pub fn triangles_intersect_shared(
    p: [DVec3; 3],
    pi: [u32; 3],
    q: [DVec3; 3],
    qi: [u32; 3],
) -> bool {
    !separated_by_an_edge_line(p, pi, q, qi) && meet_beyond_shared(p, pi, q, qi)
}

/// [`triangles_intersect_shared`] by the 3-D predicates alone.
fn meet_beyond_shared(p: [DVec3; 3], pi: [u32; 3], q: [DVec3; 3], qi: [u32; 3]) -> bool {
    let mut shared_p = [usize::MAX; 3];
    let mut count = 0;
    for a in 0..3 {
        for b in 0..3 {
            if pi[a] == qi[b] {
                shared_p[a] = b;
                count += 1;
            }
        }
    }
    match count {
        0 => triangles_intersect(p, q),
        1 => {
            let a = (0..3).find(|&k| shared_p[k] != usize::MAX).unwrap_or(0);
            let b = shared_p[a];
            let (p1, p2) = (p[(a + 1) % 3], p[(a + 2) % 3]);
            let (q1, q2) = (q[(b + 1) % 3], q[(b + 2) % 3]);
            segment_meets_triangle(p1, p2, q) || segment_meets_triangle(q1, q2, p)
        }
        2 => {
            let apex_p = (0..3).find(|&k| shared_p[k] == usize::MAX).unwrap_or(0);
            let apex_q = (0..3).find(|&k| !shared_p.contains(&k)).unwrap_or(0);
            let (a, b) = (p[(apex_p + 1) % 3], p[(apex_p + 2) % 3]);
            let (c, d) = (p[apex_p], q[apex_q]);
            if orient3d_sign(a, b, c, d) != 0 {
                return false;
            }
            let normal = (b - a).cross(c - a);
            if normal == DVec3::ZERO {
                return false;
            }
            let pr = drop_axis(normal);
            orient2d_sign(pr(a), pr(b), pr(c)) * orient2d_sign(pr(a), pr(b), pr(d)) > 0
        }
        _ => true,
    }
}

/// Whether, projected along a coordinate axis, the line through an edge of one triangle
/// has the other triangle strictly on its far side, but for the vertices the two share by
/// id (which lie on it): then the triangles meet at most in what they share, and
/// [`triangles_intersect_shared`] is `false` (the separating axis test, Gottschalk et al.
/// 1996, on edge normals of the projection). Exact and cheap: `orient2d` of neighbouring
/// patch triangles is far from zero, while `orient3d` of such coplanar pairs is exactly
/// zero and needs its slow exact stage. Triangles that repeat an id are not tested.
fn separated_by_an_edge_line(p: [DVec3; 3], pi: [u32; 3], q: [DVec3; 3], qi: [u32; 3]) -> bool {
    let distinct = |t: [u32; 3]| t[0] != t[1] && t[1] != t[2] && t[2] != t[0];
    let normal = (p[1] - p[0]).cross(p[2] - p[0]);
    if !distinct(pi) || !distinct(qi) || normal == DVec3::ZERO {
        return false;
    }
    let pr = drop_axis(normal);
    let (p2, q2) = (p.map(&pr), q.map(&pr));
    let splits = |a: [DVec2; 3], ai: [u32; 3], b: [DVec2; 3], bi: [u32; 3]| {
        (0..3).any(|k| {
            let (u, w) = (k, (k + 1) % 3);
            let side = orient2d_sign(a[u], a[w], a[(k + 2) % 3]);
            side != 0
                && (0..3).all(|j| {
                    bi[j] == ai[u] || bi[j] == ai[w] || orient2d_sign(a[u], a[w], b[j]) == -side
                })
        })
    };
    splits(p2, pi, q2, qi) || splits(q2, qi, p2, pi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    #[test]
    fn crossing_and_separate_triangles() {
        let p = [v(0.0, 0.0, 0.0), v(2.0, 0.0, 0.0), v(0.0, 2.0, 0.0)];
        let through = [v(0.5, 0.5, -1.0), v(0.5, 0.5, 1.0), v(3.0, 3.0, 0.0)];
        let above = [v(0.5, 0.5, 1.0), v(1.5, 0.5, 1.0), v(0.5, 1.5, 1.0)];
        assert!(triangles_intersect(p, through));
        assert!(!triangles_intersect(p, above));
        // coplanar overlap and coplanar containment
        let inner = [v(0.2, 0.2, 0.0), v(0.6, 0.2, 0.0), v(0.2, 0.6, 0.0)];
        assert!(triangles_intersect(p, inner));
        let shifted = [v(1.0, 1.0, 0.0), v(3.0, 1.0, 0.0), v(1.0, 3.0, 0.0)];
        assert!(triangles_intersect(p, shifted));
        let apart = [v(3.0, 3.0, 0.0), v(4.0, 3.0, 0.0), v(3.0, 4.0, 0.0)];
        assert!(!triangles_intersect(p, apart));
        // touching at a point counts
        let touch = [v(1.0, 1.0, 0.0), v(1.0, 1.0, 1.0), v(2.0, 2.0, 1.0)];
        assert!(triangles_intersect(p, touch));
    }

    #[test]
    fn shared_vertex_cases() {
        let s = v(0.0, 0.0, 0.0);
        let p = [s, v(2.0, 0.0, 0.0), v(0.0, 2.0, 0.0)];
        // fan neighbour out of plane: only the vertex in common
        let q = [s, v(0.0, 0.0, 1.0), v(1.0, 0.0, 1.0)];
        assert!(!triangles_intersect_shared(p, [0, 1, 2], q, [0, 3, 4]));
        // piercing through p's interior from the shared vertex
        let r = [s, v(1.0, 1.0, 1.0), v(1.0, 1.0, -1.0)];
        assert!(triangles_intersect_shared(p, [0, 1, 2], r, [0, 5, 6]));
        // coplanar, overlapping wedge
        let w = [s, v(1.0, 0.5, 0.0), v(0.5, 1.0, 0.0)];
        assert!(triangles_intersect_shared(p, [0, 1, 2], w, [0, 7, 8]));
        // coplanar, disjoint wedge
        let d = [s, v(-1.0, 0.0, 0.0), v(0.0, -1.0, 0.0)];
        assert!(!triangles_intersect_shared(p, [0, 1, 2], d, [0, 9, 10]));
    }

    #[test]
    fn separating_line_pretest_agrees_with_the_exact_predicates() {
        // triangles on a coarse lattice in one plane (flat, and tilted with exact
        // coordinates) share vertices, edges, touch and overlap often: the pre-test may only
        // answer where the 3-D predicates say the triangles do not meet
        let mut seed = 777u64;
        let mut next = |n: u64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) % n
        };
        let lattice: Vec<DVec3> = (0..16)
            .map(|i| {
                let (x, y) = ((i % 4) as f64, (i / 4) as f64);
                v(x, y, 0.5 * x + 0.25 * y)
            })
            .collect();
        let (mut separated, mut meeting) = (0, 0);
        for tilted in [false, true] {
            for _ in 0..20000 {
                let mut ids = || {
                    let t = [next(16), next(16), next(16)].map(|i| i as u32);
                    (
                        t,
                        t.map(|i| {
                            let p = lattice[i as usize];
                            if tilted {
                                p
                            } else {
                                v(p.x, p.y, 0.0)
                            }
                        }),
                    )
                };
                let ((pi, p), (qi, q)) = (ids(), ids());
                let exact = meet_beyond_shared(p, pi, q, qi);
                if separated_by_an_edge_line(p, pi, q, qi) {
                    assert!(!exact, "{pi:?} {qi:?} tilted {tilted}");
                    separated += 1;
                }
                meeting += exact as usize;
                assert_eq!(triangles_intersect_shared(p, pi, q, qi), exact);
            }
        }
        // both answers occur often enough for the check to mean something
        assert!(separated > 5000 && meeting > 5000, "{separated} {meeting}");
    }
}
