//! The patch as an editable triangle set: its vertices, faces and the corner lists at
//! each vertex that find the face of an edge, with the queries and edits the passes share.

use glam::DVec3;

use crate::mesh::topology::WordSet;
use crate::patch::{Declined, Patch};

/// A refined patch may have at most this many triangles.
pub(super) const MAX_TRIANGLES: usize = 4_000_000;

/// Smallest cosine between a face's normal before and after a move or collapse.
pub(super) const MIN_NORMAL_COS: f64 = 0.5;

/// The patch as an editable triangle set: loop vertices `0..n_loop` (fixed), new vertices
/// after them; the faces at each vertex with the directed edge each starts there, so that
/// the face of an edge is found in the short list of its first vertex (no edge table).
pub(super) struct Work {
    pub(super) pos: Vec<DVec3>,
    /// Target edge length at each vertex: the ring's (times the density), larger at loop
    /// vertices whose loop edges are longer, interpolated at split points.
    pub(super) size: Vec<f64>,
    pub(super) n_loop: usize,
    pub(super) tris: Vec<[u32; 3]>,
    pub(super) face_alive: Vec<bool>,
    /// At each vertex `v`, `(face, next)` for each live face with a corner at `v`, in the
    /// order the faces were attached: `next` follows `v` in the face, which is the face
    /// of the directed edge `v → next` (a patch uses each directed edge once).
    pub(super) corners: Vec<Vec<(u32, u32)>>,
    pub(super) vertex_alive: Vec<bool>,
    /// Pairs `(i, j)`, `i < j`, of loop vertices that the mesh already joins by an edge:
    /// the patch must not join them too.
    pub(super) mesh_chords: WordSet<(u32, u32)>,
    /// Number of live faces.
    pub(super) live_faces: usize,
    /// Splitting stops with a refusal beyond this many live triangles.
    pub(super) max_live_faces: usize,
}

pub(super) fn tri_normal(p: [DVec3; 3]) -> DVec3 {
    (p[1] - p[0]).cross(p[2] - p[0])
}

/// Whether the angle between the (non-zero) normals `before` and `after` has a cosine
/// above [`MIN_NORMAL_COS`], compared without square roots.
pub(super) fn turns_little(before: DVec3, after: DVec3) -> bool {
    let d = before.dot(after);
    d > 0.0 && d * d > MIN_NORMAL_COS * MIN_NORMAL_COS * before.length_squared() * after.length_squared()
}

pub(super) fn angle_at(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (u, v) = (b - a, c - a);
    u.cross(v).length().atan2(u.dot(v))
}

impl Work {
    pub(super) fn new(
        points: Vec<DVec3>,
        size: Vec<f64>,
        n_loop: usize,
        triangles: &[[u32; 3]],
    ) -> Result<Work, Declined> {
        let n = points.len();
        let mut w = Work {
            pos: points,
            size,
            n_loop,
            tris: Vec::with_capacity(2 * triangles.len()),
            face_alive: Vec::with_capacity(2 * triangles.len()),
            corners: vec![Vec::new(); n],
            vertex_alive: vec![true; n],
            mesh_chords: WordSet::default(),
            live_faces: 0,
            max_live_faces: MAX_TRIANGLES,
        };
        for t in triangles {
            if t.iter().any(|&v| v as usize >= n) || t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
                return Err(Declined::new(
                    "refinement: the patch has an invalid triangle",
                ));
            }
            if (0..3).any(|k| w.edge_face(t[k], t[(k + 1) % 3]).is_some()) {
                return Err(Declined::new(
                    "refinement: the patch uses a directed edge twice",
                ));
            }
            w.add_face(*t);
        }
        Ok(w)
    }

    pub(super) fn is_loop(&self, v: u32) -> bool {
        (v as usize) < self.n_loop
    }

    /// Whether a new edge `a b` is allowed: not between two loop vertices that the mesh
    /// already joins, nor along the loop.
    pub(super) fn may_join(&self, a: u32, b: u32) -> bool {
        if !(self.is_loop(a) && self.is_loop(b)) {
            return true;
        }
        let n = self.n_loop as u32;
        let consecutive = (a + 1) % n == b || (b + 1) % n == a;
        !consecutive && !self.mesh_chords.contains(&(a.min(b), a.max(b)))
    }

    pub(super) fn add_face(&mut self, t: [u32; 3]) -> u32 {
        let f = self.tris.len() as u32;
        self.tris.push(t);
        self.face_alive.push(true);
        self.live_faces += 1;
        self.attach(f, t);
        f
    }

    /// Records the corners of face `f`, `t`.
    pub(super) fn attach(&mut self, f: u32, t: [u32; 3]) {
        for k in 0..3 {
            self.corners[t[k] as usize].push((f, t[(k + 1) % 3]));
        }
    }

    /// The face of the directed edge `a → b` (the last attached, were there two).
    pub(super) fn edge_face(&self, a: u32, b: u32) -> Option<u32> {
        self.corners[a as usize]
            .iter()
            .rev()
            .find(|c| c.1 == b)
            .map(|c| c.0)
    }

    /// The faces with a corner at `v`, in the order they were attached.
    pub(super) fn faces_at(&self, v: u32) -> impl Iterator<Item = u32> + '_ {
        self.corners[v as usize].iter().map(|c| c.0)
    }

    pub(super) fn remove_face(&mut self, f: u32) {
        let t = self.tris[f as usize];
        self.live_faces -= self.face_alive[f as usize] as usize;
        self.face_alive[f as usize] = false;
        for v in t {
            self.corners[v as usize].retain(|c| c.0 != f);
        }
    }

    pub(super) fn replace_face(&mut self, f: u32, t: [u32; 3]) {
        self.remove_face(f);
        self.tris[f as usize] = t;
        self.face_alive[f as usize] = true;
        self.live_faces += 1;
        self.attach(f, t);
    }

    pub(super) fn add_vertex(&mut self, p: DVec3, size: f64) -> u32 {
        self.pos.push(p);
        self.size.push(size);
        self.corners.push(Vec::new());
        self.vertex_alive.push(true);
        self.pos.len() as u32 - 1
    }

    pub(super) fn points(&self, t: [u32; 3]) -> [DVec3; 3] {
        t.map(|v| self.pos[v as usize])
    }

    /// The vertex of face `f` that is neither `a` nor `b`.
    pub(super) fn third(&self, f: u32, a: u32, b: u32) -> u32 {
        let t = self.tris[f as usize];
        t.into_iter().find(|&v| v != a && v != b).unwrap_or(a)
    }

    /// Faces `(a, b, c)` and `(b, a, d)` of an edge with a face on each side.
    pub(super) fn edge_faces(&self, a: u32, b: u32) -> Option<(u32, u32, u32, u32)> {
        let f1 = self.edge_face(a, b)?;
        let f2 = self.edge_face(b, a)?;
        Some((f1, f2, self.third(f1, a, b), self.third(f2, a, b)))
    }

    pub(super) fn has_edge(&self, a: u32, b: u32) -> bool {
        self.edge_face(a, b).is_some() || self.edge_face(b, a).is_some()
    }

    pub(super) fn neighbors(&self, v: u32) -> Vec<u32> {
        let mut out: Vec<u32> = self
            .faces_at(v)
            .flat_map(|f| self.tris[f as usize])
            .filter(|&u| u != v)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Edges with a face on each side, each once (`a < b`), in face order.
    pub(super) fn interior_edges(&self) -> Vec<(u32, u32)> {
        let mut out = self.forward_edges();
        out.retain(|&(a, b)| self.edge_face(b, a).is_some());
        out
    }

    /// The edges `(a, b)`, `a < b`, of the live faces that run from `a` to `b` in their
    /// face, in face order: [`Work::interior_edges`] and the loop edges that run that way.
    pub(super) fn forward_edges(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for (f, t) in self.tris.iter().enumerate() {
            if !self.face_alive[f] {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if a < b {
                    out.push((a, b));
                }
            }
        }
        out
    }

    pub(super) fn length(&self, a: u32, b: u32) -> f64 {
        (self.pos[a as usize] - self.pos[b as usize]).length()
    }

    /// The edges with a face on each side among those of `faces` (live ones), each once
    /// as `(a, b)`, `a < b`, sorted.
    pub(super) fn interior_edges_of(&self, faces: &[u32]) -> Vec<(u32, u32)> {
        let mut out = Vec::with_capacity(3 * faces.len());
        for &f in faces {
            if !self.face_alive[f as usize] {
                continue;
            }
            let t = self.tris[f as usize];
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if self.edge_face(b, a).is_some() {
                    out.push((a.min(b), a.max(b)));
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The target length of edge `a b`: the mean of its ends' sizes.
    pub(super) fn edge_size(&self, a: u32, b: u32) -> f64 {
        0.5 * (self.size[a as usize] + self.size[b as usize])
    }

    pub(super) fn into_patch(self, boundary: Vec<u32>) -> Patch {
        let mut map = vec![u32::MAX; self.pos.len()];
        for (v, m) in map.iter_mut().enumerate().take(self.n_loop) {
            *m = v as u32;
        }
        let mut interior = Vec::new();
        for v in self.n_loop..self.pos.len() {
            if self.vertex_alive[v] && !self.corners[v].is_empty() {
                map[v] = (self.n_loop + interior.len()) as u32;
                interior.push(self.pos[v].to_array());
            }
        }
        let triangles = self
            .tris
            .iter()
            .zip(&self.face_alive)
            .filter(|(_, &alive)| alive)
            .map(|(t, _)| t.map(|v| map[v as usize]))
            .collect();
        Patch {
            boundary,
            interior,
            triangles,
        }
    }
}
