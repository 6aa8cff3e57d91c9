//! Collapses of short edges, where the patch stays a disc without folds or long edges.

use glam::DVec3;

use super::split::SPLIT_ABOVE;
use super::work::{tri_normal, turns_little, Work};

/// Edges shorter than this times their target length are collapsed.
const COLLAPSE_BELOW: f64 = 0.8;

impl Work {
    /// Collapses `a` into `b` (which moves to `target` and takes the target edge length
    /// `size`), if that keeps the patch a manifold disc without folds, long edges or new
    /// loop-to-loop edges.
    fn collapse(&mut self, a: u32, b: u32, target: DVec3, size: f64) -> bool {
        if self.is_loop(a) {
            return false;
        }
        let Some((f1, f2, c, d)) = self.edge_faces(a, b) else {
            return false;
        };
        if c == d {
            return false;
        }
        let na = self.neighbors(a);
        let nb = self.neighbors(b);
        let common = na.iter().filter(|v| nb.binary_search(v).is_ok()).count();
        if common != 2 {
            return false;
        }
        if self.is_loop(b)
            && na
                .iter()
                .any(|&x| x != b && nb.binary_search(&x).is_err() && !self.may_join(b, x))
        {
            return false;
        }
        // every edge at the merged vertex stays short enough
        if na.iter().chain(nb.iter()).any(|&x| {
            x != a
                && x != b
                && (self.pos[x as usize] - target).length()
                    > SPLIT_ABOVE * 0.5 * (size + self.size[x as usize])
        }) {
            return false;
        }
        let moved: Vec<(u32, [u32; 3])> = self
            .faces_at(a)
            .chain(self.faces_at(b))
            .filter(|&f| f != f1 && f != f2)
            .map(|f| (f, self.tris[f as usize].map(|v| if v == a { b } else { v })))
            .collect();
        for &(f, t) in &moved {
            let before = tri_normal(self.points(self.tris[f as usize]));
            let after = tri_normal(t.map(|v| if v == b { target } else { self.pos[v as usize] }));
            if !turns_little(before, after) {
                return false;
            }
        }
        self.remove_face(f1);
        self.remove_face(f2);
        for (f, t) in moved {
            if self.tris[f as usize] != t {
                self.replace_face(f, t);
            }
        }
        self.pos[b as usize] = target;
        self.size[b as usize] = size;
        self.vertex_alive[a as usize] = false;
        true
    }

    /// Collapses edges shorter than [`COLLAPSE_BELOW`] times their target, shortest first.
    pub(super) fn collapse_short(&mut self) {
        let mut short: Vec<(f64, u32, u32)> = self
            .interior_edges()
            .into_iter()
            .filter(|&(a, b)| !(self.is_loop(a) && self.is_loop(b)))
            .map(|(a, b)| (self.length(a, b) / self.edge_size(a, b), a, b))
            .filter(|e| e.0 < COLLAPSE_BELOW)
            .collect();
        short.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
        for (_, a, b) in short {
            if !self.vertex_alive[a as usize]
                || !self.vertex_alive[b as usize]
                || !self.has_edge(a, b)
                || self.length(a, b) >= COLLAPSE_BELOW * self.edge_size(a, b)
            {
                continue;
            }
            let (from, to) = if self.is_loop(a) { (b, a) } else { (a, b) };
            let (target, size) = if self.is_loop(to) {
                (self.pos[to as usize], self.size[to as usize])
            } else {
                (
                    0.5 * (self.pos[from as usize] + self.pos[to as usize]),
                    self.edge_size(from, to),
                )
            };
            self.collapse(from, to, target, size);
        }
    }
}
