//! Splits of long edges, in waves, and of the chords of thin triangles on the loop.

use crate::patch::Declined;

use super::work::{angle_at, Work, MAX_TRIANGLES};

/// Edges longer than this times their target length are split.
pub(super) const SPLIT_ABOVE: f64 = 4.0 / 3.0;

/// Triangles on three loop vertices with a smaller angle (degrees) get their chord split
/// (unless the angle is the loop's own).
const MIN_EAR_ANGLE: f64 = 30.0;

/// Rounds of splits within one split pass at most.
const MAX_SPLIT_WAVES: usize = 64;

impl Work {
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

    /// Splits edges longer than [`SPLIT_ABOVE`] times their target, longest first, in
    /// waves until none is left. A wave splits every edge that is long when it starts, and
    /// moves no vertex, so the next one looks only at the faces it made or changed.
    pub(super) fn split_long(&mut self) -> Result<(), Declined> {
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
    pub(super) fn growth_refusal(&self) -> Declined {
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
}
