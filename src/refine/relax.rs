//! Tangential relaxation of the new vertices.

use glam::DVec3;

use super::work::{tri_normal, turns_little, Work};

impl Work {
    /// Moves each new vertex to the area-weighted centroid of its faces, within the plane
    /// of its normal; a move that would turn a face by more than 60° is halved, then
    /// dropped.
    pub(super) fn relax(&mut self) {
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
}
