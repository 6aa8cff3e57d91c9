//! Recursive splitting of a complex 3-D hole into planar ones (water-tight paper).

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use glam::{DVec2, DVec3};

use super::cdt::{planar_fill, point_budget};
use super::minweight::min_weight_loop;
use crate::patch::{Declined, HoleLoop, Patch};
use crate::geometry::{fit_plane, signed_area, Plane};
use crate::holes::Hole;
use crate::intersect::{segment_crosses, TriangleIndex};
use crate::mesh::HalfEdgeMesh;

/// Distance from the plane of `(s.prev, s, s.next)` that still counts as in the plane,
/// as a share of the loop's mean edge length.
pub const PLANE_TOLERANCE: f64 = 0.25;

/// Cosine of the dihedral angle (170°) beyond which a part and a mesh face beside it
/// count as folded onto each other.
const COPLANAR_FOLD: f64 = -0.985;

/// A cut candidate: vertex `v` with its priority (smaller is cut first).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Candidate {
    angle: f64,
    vertex: u32,
    version: u32,
}

impl Eq for Candidate {}
impl Ord for Candidate {
    fn cmp(&self, other: &Self) -> Ordering {
        // a max-heap: the smallest angle, then the smallest vertex, comes out first
        other
            .angle
            .total_cmp(&self.angle)
            .then(other.vertex.cmp(&self.vertex))
    }
}
impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The shrinking rest of the loop as a doubly linked list, and the fill built so far.
struct State<'a> {
    lp: &'a HoleLoop,
    ids: &'a [u32],
    index: &'a TriangleIndex<'a>,
    next: Vec<u32>,
    prev: Vec<u32>,
    version: Vec<u32>,
    alive: usize,
    tol: f64,
    target: f64,
    budget: usize,
    /// The closing edges so far, keyed `(a, b)` as the rest runs them, with the unit
    /// normal of the part triangle across each.
    chords: HashMap<(u32, u32), DVec3>,
    interior: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
}

impl State<'_> {
    /// Interior angle at `s` in `(0, 2π)`, measured around the surface normal at `s`.
    fn angle(&self, s: usize) -> f64 {
        let p = &self.lp.points;
        let (a, b) = (
            p[self.prev[s] as usize] - p[s],
            p[self.next[s] as usize] - p[s],
        );
        let normal = self.lp.vertex_normals[s];
        let inner = a.angle_between(b);
        if !inner.is_finite() {
            return std::f64::consts::PI;
        }
        // the loop winds counter-clockwise around the normal: a left turn is convex
        let turn = (-a).cross(b).dot(normal);
        if turn >= 0.0 {
            inner
        } else {
            2.0 * std::f64::consts::PI - inner
        }
    }

    /// The priority of `s`: its interior angle, plus a penalty where the plane of
    /// `(s.prev, s, s.next)` leaves the surface (sharp corners in the surface's tangent
    /// plane are cut first).
    fn candidate(&mut self, s: usize) -> Candidate {
        self.version[s] += 1;
        let along = self
            .local_plane(s)
            .map_or(0.0, |p| p.normal.dot(self.lp.vertex_normals[s]));
        Candidate {
            angle: self.angle(s) + 2.0 * (1.0 - along),
            vertex: s as u32,
            version: self.version[s],
        }
    }

    /// Plane through `s.prev`, `s`, `s.next` (around the surface normal where they are
    /// nearly collinear).
    fn local_plane(&self, s: usize) -> Option<Plane> {
        let p = &self.lp.points;
        let (a, b, c) = (p[self.prev[s] as usize], p[s], p[self.next[s] as usize]);
        let cross = (b - a).cross(c - b);
        let scale = (b - a).length_squared().max((c - b).length_squared());
        let normal = if cross.length_squared() > 1e-8 * scale * scale {
            cross
        } else {
            let d = (c - a).normalize_or_zero();
            let vn = self.lp.vertex_normals[s];
            vn - d * vn.dot(d)
        };
        let mut normal = normal.normalize_or_zero();
        if normal == DVec3::ZERO {
            return None;
        }
        if normal.dot(self.lp.vertex_normals[s]) < 0.0 {
            normal = -normal;
        }
        Some(Plane::new(b, normal))
    }

    /// Loop indices from `a` to `b` along `next`.
    fn run(&self, a: usize, b: usize) -> Vec<usize> {
        let mut out = vec![a];
        let mut v = a;
        while v != b {
            v = self.next[v] as usize;
            out.push(v);
        }
        out
    }

    /// Whether the closing edge `a → b` is a diagonal of the rest: new, not a mesh edge,
    /// inside the rest's interior angle at both ends and not through a mesh face.
    fn chord_ok(&self, a: usize, b: usize) -> bool {
        let (a32, b32) = (a as u32, b as u32);
        !self.lp.is_mesh_edge(a, b)
            && !self.chords.contains_key(&(a32, b32))
            && !self.chords.contains_key(&(b32, a32))
            && self.in_cone(a, b)
            && self.in_cone(b, a)
            && !segment_crosses(self.index, self.ids[a], self.ids[b])
    }

    /// Whether the direction from `v` to `other` lies inside the interior angle at `v`
    /// (counter-clockwise from the edge to `v.next` to the edge to `v.prev`, around the
    /// surface normal at `v`): the ear-clipping test that keeps the rest from turning
    /// inside out.
    fn in_cone(&self, v: usize, other: usize) -> bool {
        let normal = self.lp.vertex_normals[v];
        if normal == DVec3::ZERO {
            return true;
        }
        let p = &self.lp.points;
        let from = p[self.next[v] as usize] - p[v];
        let chord = ccw_angle(normal, from, p[other] - p[v]);
        chord > 0.0 && chord < ccw_angle(normal, from, p[self.prev[v] as usize] - p[v])
    }

    /// Fills the closed polygon `part` (loop indices, in loop order) in `plane` or its
    /// flip, whichever it winds counter-clockwise around, if that side faces the way of
    /// the surface (when `check_facing`) and no triangle folds onto a face beside it.
    /// Returns the unit normal of the triangle on the edge from the part's last vertex back
    /// to its first.
    fn fill_part(
        &mut self,
        part: &[usize],
        plane: Plane,
        check_facing: bool,
    ) -> Result<DVec3, Declined> {
        let points: Vec<DVec3> = part.iter().map(|&i| self.lp.points[i]).collect();
        let poly: Vec<DVec2> = points.iter().map(|&q| plane.project(q)).collect();
        let plane = if signed_area(&poly) < 0.0 {
            plane.flipped()
        } else {
            plane
        };
        // a part may stand across the surface (cutting off a corner), but not face away
        // from it (the corner triangle of a reflex vertex)
        let facing: f64 = part
            .iter()
            .map(|&i| self.lp.vertex_normals[i].dot(plane.normal))
            .sum();
        if check_facing && facing < -0.1 * part.len() as f64 {
            return Err(Declined::new("part faces away from the surface"));
        }
        let n = self.lp.len();
        let budget = point_budget(part.len()).min(self.budget);
        let lp = self.lp;
        let forbidden = |i: usize, k: usize| lp.is_mesh_edge(part[i], part[k]);
        let fill = planar_fill(&points, &plane, Some(self.target), budget, &forbidden)?;
        // a triangle on a loop edge must not fold back onto the mesh face beside it
        let k = part.len() as u32;
        let position = |v: u32| {
            if v < k {
                points[v as usize]
            } else {
                fill.interior[(v - k) as usize]
            }
        };
        let mut closing = DVec3::ZERO;
        for t in &fill.triangles {
            let [p, q, r] = t.map(position);
            let normal = (q - p).cross(r - p).normalize_or_zero();
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                if a + 1 == k && b == 0 {
                    closing = normal;
                }
                if a < k
                    && b < k
                    && part[b as usize] == (part[a as usize] + 1) % n
                    && self.lp.face_normals[part[a as usize]].dot(normal) < COPLANAR_FOLD
                {
                    return Err(Declined::new("part folds onto a face beside the loop"));
                }
            }
        }
        self.budget -= fill.interior.len().min(self.budget);
        let n = n as u32;
        let base = n + self.interior.len() as u32;
        self.interior.extend_from_slice(&fill.interior);
        self.triangles.extend(fill.triangles.iter().map(|t| {
            t.map(|v| {
                if v < k {
                    part[v as usize] as u32
                } else {
                    base + v - k
                }
            })
        }));
        Ok(closing)
    }

    /// Tries to cut off the planar stretch around `s`; the ends of the closing edge when a
    /// part was filled.
    fn cut_at(&mut self, s: usize) -> Option<(usize, usize)> {
        let plane = self.local_plane(s)?;
        let (mut a, mut b) = (self.prev[s] as usize, self.next[s] as usize);
        let mut back = 1usize;
        let mut fwd = 1usize;
        let limit = self.alive - 1;
        // walk forward, then backward, while the loop stays in the plane
        while back + fwd + 1 < limit {
            let nb = self.next[b] as usize;
            if plane.distance(self.lp.points[nb]).abs() > self.tol {
                break;
            }
            b = nb;
            fwd += 1;
        }
        while back + fwd + 1 < limit {
            let pa = self.prev[a] as usize;
            if plane.distance(self.lp.points[pa]).abs() > self.tol {
                break;
            }
            a = pa;
            back += 1;
        }
        // shrink towards s until the part fills cleanly
        loop {
            if self.chord_ok(a, b) {
                let part = self.run(a, b);
                if let Ok(closing) = self.fill_part(&part, plane, true) {
                    for &v in &part[1..part.len() - 1] {
                        self.alive -= 1;
                        self.version[v] += 1;
                    }
                    self.next[a] = b as u32;
                    self.prev[b] = a as u32;
                    self.chords.insert((a as u32, b as u32), closing);
                    return Some((a, b));
                }
            }
            if back == 1 && fwd == 1 {
                return None;
            }
            let (nback, nfwd) = (back.div_ceil(2), fwd.div_ceil(2));
            for _ in nback..back {
                a = self.next[a] as usize;
            }
            for _ in nfwd..fwd {
                b = self.prev[b] as usize;
            }
            back = nback;
            fwd = nfwd;
        }
    }

    /// Fills the whole rest when it is planar within the tolerance.
    fn try_fill_rest(&mut self, start: usize) -> bool {
        let rest = self.run(start, self.prev[start] as usize);
        let points: Vec<DVec3> = rest.iter().map(|&i| self.lp.points[i]).collect();
        let plane = fit_plane(&points);
        if points.iter().any(|&q| plane.distance(q).abs() > self.tol) {
            return false;
        }
        self.fill_part(&rest, plane, true).is_ok()
    }

    /// Triangulates the rest, which no plane holds and no cut shortens, by minimum weight
    /// ([`super::minweight`]): the triangulation of its loop with the smallest worst
    /// dihedral angle, then the smallest area, over the rest's own vertices.
    fn fill_rest_min_weight(&mut self, start: usize) -> Result<(), Declined> {
        let rest = self.run(start, self.prev[start] as usize);
        let m = rest.len();
        let n = self.lp.len();
        // beside the rest: the mesh face across a loop edge, the part across a closing edge
        let beside = |j: usize| {
            let (a, b) = (rest[j], rest[(j + 1) % m]);
            if b == (a + 1) % n {
                self.lp.face_normals[a]
            } else {
                self.chords
                    .get(&(a as u32, b as u32))
                    .copied()
                    .unwrap_or(DVec3::ZERO)
            }
        };
        let rest_loop = HoleLoop {
            points: rest.iter().map(|&i| self.lp.points[i]).collect(),
            face_normals: (0..m).map(beside).collect(),
            vertex_normals: rest.iter().map(|&i| self.lp.vertex_normals[i]).collect(),
            neighbors: rest.iter().map(|&i| self.lp.neighbors[i].clone()).collect(),
            ids: rest.iter().map(|&i| self.ids[i]).collect(),
        };
        let triangles = min_weight_loop(&rest_loop)?;
        self.triangles
            .extend(triangles.iter().map(|t| t.map(|v| rest[v as usize] as u32)));
        Ok(())
    }
}

/// Counter-clockwise angle in `[0, 2π)` from `from` to `to`, both projected on the plane
/// across the unit `normal` and seen from it.
fn ccw_angle(normal: DVec3, from: DVec3, to: DVec3) -> f64 {
    let (a, b) = (
        from - normal * from.dot(normal),
        to - normal * to.dot(normal),
    );
    let angle = normal.dot(a.cross(b)).atan2(a.dot(b));
    if angle < 0.0 {
        angle + std::f64::consts::TAU
    } else {
        angle
    }
}

/// Fills `hole` by cutting it into planar parts: from a vertex `s` (sharpest convex
/// corners first), walk towards `s.prev` and `s.next` while the loop stays within
/// [`PLANE_TOLERANCE`] × the mean edge length of the plane of `(s.prev, s, s.next)`, add
/// the edge that closes that stretch, fill the stretch as a planar hole (the constrained
/// Delaunay fill of [`super::cdt`](mod@super::cdt), refined to the ring's edge length), and go on with the
/// rest of the loop, which that edge closes the other way round. A stretch whose
/// projection is not simple, whose closing edge is already a mesh edge, passes through a
/// mesh face or leaves an end outside the loop's interior angle there (seen along the
/// surface normal, as in ear clipping), or that would face away from the surface, is
/// shrunk towards `s`; when even the corner triangle at `s` fails, the next vertex is
/// tried. A rest that no vertex cuts cleanly any more (a strongly curved loop, around a
/// limb or across a thin part, leaves a short non-planar one) is triangulated by minimum
/// weight ([`super::min_weight`]), with the mesh faces and parts beside it.
///
/// The recursive algorithm of Liu, Burschka & Hirzinger, "Filling holes in triangular
/// meshes in engineering" (water-tight repair of complex 3-D holes), with an explicit
/// work list instead of recursion: the rest is a linked list, candidates sit in a priority
/// queue updated only at the ends of each cut, and whole-rest planarity is checked again
/// only after the rest shrank by a quarter, so the work stays near-linear in the loop
/// length. Declines when the minimum-weight triangulation of the last rest fails.
///
/// ```
/// use holefill::{detect_holes, fill::split, HalfEdgeMesh, Mesh, NonManifoldPolicy};
/// // a unit cube without its top (z = 1) and front (y = 0) faces: one loop of six edges
/// // over two planes, cut into the two squares
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0],
///          [0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0], [1.0, 1.0, 1.0]],
///     vec![[0, 2, 3], [0, 3, 1], [2, 6, 7], [2, 7, 3], [0, 4, 6], [0, 6, 2], [1, 3, 7], [1, 7, 5]],
/// ).unwrap();
/// let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Reject).unwrap();
/// let hole = &detect_holes(&he)[0];
/// assert_eq!(hole.edge_count(), 6);
/// let patch = split(&he, hole).unwrap();
/// let point = |i: u32| mesh.positions[patch.boundary[i as usize] as usize];
/// for t in &patch.triangles {
///     let on_top = t.iter().all(|&i| point(i)[2] == 1.0);
///     let on_front = t.iter().all(|&i| point(i)[1] == 0.0);
///     assert!(on_top || on_front, "each triangle lies on one of the two planes");
/// }
/// assert!(patch.interior.is_empty() && patch.triangles.len() == 4);
/// ```
pub fn split(mesh: &HalfEdgeMesh, hole: &Hole) -> Result<Patch, Declined> {
    let triangles: Vec<[u32; 3]> = (0..mesh.n_faces() as u32)
        .map(|f| mesh.face_vertices(f).map(|v| mesh.original_vertex(v)))
        .collect();
    let index = TriangleIndex::new(mesh.positions(), &triangles);
    split_with_index(mesh, hole, &index)
}

/// [`split`] with the mesh faces already indexed (vertex ids: input ids).
pub(crate) fn split_with_index(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    index: &TriangleIndex<'_>,
) -> Result<Patch, Declined> {
    let lp = HoleLoop::new(mesh, hole)?;
    let n = lp.len();
    if hole
        .vertices
        .iter()
        .any(|&v| v as usize >= index.n_vertices())
    {
        return Err(Declined::new("hole does not belong to the indexed mesh"));
    }
    let mean = lp.mean_edge_length();
    let target = if hole.ring_mean_edge_length > 0.0 {
        hole.ring_mean_edge_length
    } else {
        mean
    };
    let mut st = State {
        lp: &lp,
        ids: &hole.vertices,
        index,
        next: (0..n as u32).map(|i| (i + 1) % n as u32).collect(),
        prev: (0..n as u32)
            .map(|i| (i + n as u32 - 1) % n as u32)
            .collect(),
        version: vec![0; n],
        alive: n,
        tol: PLANE_TOLERANCE * mean,
        target,
        budget: point_budget(n),
        chords: HashMap::new(),
        interior: Vec::new(),
        triangles: Vec::new(),
    };
    let mut heap: BinaryHeap<Candidate> = (0..n).map(|s| st.candidate(s)).collect();
    let mut checked_at = usize::MAX;
    let mut start = 0usize;
    loop {
        if st.alive == 3 {
            let (a, b) = (start, st.next[start] as usize);
            let c = st.next[b] as usize;
            let (p, q, r) = (lp.points[a], lp.points[b], lp.points[c]);
            let normal = (q - p).cross(r - p);
            if normal == DVec3::ZERO {
                return Err(Declined::new("the last triangle is degenerate"));
            }
            // the last triangle has no choice left: only its folds are checked
            st.fill_part(&[a, b, c], Plane::new(p, normal), false)?;
            break;
        }
        if checked_at == usize::MAX || 4 * st.alive <= 3 * checked_at {
            checked_at = st.alive;
            if st.try_fill_rest(start) {
                break;
            }
        }
        let Some(c) = heap.pop() else {
            // no planar cut left: the rest is one non-planar loop of its own
            st.fill_rest_min_weight(start).map_err(|d| {
                Declined::new(format!(
                    "no clean planar cut left ({} of {n} loop vertices remain) and {}",
                    st.alive, d.reason
                ))
            })?;
            break;
        };
        let s = c.vertex as usize;
        if c.version != st.version[s] {
            continue;
        }
        if let Some((a, b)) = st.cut_at(s) {
            // the ends of the cut changed their neighbours: score them again
            start = a;
            for e in [a, b] {
                let cand = st.candidate(e);
                heap.push(cand);
            }
        }
    }
    Ok(Patch {
        boundary: hole.vertices.clone(),
        interior: st.interior.iter().map(|p| p.to_array()).collect(),
        triangles: st.triangles,
    })
}
