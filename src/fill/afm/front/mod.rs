//! The advancing front: its state (points, triangles, fronts, the heap of angles) and one
//! step at a time; the fans the rules build are in `fan.rs`, the checks of a step in
//! `checks.rs`.

mod checks;
mod fan;

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::hash::BuildHasherDefault;

use glam::DVec3;

use super::geometry::{FrontGeometry, TangentFrame};
use super::grid::{CellHasher, Grid};
use super::rules::{front_step_rule, Applied, CornerChoice, FrontOptions, FrontRule, StepReport, MERGE_FRACTION};
use crate::patch::Declined;

/// One vertex occurrence on a front (a point can be on two fronts after a split).
#[derive(Debug, Clone, Copy)]
struct Node {
    point: u32,
    prev: u32,
    next: u32,
    /// Id of the front loop the node is on.
    front: u32,
    /// Bumped whenever the node's angle may have changed (lazy heap invalidation).
    version: u32,
    alive: bool,
}

/// Heap entry: a node and its angle when pushed.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    angle: f64,
    node: u32,
    version: u32,
}

impl PartialEq for Candidate {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Candidate {}
impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Candidate {
    /// Smallest angle first (the heap is a max-heap), ties by node id for determinism.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .angle
            .total_cmp(&self.angle)
            .then_with(|| other.node.cmp(&self.node))
    }
}

/// A point of a candidate fan: an existing front node or a position to create.
#[derive(Debug, Clone, Copy)]
struct FanPoint {
    position: DVec3,
    /// Point id when the point exists.
    point: Option<u32>,
    /// Front node when the point exists on C's front.
    node: Option<u32>,
    /// Front edge `(node, next)` to split at this point (EAFM midpoint).
    splits: Option<u32>,
}

impl FanPoint {
    fn existing(node: u32, point: u32, position: DVec3) -> FanPoint {
        FanPoint {
            position,
            point: Some(point),
            node: Some(node),
            splits: None,
        }
    }
    fn new(position: DVec3) -> FanPoint {
        FanPoint {
            position,
            point: None,
            node: None,
            splits: None,
        }
    }
}

/// A patch whose area exceeds this many times the largest area its loop can enclose
/// in a plane is growing away from the hole, and is declined.
const RUNAWAY_AREA_FACTOR: f64 = 4.0;
/// Grid cell size, in edge lengths (or the longest loop edge, if longer).
const GRID_CELL_EDGES: f64 = 4.0;
/// Smallest angle of a triangle the front may create (degrees); flatter ones count as
/// degenerate.
const MIN_TRIANGLE_ANGLE_DEGREES: f64 = 0.5;
/// Most triangles a front may create, whatever the hole.
const MAX_TRIANGLES: usize = 20_000_000;
/// How many existing front points the bridge fallback tries.
const BRIDGE_CANDIDATES: usize = 24;
/// Largest front measured in its own plane: the tangent plane of a vertex on a front of
/// at most this many vertices tilts towards the front's Newell normal (by its roundness),
/// so that a front closing on a curved surface is not measured in planes inherited from
/// far away and does not turn inside out.
pub const SMALL_FRONT: usize = 16;
/// Reach of the corner rule around a new point, as a fraction of the edge length.
pub const CORNER_FRACTION: f64 = 0.5;

/// The advancing front over a geometry `G`: the rules, the merge threshold, the corner
/// rule, the front splitting and the safety checks, independent of where the points live.
///
/// Points `0..n` are the initial loop, in order, with the region to fill on the left of
/// each edge seen from the normals; new points follow. Triangles follow the loop order.
///
/// ```
/// use glam::DVec3;
/// use holefill::fill::afm::{AdvancingFront, FrontOptions, PlanarGeometry};
/// let square = vec![DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0),
///                   DVec3::new(1.0, 1.0, 0.0), DVec3::new(0.0, 1.0, 0.0)];
/// let normals = vec![DVec3::Z; 4];
/// let options = FrontOptions { edge_length: 1.0, corner_enhancement: false };
/// let front = AdvancingFront::new(PlanarGeometry { counter_clockwise: true }, square, normals, 1.0, options).unwrap();
/// let (points, triangles) = front.run().unwrap();
/// // each 90° corner gets two triangles around one new point, which merge into a centre
/// assert_eq!(points.len(), 5);
/// assert_eq!(triangles.len(), 4);
/// assert!(points[4].abs_diff_eq(DVec3::new(0.5, 0.5, 0.0), 0.3));
/// ```
#[derive(Debug)]
pub struct AdvancingFront<G: FrontGeometry> {
    geometry: G,
    options: FrontOptions,
    merge_radius: f64,
    points: Vec<DVec3>,
    normals: Vec<DVec3>,
    /// [`FrontGeometry::footprint`] of each point.
    footprints: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    /// For each front edge created by the patch, keyed `(from, to)` by point ids, the
    /// triangle behind it (the one holding `to → from`).
    behind: HashMap<(u32, u32), u32, BuildHasherDefault<CellHasher>>,
    nodes: Vec<Node>,
    /// Live node count of each front id.
    front_sizes: Vec<usize>,
    live_nodes: usize,
    heap: BinaryHeap<Candidate>,
    /// Nodes whose every option was invalid, with the version they failed at.
    blocked: Vec<(u32, u32)>,
    progress_since_retry: bool,
    grid: Grid,
    /// Longest front edge so far: the reach of an edge query.
    max_edge: f64,
    max_triangles: usize,
    /// Area of the triangles so far, and the most a fill of this loop can need: a front
    /// that grows beyond it is running away from the hole.
    area: f64,
    max_area: f64,
    attempts: usize,
    max_attempts: usize,
}

impl<G: FrontGeometry> AdvancingFront<G> {
    /// A front over the closed loop `points` (at least three) with unit `normals` per
    /// point; `area` is an estimate of the area to fill (it bounds the work).
    pub fn new(
        geometry: G,
        points: Vec<DVec3>,
        normals: Vec<DVec3>,
        area: f64,
        options: FrontOptions,
    ) -> Result<AdvancingFront<G>, Declined> {
        let n = points.len();
        if n < 3 {
            return Err(Declined::new(format!(
                "a loop of {n} vertices is not a hole"
            )));
        }
        if normals.len() != n {
            return Err(Declined::new("one normal per loop point is needed"));
        }
        if n >= (u32::MAX / 4) as usize {
            return Err(Declined::new(format!(
                "a loop of {n} vertices exceeds the index range"
            )));
        }
        if !points.iter().chain(normals.iter()).all(|p| p.is_finite()) {
            return Err(Declined::new(
                "the loop has a non-finite coordinate or normal",
            ));
        }
        let l = options.edge_length;
        if !(l.is_finite() && l > 0.0) {
            return Err(Declined::new(format!(
                "edge length {l} is not a positive number"
            )));
        }
        let mut max_edge = 0.0f64;
        let mut perimeter = 0.0;
        for i in 0..n {
            let e = (points[(i + 1) % n] - points[i]).length();
            max_edge = max_edge.max(e);
            perimeter += e;
        }
        // Work bound: the largest area the loop can enclose (isoperimetric), twice over for
        // curvature, in triangles of the target size, with room for the fallbacks.
        let area_bound = area
            .abs()
            .max(perimeter * perimeter / (4.0 * std::f64::consts::PI));
        let estimate = 8.0 * area_bound / (0.433 * l * l) + 4.0 * n as f64 + 64.0;
        if estimate.is_nan() || estimate >= MAX_TRIANGLES as f64 {
            return Err(Declined::new(format!(
                "filling needs about {estimate:.0} triangles at edge length {l:e} (limit {MAX_TRIANGLES})"
            )));
        }
        let max_triangles = estimate as usize;
        let footprints = points.iter().map(|&p| geometry.footprint(p)).collect();
        let mut front = AdvancingFront {
            geometry,
            options,
            merge_radius: MERGE_FRACTION * l,
            points,
            normals,
            footprints,
            triangles: Vec::new(),
            behind: HashMap::default(),
            nodes: Vec::with_capacity(2 * n),
            front_sizes: vec![n],
            live_nodes: n,
            heap: BinaryHeap::new(),
            blocked: Vec::new(),
            progress_since_retry: true,
            // cells of a few edge lengths: a query then meets a handful of cells
            grid: Grid::new(GRID_CELL_EDGES * l.max(max_edge)),
            max_edge,
            max_triangles,
            area: 0.0,
            max_area: RUNAWAY_AREA_FACTOR * area_bound,
            attempts: 0,
            max_attempts: 8 * max_triangles + 16 * n,
        };
        for i in 0..n as u32 {
            let prev = if i == 0 { n as u32 - 1 } else { i - 1 };
            let next = if i as usize + 1 == n { 0 } else { i + 1 };
            front.nodes.push(Node {
                point: i,
                prev,
                next,
                front: 0,
                version: 0,
                alive: true,
            });
            front.grid.insert(i, front.footprints[i as usize]);
        }
        for i in 0..n as u32 {
            front.push(i);
        }
        Ok(front)
    }

    /// All points so far: the loop, then the created ones.
    pub fn points(&self) -> &[DVec3] {
        &self.points
    }
    /// All triangles so far.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// Whether every front has closed.
    pub fn is_closed(&self) -> bool {
        self.live_nodes == 0
    }
    /// The points of the live fronts, each front in order from its smallest node.
    pub fn fronts(&self) -> Vec<Vec<u32>> {
        let mut seen = vec![false; self.nodes.len()];
        let mut out = Vec::new();
        for start in 0..self.nodes.len() {
            if seen[start] || !self.nodes[start].alive {
                continue;
            }
            let mut lp = Vec::new();
            let mut n = start;
            while !seen[n] && lp.len() <= self.nodes.len() {
                seen[n] = true;
                lp.push(self.nodes[n].point);
                n = self.nodes[n].next as usize;
            }
            out.push(lp);
        }
        out
    }

    /// Runs the front until it closes; the points and triangles of the fill.
    pub fn run(mut self) -> Result<(Vec<DVec3>, Vec<[u32; 3]>), Declined> {
        while self.step()?.is_some() {}
        Ok((self.points, self.triangles))
    }

    /// Advances the front at its smallest-angle vertex that admits a valid step; `None`
    /// once every front has closed.
    pub fn step(&mut self) -> Result<Option<StepReport>, Declined> {
        loop {
            if self.live_nodes == 0 {
                return Ok(None);
            }
            let Some(candidate) = self.heap.pop() else {
                if self.blocked.is_empty() || !self.progress_since_retry {
                    return Err(Declined::new(format!(
                        "the advancing front got stuck with {} front vertices left",
                        self.live_nodes
                    )));
                }
                self.progress_since_retry = false;
                for (node, version) in std::mem::take(&mut self.blocked) {
                    let nd = self.nodes[node as usize];
                    if nd.alive && nd.version == version {
                        let angle = self.angle_at(node);
                        self.heap.push(Candidate {
                            angle,
                            node,
                            version,
                        });
                    }
                }
                continue;
            };
            let node = self.nodes[candidate.node as usize];
            if !node.alive || node.version != candidate.version {
                continue;
            }
            self.attempts += 1;
            if self.attempts > self.max_attempts || self.triangles.len() > self.max_triangles {
                return Err(Declined::new(format!(
                    "the advancing front did not close within {} triangles",
                    self.max_triangles
                )));
            }
            if self.area > self.max_area {
                return Err(Declined::new(format!(
                    "the advancing front grows away from the hole (patch area {:.3e}, at most {:.3e} expected)",
                    self.area, self.max_area
                )));
            }
            match self.advance(candidate.node)? {
                Some(report) => {
                    self.progress_since_retry = true;
                    return Ok(Some(report));
                }
                None => self.blocked.push((candidate.node, node.version)),
            }
        }
    }

    /// Re-queues node `n` with its current angle.
    fn push(&mut self, n: u32) {
        let node = &mut self.nodes[n as usize];
        node.version = node.version.wrapping_add(1);
        let version = node.version;
        let angle = self.angle_at(n);
        self.heap.push(Candidate {
            angle,
            node: n,
            version,
        });
    }

    /// The tangent frame at node `n`: its point's normal estimate, tilted towards the
    /// normal of its front when that front is small (see [`SMALL_FRONT`]).
    fn frame_at(&self, n: u32) -> TangentFrame {
        let nd = self.nodes[n as usize];
        let own = self.normals[nd.point as usize];
        let size = self.front_sizes[nd.front as usize];
        let mut normal = own;
        if size <= SMALL_FRONT {
            let first = self.position_of_node(n);
            let (mut newell, mut perimeter) = (DVec3::ZERO, 0.0);
            let (mut m, mut p) = (n, first);
            for _ in 0..size {
                m = self.nodes[m as usize].next;
                let q = self.position_of_node(m);
                newell += (p - first).cross(q - first);
                perimeter += (q - p).length();
                p = q;
            }
            // how round the front is: 1 for a circle, towards 0 for a sliver
            let roundness = if perimeter > 0.0 {
                (std::f64::consts::TAU * newell.length() / (perimeter * perimeter)).min(1.0)
            } else {
                0.0
            };
            if let Some(w) = newell.try_normalize().filter(|w| w.dot(own) > 0.0) {
                normal = own + 2.0 * roundness * w;
            }
        }
        self.geometry
            .tangent_frame(self.points[nd.point as usize], normal)
    }

    /// Interior angle at node `n` in `[0, 2π)`: from the edge to `next` counter-clockwise
    /// to the edge to `prev`, in the tangent plane.
    fn angle_at(&self, n: u32) -> f64 {
        let node = self.nodes[n as usize];
        let frame = self.frame_at(n);
        let e1 = frame.project(self.points[self.nodes[node.next as usize].point as usize]);
        let e2 = frame.project(self.points[self.nodes[node.prev as usize].point as usize]);
        let a = e1.perp_dot(e2).atan2(e1.dot(e2));
        if a < 0.0 {
            a + std::f64::consts::TAU
        } else {
            a
        }
    }

    /// One step at node `c`, or `None` when no option is valid there now.
    fn advance(&mut self, c: u32) -> Result<Option<StepReport>, Declined> {
        let node = self.nodes[c as usize];
        let angle = self.angle_at(c);
        let rule = front_step_rule(angle);
        if self.front_sizes[node.front as usize] <= 3 {
            // a front of three vertices is its own final triangle
            let triangles = self.close_if_small(c)?;
            return Ok(Some(StepReport {
                vertex: node.point,
                angle,
                rule,
                applied: Applied::Close,
                new_points: Vec::new(),
                merged: Vec::new(),
                corner: Vec::new(),
                triangles,
                split: false,
            }));
        }
        let frame = self.frame_at(c);
        let mut rules = vec![rule];
        if rule == FrontRule::ThreeTriangles {
            rules.push(FrontRule::TwoTriangles);
        }
        if rule != FrontRule::OneTriangle && angle < std::f64::consts::PI {
            rules.push(FrontRule::OneTriangle);
        }
        for &r in &rules {
            // with EAFM, the corner rule's points first, then the plain AFM points
            for use_corner in [true, false] {
                if use_corner && !self.options.corner_enhancement {
                    continue;
                }
                let mut corner = Vec::new();
                let fan = self.rule_fan(c, &frame, angle, r, use_corner.then_some(&mut corner));
                let moved = corner.iter().any(|choice| *choice != CornerChoice::Kept);
                if let Some(fan) = fan.filter(|fan| self.fan_is_valid(c, &frame, fan)) {
                    let report =
                        self.apply(c, &frame, &fan, angle, rule, Applied::Rule(r), corner)?;
                    return Ok(Some(report));
                }
                if use_corner && !moved {
                    break; // the plain fan is the same one
                }
            }
        }
        if let Some(fan) = self.bridge_fan(c, &frame) {
            let report = self.apply(c, &frame, &fan, angle, rule, Applied::Bridge, Vec::new())?;
            return Ok(Some(report));
        }
        let ear = [self.fan_node(node.next), self.fan_node(node.prev)];
        if self.fan_is_valid_as(c, &frame, &ear, false) {
            let report = self.apply(c, &frame, &ear, angle, rule, Applied::Ear, Vec::new())?;
            return Ok(Some(report));
        }
        Ok(None)
    }

    /// Builds the fan `[B, …, A]` at `c` (already checked) and updates the fronts.
    #[allow(clippy::too_many_arguments)]
    fn apply(
        &mut self,
        c: u32,
        frame: &TangentFrame,
        fan: &[FanPoint],
        angle: f64,
        rule: FrontRule,
        applied: Applied,
        corner: Vec<CornerChoice>,
    ) -> Result<StepReport, Declined> {
        let mut fan = fan.to_vec();
        let mut new_points = Vec::new();
        let mut affected = Vec::new();
        for f in fan.iter_mut() {
            if let Some(e) = f.splits {
                let n = self.split_edge(e, f.position)?;
                *f = self.fan_node(n);
                new_points.push(f.point.unwrap_or(u32::MAX));
                affected.extend([e, self.nodes[n as usize].next]);
            }
        }
        let fan = &fan[..];
        let node = self.nodes[c as usize];
        let (a, b, front) = (node.prev, node.next, node.front);
        let front_direction = self.position_of_node(b) - self.position_of_node(a);
        let k = fan.len() - 1;
        let mut merged = Vec::new();
        let mut ids = Vec::with_capacity(fan.len());
        for f in fan {
            let id = match f.point {
                Some(p) => p,
                None => {
                    let id = self.points.len() as u32;
                    self.points.push(f.position);
                    self.footprints.push(self.geometry.footprint(f.position));
                    self.normals.push(self.geometry.new_point_normal(frame, front_direction));
                    new_points.push(id);
                    id
                }
            };
            ids.push(id);
        }
        self.behind
            .remove(&(self.nodes[a as usize].point, node.point));
        self.behind
            .remove(&(node.point, self.nodes[b as usize].point));
        for i in 0..k {
            let t = self.triangles.len() as u32;
            self.triangles.push([node.point, ids[i], ids[i + 1]]);
            self.behind.insert((ids[i + 1], ids[i]), t);
            let (p, q, r) = (
                self.points[node.point as usize],
                self.points[ids[i] as usize],
                self.points[ids[i + 1] as usize],
            );
            self.area += 0.5 * (q - p).cross(r - p).length();
            let e = (self.points[ids[i + 1] as usize] - self.points[ids[i] as usize]).length();
            self.max_edge = self.max_edge.max(e);
        }
        self.kill(c);
        affected.extend([a, b]);
        let mut merges = Vec::new();
        let mut prev = a;
        for i in (1..k).rev() {
            let n = self.nodes.len() as u32;
            self.nodes.push(Node {
                point: ids[i],
                prev,
                next: b,
                front,
                version: 0,
                alive: true,
            });
            self.nodes[prev as usize].next = n;
            self.grid.insert(n, self.footprints[ids[i] as usize]);
            self.live_nodes += 1;
            self.front_sizes[front as usize] += 1;
            if let Some(q) = fan[i].node {
                merges.push((q, n));
                if !new_points.contains(&ids[i]) {
                    merged.push(ids[i]);
                }
            }
            affected.push(n);
            prev = n;
        }
        self.nodes[prev as usize].next = b;
        self.nodes[b as usize].prev = prev;
        let split = !merges.is_empty();
        for (q, n) in merges {
            // the merged point now has two nodes: swapping their successors cuts the front
            let (qn, nn) = (self.nodes[q as usize].next, self.nodes[n as usize].next);
            self.nodes[q as usize].next = nn;
            self.nodes[nn as usize].prev = q;
            self.nodes[n as usize].next = qn;
            self.nodes[qn as usize].prev = n;
            self.relabel_smaller(q, n)?;
            affected.push(q);
        }
        let mut triangles = k;
        for &n in &affected {
            if self.nodes[n as usize].alive {
                triangles += self.close_if_small(n)?;
            }
        }
        for &n in &affected {
            if self.nodes[n as usize].alive {
                self.push(n);
            }
        }
        Ok(StepReport {
            vertex: node.point,
            angle,
            rule,
            applied,
            new_points,
            merged,
            corner,
            triangles,
            split,
        })
    }

    /// Inserts a new point at `position` (on the edge) into the front edge that starts at
    /// node `e`, splitting the patch triangle behind the edge in two; the new node.
    fn split_edge(&mut self, e: u32, position: DVec3) -> Result<u32, Declined> {
        let nd = self.nodes[e as usize];
        let (pa, pb) = (nd.point, self.nodes[nd.next as usize].point);
        let Some(t) = self.behind.remove(&(pa, pb)) else {
            return Err(Declined::new(
                "internal error: split of an edge without a patch triangle",
            ));
        };
        let tri = self.triangles[t as usize];
        let Some(j) = (0..3).find(|&j| tri[j] == pb && tri[(j + 1) % 3] == pa) else {
            return Err(Declined::new(
                "internal error: patch triangle does not hold its front edge",
            ));
        };
        let x = tri[(j + 2) % 3];
        let m = self.points.len() as u32;
        self.points.push(position);
        self.footprints.push(self.geometry.footprint(position));
        let normal = self.normals[pa as usize] + self.normals[pb as usize];
        self.normals
            .push(normal.try_normalize().unwrap_or(self.normals[pa as usize]));
        let u = self.triangles.len() as u32;
        self.triangles[t as usize] = [pb, m, x];
        self.triangles.push([m, pa, x]);
        if self.behind.get(&(x, pa)) == Some(&t) {
            self.behind.insert((x, pa), u);
        }
        self.behind.insert((pa, m), u);
        self.behind.insert((m, pb), t);
        let n = self.nodes.len() as u32;
        self.nodes.push(Node {
            point: m,
            prev: e,
            next: nd.next,
            front: nd.front,
            version: 0,
            alive: true,
        });
        self.nodes[nd.next as usize].prev = n;
        self.nodes[e as usize].next = n;
        self.grid.insert(n, self.footprints[m as usize]);
        self.live_nodes += 1;
        self.front_sizes[nd.front as usize] += 1;
        Ok(n)
    }

    /// After a cut, `x` and `y` lie on two loops that still share a front id: gives the
    /// shorter loop a new id, walking both in step so the cost is that of the shorter.
    fn relabel_smaller(&mut self, x: u32, y: u32) -> Result<(), Declined> {
        let old = self.nodes[x as usize].front as usize;
        let total = self.front_sizes[old];
        let (mut px, mut py) = (self.nodes[x as usize].next, self.nodes[y as usize].next);
        let mut count = 1usize;
        let small = loop {
            if px == x {
                break x;
            }
            if py == y {
                break y;
            }
            if count > total {
                return Err(Declined::new("internal error: a front loop does not close"));
            }
            px = self.nodes[px as usize].next;
            py = self.nodes[py as usize].next;
            count += 1;
        };
        let id = self.front_sizes.len() as u32;
        self.front_sizes.push(count);
        self.front_sizes[old] = total.saturating_sub(count);
        let mut n = small;
        for _ in 0..count {
            self.nodes[n as usize].front = id;
            n = self.nodes[n as usize].next;
        }
        Ok(())
    }

    /// Closes the front of node `n` when it is down to two edges (they cancel) or three
    /// (its final triangle); the number of triangles added.
    fn close_if_small(&mut self, n: u32) -> Result<usize, Declined> {
        let size = self.front_sizes[self.nodes[n as usize].front as usize];
        if size > 3 {
            return Ok(0);
        }
        let y = self.nodes[n as usize].next;
        let z = self.nodes[y as usize].next;
        if size == 3 {
            let (p, q, r) = (
                self.nodes[n as usize].point,
                self.nodes[y as usize].point,
                self.nodes[z as usize].point,
            );
            let corner = |p: u32| (self.points[p as usize], self.normals[p as usize]);
            if self.closing_folds([corner(p), corner(q), corner(r)], false) {
                return Err(Declined::new(
                    "the last triangle of a front would fold over",
                ));
            }
            self.triangles.push([p, q, r]);
            self.kill(z);
        }
        if size >= 2 {
            self.kill(y);
        }
        self.kill(n);
        Ok(usize::from(size == 3))
    }

    fn kill(&mut self, n: u32) {
        let nd = self.nodes[n as usize];
        if nd.alive {
            self.nodes[n as usize].alive = false;
            self.grid.remove(n, self.footprints[nd.point as usize]);
            self.live_nodes -= 1;
            let size = &mut self.front_sizes[nd.front as usize];
            *size = size.saturating_sub(1);
        }
    }
}
