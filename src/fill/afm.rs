//! Advancing front mesh (AFM) hole filling and its corner enhancement (EAFM).
//!
//! The front starts as the hole's loop and advances inwards: the front vertex with the
//! smallest interior angle θ is treated first, with the rules of
//!
//! - W. Zhao, S. Gao, H. Lin, *A robust hole-filling algorithm for triangular mesh*, The
//!   Visual Computer 23 (2007) 987–997 — the advancing front mesh with its angle rules:
//!   θ ≤ 75° closes the gap with one triangle, 75° < θ < 135° adds one point and two
//!   triangles, θ ≥ 135° adds two points and three triangles; a new point closer than a
//!   threshold to a front point is merged into it;
//! - N. Awang, R. W. Rahmat, P. S. Sulaiman, A. Jaafar, S. B. Ng, *Filling simple holes of
//!   triangular mesh by using Enhanced Advancing Front Mesh (EAFM) method*, International
//!   Journal of Engineering & Technology 7 (2.15) (2018) 81–85 — the corner enhancement: a
//!   new point PT near a corner that is beyond the threshold of every active point is
//!   compared with the midpoint of the nearest active pair, and an unused active point is
//!   taken when one is near; see [`CornerChoice`] for the concrete rule used here.
//!
//! The rules are written once, in [`AdvancingFront`], over a small [`FrontGeometry`] trait;
//! [`SurfaceGeometry`] places points in the local tangent plane of a mesh and
//! [`PlanarGeometry`] in the plane z = 0. [`advancing_front`] fills a mesh hole and
//! [`advancing_front_planar`] a 2-D polygon.
//!
//! Each step is one fan of triangles around the chosen vertex C: `[C, B, new or merged
//! points…, A]` for C's front neighbours A → C → B. A merged point that is not a
//! neighbour of C splits the front in two, and both fronts advance; a front of three
//! vertices becomes its final triangle. A binary heap keyed by angle with lazy
//! invalidation picks the vertex and a hash grid over the front answers proximity
//! queries, so a loop of h edges costs about O(h log h) per ring of the patch.
//!
//! Safety: every step is checked before it is applied, in the geometry's check plane
//! ([`FrontGeometry::check_frame`]): each triangle is counter-clockwise and not degenerate
//! (and does not fold against the local front normal), the fan sweeps C's interior angle
//! once and stays inside the front's angle at every existing point it uses, no new edge
//! crosses a front edge, no front point lies inside a new triangle, and a front of three
//! vertices the step would leave has a valid final triangle. A step that fails falls back
//! to the next smaller rule, then to a bridge to another front point, then to an ear
//! ([`Applied`]). A front that gets stuck, runs away from the hole (more area than the
//! loop can enclose, several times over) or exceeds a triangle bound derived from the
//! hole's area is reported as [`Declined`] instead of giving a bad patch; no input hangs.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::hash::{BuildHasherDefault, Hasher};

use glam::{DVec2, DVec3};

use crate::patch::{Declined, Patch};
use crate::geometry::{is_simple_polygon, segments_intersect};
use crate::holes::Hole;
use crate::mesh::HalfEdgeMesh;

/// Largest interior angle, in degrees, that the front closes with one triangle.
pub const ONE_TRIANGLE_MAX_DEGREES: f64 = 75.0;
/// Smallest interior angle, in degrees, that gets three triangles and two new points.
pub const THREE_TRIANGLES_MIN_DEGREES: f64 = 135.0;
/// A new point closer than this fraction of the edge length to a front point merges into it.
pub const MERGE_FRACTION: f64 = 0.25;

/// What the AFM does at a front vertex, by its interior angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FrontRule {
    /// θ ≤ 75°: connect the two neighbours; one triangle, no new point.
    OneTriangle,
    /// 75° < θ < 135°: one new point on the bisector; two triangles.
    TwoTriangles,
    /// θ ≥ 135°: two new points on the trisectors; three triangles.
    ThreeTriangles,
}

impl FrontRule {
    /// Number of points the rule creates.
    pub fn new_points(self) -> usize {
        match self {
            FrontRule::OneTriangle => 0,
            FrontRule::TwoTriangles => 1,
            FrontRule::ThreeTriangles => 2,
        }
    }
    /// Number of triangles the rule creates.
    pub fn triangles(self) -> usize {
        self.new_points() + 1
    }
}

/// The AFM rule for a front vertex with interior angle `theta` (radians).
///
/// ```
/// use holefill::fill::afm::{front_step_rule, FrontRule};
/// assert_eq!(front_step_rule(60f64.to_radians()), FrontRule::OneTriangle);
/// assert_eq!(front_step_rule(100f64.to_radians()), FrontRule::TwoTriangles);
/// assert_eq!(front_step_rule(150f64.to_radians()), FrontRule::ThreeTriangles);
/// ```
pub fn front_step_rule(theta: f64) -> FrontRule {
    let degrees = theta.to_degrees();
    if degrees <= ONE_TRIANGLE_MAX_DEGREES {
        FrontRule::OneTriangle
    } else if degrees < THREE_TRIANGLES_MIN_DEGREES {
        FrontRule::TwoTriangles
    } else {
        FrontRule::ThreeTriangles
    }
}

/// An orthonormal frame of a tangent plane: `u × v = normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentFrame {
    pub origin: DVec3,
    pub u: DVec3,
    pub v: DVec3,
    pub normal: DVec3,
}

impl TangentFrame {
    /// The frame at `origin` with unit `normal` and any tangent basis.
    pub fn from_normal(origin: DVec3, normal: DVec3) -> TangentFrame {
        let u = normal.any_orthonormal_vector();
        TangentFrame {
            origin,
            u,
            v: normal.cross(u),
            normal,
        }
    }
    /// Coordinates of `p` projected on the plane.
    #[inline]
    pub fn project(&self, p: DVec3) -> DVec2 {
        let d = p - self.origin;
        DVec2::new(d.dot(self.u), d.dot(self.v))
    }
}

/// The geometry the front advances on: where the tangent plane of a front point is, and
/// where a point given in that plane ends up.
///
/// The front rules only ever measure angles and place points in a tangent plane, so a
/// geometry is two functions. [`SurfaceGeometry`] and [`PlanarGeometry`] are the two in use.
pub trait FrontGeometry {
    /// The tangent frame at a front point `origin` whose estimated unit normal is `normal`
    /// (the side the patch faces).
    fn tangent_frame(&self, origin: DVec3, normal: DVec3) -> TangentFrame;
    /// The point at tangent-plane coordinates `uv` of `frame`, placed on the geometry.
    fn lift(&self, frame: &TangentFrame, uv: DVec2) -> DVec3;
    /// The normal estimate of a point created in `frame` by a step at a front vertex whose
    /// front runs along `front_direction` there (from its predecessor to its successor).
    fn new_point_normal(&self, frame: &TangentFrame, front_direction: DVec3) -> DVec3;
    /// Where a point stands for proximity (the grid, merging, the corner rule): the point
    /// itself, or its projection where the patch must be a graph over a plane.
    fn footprint(&self, p: DVec3) -> DVec3 {
        p
    }
    /// The frame a step's triangles are checked in (shape, crossings, containment), given
    /// the step's tangent frame: that frame itself unless the patch must be a graph over
    /// a plane.
    fn check_frame(&self, frame: &TangentFrame) -> TangentFrame {
        *frame
    }
}

/// A surface around a mesh hole: the tangent plane of a point is the plane through it
/// perpendicular to its normal estimate, and new points stay in that plane (the fairing
/// stage moves them later).
///
/// A new point's normal is that of the plane it was created in, turned halfway towards
/// the hole's plane: each ring of the patch leans less than the one before, so that on a
/// curved surface the patch flattens towards the hole's plane and closes, instead of
/// curling into a cone whose front turns inside out.
///
/// The plane is turned to as seen from the side the front faces there
/// ([`SurfaceGeometry::plane_normal_seen_from`]): where a loop that does not project onto
/// its plane winds backwards around the hole's normal (over a ridge, around an ear), the
/// front sees the hole's inside on its left from below the plane, and turning it towards
/// the normal above would make its rings curl over into a U-turn and then grow away from
/// the hole as a flat sheet, taking the outside for the inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceGeometry {
    /// The hole's unit normal: the fallback for degenerate estimates and, up to its sign,
    /// the direction new points' normals lean to.
    pub hole_normal: DVec3,
    /// The hole's centre (the loop's centroid), which the front winds around, for a loop
    /// that does not project onto the hole's plane without overlap; `None` for one that
    /// does, which winds forwards around the hole's normal everywhere.
    pub hole_centre: Option<DVec3>,
    /// When set, the patch must be a graph over this plane (the hole's plane, for a loop
    /// that projects onto it without overlap): steps are checked, and points compared, in
    /// its projection, so that parts of the front at different heights cannot pass over
    /// one another unseen. A valid triangulation of the projection cannot intersect itself.
    pub graph_plane: Option<TangentFrame>,
}

impl SurfaceGeometry {
    /// The hole's normal, or its opposite where the front at `origin`, running along
    /// `direction`, winds backwards (clockwise) around it about the hole's centre: the
    /// normal of the hole's plane seen from the side where that part of the front has the
    /// hole's inside on its left.
    pub fn plane_normal_seen_from(&self, origin: DVec3, direction: DVec3) -> DVec3 {
        let backwards = self
            .hole_centre
            .is_some_and(|c| self.hole_normal.cross(direction).dot(c - origin) < 0.0);
        if backwards {
            -self.hole_normal
        } else {
            self.hole_normal
        }
    }
}

impl FrontGeometry for SurfaceGeometry {
    fn tangent_frame(&self, origin: DVec3, normal: DVec3) -> TangentFrame {
        let n = normal
            .try_normalize()
            .or_else(|| self.hole_normal.try_normalize())
            .unwrap_or(DVec3::Z);
        TangentFrame::from_normal(origin, n)
    }
    fn lift(&self, frame: &TangentFrame, uv: DVec2) -> DVec3 {
        frame.origin + frame.u * uv.x + frame.v * uv.y
    }
    fn new_point_normal(&self, frame: &TangentFrame, front_direction: DVec3) -> DVec3 {
        let towards = self.plane_normal_seen_from(frame.origin, front_direction);
        (frame.normal + towards)
            .try_normalize()
            .unwrap_or(frame.normal)
    }
    fn footprint(&self, p: DVec3) -> DVec3 {
        match &self.graph_plane {
            Some(plane) => p - plane.normal * (p - plane.origin).dot(plane.normal),
            None => p,
        }
    }
    fn check_frame(&self, frame: &TangentFrame) -> TangentFrame {
        match &self.graph_plane {
            Some(plane) => TangentFrame {
                origin: frame.origin,
                ..*plane
            },
            None => *frame,
        }
    }
}

/// The plane z = 0, seen from +Z (`counter_clockwise`) or from −Z: every tangent plane is
/// the plane itself and every point stays in it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlanarGeometry {
    /// Whether the front winds counter-clockwise seen from +Z (the patch faces +Z).
    pub counter_clockwise: bool,
}

impl FrontGeometry for PlanarGeometry {
    fn tangent_frame(&self, origin: DVec3, _normal: DVec3) -> TangentFrame {
        if self.counter_clockwise {
            TangentFrame {
                origin,
                u: DVec3::X,
                v: DVec3::Y,
                normal: DVec3::Z,
            }
        } else {
            TangentFrame {
                origin,
                u: DVec3::Y,
                v: DVec3::X,
                normal: DVec3::NEG_Z,
            }
        }
    }
    fn lift(&self, frame: &TangentFrame, uv: DVec2) -> DVec3 {
        let p = frame.origin + frame.u * uv.x + frame.v * uv.y;
        DVec3::new(p.x, p.y, 0.0)
    }
    fn new_point_normal(&self, frame: &TangentFrame, _front_direction: DVec3) -> DVec3 {
        frame.normal
    }
}

/// Parameters of an [`AdvancingFront`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontOptions {
    /// Target edge length L: new points lie at this distance from the vertex they grow
    /// from, and the merge threshold is `MERGE_FRACTION · L`.
    pub edge_length: f64,
    /// Apply the EAFM corner rule ([`CornerChoice`]) to the points the AFM rules create.
    pub corner_enhancement: bool,
}

/// How a step was built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Applied {
    /// The rule selected by the angle, or a smaller one when its triangles were invalid.
    Rule(FrontRule),
    /// Every rule was invalid; the vertex was connected to another point of its front
    /// (two triangles through that point, splitting the front).
    Bridge,
    /// Every rule and bridge was invalid; the vertex was closed with one triangle checked
    /// only in the check plane and without the smallest-angle limit (a simple polygon
    /// always has such an ear, so a front that stays simple in that plane can advance).
    Ear,
    /// A front of three vertices became its final triangle.
    Close,
}

/// What the EAFM corner rule decided for one point created by an AFM rule.
///
/// The rule as implemented here. Let PT be a point an AFM rule creates at vertex C, L the
/// edge length, r = ¼ L the merge threshold and ρ = ½ L ([`CORNER_FRACTION`]) the corner
/// reach; the *active points* are the vertices of C's front (points not yet surrounded by
/// triangles, so still usable). The rule applies only where AFM would create PT as it is
/// (no active point within r of PT) and PT lies **near a corner**, defined as: some front
/// edge that does not touch C passes within ρ of PT. Away from corners the nearest such
/// edge is about L from PT or farther; it comes this close where the front turns back
/// towards C — a sharp corner of the hole, a notch, or two parts of the front meeting —
/// which is where plain AFM leaves a point stranded half an edge from the front (a sliver
/// wedge later) or has to fall back to a single triangle across the gap. The nearest such
/// edge is the *nearest active pair* (A, B) and M its midpoint; PT *bisects* the pair when
/// its foot on the line AB falls strictly inside the segment.
///
/// 1. PT bisects (A, B) and an unused active point (any vertex of C's front but C) lies
///    within ρ of PT: the nearest one is taken instead of PT
///    ([`CornerChoice::ActivePoint`] with `bisecting`).
/// 2. PT bisects (A, B) and no active point lies within ρ of PT: of PT and M, the one
///    farther from its nearest active point becomes NP. M is inserted into the edge,
///    splitting the patch triangle behind it ([`CornerChoice::Midpoint`]); an edge of the
///    hole's own loop is never split, so there PT stays ([`CornerChoice::Kept`]).
/// 3. PT does not bisect (A, B): its nearest point on the pair is an end, which (or any
///    nearer active point) is taken when within ρ ([`CornerChoice::ActivePoint`] without
///    `bisecting`), else PT stays ([`CornerChoice::Kept`]).
///
/// A step built from the rule's points passes the same checks as any other; when it fails
/// them, the plain AFM points of the same rule are tried before a smaller rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CornerChoice {
    /// An existing front point was taken instead of PT; `bisecting` tells whether PT
    /// bisected the nearest active pair (case 1) or not (case 3).
    ActivePoint { point: u32, bisecting: bool },
    /// The midpoint of the nearest active pair `(a, b)` (point ids) was taken.
    Midpoint(u32, u32),
    /// PT was kept.
    Kept,
}

/// What one [`AdvancingFront::step`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport {
    /// The point the step advanced from (C); for [`Applied::Close`] the first corner.
    pub vertex: u32,
    /// Interior angle at that point, radians.
    pub angle: f64,
    /// The rule the angle selects.
    pub rule: FrontRule,
    /// What was built.
    pub applied: Applied,
    /// Points the step created.
    pub new_points: Vec<u32>,
    /// Existing front points the step's new points were merged into.
    pub merged: Vec<u32>,
    /// The corner rule's decisions, one per point it was asked about (EAFM only).
    pub corner: Vec<CornerChoice>,
    /// Triangles the step added, closing triangles of small fronts included.
    pub triangles: usize,
    /// Whether the step split a front into two.
    pub split: bool,
}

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

/// Hasher for grid cell keys (three small integers): multiply–rotate, no DoS concern.
#[derive(Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u32(&mut self, i: u32) {
        self.write_u64(i as u64);
    }
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

/// A grid cell, hashed as three words (the derived hash of an array goes byte by byte).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct CellKey([i64; 3]);

impl std::hash::Hash for CellKey {
    fn hash<H: Hasher>(&self, state: &mut H) {
        for k in self.0 {
            state.write_u64(k as u64);
        }
    }
}

/// Uniform hash grid over the live front nodes, for nearest-front queries in O(1) expected.
#[derive(Debug)]
struct Grid {
    cell: f64,
    cells: HashMap<CellKey, Vec<u32>, BuildHasherDefault<CellHasher>>,
}

impl Grid {
    fn new(cell: f64) -> Grid {
        Grid {
            cell,
            cells: HashMap::default(),
        }
    }
    fn key(&self, p: DVec3) -> CellKey {
        // `as` saturates, so far-away points land in edge cells instead of overflowing
        let k = (p / self.cell).floor();
        CellKey([k.x as i64, k.y as i64, k.z as i64])
    }
    fn insert(&mut self, node: u32, p: DVec3) {
        let key = self.key(p);
        self.cells.entry(key).or_default().push(node);
    }
    fn remove(&mut self, node: u32, p: DVec3) {
        let key = self.key(p);
        if let Some(list) = self.cells.get_mut(&key) {
            if let Some(i) = list.iter().position(|&n| n == node) {
                list.swap_remove(i);
            }
            if list.is_empty() {
                self.cells.remove(&key);
            }
        }
    }
    /// Appends to `out` the nodes in cells that meet the ball (a superset of the nodes
    /// within `radius` of `center`).
    fn query(&self, center: DVec3, radius: f64, out: &mut Vec<u32>) {
        out.clear();
        let CellKey(lo) = self.key(center - DVec3::splat(radius));
        let CellKey(hi) = self.key(center + DVec3::splat(radius));
        let span = |a: i64, b: i64| (b.saturating_sub(a).saturating_add(1)).max(0) as u128;
        let cells = span(lo[0], hi[0]) * span(lo[1], hi[1]) * span(lo[2], hi[2]);
        if cells > self.cells.len() as u128 {
            for list in self.cells.values() {
                out.extend_from_slice(list);
            }
            return;
        }
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    if let Some(list) = self.cells.get(&CellKey([x, y, z])) {
                        out.extend_from_slice(list);
                    }
                }
            }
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

    /// The fan an AFM rule builds at `c`: `[B, new or merged points…, A]`, or `None` when
    /// merging made it inconsistent.
    fn rule_fan(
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

    fn position_of_node(&self, n: u32) -> DVec3 {
        self.points[self.nodes[n as usize].point as usize]
    }

    fn fan_node(&self, n: u32) -> FanPoint {
        let p = self.nodes[n as usize].point;
        FanPoint::existing(n, p, self.points[p as usize])
    }

    /// Live nodes in the grid cells around footprint `p` (a superset of those whose
    /// footprint is within `radius`).
    fn nearby(&self, p: DVec3, radius: f64) -> Vec<u32> {
        let mut found = Vec::new();
        self.grid.query(p, radius, &mut found);
        found.retain(|&m| self.nodes[m as usize].alive);
        found
    }

    /// The live node of `c`'s front nearest to `p` (by footprints), closer than `radius`,
    /// other than the nodes of `c`'s point.
    fn nearest_within(&self, c: u32, p: DVec3, radius: f64) -> Option<(u32, f64)> {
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
    fn resolve(&self, c: u32, pt: DVec3, corner: Option<&mut Vec<CornerChoice>>) -> FanPoint {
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
    fn corner_rule(&self, c: u32, pt: DVec3, corner: &mut Vec<CornerChoice>) -> FanPoint {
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
    fn dedupe(&self, c: u32, fan: Vec<FanPoint>) -> Option<Vec<FanPoint>> {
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

    /// Whether the fan of triangles `[C, s_i, s_{i+1}]` can be built at `c`: each triangle
    /// faces the front normal and is not degenerate, the fan stays inside the front's
    /// angle at every existing point it uses, no new edge crosses a front edge and no
    /// front point lies inside a new triangle (all in `c`'s tangent plane).
    fn fan_is_valid(&self, c: u32, local: &TangentFrame, fan: &[FanPoint]) -> bool {
        self.fan_is_valid_as(c, local, fan, true)
    }

    /// [`Self::fan_is_valid`], or, unless `strict`, the same checks in the check plane
    /// only and without the smallest-angle limit.
    fn fan_is_valid_as(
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
    fn bridge_fan(&self, c: u32, frame: &TangentFrame) -> Option<Vec<FanPoint>> {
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

    /// Whether the last triangle of a front, given by its corners' positions and normal
    /// estimates in front order, would fold over in the check plane or, when `strict`, in
    /// its own plane.
    fn closing_folds(&self, corners: [(DVec3, DVec3); 3], strict: bool) -> bool {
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
    fn fronts_closed_by(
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

/// Counter-clockwise angle from `from` to `to`, in `[0, 2π)`.
fn ccw_angle(from: DVec2, to: DVec2) -> f64 {
    let a = from.perp_dot(to).atan2(from.dot(to));
    if a < 0.0 {
        a + std::f64::consts::TAU
    } else {
        a
    }
}

/// Whether triangle `abc` is counter-clockwise with every angle's sine at least `min_sin`.
fn well_shaped(a: DVec2, b: DVec2, c: DVec2, min_sin: f64) -> bool {
    let twice_area = (b - a).perp_dot(c - a);
    let (ab, bc, ca) = ((b - a).length(), (c - b).length(), (a - c).length());
    twice_area > 0.0
        && twice_area >= min_sin * ab * ca
        && twice_area >= min_sin * ab * bc
        && twice_area >= min_sin * bc * ca
}

/// Smallest angle of triangle `abc` (radians).
fn min_angle(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    let corner = |p: DVec2, q: DVec2, r: DVec2| (q - p).angle_to(r - p).abs();
    corner(a, b, c).min(corner(b, c, a)).min(corner(c, a, b))
}

/// Whether `p` lies in the closed counter-clockwise triangle `abc`.
fn in_closed_triangle(a: DVec2, b: DVec2, c: DVec2, p: DVec2) -> bool {
    (b - a).perp_dot(p - a) >= 0.0
        && (c - b).perp_dot(p - b) >= 0.0
        && (a - c).perp_dot(p - c) >= 0.0
}

/// Fills `hole` of `mesh` with the advancing front (AFM), with the EAFM corner rule when
/// `corner_enhancement` is set.
///
/// `hole` must come from [`crate::detect_holes`] on this `mesh`. New points are placed at
/// the hole's `ring_mean_edge_length` from the vertex they grow from, in its tangent plane:
/// the plane perpendicular to the vertex normal. A loop vertex's normal is the
/// area-weighted normal of its faces tilted halfway towards the hole's normal; a new
/// point's is that of the plane it was made in, again tilted halfway towards the hole's
/// normal, so that on a curved surface the patch flattens and closes (a small front is
/// measured in its own plane, see [`SMALL_FRONT`]). Where a loop that does not project
/// onto the hole's plane winds backwards around it, both tilt towards the opposite normal
/// ([`SurfaceGeometry::plane_normal_seen_from`]), so the front keeps the hole's side. The patch's triangles follow the loop
/// order of `hole.vertices`, like the faces around the hole.
///
/// When the loop projects onto the hole's plane without overlap, the patch is first built
/// as a graph over that plane (every step checked in the projection, so it cannot
/// intersect itself); if that is declined — typically where the surface curls under the
/// plane and the patch would fold back onto it — the front is run again following the
/// surface, with its checks in each step's tangent plane.
///
/// Declines loops of fewer than three vertices, holes that do not belong to `mesh`,
/// fronts that get stuck, tangle or run away from the hole, and patches that fold back
/// onto the faces beside the loop (the outer border of a flat open sheet, for one).
///
/// ```
/// use holefill::{detect_holes, HalfEdgeMesh, Mesh, NonManifoldPolicy};
/// use holefill::fill::afm::advancing_front;
/// // a unit square of four triangles around a missing centre square
/// let mut positions = Vec::new();
/// for y in 0..4 { for x in 0..4 { positions.push([x as f64, y as f64, 0.0]); } }
/// let mut triangles = Vec::new();
/// for y in 0..3u32 { for x in 0..3u32 {
///     if (x, y) == (1, 1) { continue; }
///     let v = 4 * y + x;
///     triangles.push([v, v + 1, v + 5]);
///     triangles.push([v, v + 5, v + 4]);
/// } }
/// let mesh = HalfEdgeMesh::build(&Mesh::new(positions, triangles).unwrap(), NonManifoldPolicy::Reject).unwrap();
/// let hole = detect_holes(&mesh).into_iter().find(|h| h.edge_count() == 4).unwrap();
/// let patch = advancing_front(&mesh, &hole, false).unwrap();
/// assert_eq!(patch.boundary, hole.vertices);
/// let area: f64 = patch.triangles.iter().map(|t| {
///     let p = t.map(|i| if (i as usize) < 4 { mesh.positions()[patch.boundary[i as usize] as usize] }
///                       else { patch.interior[i as usize - 4] });
///     let (a, b, c) = (glam::DVec3::from(p[0]), glam::DVec3::from(p[1]), glam::DVec3::from(p[2]));
///     0.5 * (b - a).cross(c - a).z
/// }).sum();
/// assert!((area - 1.0).abs() < 1e-12);
/// ```
pub fn advancing_front(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    corner_enhancement: bool,
) -> Result<Patch, Declined> {
    let fill = |as_graph: bool| -> Result<Patch, Declined> {
        let n = hole.half_edges.len();
        let front = surface_front_as(mesh, hole, corner_enhancement, as_graph)?;
        let (points, triangles) = front.run()?;
        // a loop through a pinch vertex holds the vertex twice: no triangle may use both
        let input = |i: u32| hole.vertices.get(i as usize).copied().ok_or(i);
        if triangles.iter().any(|t| {
            let [a, b, c] = t.map(input);
            a == b || b == c || c == a
        }) {
            return Err(Declined::new(
                "a triangle would join a pinch vertex of the loop to itself",
            ));
        }
        let folded = folded_boundary_edges(mesh, hole, &points, &triangles);
        if folded > 0 {
            return Err(Declined::new(format!(
                "the patch folds back onto the faces beside {folded} of the {n} loop edges"
            )));
        }
        Ok(Patch {
            boundary: hole.vertices.clone(),
            interior: points[n..].iter().map(|p| p.to_array()).collect(),
            triangles,
        })
    };
    if !hole.projection_is_simple {
        return fill(false);
    }
    // as a graph over the hole's plane first; where the surface curls under that plane,
    // following the surface may still work
    fill(true).or_else(|graph| {
        fill(false).map_err(|free| {
            Declined::new(format!(
                "as a graph over the hole's plane: {}; following the surface: {}",
                graph.reason, free.reason
            ))
        })
    })
}

/// Cosine of the largest turn between a patch triangle and the mesh face across a loop
/// edge: beyond it (about 170°) the patch folds back onto the mesh.
const FOLD_COSINE: f64 = -0.985;

/// How many loop edges have a patch triangle that folds back onto the mesh face across
/// the edge (the case of a flat open sheet, whose "hole" is its own outer border).
fn folded_boundary_edges(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    points: &[DVec3],
    triangles: &[[u32; 3]],
) -> usize {
    let n = hole.half_edges.len() as u32;
    let mut on_edge = vec![None; n as usize];
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a < n && b == (a + 1) % n {
                on_edge[a as usize] = Some(*t);
            }
        }
    }
    let normal = |t: [u32; 3]| {
        let [a, b, c] = t.map(|i| points[i as usize]);
        (b - a).cross(c - a).normalize_or_zero()
    };
    let mut folded = 0;
    for (i, &h) in hole.half_edges.iter().enumerate() {
        let (Some(t), Some(f)) = (on_edge[i], mesh.face(mesh.twin(h))) else {
            continue;
        };
        let [a, b, c] = mesh.face_vertices(f).map(|v| mesh.position(v));
        let face = (b - a).cross(c - a).normalize_or_zero();
        if normal(t).dot(face) < FOLD_COSINE {
            folded += 1;
        }
    }
    folded
}

/// The [`AdvancingFront`] that [`advancing_front`] runs first, for stepping through the
/// rules one at a time: a graph over the hole's plane when the loop projects onto it
/// without overlap, else following the surface.
pub fn surface_front(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    corner_enhancement: bool,
) -> Result<AdvancingFront<SurfaceGeometry>, Declined> {
    surface_front_as(mesh, hole, corner_enhancement, hole.projection_is_simple)
}

/// [`surface_front`], as a graph over the hole's plane when `as_graph` (which needs a loop
/// that projects onto the plane without overlap) or else following the surface.
fn surface_front_as(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    corner_enhancement: bool,
    as_graph: bool,
) -> Result<AdvancingFront<SurfaceGeometry>, Declined> {
    let n = hole.half_edges.len();
    if n != hole.vertices.len() {
        return Err(Declined::new("the hole's vertices and half-edges disagree"));
    }
    if let Some(&h) = hole
        .half_edges
        .iter()
        .find(|&&h| h as usize >= mesh.n_half_edges() || !mesh.is_boundary(h))
    {
        return Err(Declined::new(format!(
            "half-edge {h} is not a boundary half-edge of this mesh"
        )));
    }
    let hole_normal = DVec3::from_array(hole.normal)
        .try_normalize()
        .unwrap_or(DVec3::Z);
    let hole_centre = DVec3::from_array(hole.centroid);
    let points: Vec<DVec3> = hole
        .half_edges
        .iter()
        .map(|&h| mesh.position(mesh.origin(h)))
        .collect();
    let geometry = SurfaceGeometry {
        hole_normal,
        hole_centre: (!hole.projection_is_simple).then_some(hole_centre),
        graph_plane: (as_graph && hole.projection_is_simple)
            .then(|| TangentFrame::from_normal(hole_centre, hole_normal)),
    };
    let mut normals = Vec::with_capacity(n);
    for (i, &h) in hole.half_edges.iter().enumerate() {
        let v = mesh.origin(h);
        let direction = points[(i + 1) % n] - points[(i + n - 1) % n];
        let towards = geometry.plane_normal_seen_from(points[i], direction);
        let mut face_normal = DVec3::ZERO;
        for e in mesh.outgoing_half_edges(v).take(mesh.n_half_edges()) {
            if let Some(f) = mesh.face(e) {
                let [i, j, k] = mesh.face_vertices(f);
                let (p, q, r) = (mesh.position(i), mesh.position(j), mesh.position(k));
                face_normal += (q - p).cross(r - p);
            }
        }
        normals.push(blend_normal(face_normal, towards));
    }
    let mut l = hole.ring_mean_edge_length;
    if !(l.is_finite() && l > 0.0) {
        l = hole.perimeter / n.max(1) as f64;
    }
    let options = FrontOptions {
        edge_length: l,
        corner_enhancement,
    };
    AdvancingFront::new(geometry, points, normals, hole.projected_area, options)
}

/// The normal a boundary vertex's tangent plane uses: its faces' normal tilted halfway to
/// `towards`, the hole's normal as [`SurfaceGeometry::plane_normal_seen_from`] the vertex.
/// The result stays on the faces' side (the loop has the hole on its left seen from
/// them), so the tangent plane never takes the mesh's side of the loop for the inside.
fn blend_normal(face_normal: DVec3, towards: DVec3) -> DVec3 {
    match face_normal.try_normalize() {
        Some(f) => (f + towards).try_normalize().unwrap_or(f),
        None => towards,
    }
}

/// Fills the planar polygon `boundary` with the advancing front: the 2-D face of the same
/// rules, for the planar workflow.
///
/// `edge_length` is the target edge length L. The output's first `boundary.len()` points
/// are the boundary, in order; the triangles follow the boundary's order (counter-clockwise
/// for a counter-clockwise boundary).
///
/// ```
/// use holefill::fill::afm::advancing_front_planar;
/// let square = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];
/// let (points, triangles) = advancing_front_planar(&square, 1.0, false).unwrap();
/// let area: f64 = triangles.iter().map(|t| {
///     let [a, b, c] = t.map(|i| points[i as usize]);
///     0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
/// }).sum();
/// assert!((area - 16.0).abs() < 1e-9);
/// ```
#[allow(clippy::type_complexity)] // the planar workflow's (points, triangles) pair
pub fn advancing_front_planar(
    boundary: &[[f64; 2]],
    edge_length: f64,
    corner_enhancement: bool,
) -> Result<(Vec<[f64; 2]>, Vec<[u32; 3]>), Declined> {
    let front = planar_front(boundary, edge_length, corner_enhancement)?;
    let (points, triangles) = front.run()?;
    Ok((points.iter().map(|p| [p.x, p.y]).collect(), triangles))
}

/// The [`AdvancingFront`] that [`advancing_front_planar`] runs, for stepping through the
/// rules one at a time. Declines a boundary that is not a simple polygon.
pub fn planar_front(
    boundary: &[[f64; 2]],
    edge_length: f64,
    corner_enhancement: bool,
) -> Result<AdvancingFront<PlanarGeometry>, Declined> {
    let points: Vec<DVec3> = boundary
        .iter()
        .map(|p| DVec3::new(p[0], p[1], 0.0))
        .collect();
    let n = points.len();
    let finite = points.iter().all(|p| p.is_finite());
    let polygon: Vec<DVec2> = points.iter().map(|p| p.truncate()).collect();
    if n >= 3 && finite && !is_simple_polygon(&polygon) {
        return Err(Declined::new(
            "the boundary is not a simple polygon (it touches or crosses itself)",
        ));
    }
    let twice_area: f64 = (0..n)
        .map(|i| {
            points[i]
                .truncate()
                .perp_dot(points[(i + 1) % n].truncate())
        })
        .sum();
    let counter_clockwise = twice_area >= 0.0;
    let normal = if counter_clockwise {
        DVec3::Z
    } else {
        DVec3::NEG_Z
    };
    let options = FrontOptions {
        edge_length,
        corner_enhancement,
    };
    AdvancingFront::new(
        PlanarGeometry { counter_clockwise },
        points,
        vec![normal; n],
        0.5 * twice_area,
        options,
    )
}
