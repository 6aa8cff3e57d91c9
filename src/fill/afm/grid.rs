//! The uniform hash grid over the live front nodes, for nearest-front queries.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use glam::DVec3;

/// Hasher for grid cell keys (three small integers): multiply–rotate, no DoS concern.
#[derive(Default)]
pub(super) struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u32(&mut self, i: u32) {
        self.write_u64(i as u64);
    }
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

/// A grid cell, hashed as three words (the derived hash of an array goes byte by byte).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct CellKey([i64; 3]);

impl std::hash::Hash for CellKey {
    fn hash<H: Hasher>(&self, state: &mut H) {
        for k in self.0 {
            state.write_u64(k as u64);
        }
    }
}

/// Uniform hash grid over the live front nodes, for nearest-front queries in O(1) expected.
#[derive(Debug)]
pub(super) struct Grid {
    cell: f64,
    cells: HashMap<CellKey, Vec<u32>, BuildHasherDefault<CellHasher>>,
}

impl Grid {
    pub(super) fn new(cell: f64) -> Grid {
        Grid {
            cell,
            cells: HashMap::default(),
        }
    }
    fn key(&self, p: DVec3) -> CellKey {
        // `as` saturates, so far-away points land in edge cells instead of overflowing
        let k = (p / self.cell).floor();
        CellKey([k.x as i64, k.y as i64, k.z as i64])
    }
    pub(super) fn insert(&mut self, node: u32, p: DVec3) {
        let key = self.key(p);
        self.cells.entry(key).or_default().push(node);
    }
    pub(super) fn remove(&mut self, node: u32, p: DVec3) {
        let key = self.key(p);
        if let Some(list) = self.cells.get_mut(&key) {
            if let Some(i) = list.iter().position(|&n| n == node) {
                list.swap_remove(i);
            }
            if list.is_empty() {
                self.cells.remove(&key);
            }
        }
    }
    /// Appends to `out` the nodes in cells that meet the ball (a superset of the nodes
    /// within `radius` of `center`).
    pub(super) fn query(&self, center: DVec3, radius: f64, out: &mut Vec<u32>) {
        out.clear();
        let CellKey(lo) = self.key(center - DVec3::splat(radius));
        let CellKey(hi) = self.key(center + DVec3::splat(radius));
        let span = |a: i64, b: i64| (b.saturating_sub(a).saturating_add(1)).max(0) as u128;
        let cells = span(lo[0], hi[0]) * span(lo[1], hi[1]) * span(lo[2], hi[2]);
        if cells > self.cells.len() as u128 {
            for list in self.cells.values() {
                out.extend_from_slice(list);
            }
            return;
        }
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    if let Some(list) = self.cells.get(&CellKey([x, y, z])) {
                        out.extend_from_slice(list);
                    }
                }
            }
        }
    }
}
