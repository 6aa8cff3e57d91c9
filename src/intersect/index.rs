//! [`TriangleIndex`]: the faces of a whole mesh in a linear bounding-volume hierarchy.

use glam::DVec3;
use rayon::prelude::*;

use super::bvh::Aabb;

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
    /// Indexes faces `0..n` by their boxes, `face_box(f)` (`None` leaves face `f` out, as
    /// does an empty box). The boxes are computed again where they are needed, three times
    /// each, rather than kept: for a large mesh their array would be larger than the whole
    /// index (48 bytes a face). The passes over the faces run in parallel (rayon); the tree
    /// is the same for any thread count (the keys are distinct, box unions exact).
    fn build(n: usize, face_box: impl Fn(usize) -> Option<Aabb> + Sync) -> FaceTree {
        let indexed_box = |f: usize| face_box(f).filter(|b| b.min.x <= b.max.x);
        let bounds = (0..n)
            .into_par_iter()
            .filter_map(indexed_box)
            .reduce(|| Aabb::EMPTY, |a, b| a.union(&b));
        let extent = bounds.max - bounds.min;
        let cells = (1u32 << MORTON_BITS) as f64;
        let scale = DVec3::from_array(
            extent
                .to_array()
                .map(|e| if e > 0.0 { cells / e } else { 0.0 }),
        );
        let top = DVec3::splat(cells - 1.0);
        // (code, face) in one word, so the sort is deterministic and cheap
        let mut keys: Vec<u64> = (0..n)
            .into_par_iter()
            .filter_map(|f| indexed_box(f).map(|b| (f, b)))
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
        keys.par_sort_unstable();
        let faces: Vec<u32> = keys.par_iter().map(|&k| k as u32).collect();
        drop(keys);
        let mut levels = Vec::new();
        let mut level: Vec<Aabb> = faces
            .par_chunks(LEAF_FACES)
            .map(|leaf| {
                leaf.iter()
                    .filter_map(|&f| indexed_box(f as usize))
                    .fold(Aabb::EMPTY, |a, b| a.union(&b))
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
        let tree = FaceTree::build(triangles.len(), |f| triangle_box(positions, triangles[f]));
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
    pub(super) fn points(&self, f: u32) -> [DVec3; 3] {
        self.triangles[f as usize].map(|v| self.position(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
