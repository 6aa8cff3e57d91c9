//! The edge connectivity of the faces during cleaning: illegal edges, components,
//! orientation and the fans of non-manifold vertices (steps 3 to 7 of
//! [`clean`](super::clean)).

use glam::DVec3;

use crate::error::Result;
use crate::mesh::topology::{DisjointSets, EdgeGroups};
use crate::mesh::INVALID;

/// Resolves every illegal edge in `illegal` (edge ids, in order) so that it keeps two
/// faces; returns the number of faces removed. `patch_size(f)` is the face count of the
/// manifold component of face `f`.
pub(super) fn resolve_illegal_edges(
    topo: &mut Topology<'_>,
    illegal: &[usize],
    patch_size: impl Fn(usize) -> u32,
) -> usize {
    let mut removed = 0;
    let mut candidates: Vec<u32> = Vec::new();
    for &e in illegal {
        if topo.live[e] <= 2 {
            continue;
        }
        candidates.clear();
        candidates.extend(topo.live_half_edges(e));
        // how strongly a face should be kept: on few illegal edges, in a large patch
        let keep_key = |h: u32| {
            let f = h as usize / 3;
            let on_illegal = (0..3)
                .filter(|&k| topo.live[topo.edge_of[3 * f + k] as usize] > 2)
                .count();
            (on_illegal, std::cmp::Reverse(patch_size(f)))
        };
        let first = candidates.iter().copied().min_by_key(|&h| (keep_key(h), h));
        let Some(first) = first else { continue };
        let forward = topo.forward(first);
        let second = candidates
            .iter()
            .copied()
            .filter(|&h| h != first)
            .min_by_key(|&h| (keep_key(h), topo.forward(h) == forward, h));
        for &h in &candidates {
            if h != first && Some(h) != second {
                topo.remove(h as usize / 3);
                removed += 1;
            }
        }
    }
    removed
}

/// The result of a breadth-first orientation of the faces.
pub(super) struct Orientation {
    /// Whether each face must be flipped to agree with the first face of its component.
    parity: Vec<bool>,
    /// Component of each face (joined across two-face edges), INVALID for inactive faces.
    component: Vec<u32>,
    /// The first face of each component.
    pub(super) seeds: Vec<u32>,
    /// Two-face edges whose faces still run them in the same direction.
    pub(super) conflicts: Vec<u32>,
}

/// What splitting the fans did.
pub(super) struct FanSplit {
    /// The vertex of each corner `3 f + k`.
    pub(super) corner_vertex: Vec<u32>,
    pub(super) vertices_split: usize,
    pub(super) vertices_added: usize,
}

/// Edge connectivity of the faces, with faces removed by marking them dead. Faces keep
/// their input orientation here; flips are applied when the result is assembled.
pub(super) struct Topology<'a> {
    tris: &'a [[u32; 3]],
    pub(super) edges: EdgeGroups,
    /// Edge of each half-edge; INVALID for the half-edges of faces that repeat a vertex.
    edge_of: Vec<u32>,
    /// Number of live faces on each edge.
    pub(super) live: Vec<u32>,
    /// Whether each face is still in the mesh.
    pub(super) alive: Vec<bool>,
}

impl<'a> Topology<'a> {
    pub(super) fn new(n_vertices: usize, tris: &'a [[u32; 3]]) -> Result<Topology<'a>> {
        let edges = EdgeGroups::build(n_vertices, tris)?;
        let mut edge_of = vec![INVALID; 3 * tris.len()];
        let mut live = vec![0u32; edges.count()];
        for (e, count) in live.iter_mut().enumerate() {
            let group = edges.group(e);
            for &h in group {
                edge_of[h as usize] = e as u32;
            }
            *count = group.len() as u32;
        }
        Ok(Topology {
            tris,
            edges,
            edge_of,
            live,
            alive: vec![true; tris.len()],
        })
    }

    /// Whether face `f` has three distinct vertices (and so takes part in the topology).
    pub(super) fn proper(&self, f: usize) -> bool {
        self.edge_of[3 * f] != INVALID
    }

    fn active(&self, f: usize) -> bool {
        self.alive[f] && self.proper(f)
    }

    pub(super) fn remove(&mut self, f: usize) {
        if !self.alive[f] {
            return;
        }
        self.alive[f] = false;
        for h in 3 * f..3 * f + 3 {
            if let Some(count) = self.live.get_mut(self.edge_of[h] as usize) {
                *count -= 1;
            }
        }
    }

    fn live_half_edges(&self, e: usize) -> impl Iterator<Item = u32> + '_ {
        self.edges
            .group(e)
            .iter()
            .copied()
            .filter(|&h| self.alive[h as usize / 3])
    }

    /// Whether half-edge `h` runs from its smaller to its larger vertex in the input.
    fn forward(&self, h: u32) -> bool {
        let (f, k) = (h as usize / 3, h as usize % 3);
        self.tris[f][k] < self.tris[f][(k + 1) % 3]
    }

    /// For each half-edge on an edge with exactly two live faces, the other one of them;
    /// INVALID elsewhere.
    fn partners(&self) -> Vec<u32> {
        let mut partner = vec![INVALID; self.edge_of.len()];
        for e in (0..self.edges.count()).filter(|&e| self.live[e] == 2) {
            let mut hs = self.live_half_edges(e);
            if let (Some(a), Some(b)) = (hs.next(), hs.next()) {
                partner[a as usize] = b;
                partner[b as usize] = a;
            }
        }
        partner
    }

    /// Active faces grouped by union-find across the edges whose live face count passes
    /// `join`: the set of each face (INVALID for inactive faces), numbered in order of
    /// their first face, and the number of sets.
    pub(super) fn face_sets(&self, join: impl Fn(u32) -> bool) -> (Vec<u32>, usize) {
        let n = self.tris.len();
        let mut sets = DisjointSets::new(n);
        for e in 0..self.edges.count() {
            if join(self.live[e]) {
                let mut faces = self.live_half_edges(e).map(|h| h / 3);
                if let Some(first) = faces.next() {
                    faces.for_each(|f| sets.union(first, f));
                }
            }
        }
        let mut label = vec![INVALID; n];
        let mut count = 0u32;
        for f in 0..n {
            if self.active(f) {
                let root = sets.find(f as u32) as usize;
                if label[root] == INVALID {
                    label[root] = count;
                    count += 1;
                }
                label[f] = label[root];
            }
        }
        (label, count as usize)
    }

    /// Breadth-first orientation across two-face edges, each component relative to its
    /// first face.
    pub(super) fn orient(&self) -> Orientation {
        let n = self.tris.len();
        let partner = self.partners();
        let mut parity = vec![false; n];
        let mut component = vec![INVALID; n];
        let mut seeds = Vec::new();
        let mut queue: Vec<u32> = Vec::new();
        for seed in 0..n {
            if !self.active(seed) || component[seed] != INVALID {
                continue;
            }
            let c = seeds.len() as u32;
            seeds.push(seed as u32);
            component[seed] = c;
            queue.clear();
            queue.push(seed as u32);
            let mut head = 0;
            while head < queue.len() {
                let f = queue[head] as usize;
                head += 1;
                for (k, &other) in partner[3 * f..3 * f + 3].iter().enumerate() {
                    let h = 3 * f + k;
                    if other == INVALID {
                        continue;
                    }
                    let g = other as usize / 3;
                    if component[g] == INVALID {
                        component[g] = c;
                        // opposite directions after flipping: same input direction, other parity
                        parity[g] = parity[f] ^ (self.forward(h as u32) == self.forward(other));
                        queue.push(g as u32);
                    }
                }
            }
        }
        let conflicts = (0..partner.len())
            .filter(|&h| partner[h] != INVALID && (h as u32) < partner[h])
            .filter(|&h| {
                let other = partner[h];
                (self.forward(h as u32) ^ parity[h / 3])
                    == (self.forward(other) ^ parity[other as usize / 3])
            })
            .map(|h| self.edge_of[h])
            .collect();
        Orientation {
            parity,
            component,
            seeds,
            conflicts,
        }
    }

    /// Removes one face of each conflicting edge that still has both: the one on more
    /// conflicting edges, then the later one. Returns the number removed.
    pub(super) fn cut_conflicts(&mut self, conflicts: &[u32]) -> usize {
        let mut on_conflicts = vec![0u32; self.tris.len()];
        for &e in conflicts {
            for h in self.live_half_edges(e as usize) {
                on_conflicts[h as usize / 3] += 1;
            }
        }
        let mut removed = 0;
        for &e in conflicts {
            if self.live[e as usize] != 2 {
                continue;
            }
            let victim = self
                .live_half_edges(e as usize)
                .map(|h| h as usize / 3)
                .max_by_key(|&f| (on_conflicts[f], f));
            if let Some(f) = victim {
                self.remove(f);
                removed += 1;
            }
        }
        removed
    }

    /// Which faces to flip: each component's parity, inverted where that gives a closed
    /// component a positive volume, or an open one fewer flips.
    pub(super) fn choose_orientation(&self, o: &Orientation, positions: &[[f64; 3]]) -> Vec<bool> {
        let count = o.seeds.len();
        let mut faces = vec![0usize; count];
        let mut flips = vec![0usize; count];
        let mut closed = vec![true; count];
        let mut volume = vec![0.0f64; count];
        let origin: Vec<DVec3> = o
            .seeds
            .iter()
            .map(|&s| DVec3::from_array(positions[self.tris[s as usize][0] as usize]))
            .collect();
        for &e in &o.conflicts {
            if let Some(h) = self.live_half_edges(e as usize).next() {
                closed[o.component[h as usize / 3] as usize] = false;
            }
        }
        for (f, t) in self.tris.iter().enumerate() {
            let c = o.component[f];
            if c == INVALID {
                continue;
            }
            let c = c as usize;
            faces[c] += 1;
            flips[c] += o.parity[f] as usize;
            if (0..3).any(|k| self.live[self.edge_of[3 * f + k] as usize] != 2) {
                closed[c] = false;
            }
            let [a, b, d] = t.map(|v| DVec3::from_array(positions[v as usize]) - origin[c]);
            let six_volume = a.dot(b.cross(d));
            volume[c] += if o.parity[f] { -six_volume } else { six_volume };
        }
        let invert: Vec<bool> = (0..count)
            .map(|c| {
                if closed[c] && volume[c] != 0.0 {
                    volume[c] < 0.0
                } else {
                    2 * flips[c] > faces[c]
                }
            })
            .collect();
        (0..self.tris.len())
            .map(|f| {
                let c = o.component[f];
                c != INVALID && (o.parity[f] ^ invert[c as usize])
            })
            .collect()
    }

    /// Gives every fan of faces around a vertex (faces joined across edges with at least
    /// two live faces) its own vertex. Fans are met in the order of the corners of the
    /// result (faces in order, each face's corners as oriented by `flipped`): the first fan
    /// of a vertex keeps it, the others get copies appended to `positions` in the order
    /// they are met, which makes cleaning a clean mesh give it back unchanged.
    pub(super) fn split_fans(&self, positions: &mut Vec<[f64; 3]>, flipped: &[bool]) -> FanSplit {
        let n_corners = 3 * self.tris.len();
        let next = |h: u32| 3 * (h / 3) + (h % 3 + 1) % 3;
        let mut fans = DisjointSets::new(n_corners);
        for e in 0..self.edges.count() {
            if self.live[e] < 2 {
                continue;
            }
            let mut hs = self.live_half_edges(e);
            let Some(first) = hs.next() else { continue };
            let first_origin = self.tris[first as usize / 3][first as usize % 3];
            for h in hs {
                // corner `h` sits at the origin of half-edge `h`, corner `next(h)` at its head
                if self.tris[h as usize / 3][h as usize % 3] == first_origin {
                    fans.union(first, h);
                    fans.union(next(first), next(h));
                } else {
                    fans.union(first, next(h));
                    fans.union(next(first), h);
                }
            }
        }
        let n_vertices = positions.len();
        let mut corner_vertex = vec![INVALID; n_corners];
        let mut fan_vertex = vec![INVALID; n_corners];
        let mut claimed = vec![false; n_vertices];
        let mut split = vec![false; n_vertices];
        let corners = (0..self.tris.len())
            .filter(|&f| self.active(f))
            .flat_map(|f| {
                let order = if flipped[f] { [0, 2, 1] } else { [0, 1, 2] };
                order.map(|k| 3 * f + k)
            });
        for c in corners {
            let v = self.tris[c / 3][c % 3];
            let root = fans.find(c as u32) as usize;
            if fan_vertex[root] == INVALID {
                fan_vertex[root] = if claimed[v as usize] {
                    split[v as usize] = true;
                    positions.push(positions[v as usize]);
                    (positions.len() - 1) as u32
                } else {
                    claimed[v as usize] = true;
                    v
                };
            }
            corner_vertex[c] = fan_vertex[root];
        }
        FanSplit {
            corner_vertex,
            vertices_split: split.iter().filter(|&&s| s).count(),
            vertices_added: positions.len() - n_vertices,
        }
    }
}
