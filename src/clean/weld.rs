//! Welding: which vertex each vertex becomes (step 1 of [`clean`](super::clean)).

use glam::DVec3;

use crate::mesh::topology::{DisjointSets, WordMap};
use crate::mesh::INVALID;

/// Of the weld `representative` (of each vertex, the vertex it welds onto), only the merges
/// that join edges: the two ends of edges that the weld makes one edge are merged (a
/// union-find, each set keeping its smallest vertex), and no other vertex.
pub(super) fn merges_joining_edges(tris: &[[u32; 3]], representative: &[u32]) -> Vec<u32> {
    let n = representative.len();
    if representative.iter().enumerate().all(|(v, &r)| r as usize == v) {
        return representative.to_vec();
    }
    let mut sets = DisjointSets::new(n);
    // the first edge met with each welded pair of ends, its ends in the pair's order
    let mut first: WordMap<(u32, u32), (u32, u32)> = WordMap::default();
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let (ra, rb) = (representative[a as usize], representative[b as usize]);
            if ra == rb {
                continue;
            }
            let (key, ends) = if ra < rb { ((ra, rb), (a, b)) } else { ((rb, ra), (b, a)) };
            match first.entry(key) {
                std::collections::hash_map::Entry::Vacant(e) => {
                    e.insert(ends);
                }
                std::collections::hash_map::Entry::Occupied(e) => {
                    let (x, y) = *e.get();
                    sets.union(x, ends.0);
                    sets.union(y, ends.1);
                }
            }
        }
    }
    (0..n as u32).map(|v| sets.find(v)).collect()
}

/// For each vertex, the first vertex with the identical position (`-0.0 == 0.0`).
pub(super) fn weld_identical(positions: &[[f64; 3]]) -> Vec<u32> {
    let mut first: WordMap<[u64; 3], u32> = WordMap::default();
    first.reserve(positions.len());
    positions
        .iter()
        .enumerate()
        // adding 0.0 turns -0.0 into 0.0 and leaves every other value as it is
        .map(|(v, p)| {
            *first
                .entry(p.map(|c| (c + 0.0).to_bits()))
                .or_insert(v as u32)
        })
        .collect()
}

/// For each vertex, the smallest vertex joined to it by a chain of vertices at most
/// `tolerance` (> 0) apart: a hash grid of cells of that size, so that close pairs lie in
/// the same or neighbouring cells (up to the rounding of the division, for pairs almost
/// exactly `tolerance` apart), and a union-find over those pairs.
pub(super) fn weld_within(positions: &[[f64; 3]], tolerance: f64) -> Vec<u32> {
    // saturating float-to-int casts keep far-out points in the extreme cells: slower
    // there, never wrong, since every candidate pair is checked by distance
    let cell = |p: &[f64; 3]| p.map(|c| (c / tolerance).floor() as i64);
    let mut head: WordMap<[i64; 3], u32> = WordMap::default();
    head.reserve(positions.len());
    let mut next = vec![INVALID; positions.len()];
    for (v, p) in positions.iter().enumerate() {
        let slot = head.entry(cell(p)).or_insert(INVALID);
        next[v] = *slot;
        *slot = v as u32;
    }
    let limit = tolerance * tolerance;
    let close = |v: u32, w: u32| {
        let (a, b) = (positions[v as usize], positions[w as usize]);
        DVec3::from_array(a).distance_squared(DVec3::from_array(b)) <= limit
    };
    let mut sets = DisjointSets::new(positions.len());
    // Each pair of neighbouring cells is visited once: a cell with itself and with the 13
    // neighbours that come after it in (x, y, z) order.
    let forward: Vec<[i64; 3]> = (-1..=1i64)
        .flat_map(|x| (-1..=1i64).flat_map(move |y| (-1..=1i64).map(move |z| [x, y, z])))
        .filter(|&d| d > [0, 0, 0])
        .collect();
    let chain = |first: u32| {
        std::iter::successors((first != INVALID).then_some(first), |&v| {
            (next[v as usize] != INVALID).then_some(next[v as usize])
        })
    };
    for (c, &first) in &head {
        for v in chain(first) {
            for w in chain(next[v as usize]) {
                if close(v, w) {
                    sets.union(v, w);
                }
            }
        }
        for d in &forward {
            let key = [0, 1, 2].map(|k| c[k].wrapping_add(d[k]));
            let Some(&other) = head.get(&key) else {
                continue;
            };
            for v in chain(first) {
                for w in chain(other) {
                    if close(v, w) {
                        sets.union(v, w);
                    }
                }
            }
        }
    }
    (0..positions.len() as u32).map(|v| sets.find(v)).collect()
}
