//! Delaunay edge flips, in passes until one flips nothing.

use crate::mesh::topology::WordSet;

use super::work::{angle_at, tri_normal, turns_little, Work};

/// What [`Work::flip_if_not_delaunay`] did with an edge.
enum Flip {
    /// Left as it is, and would be again while its two faces stay.
    Kept,
    /// Left as it is because the other diagonal is already an edge elsewhere.
    Blocked,
    /// Flipped to the edge between these two vertices.
    Flipped(u32, u32),
}

impl Work {
    /// Flips edge `a b` to `c d` when its opposite angles sum to more than 180° (it is not
    /// locally Delaunay) and the flip adds no loop-to-loop edge and folds nothing.
    fn flip_if_not_delaunay(&mut self, a: u32, b: u32) -> Flip {
        let Some((f1, f2, c, d)) = self.edge_faces(a, b) else {
            return Flip::Kept;
        };
        if c == d || !self.may_join(c, d) {
            return Flip::Kept;
        }
        let [pa, pb, pc, pd] = [a, b, c, d].map(|v| self.pos[v as usize]);
        // two acute opposite angles sum to less than 180°: the test below without atan2
        if (pa - pc).dot(pb - pc) > 0.0 && (pb - pd).dot(pa - pd) > 0.0 {
            return Flip::Kept;
        }
        if angle_at(pc, pa, pb) + angle_at(pd, pb, pa) <= std::f64::consts::PI + 1e-9 {
            return Flip::Kept;
        }
        // asked only of an edge that is not Delaunay: one that is stays so while its faces
        // stay, so whether its other diagonal exists cannot change what a later pass does
        if self.has_edge(c, d) {
            return Flip::Blocked;
        }
        let (t1, t2) = ([a, d, c], [d, b, c]);
        let n1 = tri_normal([pa, pd, pc]);
        let n2 = tri_normal([pd, pb, pc]);
        let old = tri_normal([pa, pb, pc]) + tri_normal([pb, pa, pd]);
        if !(turns_little(n1, n2) && turns_little(old, n1) && turns_little(old, n2)) {
            return Flip::Kept;
        }
        self.replace_face(f1, t1);
        self.replace_face(f2, t2);
        Flip::Flipped(c, d)
    }

    /// Passes of [`Work::flip_if_not_delaunay`] over every interior edge until one flips
    /// nothing. After the first pass, an edge is tested again only if one of its faces was
    /// replaced by a flip since its last test or its flip was blocked by an existing edge
    /// (the only tests whose outcome can change, the positions staying as they are): the
    /// flips are those of full passes. Those later passes go over the edges in the same
    /// order without first asking which have a face on each side ([`Work::forward_edges`]):
    /// the few marked ones are tested, and the test keeps an edge without two faces.
    ///
    /// Whether an edge `(a, b)` is marked is asked of the sets only when `a` was the first
    /// vertex of a marked edge in this pass or the one before (a per-vertex pass stamp):
    /// most edges of a later pass are passed over without a set lookup.
    pub(super) fn flip_all(&mut self) {
        let mut recheck: Option<WordSet<(u32, u32)>> = None;
        // the last pass (counted from 1) in which each vertex began a marked edge
        let mut marked_in = vec![0u32; self.pos.len()];
        for pass in 1..=16u32 {
            let mut next: WordSet<(u32, u32)> = WordSet::default();
            let mut flipped = 0;
            let edges = match recheck {
                None => self.interior_edges(),
                Some(_) => self.forward_edges(),
            };
            for (a, b) in edges {
                // marked in the pass before, or by a flip earlier in this pass
                if recheck.as_ref().is_some_and(|r| {
                    marked_in[a as usize] + 1 < pass || (!r.contains(&(a, b)) && !next.contains(&(a, b)))
                }) {
                    continue;
                }
                let mut mark = |u: u32, v: u32| {
                    let (u, v) = (u.min(v), u.max(v));
                    marked_in[u as usize] = pass;
                    next.insert((u, v));
                };
                match self.flip_if_not_delaunay(a, b) {
                    Flip::Kept => {}
                    Flip::Blocked => mark(a, b),
                    Flip::Flipped(c, d) => {
                        flipped += 1;
                        for (u, v) in [(a, c), (c, b), (b, d), (d, a), (c, d)] {
                            mark(u, v);
                        }
                    }
                }
            }
            if flipped == 0 {
                return;
            }
            recheck = Some(next);
        }
    }
}
