//! Refinement of a patch to the density of the mesh around its hole.
//!
//! The subdivision step of the water-tight paper (Liu, Burschka & Hirzinger, after
//! P. Liepa, *Filling holes in meshes*, SGP 2003): the patch is subdivided until its edges
//! match the mean edge length of the ring of faces around the hole, times a density
//! factor, with Delaunay edge flips and tangential relaxation inside the patch. It is done
//! here as an isotropic remeshing restricted to the patch (M. Botsch, L. Kobbelt, *A
//! remeshing approach to multiresolution modeling*, SGP 2004): edges longer than 4/3 of
//! the target are split at their midpoints, edges shorter than 4/5 of it are collapsed
//! (only where the link condition holds, nothing folds and no edge becomes too long),
//! edges whose opposite angles sum to more than 180° are flipped, and the new vertices are
//! moved to the area-weighted centroid of their faces within their tangent plane. The
//! loop's edges and vertices are never split, flipped, collapsed or moved, and no new
//! edge joins two loop vertices.

use glam::DVec3;

use crate::patch::{Declined, Patch};
use crate::holes::Hole;
use crate::mesh::topology::{WordMap, WordSet};
use crate::mesh::HalfEdgeMesh;

/// How much work a refinement does: split / collapse / flip / relax rounds, then
/// relaxation sweeps.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Passes {
    rounds: usize,
    final_relaxations: usize,
    /// Decline when splitting would take the patch beyond this many times its triangles.
    max_growth: Option<usize>,
}

impl Passes {
    /// What [`refine_patch`] does. Five rounds and three final sweeps measured as good as
    /// eight and four (median Chamfer of the benchmark's cut holes within 1 %, p5 minimum
    /// angle within 1° on spot, cow, homer and fandisk) for 40 % less work; four and two
    /// lost 6° of p5 angle on the smallest holes.
    pub(crate) const FULL: Passes = Passes {
        rounds: 5,
        final_relaxations: 3,
        max_growth: None,
    };
    /// Enough before fairing, which moves every new vertex, when a full refinement follows
    /// it: three rounds and one sweep gave the same cut-hole Chamfer medians (within 1 %)
    /// and p5 angles (within 1°) as a full one there, for 4 % less time of the whole fill
    /// of the bunny.
    pub(crate) const BEFORE_FAIRING: Passes = Passes {
        rounds: 3,
        final_relaxations: 1,
        max_growth: None,
    };
    /// The full refinement of a faired patch, which was refined before fairing: one that
    /// would need more than six times its triangles at once has been stretched far beyond
    /// the refined surface (a fairing that overshoots, as the triharmonic one can on a
    /// coarse mesh) and is declined instead of refined. Measured: beetle's 84-edge hole,
    /// whose triharmonic patch of 892 triangles swelled to 14,248 during refinement (29 ms)
    /// and then folded; on the benchmark's cut holes the most was 3.2 times, on the way to
    /// 1.9 times at the end.
    pub(crate) const AFTER_FAIRING: Passes = Passes {
        max_growth: Some(6),
        ..Passes::FULL
    };
}

/// A refined patch may have at most this many triangles.
const MAX_TRIANGLES: usize = 4_000_000;

/// Edges longer than this times their target length are split.
const SPLIT_ABOVE: f64 = 4.0 / 3.0;

/// Edges shorter than this times their target length are collapsed.
const COLLAPSE_BELOW: f64 = 0.8;

/// Size of a loop vertex relative to its longest loop edge (at least the target): above
/// 3/4, so that the edges of the triangle on a loop edge, which cannot all be shorter than
/// half the loop edge, are never split without end.
const LOOP_SIZE_SHARE: f64 = 0.76;

/// Triangles on three loop vertices with a smaller angle (degrees) get their chord split
/// (unless the angle is the loop's own).
const MIN_EAR_ANGLE: f64 = 30.0;

/// Rounds of splits within one split pass at most.
const MAX_SPLIT_WAVES: usize = 64;

/// Smallest cosine between a face's normal before and after a move or collapse.
const MIN_NORMAL_COS: f64 = 0.5;

/// What [`Work::flip_if_not_delaunay`] did with an edge.
enum Flip {
    /// Left as it is, and would be again while its two faces stay.
    Kept,
    /// Left as it is because the other diagonal is already an edge elsewhere.
    Blocked,
    /// Flipped to the edge between these two vertices.
    Flipped(u32, u32),
}

/// The patch as an editable triangle set: loop vertices `0..n_loop` (fixed), new vertices
/// after them; the faces at each vertex with the directed edge each starts there, so that
/// the face of an edge is found in the short list of its first vertex (no edge table).
struct Work {
    pos: Vec<DVec3>,
    /// Target edge length at each vertex: the ring's (times the density), larger at loop
    /// vertices whose loop edges are longer, interpolated at split points.
    size: Vec<f64>,
    n_loop: usize,
    tris: Vec<[u32; 3]>,
    face_alive: Vec<bool>,
    /// At each vertex `v`, `(face, next)` for each live face with a corner at `v`, in the
    /// order the faces were attached: `next` follows `v` in the face, which is the face
    /// of the directed edge `v → next` (a patch uses each directed edge once).
    corners: Vec<Vec<(u32, u32)>>,
    vertex_alive: Vec<bool>,
    /// Pairs `(i, j)`, `i < j`, of loop vertices that the mesh already joins by an edge:
    /// the patch must not join them too.
    mesh_chords: WordSet<(u32, u32)>,
    /// Number of live faces.
    live_faces: usize,
    /// Splitting stops with a refusal beyond this many live triangles.
    max_live_faces: usize,
}

fn tri_normal(p: [DVec3; 3]) -> DVec3 {
    (p[1] - p[0]).cross(p[2] - p[0])
}

/// Whether the angle between the (non-zero) normals `before` and `after` has a cosine
/// above [`MIN_NORMAL_COS`], compared without square roots.
fn turns_little(before: DVec3, after: DVec3) -> bool {
    let d = before.dot(after);
    d > 0.0 && d * d > MIN_NORMAL_COS * MIN_NORMAL_COS * before.length_squared() * after.length_squared()
}

fn angle_at(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (u, v) = (b - a, c - a);
    u.cross(v).length().atan2(u.dot(v))
}

impl Work {
    fn new(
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

    fn is_loop(&self, v: u32) -> bool {
        (v as usize) < self.n_loop
    }

    /// Whether a new edge `a b` is allowed: not between two loop vertices that the mesh
    /// already joins, nor along the loop.
    fn may_join(&self, a: u32, b: u32) -> bool {
        if !(self.is_loop(a) && self.is_loop(b)) {
            return true;
        }
        let n = self.n_loop as u32;
        let consecutive = (a + 1) % n == b || (b + 1) % n == a;
        !consecutive && !self.mesh_chords.contains(&(a.min(b), a.max(b)))
    }

    fn add_face(&mut self, t: [u32; 3]) -> u32 {
        let f = self.tris.len() as u32;
        self.tris.push(t);
        self.face_alive.push(true);
        self.live_faces += 1;
        self.attach(f, t);
        f
    }

    /// Records the corners of face `f`, `t`.
    fn attach(&mut self, f: u32, t: [u32; 3]) {
        for k in 0..3 {
            self.corners[t[k] as usize].push((f, t[(k + 1) % 3]));
        }
    }

    /// The face of the directed edge `a → b` (the last attached, were there two).
    fn edge_face(&self, a: u32, b: u32) -> Option<u32> {
        self.corners[a as usize]
            .iter()
            .rev()
            .find(|c| c.1 == b)
            .map(|c| c.0)
    }

    /// The faces with a corner at `v`, in the order they were attached.
    fn faces_at(&self, v: u32) -> impl Iterator<Item = u32> + '_ {
        self.corners[v as usize].iter().map(|c| c.0)
    }

    fn remove_face(&mut self, f: u32) {
        let t = self.tris[f as usize];
        self.live_faces -= self.face_alive[f as usize] as usize;
        self.face_alive[f as usize] = false;
        for v in t {
            self.corners[v as usize].retain(|c| c.0 != f);
        }
    }

    fn replace_face(&mut self, f: u32, t: [u32; 3]) {
        self.remove_face(f);
        self.tris[f as usize] = t;
        self.face_alive[f as usize] = true;
        self.live_faces += 1;
        self.attach(f, t);
    }

    fn add_vertex(&mut self, p: DVec3, size: f64) -> u32 {
        self.pos.push(p);
        self.size.push(size);
        self.corners.push(Vec::new());
        self.vertex_alive.push(true);
        self.pos.len() as u32 - 1
    }

    fn points(&self, t: [u32; 3]) -> [DVec3; 3] {
        t.map(|v| self.pos[v as usize])
    }

    /// The vertex of face `f` that is neither `a` nor `b`.
    fn third(&self, f: u32, a: u32, b: u32) -> u32 {
        let t = self.tris[f as usize];
        t.into_iter().find(|&v| v != a && v != b).unwrap_or(a)
    }

    /// Faces `(a, b, c)` and `(b, a, d)` of an edge with a face on each side.
    fn edge_faces(&self, a: u32, b: u32) -> Option<(u32, u32, u32, u32)> {
        let f1 = self.edge_face(a, b)?;
        let f2 = self.edge_face(b, a)?;
        Some((f1, f2, self.third(f1, a, b), self.third(f2, a, b)))
    }

    fn has_edge(&self, a: u32, b: u32) -> bool {
        self.edge_face(a, b).is_some() || self.edge_face(b, a).is_some()
    }

    fn neighbors(&self, v: u32) -> Vec<u32> {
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
    fn interior_edges(&self) -> Vec<(u32, u32)> {
        let mut out = self.forward_edges();
        out.retain(|&(a, b)| self.edge_face(b, a).is_some());
        out
    }

    /// The edges `(a, b)`, `a < b`, of the live faces that run from `a` to `b` in their
    /// face, in face order: [`Work::interior_edges`] and the loop edges that run that way.
    fn forward_edges(&self) -> Vec<(u32, u32)> {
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

    fn length(&self, a: u32, b: u32) -> f64 {
        (self.pos[a as usize] - self.pos[b as usize]).length()
    }

    /// Splits edge `a b` at its midpoint into four triangles; returns them (`None` where
    /// `a b` has not a face on each side).
    fn split(&mut self, a: u32, b: u32) -> Option<[u32; 4]> {
        let (f1, f2, c, d) = self.edge_faces(a, b)?;
        let m = self.add_vertex(
            0.5 * (self.pos[a as usize] + self.pos[b as usize]),
            0.5 * (self.size[a as usize] + self.size[b as usize]),
        );
        self.replace_face(f1, [a, m, c]);
        let g1 = self.add_face([m, b, c]);
        self.replace_face(f2, [b, m, d]);
        let g2 = self.add_face([m, a, d]);
        Some([f1, g1, f2, g2])
    }

    /// The edges with a face on each side among those of `faces` (live ones), each once
    /// as `(a, b)`, `a < b`, sorted.
    fn interior_edges_of(&self, faces: &[u32]) -> Vec<(u32, u32)> {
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

    /// Moves each new vertex to the area-weighted centroid of its faces, within the plane
    /// of its normal; a move that would turn a face by more than 60° is halved, then
    /// dropped.
    fn relax(&mut self) {
        let mut normals: Vec<DVec3> = Vec::new();
        for v in self.n_loop as u32..self.pos.len() as u32 {
            if !self.vertex_alive[v as usize] || self.corners[v as usize].is_empty() {
                continue;
            }
            let p = self.pos[v as usize];
            let mut centroid = DVec3::ZERO;
            let mut apex = DVec3::ZERO;
            let mut normal = DVec3::ZERO;
            let mut area = 0.0;
            let mut on_loop_edge = false;
            let corners = &self.corners[v as usize];
            normals.clear();
            for &(f, _) in corners {
                let t = self.tris[f as usize];
                let q = self.points(t);
                let n = tri_normal(q);
                normals.push(n);
                let length = n.length();
                let a = 0.5 * length;
                centroid += a * (q[0] + q[1] + q[2]) / 3.0;
                normal += n;
                area += a;
                // the apex of the equilateral triangle on the opposite edge
                let k = t.iter().position(|&u| u == v).unwrap_or(0);
                let (u, w) = (q[(k + 1) % 3], q[(k + 2) % 3]);
                let unit = if length > 0.0 { n / length } else { DVec3::ZERO };
                apex += 0.5 * (u + w) + 0.5 * 3f64.sqrt() * unit.cross(w - u);
                on_loop_edge |= self.is_loop(t[(k + 1) % 3]) && self.is_loop(t[(k + 2) % 3]);
            }
            if !(area > 0.0) {
                continue;
            }
            let centroid = if on_loop_edge {
                apex * area / corners.len() as f64
            } else {
                centroid
            };
            let normal = normal.normalize_or_zero();
            let step = centroid / area - p;
            let step = step - normal * step.dot(normal);
            for scale in [1.0, 0.5] {
                let target = p + scale * step;
                if self.move_keeps_faces(v, target, &normals) {
                    self.pos[v as usize] = target;
                    break;
                }
            }
        }
    }

    /// Whether moving `v` to `target` turns none of its faces (whose normals are
    /// `before`, in the order of its face list) too far.
    fn move_keeps_faces(&self, v: u32, target: DVec3, before: &[DVec3]) -> bool {
        target.is_finite()
            && self.faces_at(v).zip(before).all(|(f, &before)| {
                let t = self.tris[f as usize];
                let after = tri_normal(t.map(|u| if u == v { target } else { self.pos[u as usize] }));
                turns_little(before, after)
            })
    }

    /// The target length of edge `a b`: the mean of its ends' sizes.
    fn edge_size(&self, a: u32, b: u32) -> f64 {
        0.5 * (self.size[a as usize] + self.size[b as usize])
    }

    /// Splits edges longer than [`SPLIT_ABOVE`] times their target, longest first, in
    /// waves until none is left. A wave splits every edge that is long when it starts, and
    /// moves no vertex, so the next one looks only at the faces it made or changed.
    fn split_long(&mut self) -> Result<(), Declined> {
        let mut changed: Option<Vec<u32>> = None;
        for _ in 0..MAX_SPLIT_WAVES {
            let edges = match &changed {
                None => self.interior_edges(),
                Some(faces) => self.interior_edges_of(faces),
            };
            let mut long: Vec<(f64, u32, u32)> = edges
                .into_iter()
                .map(|(a, b)| (self.length(a, b) / self.edge_size(a, b), a, b))
                .filter(|e| e.0 > SPLIT_ABOVE)
                .collect();
            long.extend(self.bad_ear_chords().into_iter().map(|(a, b)| (0.0, a, b)));
            if long.is_empty() {
                break;
            }
            long.sort_by(|x, y| y.0.total_cmp(&x.0).then((x.1, x.2).cmp(&(y.1, y.2))));
            let mut made = Vec::with_capacity(4 * long.len());
            for (_, a, b) in long {
                if self.tris.len() > MAX_TRIANGLES {
                    return Err(Declined::new(format!(
                        "refinement: more than {MAX_TRIANGLES} triangles"
                    )));
                }
                if self.live_faces > self.max_live_faces {
                    return Err(self.growth_refusal());
                }
                made.extend(self.split(a, b).into_iter().flatten());
            }
            changed = Some(made);
        }
        Ok(())
    }

    /// Why splitting stops beyond [`Work::max_live_faces`].
    fn growth_refusal(&self) -> Declined {
        Declined::new(format!(
            "refinement: the patch would grow beyond {} triangles (stretched far beyond the surface it was refined on)",
            self.max_live_faces
        ))
    }

    /// The chords to split of triangles on three loop vertices whose smallest angle is
    /// below [`MIN_EAR_ANGLE`] and not the loop's own angle between two loop edges (which
    /// no triangulation can widen): the longest edge that is not a loop edge.
    fn bad_ear_chords(&self) -> Vec<(u32, u32)> {
        let n = self.n_loop as u32;
        let mut out = Vec::new();
        for (f, t) in self.tris.iter().enumerate() {
            if !self.face_alive[f] || !t.iter().all(|&v| self.is_loop(v)) {
                continue;
            }
            let p = self.points(*t);
            let angles = [0, 1, 2].map(|k| angle_at(p[k], p[(k + 1) % 3], p[(k + 2) % 3]));
            let k = (0..3).fold(0, |m, k| if angles[k] < angles[m] { k } else { m });
            if angles[k] >= MIN_EAR_ANGLE.to_radians() {
                continue;
            }
            let (prev, next) = (t[(k + 2) % 3], t[(k + 1) % 3]);
            let is_loop_edge = |a: u32, b: u32| (a + 1) % n == b;
            if is_loop_edge(prev, t[k]) && is_loop_edge(t[k], next) {
                continue;
            }
            let chord = (0..3)
                .map(|e| (t[e], t[(e + 1) % 3]))
                .filter(|&(a, b)| !is_loop_edge(a, b) && self.edge_faces(a, b).is_some())
                .max_by(|x, y| self.length(x.0, x.1).total_cmp(&self.length(y.0, y.1)));
            if let Some((a, b)) = chord {
                out.push((a.min(b), a.max(b)));
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Collapses edges shorter than [`COLLAPSE_BELOW`] times their target, shortest first.
    fn collapse_short(&mut self) {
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
    fn flip_all(&mut self) {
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

    fn into_patch(self, boundary: Vec<u32>) -> Patch {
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

/// Pairs of loop positions whose vertices the mesh joins by an edge (loop edges
/// included), through the fan of each loop vertex beside the hole.
fn mesh_chords(mesh: &HalfEdgeMesh, hole: &Hole) -> WordSet<(u32, u32)> {
    let index: WordMap<u32, u32> = hole
        .vertices
        .iter()
        .enumerate()
        .map(|(i, &v)| (v, i as u32))
        .collect();
    let nh = mesh.n_half_edges() as u32;
    let mut out = WordSet::default();
    for (i, &h) in hole.half_edges.iter().enumerate() {
        if h >= nh {
            continue;
        }
        for e in mesh.outgoing_half_edges(mesh.origin(h)) {
            if let Some(&j) = index.get(&mesh.original_vertex(mesh.dest(e))) {
                let i = i as u32;
                out.insert((i.min(j), i.max(j)));
            }
        }
    }
    out
}

/// Refines `patch` (a patch of `hole` in `mesh`) until its edges are about the mean edge
/// length of the ring of faces around the hole ([`Hole::ring_mean_edge_length`]) times
/// `density` (1: the same density; 2: edges twice as long).
///
/// Isotropic remeshing restricted to the patch, in rounds of splits of long edges,
/// collapses of short ones, Delaunay flips and tangential relaxation (see the
/// [module](self) for the papers and the rules). The loop's vertices and edges, the mesh
/// and the patch's orientation stay as they are; no edge between two loop vertices is
/// added. The result depends only on its input. A patch that does not belong to the
/// hole, or a `density` that is not a positive finite number, is [`Declined`].
///
/// ```
/// use holefill::{detect_holes, refine::refine_patch, HalfEdgeMesh, Mesh, NonManifoldPolicy, Patch};
/// // a flat 8 × 8 ring of unit squares around a 4 × 4 hole, closed by two triangles
/// let n = 8;
/// let mut positions = Vec::new();
/// for j in 0..=n { for i in 0..=n { positions.push([i as f64, j as f64, 0.0]); } }
/// let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
/// let mut triangles = Vec::new();
/// for j in 0..n { for i in 0..n {
///     if (2..6).contains(&i) && (2..6).contains(&j) { continue; }
///     triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
///     triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
/// } }
/// let mesh = Mesh::new(positions, triangles).unwrap();
/// let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap();
/// let hole = detect_holes(&he).into_iter().find(|h| !h.is_outer_border).unwrap();
/// let fan: Vec<[u32; 3]> = (1..15).map(|k| [0, k, k + 1]).collect();
/// let coarse = Patch { boundary: hole.vertices.clone(), interior: vec![], triangles: fan };
/// let fine = refine_patch(&he, &hole, &coarse, 1.0).unwrap();
/// assert!(fine.interior.len() >= 5);
/// assert!(fine.triangles.len() > coarse.triangles.len());
/// ```
pub fn refine_patch(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    patch: &Patch,
    density: f64,
) -> Result<Patch, Declined> {
    refine_patch_with(mesh, hole, patch, density, Passes::FULL)
}

/// [`refine_patch`] with the amount of work given.
pub(crate) fn refine_patch_with(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    patch: &Patch,
    density: f64,
    passes: Passes,
) -> Result<Patch, Declined> {
    if !(density > 0.0 && density.is_finite()) {
        return Err(Declined::new(format!(
            "refinement: density {density} is not a positive number"
        )));
    }
    patch.check_belongs_to(mesh, hole, "refinement")?;
    let nb = patch.boundary.len();
    if nb < 3 {
        return Err(Declined::new(
            "refinement: the patch does not belong to this hole",
        ));
    }
    let mut points: Vec<DVec3> = patch.boundary.iter().map(|&v| mesh.position(v)).collect();
    let loop_mean = (0..nb)
        .map(|i| (points[(i + 1) % nb] - points[i]).length())
        .sum::<f64>()
        / nb as f64;
    let ring = if hole.ring_mean_edge_length > 0.0 && hole.ring_mean_edge_length.is_finite() {
        hole.ring_mean_edge_length
    } else {
        loop_mean
    };
    let target = ring * density;
    if !(target > 0.0 && target.is_finite()) {
        return Err(Declined::new("refinement: the loop has no length"));
    }
    // a loop edge cannot be split, so the triangle on it keeps an edge of at least half
    // its length: loop vertices with long loop edges get a larger size
    let mut size: Vec<f64> = (0..nb)
        .map(|i| {
            let longest = (points[(i + 1) % nb] - points[i])
                .length()
                .max((points[i] - points[(i + nb - 1) % nb]).length());
            target.max(LOOP_SIZE_SHARE * longest)
        })
        .collect();
    size.resize(nb + patch.interior.len(), target);
    points.extend(patch.interior.iter().map(|p| DVec3::from_array(*p)));
    let largest = size.iter().copied().fold(target, f64::max);
    let mut work = Work::new(points, size, nb, &patch.triangles)?;
    work.mesh_chords = mesh_chords(mesh, hole);
    if let Some(growth) = passes.max_growth {
        work.max_live_faces = growth * patch.triangles.len();
        // splitting keeps the area and ends with no edge longer than SPLIT_ABOVE times the
        // largest size, so with at least the area over that equilateral triangle's: a patch
        // that must grow beyond the limit is declined before any split
        let area: f64 = work.tris.iter().map(|&t| 0.5 * tri_normal(work.points(t)).length()).sum();
        let widest = 3f64.sqrt() / 4.0 * (SPLIT_ABOVE * largest).powi(2);
        if area / widest > work.max_live_faces as f64 {
            return Err(work.growth_refusal());
        }
    }
    for _ in 0..passes.rounds {
        work.split_long()?;
        work.collapse_short();
        work.flip_all();
        work.relax();
    }
    for _ in 0..passes.final_relaxations {
        work.flip_all();
        work.relax();
    }
    work.flip_all();
    Ok(work.into_patch(patch.boundary.clone()))
}
