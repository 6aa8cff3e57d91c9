//! The checks of a step before it is applied: the fan's triangles, the bridge fallback,
//! and the final triangles of the fronts a step closes.

use glam::{DVec2, DVec3};

use super::{AdvancingFront, FanPoint, BRIDGE_CANDIDATES, MIN_TRIANGLE_ANGLE_DEGREES};
use crate::geometry::segments_intersect;
use crate::fill::afm::geometry::{ccw_angle, in_closed_triangle, min_angle, well_shaped, FrontGeometry, TangentFrame};

impl<G: FrontGeometry> AdvancingFront<G> {
    /// Whether the fan of triangles `[C, s_i, s_{i+1}]` can be built at `c`: each triangle
    /// faces the front normal and is not degenerate, the fan stays inside the front's
    /// angle at every existing point it uses, no new edge crosses a front edge and no
    /// front point lies inside a new triangle (all in `c`'s tangent plane).
    pub(super) fn fan_is_valid(&self, c: u32, local: &TangentFrame, fan: &[FanPoint]) -> bool {
        self.fan_is_valid_as(c, local, fan, true)
    }

    /// [`Self::fan_is_valid`], or, unless `strict`, the same checks in the check plane
    /// only and without the smallest-angle limit.
    pub(super) fn fan_is_valid_as(
        &self,
        c: u32,
        local: &TangentFrame,
        fan: &[FanPoint],
        strict: bool,
    ) -> bool {
        let node = self.nodes[c as usize];
        let k = fan.len() - 1;
        if k == 0 {
            return false;
        }
        let frame = &self.geometry.check_frame(local);
        let q: Vec<DVec2> = fan.iter().map(|f| frame.project(f.position)).collect();
        let min_sin = if strict {
            MIN_TRIANGLE_ANGLE_DEGREES.to_radians().sin()
        } else {
            0.0
        };
        for i in 0..k {
            if !well_shaped(DVec2::ZERO, q[i], q[i + 1], min_sin) {
                return false;
            }
            if !strict {
                continue;
            }
            // no fold against the local front normal either
            let (a, b) = (
                local.project(fan[i].position),
                local.project(fan[i + 1].position),
            );
            if a.perp_dot(b).is_nan() || a.perp_dot(b) <= 0.0 {
                return false;
            }
        }
        // at C, the fan must sweep C's interior angle once, not wrap around C's outside
        let sweep: f64 = (0..k).map(|i| ccw_angle(q[i], q[i + 1])).sum();
        if (sweep - ccw_angle(q[0], q[k])).abs() > 1e-9 {
            return false;
        }
        // at an existing point, the fan must lie within the front's interior angle there
        for i in 0..=k {
            // the front's neighbours of the point: a node's, or those of the edge it splits
            let (next, prev) = match (fan[i].node, fan[i].splits) {
                (Some(n), _) => (self.nodes[n as usize].next, self.nodes[n as usize].prev),
                (None, Some(e)) => (self.nodes[e as usize].next, e),
                (None, None) => continue,
            };
            let s = q[i];
            let span_start = if i == k { DVec2::ZERO } else { q[i + 1] } - s;
            let span_end = if i == 0 { DVec2::ZERO } else { q[i - 1] } - s;
            let wedge_start = frame.project(self.position_of_node(next)) - s;
            let wedge_end = frame.project(self.position_of_node(prev)) - s;
            let (a0, a1, a2) = (
                ccw_angle(wedge_start, span_start),
                ccw_angle(wedge_start, span_end),
                ccw_angle(wedge_start, wedge_end),
            );
            let tol = 1e-9;
            let start_ok = a0 <= tol || a0 >= std::f64::consts::TAU - tol || a0 <= a1 + tol;
            if !(start_ok && a1 <= a2 + tol) {
                return false;
            }
        }
        let cp = self.footprints[node.point as usize];
        let reach = fan
            .iter()
            .map(|f| (self.geometry.footprint(f.position) - cp).length())
            .fold(0.0, f64::max);
        let radius = reach + self.max_edge;
        let fan_ids: Vec<u32> = fan
            .iter()
            .filter_map(|f| f.point)
            .chain(std::iter::once(node.point))
            .collect();
        // new edges as (fan index or usize::MAX for C, fan index)
        let mut edges: Vec<(usize, usize)> = (0..k).map(|i| (i, i + 1)).collect();
        edges.extend((1..k).map(|i| (usize::MAX, i)));
        let end = |i: usize| {
            if i == usize::MAX {
                (DVec2::ZERO, Some(node.point))
            } else {
                (q[i], fan[i].point)
            }
        };
        for m in self.nearby(cp, radius) {
            if m == c || m == node.prev {
                continue; // the two front edges the fan replaces
            }
            let nd = self.nodes[m as usize];
            let (mp, np) = (nd.point, self.nodes[nd.next as usize].point);
            let (x0, x1) = (
                frame.project(self.points[mp as usize]),
                frame.project(self.points[np as usize]),
            );
            let splits_m = |i: usize| i != usize::MAX && fan[i].splits == Some(m);
            for &(i, j) in &edges {
                let ((y0, id0), (y1, id1)) = (end(i), end(j));
                let shares = [id0, id1]
                    .iter()
                    .any(|id| *id == Some(mp) || *id == Some(np))
                    || splits_m(i)
                    || splits_m(j);
                if !shares && segments_intersect(x0, x1, y0, y1) {
                    return false;
                }
            }
            if !fan_ids.contains(&mp)
                && (0..k).any(|i| in_closed_triangle(DVec2::ZERO, q[i], q[i + 1], x0))
            {
                return false;
            }
        }
        // a front the step leaves with three vertices closes with a forced triangle
        let forced = self.fronts_closed_by(c, local, fan);
        !forced.into_iter().any(|t| self.closing_folds(t, strict))
    }

    /// The fallback when no rule is valid at `c`: two triangles through the existing point
    /// of `c`'s front that makes the best-shaped valid fan `[B, Q, A]`.
    pub(super) fn bridge_fan(&self, c: u32, frame: &TangentFrame) -> Option<Vec<FanPoint>> {
        let node = self.nodes[c as usize];
        let cp = self.footprints[node.point as usize];
        let footprint = |n: u32| self.footprints[self.nodes[n as usize].point as usize];
        let da = (footprint(node.prev) - cp).length();
        let db = (footprint(node.next) - cp).length();
        let radius = 2.0 * self.options.edge_length.max(da).max(db);
        let mut candidates: Vec<(f64, u32)> = self
            .nearby(cp, radius)
            .into_iter()
            .filter(|&m| {
                let nd = self.nodes[m as usize];
                nd.front == node.front
                    && m != c
                    && m != node.prev
                    && m != node.next
                    && nd.point != node.point
            })
            .map(|m| ((footprint(m) - cp).length(), m))
            .filter(|&(d, _)| d < radius)
            .collect();
        candidates.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        candidates.truncate(BRIDGE_CANDIDATES);
        let mut best: Option<(f64, Vec<FanPoint>)> = None;
        for (_, m) in candidates {
            let fan = vec![
                self.fan_node(node.next),
                self.fan_node(m),
                self.fan_node(node.prev),
            ];
            let Some(fan) = self.dedupe(c, fan) else {
                continue;
            };
            if !self.fan_is_valid(c, frame, &fan) {
                continue;
            }
            let q: Vec<DVec2> = fan.iter().map(|f| frame.project(f.position)).collect();
            let score = (0..fan.len() - 1)
                .map(|i| min_angle(DVec2::ZERO, q[i], q[i + 1]))
                .fold(f64::INFINITY, f64::min);
            if best.as_ref().is_none_or(|(s, _)| score > *s) {
                best = Some((score, fan));
            }
        }
        best.map(|(_, fan)| fan)
    }

    /// Whether the last triangle of a front, given by its corners' positions and normal
    /// estimates in front order, would fold over in the check plane or, when `strict`, in
    /// its own plane.
    pub(super) fn closing_folds(&self, corners: [(DVec3, DVec3); 3], strict: bool) -> bool {
        let normal = corners[0].1 + corners[1].1 + corners[2].1;
        let local = self.geometry.tangent_frame(corners[0].0, normal);
        let folds = |frame: &TangentFrame| {
            let [a, b, c] = corners.map(|(p, _)| frame.project(p));
            let twice_area = (b - a).perp_dot(c - a);
            twice_area.is_nan() || twice_area <= 0.0
        };
        (strict && folds(&local)) || folds(&self.geometry.check_frame(&local))
    }

    /// The fronts of three vertices the fan `[B, …, A]` at `c` would leave (each closes
    /// with a forced triangle), as corners in front order.
    pub(super) fn fronts_closed_by(
        &self,
        c: u32,
        local: &TangentFrame,
        fan: &[FanPoint],
    ) -> Vec<[(DVec3, DVec3); 3]> {
        let node = self.nodes[c as usize];
        let (a, b) = (node.prev, node.next);
        let k = fan.len() - 1;
        let front_direction = self.position_of_node(b) - self.position_of_node(a);
        let new_normal = self.geometry.new_point_normal(local, front_direction);
        let corner = |f: &FanPoint| {
            let normal = f.point.map_or(new_normal, |p| self.normals[p as usize]);
            (f.position, normal)
        };
        let at = |n: u32| {
            let p = self.nodes[n as usize].point;
            (self.points[p as usize], self.normals[p as usize])
        };
        let triangle = |seq: &[(DVec3, DVec3)]| <[(DVec3, DVec3); 3]>::try_from(seq).ok();
        let mut out = Vec::new();
        let Some(j) = (1..k).find(|&i| fan[i].node.is_some() || fan[i].splits.is_some()) else {
            // no cut: a front of four closed at one corner leaves (A, B, B's successor)
            if k == 1 && self.front_sizes[node.front as usize] == 4 {
                out.push([at(a), at(b), at(self.nodes[b as usize].next)]);
            }
            return out;
        };
        // the point the fan reaches the front at, between `before` and `after`
        let (before, after) = match (fan[j].node, fan[j].splits) {
            (Some(q), _) => (self.nodes[q as usize].prev, self.nodes[q as usize].next),
            (None, Some(e)) => (e, self.nodes[e as usize].next),
            (None, None) => return out,
        };
        // the side from B: Q, s_{j-1}, …, B, B's successors up to `before`
        let mut seq: Vec<_> = (0..=j).rev().map(|i| corner(&fan[i])).collect();
        let mut n = b;
        while n != before && seq.len() <= 3 {
            n = self.nodes[n as usize].next;
            seq.push(at(n));
        }
        if n == before {
            out.extend(triangle(&seq));
        }
        // the side to A: Q, `after`, …, A, s_{k-1}, …, s_{j+1}
        let mut seq = vec![corner(&fan[j]), at(after)];
        let mut n = after;
        while n != a && seq.len() <= 3 {
            n = self.nodes[n as usize].next;
            seq.push(at(n));
        }
        if n == a {
            seq.extend((j + 1..k).rev().map(|i| corner(&fan[i])));
            out.extend(triangle(&seq));
        }
        out
    }
}
