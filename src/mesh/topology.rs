//! Small topology helpers shared by the stages that need them: a union-find, a counting
//! sort into buckets (CSR layout), the grouping of half-edges by undirected edge, and a
//! fast hasher for maps keyed by vertex ids or coordinates.
//!
//! Half-edges are numbered as in [`super::HalfEdgeMesh`]: `3 f + k` runs from corner `k`
//! of face `f` to corner `k + 1`.

use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};

use crate::error::{Error, Result};

/// Union-find with path halving, over `u32` ids; the smaller root wins every union, so
/// the root of a set is its smallest member and the result does not depend on the order
/// of the unions.
pub(crate) struct DisjointSets(Vec<u32>);

impl DisjointSets {
    /// `n` singleton sets `0..n`.
    pub(crate) fn new(n: usize) -> Self {
        DisjointSets((0..n as u32).collect())
    }

    /// The root (smallest member) of the set of `x`.
    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let parent = self.0[self.0[x as usize] as usize];
            self.0[x as usize] = parent;
            x = parent;
        }
        x
    }

    /// Joins the sets of `a` and `b`.
    pub(crate) fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.0[hi as usize] = lo;
        }
    }
}

/// Items `0..n_items` sorted into buckets by `key(item) < n_keys` (a stable counting
/// sort; items whose key is `None` are left out), in CSR layout: bucket `k` is
/// `items[start[k]..start[k + 1]]`, its items in increasing order. O(n_keys + n_items).
pub(crate) fn bucket_by_key(
    n_keys: usize,
    n_items: usize,
    key: impl Fn(usize) -> Option<u32>,
) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n_keys + 1];
    for i in 0..n_items {
        if let Some(k) = key(i) {
            start[k as usize + 1] += 1;
        }
    }
    for k in 0..n_keys {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; start[n_keys] as usize];
    for i in 0..n_items {
        if let Some(k) = key(i) {
            items[fill[k as usize] as usize] = i as u32;
            fill[k as usize] += 1;
        }
    }
    (start, items)
}

/// The half-edges of a triangle list grouped by undirected edge, in CSR layout.
///
/// Built in expected O(n) without hashing: half-edges are bucketed by their smaller
/// endpoint (a counting sort), then each bucket is sorted stably by the larger endpoint. Groups
/// come out ordered by `(smaller, larger)` endpoint and the half-edges of a group in
/// increasing order, so the result is deterministic. Faces that repeat a vertex contribute
/// no half-edges.
pub(crate) struct EdgeGroups {
    /// Half-edge ids, group after group.
    half_edges: Vec<u32>,
    /// Whether each of `half_edges` runs from the smaller endpoint to the larger.
    forward: Vec<bool>,
    /// Group `e` is `half_edges[start[e]..start[e + 1]]`.
    start: Vec<u32>,
}

impl EdgeGroups {
    /// Groups the half-edges of `triangles`, whose indices are all `< n_vertices`.
    ///
    /// Fails when `3 * triangles.len()` does not fit a `u32` half-edge id.
    pub(crate) fn build(n_vertices: usize, triangles: &[[u32; 3]]) -> Result<EdgeGroups> {
        let n_half = 3 * triangles.len();
        if n_half >= u32::MAX as usize / 2 {
            return Err(Error::InvalidOption {
                name: "mesh",
                reason: format!("{} faces exceed the half-edge index range", triangles.len()),
            });
        }
        // Each half-edge as `larger endpoint << 32 | forward << 31 | id` (the id is below
        // 2^31, checked above), bucketed by its smaller endpoint (a counting sort, which
        // keeps ids increasing), each bucket then sorted stably by the larger endpoint.
        let proper = |t: &[u32; 3]| t[0] != t[1] && t[1] != t[2] && t[2] != t[0];
        let mut bucket_start = vec![0u32; n_vertices + 1];
        for t in triangles.iter().filter(|t| proper(t)) {
            for k in 0..3 {
                bucket_start[t[k].min(t[(k + 1) % 3]) as usize + 1] += 1;
            }
        }
        for v in 0..n_vertices {
            bucket_start[v + 1] += bucket_start[v];
        }
        let mut fill = bucket_start.clone();
        let mut keyed = vec![0u64; bucket_start[n_vertices] as usize];
        for (f, t) in triangles.iter().enumerate().filter(|(_, t)| proper(t)) {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let slot = &mut fill[a.min(b) as usize];
                keyed[*slot as usize] = (a.max(b) as u64) << 32 | ((a < b) as u64) << 31 | (3 * f + k) as u64;
                *slot += 1;
            }
        }
        drop(fill);
        let mut start = Vec::with_capacity(keyed.len() / 2 + 1);
        for v in 0..n_vertices {
            let (lo, hi) = (bucket_start[v] as usize, bucket_start[v + 1] as usize);
            let slice = &mut keyed[lo..hi];
            slice.sort_by_key(|k| k >> 32);
            for i in 0..slice.len() {
                if i == 0 || slice[i] >> 32 != slice[i - 1] >> 32 {
                    start.push((lo + i) as u32);
                }
            }
        }
        start.push(keyed.len() as u32);
        let half_edges = keyed.iter().map(|&k| k as u32 & !(1 << 31)).collect();
        let forward = keyed.iter().map(|&k| (k >> 31) & 1 == 1).collect();
        Ok(EdgeGroups {
            half_edges,
            forward,
            start,
        })
    }

    /// Number of undirected edges.
    pub(crate) fn count(&self) -> usize {
        self.start.len() - 1
    }

    /// The half-edges of edge `e`, in increasing order.
    pub(crate) fn group(&self, e: usize) -> &[u32] {
        &self.half_edges[self.start[e] as usize..self.start[e + 1] as usize]
    }

    /// For each half-edge of [`EdgeGroups::group`]`(e)`, whether it runs from the edge's
    /// smaller endpoint to the larger.
    pub(crate) fn forward(&self, e: usize) -> &[bool] {
        &self.forward[self.start[e] as usize..self.start[e + 1] as usize]
    }
}

/// A fast hasher for keys made of machine words (positions' bits, grid cells, vertex ids); the
/// inputs are geometry, not adversarial strings.
#[derive(Default)]
pub(crate) struct WordHasher(u64);

impl Hasher for WordHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(x as u64);
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(23) ^ x).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
    fn finish(&self) -> u64 {
        // the finaliser of MurmurHash3, so that the low bits depend on every input bit
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    }
}

/// A hash map keyed by machine words, hashed with [`WordHasher`].
pub(crate) type WordMap<K, V> = HashMap<K, V, BuildHasherDefault<WordHasher>>;

/// A hash set of machine words, hashed with [`WordHasher`].
pub(crate) type WordSet<K> = HashSet<K, BuildHasherDefault<WordHasher>>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_half_edges_by_undirected_edge() {
        // faces 0 and 1 share edge 1-2; face 2 repeats a vertex and is left out
        let tris = [[0, 1, 2], [2, 1, 3], [3, 3, 0]];
        let groups = EdgeGroups::build(4, &tris).unwrap();
        let all: Vec<Vec<u32>> = (0..groups.count())
            .map(|e| groups.group(e).to_vec())
            .collect();
        // edges in (min, max) order: 0-1, 0-2, 1-2, 1-3, 2-3
        assert_eq!(all, vec![vec![0], vec![2], vec![1, 3], vec![4], vec![5]]);
    }

    #[test]
    fn buckets_are_stable() {
        let (start, items) = bucket_by_key(3, 6, |i| (i != 4).then_some((i % 3) as u32));
        assert_eq!(start, vec![0, 2, 3, 5]);
        assert_eq!(items, vec![0, 3, 1, 2, 5]);
    }

    #[test]
    fn union_find_roots_are_smallest_members() {
        let mut sets = DisjointSets::new(5);
        sets.union(4, 3);
        sets.union(3, 1);
        assert_eq!(sets.find(4), 1);
        assert_eq!(sets.find(0), 0);
    }
}
