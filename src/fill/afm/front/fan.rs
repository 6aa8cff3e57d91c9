//! The fans the rules build at a front vertex: the AFM rule's fan, its points merged into
//! nearby front points or placed by the EAFM corner rule, repeated points dropped.

use glam::{DVec2, DVec3};

use super::{AdvancingFront, FanPoint, CORNER_FRACTION};
use crate::fill::afm::geometry::{FrontGeometry, TangentFrame};
use crate::fill::afm::rules::{CornerChoice, FrontRule};

impl<G: FrontGeometry> AdvancingFront<G> {
    /// The fan an AFM rule builds at `c`: `[B, new or merged points…, A]`, or `None` when
    /// merging made it inconsistent.
    pub(super) fn rule_fan(
        &self,
        c: u32,
        frame: &TangentFrame,
        angle: f64,
        rule: FrontRule,
        mut corner: Option<&mut Vec<CornerChoice>>,
    ) -> Option<Vec<FanPoint>> {
        let node = self.nodes[c as usize];
        let (a, b) = (node.prev, node.next);
        let e1 = frame.project(self.position_of_node(b));
        let start = e1.y.atan2(e1.x);
        let k = rule.new_points();
        let mut fan = Vec::with_capacity(k + 2);
        fan.push(self.fan_node(b));
        for j in 1..=k {
            let phi = start + angle * j as f64 / (k + 1) as f64;
            let pt = self
                .geometry
                .lift(frame, self.options.edge_length * DVec2::from_angle(phi));
            fan.push(self.resolve(c, pt, corner.as_deref_mut()));
        }
        fan.push(self.fan_node(a));
        self.dedupe(c, fan)
    }

    pub(super) fn position_of_node(&self, n: u32) -> DVec3 {
        self.points[self.nodes[n as usize].point as usize]
    }

    pub(super) fn fan_node(&self, n: u32) -> FanPoint {
        let p = self.nodes[n as usize].point;
        FanPoint::existing(n, p, self.points[p as usize])
    }

    /// Live nodes in the grid cells around footprint `p` (a superset of those whose
    /// footprint is within `radius`).
    pub(super) fn nearby(&self, p: DVec3, radius: f64) -> Vec<u32> {
        let mut found = Vec::new();
        self.grid.query(p, radius, &mut found);
        found.retain(|&m| self.nodes[m as usize].alive);
        found
    }

    /// The live node of `c`'s front nearest to `p` (by footprints), closer than `radius`,
    /// other than the nodes of `c`'s point.
    pub(super) fn nearest_within(&self, c: u32, p: DVec3, radius: f64) -> Option<(u32, f64)> {
        let front = self.nodes[c as usize].front;
        let cp = self.nodes[c as usize].point;
        let p = self.geometry.footprint(p);
        let mut best: Option<(u32, f64)> = None;
        for m in self.nearby(p, radius) {
            let nd = self.nodes[m as usize];
            if nd.front != front || nd.point == cp {
                continue;
            }
            let d = (self.footprints[nd.point as usize] - p).length();
            if d < radius && best.is_none_or(|(bm, bd)| d < bd || (d == bd && m < bm)) {
                best = Some((m, d));
            }
        }
        best
    }

    /// Where a point `pt` created by a rule at `c` ends up: merged into a front point
    /// within the threshold, moved by the corner rule (EAFM), or created as it is.
    ///
    /// The corner rule applies when `corner` collects its decisions.
    pub(super) fn resolve(&self, c: u32, pt: DVec3, corner: Option<&mut Vec<CornerChoice>>) -> FanPoint {
        if let Some((q, _)) = self.nearest_within(c, pt, self.merge_radius) {
            return self.fan_node(q);
        }
        match corner {
            Some(corner) => self.corner_rule(c, pt, corner),
            None => FanPoint::new(pt),
        }
    }

    /// The EAFM corner rule for a point `pt` created at `c` with no front point within the
    /// merge threshold; see [`CornerChoice`].
    pub(super) fn corner_rule(&self, c: u32, pt: DVec3, corner: &mut Vec<CornerChoice>) -> FanPoint {
        let node = self.nodes[c as usize];
        let reach = CORNER_FRACTION * self.options.edge_length;
        let fpt = self.geometry.footprint(pt);
        // the nearest active pair: the front edge nearest to PT that does not touch C
        let mut pair: Option<(f64, f64, u32)> = None; // (distance, t, node of the edge's start)
        for m in self.nearby(fpt, reach + self.max_edge) {
            let nd = self.nodes[m as usize];
            if nd.front != node.front || m == c || m == node.prev {
                continue;
            }
            let (p, q) = (
                self.footprints[nd.point as usize],
                self.footprints[self.nodes[nd.next as usize].point as usize],
            );
            let d = q - p;
            let t = if d.length_squared() > 0.0 {
                (fpt - p).dot(d) / d.length_squared()
            } else {
                0.0
            };
            let dist = (p + d * t.clamp(0.0, 1.0) - fpt).length();
            if pair.is_none_or(|(bd, _, bm)| dist < bd || (dist == bd && m < bm)) {
                pair = Some((dist, t, m));
            }
        }
        let Some((_, t, m)) = pair.filter(|&(dist, _, _)| dist < reach) else {
            return FanPoint::new(pt); // not near a corner: the rule does not apply
        };
        let bisecting = t > 0.0 && t < 1.0;
        if let Some((u, _)) = self.nearest_within(c, pt, reach) {
            // cases 1 and 3: an unused active point (when PT does not bisect the pair, that
            // is the pair's nearer end) lies within reach: take it
            corner.push(CornerChoice::ActivePoint {
                point: self.nodes[u as usize].point,
                bisecting,
            });
            return self.fan_node(u);
        }
        if !bisecting {
            corner.push(CornerChoice::Kept);
            return FanPoint::new(pt);
        }
        // case 2: no active point near PT; the farther of PT and the pair's midpoint from
        // the nearest active point becomes NP
        let nd = self.nodes[m as usize];
        let (pa, pb) = (nd.point, self.nodes[nd.next as usize].point);
        let mid = 0.5 * (self.points[pa as usize] + self.points[pb as usize]);
        let clearance = |p: DVec3| {
            let p = self.geometry.footprint(p);
            self.nearby(p, 2.0 * self.options.edge_length + self.max_edge)
                .into_iter()
                .filter(|&x| self.nodes[x as usize].front == node.front && x != c)
                .map(|x| (self.footprints[self.nodes[x as usize].point as usize] - p).length())
                .fold(f64::INFINITY, f64::min)
        };
        if clearance(mid) > clearance(pt) && self.behind.contains_key(&(pa, pb)) {
            corner.push(CornerChoice::Midpoint(pa, pb));
            return FanPoint {
                position: mid,
                point: None,
                node: None,
                splits: Some(m),
            };
        }
        corner.push(CornerChoice::Kept);
        FanPoint::new(pt)
    }

    /// Drops repeated points from a fan `[B, …, A]` at `c`; `None` when what is left is not
    /// a fan (a point twice, or more than one merge with a non-neighbouring front point).
    pub(super) fn dedupe(&self, c: u32, fan: Vec<FanPoint>) -> Option<Vec<FanPoint>> {
        let node = self.nodes[c as usize];
        let mut out: Vec<FanPoint> = Vec::with_capacity(fan.len());
        for p in fan {
            if let (Some(x), Some(last)) = (p.point, out.last().and_then(|l| l.point)) {
                if x == last {
                    // keep the later one when it is A, so that the fan ends on A's node
                    if p.node == Some(node.prev) {
                        out.pop();
                    } else {
                        continue;
                    }
                }
            }
            out.push(p);
        }
        if out.len() < 2
            || out[0].node != Some(node.next)
            || out[out.len() - 1].node != Some(node.prev)
        {
            return None;
        }
        let mut ids: Vec<u32> = out.iter().filter_map(|p| p.point).collect();
        ids.push(node.point);
        ids.sort_unstable();
        if ids.windows(2).any(|w| w[0] == w[1]) {
            return None;
        }
        let inner_merges = out[1..out.len() - 1]
            .iter()
            .filter(|p| p.node.is_some() || p.splits.is_some())
            .count();
        if inner_merges > 1 {
            return None;
        }
        Some(out)
    }
}
