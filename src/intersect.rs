//! Exact triangle–triangle intersection, a static bounding-volume hierarchy over the few
//! triangles of patches, a linear BVH over the faces of a whole mesh ([`TriangleIndex`]),
//! and the intersection queries of the fill stage: the self-intersections of a mesh and
//! the conflicts of a patch with itself and with the mesh around it.
//!
//! Every decision goes through Shewchuk's adaptive exact predicates (`orient3d`,
//! `orient2d` of the `robust` crate), so the answer is exact for the `f64` input: touching
//! counts as intersecting, and triangles that share vertices (by index) intersect only when
//! they meet beyond the shared vertex or edge.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Smallest coordinates.
    pub min: DVec3,
    /// Largest coordinates.
    pub max: DVec3,
}

impl Aabb {
    /// The empty box (contains nothing, the identity of [`Aabb::union`]).
    pub const EMPTY: Aabb = Aabb {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    /// The smallest box containing `points`.
    pub fn of_points(points: &[DVec3]) -> Aabb {
        points.iter().fold(Aabb::EMPTY, |b, &p| Aabb {
            min: b.min.min(p),
            max: b.max.max(p),
        })
    }
    /// The smallest box containing both.
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }
    /// Whether the closed boxes share a point.
    pub fn overlaps(&self, other: &Aabb) -> bool {
        self.min.cmple(other.max).all() && other.min.cmple(self.max).all()
    }
    /// The box grown by `margin` on every side.
    pub fn expanded(&self, margin: f64) -> Aabb {
        Aabb {
            min: self.min - DVec3::splat(margin),
            max: self.max + DVec3::splat(margin),
        }
    }
    fn center(&self) -> DVec3 {
        0.5 * (self.min + self.max)
    }
}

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
fn orient2d_sign(a: DVec2, b: DVec2, c: DVec2) -> i32 {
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
fn drop_axis(normal: DVec3) -> impl Fn(DVec3) -> DVec2 {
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
fn segments_meet_2d(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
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
fn point_in_triangle_2d(p: DVec2, a: DVec2, b: DVec2, c: DVec2) -> bool {
    let (s1, s2, s3) = (
        orient2d_sign(a, b, p),
        orient2d_sign(b, c, p),
        orient2d_sign(c, a, p),
    );
    (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0)
}

/// Whether the closed segment `pq` meets the closed triangle `t` (exact). A degenerate
/// (zero-area) triangle meets nothing: degenerate triangles are caught elsewhere.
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

/// A static bounding-volume hierarchy over boxes (median split on the longest axis).
#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<BvhNode>,
    /// Item ids in leaf order.
    items: Vec<u32>,
}

#[derive(Debug, Clone)]
struct BvhNode {
    bbox: Aabb,
    /// Leaves: first item and count; inner nodes: children `first` and `first + 1`, count 0.
    first: u32,
    count: u32,
}

const LEAF_SIZE: usize = 4;

impl Bvh {
    /// Builds the hierarchy over `boxes` (item `i` is `boxes[i]`) in O(n log n).
    pub fn build(boxes: &[Aabb]) -> Bvh {
        let mut items: Vec<u32> = (0..boxes.len() as u32).collect();
        let mut nodes = vec![BvhNode {
            bbox: Aabb::EMPTY,
            first: 0,
            count: 0,
        }];
        if boxes.is_empty() {
            return Bvh {
                nodes: Vec::new(),
                items,
            };
        }
        // (node, start, end) ranges still to split
        let mut stack = vec![(0usize, 0usize, boxes.len())];
        while let Some((node, start, end)) = stack.pop() {
            let slice = &mut items[start..end];
            let bbox = slice
                .iter()
                .fold(Aabb::EMPTY, |b, &i| b.union(&boxes[i as usize]));
            nodes[node].bbox = bbox;
            if slice.len() <= LEAF_SIZE {
                nodes[node].first = start as u32;
                nodes[node].count = slice.len() as u32;
                continue;
            }
            let centers = slice.iter().fold(Aabb::EMPTY, |b, &i| {
                let c = boxes[i as usize].center();
                Aabb {
                    min: b.min.min(c),
                    max: b.max.max(c),
                }
            });
            let ext = centers.max - centers.min;
            let axis = if ext.x >= ext.y && ext.x >= ext.z {
                0
            } else if ext.y >= ext.z {
                1
            } else {
                2
            };
            let mid = slice.len() / 2;
            slice.select_nth_unstable_by(mid, |&i, &j| {
                let (ci, cj) = (
                    boxes[i as usize].center()[axis],
                    boxes[j as usize].center()[axis],
                );
                ci.total_cmp(&cj).then(i.cmp(&j))
            });
            let left = nodes.len();
            nodes.push(BvhNode {
                bbox: Aabb::EMPTY,
                first: 0,
                count: 0,
            });
            nodes.push(BvhNode {
                bbox: Aabb::EMPTY,
                first: 0,
                count: 0,
            });
            nodes[node].first = left as u32;
            stack.push((left, start, start + mid));
            stack.push((left + 1, start + mid, end));
        }
        Bvh { nodes, items }
    }

    /// Calls `visit` with every item whose box overlaps `query` (and possibly a few whose
    /// node boxes do but whose own box does not: callers test the item exactly).
    pub fn query(&self, query: &Aabb, boxes: &[Aabb], mut visit: impl FnMut(u32)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if !node.bbox.overlaps(query) {
                continue;
            }
            if node.count > 0 {
                for &i in &self.items[node.first as usize..(node.first + node.count) as usize] {
                    if boxes[i as usize].overlaps(query) {
                        visit(i);
                    }
                }
            } else {
                stack.push(node.first);
                stack.push(node.first + 1);
            }
        }
    }
}

/// Triangles over borrowed positions with a linear bounding-volume hierarchy over their
/// boxes (`FaceTree`): the mesh faces a patch is tested against. Building it is one sort
/// of the faces by a Morton code and a bottom-up pass, so indexing a large mesh for a few
/// small patches costs little more than reading it, and a query costs about the logarithm
/// of the face count plus the faces it meets, whatever the sizes of the faces and of the
/// query box.
#[derive(Debug, Clone)]
pub struct TriangleIndex<'a> {
    positions: &'a [[f64; 3]],
    triangles: &'a [[u32; 3]],
    tree: FaceTree,
}

/// A linear BVH (Lauterbach et al. 2009, "Fast BVH construction on GPUs"): the faces
/// sorted by the Morton code of their box centres, cut into leaves of [`LEAF_FACES`]
/// consecutive faces, and levels of nodes over [`FANOUT`] consecutive nodes of the level
/// below, up to a single root.
#[derive(Debug, Clone)]
struct FaceTree {
    /// Indexed faces in Morton order; leaf `i` holds `faces[LEAF_FACES * i..][..LEAF_FACES]`.
    faces: Vec<u32>,
    /// `levels[0]` are the leaf boxes; node `i` of `levels[k]` bounds nodes
    /// `FANOUT * i..FANOUT * (i + 1)` of `levels[k - 1]`; the last level is the root alone.
    levels: Vec<Vec<Aabb>>,
}

/// Faces per leaf of the [`FaceTree`].
const LEAF_FACES: usize = 4;

/// Children per inner node of the [`FaceTree`].
const FANOUT: usize = 4;

/// Bits of the Morton code per axis.
const MORTON_BITS: u32 = 10;

/// Spreads the low [`MORTON_BITS`] bits of `x` to every third bit.
fn spread_bits(x: u32) -> u64 {
    let mut x = x as u64 & 0x3ff;
    x = (x | (x << 16)) & 0x0300_00ff;
    x = (x | (x << 8)) & 0x0300_f00f;
    x = (x | (x << 4)) & 0x030c_30c3;
    (x | (x << 2)) & 0x0924_9249
}

impl FaceTree {
    /// Indexes faces `0..boxes.len()` by their boxes; empty boxes ([`Aabb::EMPTY`]) are
    /// left out.
    fn build(boxes: &[Aabb]) -> FaceTree {
        let is_indexed = |b: &Aabb| b.min.x <= b.max.x;
        let bounds = boxes
            .iter()
            .filter(|b| is_indexed(b))
            .fold(Aabb::EMPTY, |a, b| a.union(b));
        let extent = bounds.max - bounds.min;
        let cells = (1u32 << MORTON_BITS) as f64;
        let scale = DVec3::from_array(
            extent
                .to_array()
                .map(|e| if e > 0.0 { cells / e } else { 0.0 }),
        );
        let top = DVec3::splat(cells - 1.0);
        // (code, face) in one word, so the sort is deterministic and cheap
        let mut keys: Vec<u64> = boxes
            .iter()
            .enumerate()
            .filter(|(_, b)| is_indexed(b))
            .map(|(f, b)| {
                // clamped as floats (NaN goes to 0), so the casts are plain truncations
                let q = ((b.center() - bounds.min) * scale)
                    .max(DVec3::ZERO)
                    .min(top);
                let code = spread_bits(q.x as u32)
                    | spread_bits(q.y as u32) << 1
                    | spread_bits(q.z as u32) << 2;
                code << 32 | f as u64
            })
            .collect();
        keys.sort_unstable();
        let faces: Vec<u32> = keys.iter().map(|&k| k as u32).collect();
        let mut levels = Vec::new();
        let mut level: Vec<Aabb> = faces
            .chunks(LEAF_FACES)
            .map(|leaf| {
                leaf.iter()
                    .fold(Aabb::EMPTY, |a, &f| a.union(&boxes[f as usize]))
            })
            .collect();
        while level.len() > 1 {
            let above = level
                .chunks(FANOUT)
                .map(|nodes| nodes.iter().fold(Aabb::EMPTY, |a, b| a.union(b)))
                .collect();
            levels.push(std::mem::replace(&mut level, above));
        }
        if !level.is_empty() {
            levels.push(level);
        }
        FaceTree { faces, levels }
    }
}

/// The box of triangle `t`; `None` when it repeats a vertex or refers to a missing one.
fn triangle_box(positions: &[[f64; 3]], t: [u32; 3]) -> Option<Aabb> {
    let n = positions.len() as u32;
    if t.iter().any(|&v| v >= n) || t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
        None
    } else {
        Some(Aabb::of_points(
            &t.map(|v| DVec3::from_array(positions[v as usize])),
        ))
    }
}

impl<'a> TriangleIndex<'a> {
    /// Indexes `triangles` over `positions`; triangles that repeat a vertex or refer to a
    /// missing one are left out (they can intersect nothing).
    pub fn new(positions: &'a [[f64; 3]], triangles: &'a [[u32; 3]]) -> TriangleIndex<'a> {
        let boxes: Vec<Aabb> = triangles
            .iter()
            .map(|&t| triangle_box(positions, t).unwrap_or(Aabb::EMPTY))
            .collect();
        let tree = FaceTree::build(&boxes);
        TriangleIndex {
            positions,
            triangles,
            tree,
        }
    }

    /// Number of vertex positions.
    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }
    /// Position of vertex `v`.
    pub fn position(&self, v: u32) -> DVec3 {
        DVec3::from_array(self.positions[v as usize])
    }
    /// Vertex ids of triangle `f`.
    pub fn triangle(&self, f: u32) -> [u32; 3] {
        self.triangles[f as usize]
    }
    /// The box of triangle `f`; `None` for a triangle that is not indexed.
    pub fn face_box(&self, f: u32) -> Option<Aabb> {
        triangle_box(self.positions, self.triangles[f as usize])
    }
    /// Calls `visit` once with every indexed triangle whose box overlaps `query`, in no
    /// particular order.
    pub fn query(&self, query: &Aabb, mut visit: impl FnMut(u32)) {
        let levels = &self.tree.levels;
        if let Some(top) = levels.len().checked_sub(1) {
            if query.min.cmple(query.max).all() && levels[top][0].overlaps(query) {
                self.visit_node(top, 0, query, &mut visit);
            }
        }
    }
    /// [`TriangleIndex::query`] below node `i` of level `level`, whose box overlaps `query`.
    fn visit_node(&self, level: usize, i: usize, query: &Aabb, visit: &mut impl FnMut(u32)) {
        if level == 0 {
            let faces = &self.tree.faces;
            for &f in &faces[LEAF_FACES * i..faces.len().min(LEAF_FACES * (i + 1))] {
                if Aabb::of_points(&self.points(f)).overlaps(query) {
                    visit(f);
                }
            }
            return;
        }
        let below = &self.tree.levels[level - 1];
        let first = FANOUT * i;
        for (child, b) in below[first..].iter().take(FANOUT).enumerate() {
            if b.overlaps(query) {
                self.visit_node(level - 1, first + child, query, visit);
            }
        }
    }
    fn points(&self, f: u32) -> [DVec3; 3] {
        self.triangles[f as usize].map(|v| self.position(v))
    }
}

/// Pairs `(f, g)`, `f < g`, of faces of `mesh` that intersect beyond the vertices they
/// share (see [`triangles_intersect_shared`]), sorted. Faces that repeat a vertex are
/// skipped. O(n log n) for meshes without clustered intersections; parallel with rayon.
///
/// ```
/// use holefill::{intersect::self_intersections, Mesh};
/// // two triangles crossing each other
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0],
///          [0.5, 0.5, -1.0], [0.5, 0.5, 1.0], [3.0, 3.0, 0.0]],
///     vec![[0, 1, 2], [3, 4, 5]],
/// ).unwrap();
/// assert_eq!(self_intersections(&mesh), vec![(0, 1)]);
/// ```
pub fn self_intersections(mesh: &crate::Mesh) -> Vec<(u32, u32)> {
    let index = TriangleIndex::new(&mesh.positions, &mesh.triangles);
    (0..mesh.triangles.len() as u32)
        .into_par_iter()
        .flat_map_iter(|f| {
            let mut found = Vec::new();
            if let Some(bbox) = index.face_box(f) {
                let (pf, tf) = (index.points(f), index.triangle(f));
                index.query(&bbox, |g| {
                    if g > f
                        && triangles_intersect_shared(pf, tf, index.points(g), index.triangle(g))
                    {
                        found.push((f, g));
                    }
                });
                found.sort_unstable();
            }
            found
        })
        .collect()
}

/// Why a set of new triangles cannot be added to a mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Conflict {
    /// Two of the new triangles intersect.
    WithItself(usize, usize),
    /// A new triangle intersects a mesh face.
    WithMesh {
        /// The new triangle.
        triangle: usize,
        /// The mesh face.
        face: u32,
    },
}

/// Tests new triangles against each other and against the faces of `index` near them;
/// returns the first conflict (in triangle order; of the mesh faces a triangle meets, the
/// smallest id), `None` when there is none.
///
/// Vertex id `v` of a new triangle is `index`'s vertex `v` when `v < index.n_vertices()`,
/// and `extra[v - index.n_vertices()]` otherwise; shared ids are shared vertices. A face id
/// in `ignore_faces` (sorted) is not tested against.
pub fn patch_conflict(
    index: &TriangleIndex,
    extra: &[DVec3],
    triangles: &[[u32; 3]],
    ignore_faces: &[u32],
) -> Option<Conflict> {
    let n = index.n_vertices();
    let pos = |v: u32| {
        if (v as usize) < n {
            index.position(v)
        } else {
            extra[v as usize - n]
        }
    };
    let points: Vec<[DVec3; 3]> = triangles.iter().map(|t| t.map(pos)).collect();
    let boxes: Vec<Aabb> = points.iter().map(|p| Aabb::of_points(p)).collect();
    // against the mesh, then against itself; in parallel, reporting the first conflict in
    // triangle order so the answer does not depend on the thread count
    let with_mesh = (0..points.len()).into_par_iter().find_map_first(|k| {
        let mut hit = None;
        index.query(&boxes[k], |f| {
            if hit.is_none_or(|h| f < h)
                && ignore_faces.binary_search(&f).is_err()
                && triangles_intersect_shared(
                    points[k],
                    triangles[k],
                    index.points(f),
                    index.triangle(f),
                )
            {
                hit = Some(f);
            }
        });
        hit.map(|face| Conflict::WithMesh { triangle: k, face })
    });
    if with_mesh.is_some() {
        return with_mesh;
    }
    let bvh = Bvh::build(&boxes);
    (0..points.len()).into_par_iter().find_map_first(|k| {
        let mut hit = None;
        bvh.query(&boxes[k], &boxes, |j| {
            let j = j as usize;
            if j > k
                && hit.is_none_or(|h| j < h)
                && triangles_intersect_shared(points[k], triangles[k], points[j], triangles[j])
            {
                hit = Some(j);
            }
        });
        hit.map(|j| Conflict::WithItself(k, j))
    })
}

/// Whether the closed segment between vertices `a` and `b` of `index` passes through a
/// face of `index` other than at `a` or `b` themselves (faces that contain `a` or `b` are
/// tested beyond that vertex).
pub fn segment_crosses(index: &TriangleIndex, a: u32, b: u32) -> bool {
    !segment_crossings(index, a, b).is_empty()
}

/// The faces that the segment `a`–`b` passes through as [`segment_crosses`] tests it, in
/// increasing order.
pub fn segment_crossings(index: &TriangleIndex, a: u32, b: u32) -> Vec<u32> {
    let (pa, pb) = (index.position(a), index.position(b));
    let bbox = Aabb::of_points(&[pa, pb]);
    let mut crossed = Vec::new();
    index.query(&bbox, |f| {
        let t = index.triangle(f);
        let p = index.points(f);
        let has_a = t.contains(&a);
        let has_b = t.contains(&b);
        let crosses = match (has_a, has_b) {
            (false, false) => segment_meets_triangle(pa, pb, p),
            (true, true) => false,
            // the segment leaves a vertex of the face: it meets the face elsewhere only when
            // it meets the opposite edge, or runs inside the face's plane into its corner
            (true, false) | (false, true) => {
                let (from, to) = if has_a { (a, pb) } else { (b, pa) };
                let k = t.iter().position(|&v| v == from).unwrap_or(0);
                let (e1, e2) = (p[(k + 1) % 3], p[(k + 2) % 3]);
                let apex = p[k];
                if orient3d_sign(p[0], p[1], p[2], to) != 0 {
                    false
                } else {
                    let normal = (e1 - apex).cross(e2 - apex);
                    if normal == DVec3::ZERO {
                        false
                    } else {
                        let pr = drop_axis(normal);
                        let (o, x, y, q) = (pr(apex), pr(e1), pr(e2), pr(to));
                        // inside the corner's wedge (closed), or on it beyond the apex
                        let s1 = orient2d_sign(o, x, q);
                        let s2 = orient2d_sign(o, q, y);
                        let orientation = orient2d_sign(o, x, y);
                        (s1 * orientation >= 0 && s2 * orientation >= 0)
                            && !(s1 == 0 && s2 == 0)
                            && (q - o).dot((x - o) + (y - o)) > 0.0
                    }
                }
            }
        };
        if crosses {
            crossed.push(f);
        }
    });
    crossed.sort_unstable();
    crossed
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

    #[test]
    fn bvh_finds_all_overlaps() {
        let boxes: Vec<Aabb> = (0..100)
            .map(|i| {
                let c = DVec3::new((i % 10) as f64, (i / 10) as f64, 0.0);
                Aabb {
                    min: c,
                    max: c + DVec3::splat(0.5),
                }
            })
            .collect();
        let bvh = Bvh::build(&boxes);
        let q = Aabb {
            min: DVec3::new(2.2, 2.2, -1.0),
            max: DVec3::new(4.1, 3.1, 1.0),
        };
        let mut found = Vec::new();
        bvh.query(&q, &boxes, |i| found.push(i));
        found.sort();
        let brute: Vec<u32> = (0..100)
            .filter(|&i| boxes[i as usize].overlaps(&q))
            .collect();
        assert_eq!(found, brute);
    }

    #[test]
    fn triangle_index_visits_every_overlapping_face_once() {
        // small faces on a wavy sheet, a few long slivers across it, a face repeating a
        // vertex and one far away: every query, from far smaller than a face to as wide as
        // the sheet, must see exactly the faces a scan sees
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        let mut seed = 12345u64;
        let mut random = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for i in 0..30 {
            for j in 0..30 {
                let (x, y) = (i as f64 * 0.1, j as f64 * 0.1);
                positions.push([x, y, 0.2 * (3.0 * x).sin() * y.cos()]);
            }
        }
        for i in 0..29u32 {
            for j in 0..29u32 {
                let v = 30 * i + j;
                triangles.push([v, v + 30, v + 1]);
                triangles.push([v + 1, v + 30, v + 31]);
            }
        }
        for _ in 0..20 {
            let p = positions.len() as u32;
            for _ in 0..3 {
                positions.push([3.0 * random(), 3.0 * random(), random() - 0.5]);
            }
            triangles.push([p, p + 1, p + 2]);
        }
        triangles.push([0, 0, 1]);
        positions.push([40.0, -7.0, 3.0]);
        let far = positions.len() as u32 - 1;
        triangles.push([far, 1, 2]);
        let index = TriangleIndex::new(&positions, &triangles);
        let assert_query_is_a_scan = |q: &Aabb| {
            let mut found = Vec::new();
            index.query(q, |f| found.push(f));
            found.sort_unstable();
            let brute: Vec<u32> = (0..triangles.len() as u32)
                .filter(|&f| index.face_box(f).is_some_and(|b| b.overlaps(q)))
                .collect();
            assert_eq!(found, brute);
        };
        for _ in 0..200 {
            let c = DVec3::new(4.0 * random() - 0.5, 4.0 * random() - 0.5, random() - 0.5);
            let r = DVec3::new(random(), random(), random()) * 0.6;
            assert_query_is_a_scan(&Aabb {
                min: c - r,
                max: c + r,
            });
        }
        // flat boxes as wide as the sheet (the large triangles of an unrefined patch) and
        // boxes far smaller than a face
        for _ in 0..100 {
            let (c, w) = (3.0 * random(), 0.01 * random());
            let z = 0.4 * random() - 0.2;
            let wide = [
                Aabb {
                    min: DVec3::new(-0.5, c - w, z),
                    max: DVec3::new(3.5, c + w, z),
                },
                Aabb {
                    min: DVec3::new(3.0 * random(), 3.0 * random(), z),
                    max: DVec3::new(3.0 + random(), 3.0 + random(), z),
                },
            ];
            let p = DVec3::new(3.0 * random(), 3.0 * random(), z);
            let tiny = Aabb {
                min: p,
                max: p + DVec3::splat(1e-6),
            };
            for q in wide.into_iter().chain([tiny]) {
                assert_query_is_a_scan(&q);
            }
        }
        let mut all = Vec::new();
        index.query(
            &Aabb {
                min: DVec3::splat(-100.0),
                max: DVec3::splat(100.0),
            },
            |f| all.push(f),
        );
        assert_eq!(all.len(), triangles.len() - 1);
        let mut none = Vec::new();
        index.query(&Aabb::EMPTY, |f| none.push(f));
        assert!(none.is_empty());
    }

    #[test]
    fn segment_through_a_face() {
        let index = TriangleIndex::new(
            &[
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [0.0, 2.0, 0.0],
                [0.5, 0.5, -1.0],
                [0.5, 0.5, 1.0],
                [5.0, 5.0, 5.0],
            ],
            &[[0, 1, 2]],
        );
        assert!(segment_crosses(&index, 3, 4));
        assert!(!segment_crosses(&index, 4, 5));
        // from a vertex of the face, out of its plane: no crossing
        assert!(!segment_crosses(&index, 0, 4));
    }
}
