//! Hole detection: every boundary loop of the mesh with the measures the fill stage and
//! the user choose by (water-tight repair pipeline of Liu, Burschka & Hirzinger: holes are
//! the boundary loops left after cleaning).

use glam::{DVec2, DVec3};
use serde::ser::{SerializeStruct, Serializer};
use serde::Serialize;

use crate::geometry::{fit_plane, is_simple_polygon, signed_area};
use crate::mesh::HalfEdgeMesh;

/// Size class of a hole by its number of boundary edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SizeClass {
    /// At most [`SizeClass::SMALL_MAX_EDGES`] edges: a few missing triangles.
    Small,
    /// At most [`SizeClass::MEDIUM_MAX_EDGES`] edges.
    Medium,
    /// More edges than that.
    Large,
}

impl SizeClass {
    /// Largest edge count of a small hole.
    pub const SMALL_MAX_EDGES: usize = 16;
    /// Largest edge count of a medium hole.
    pub const MEDIUM_MAX_EDGES: usize = 256;

    /// The class of a loop with `edges` edges.
    pub fn of(edges: usize) -> SizeClass {
        if edges <= Self::SMALL_MAX_EDGES {
            SizeClass::Small
        } else if edges <= Self::MEDIUM_MAX_EDGES {
            SizeClass::Medium
        } else {
            SizeClass::Large
        }
    }
    /// Lower-case name, as used in reports.
    pub fn name(self) -> &'static str {
        match self {
            SizeClass::Small => "small",
            SizeClass::Medium => "medium",
            SizeClass::Large => "large",
        }
    }
}

/// One boundary loop and its measures.
#[derive(Debug, Clone, PartialEq)]
pub struct Hole {
    /// Input vertex ids in loop order, each at most once. The loop runs against the
    /// orientation of the faces beside it, so a patch whose triangles follow this order is
    /// oriented like the mesh.
    pub vertices: Vec<u32>,
    /// Boundary half-edges of the loop in the [`HalfEdgeMesh`] it was found in; where the
    /// loop passes a pinch vertex they close in input vertex ids, not in split ones.
    pub half_edges: Vec<u32>,
    /// Loop vertices where the surface is pinched (the input vertex has several fans of
    /// faces, so other loops or other parts of the surface meet there too).
    pub pinch_vertices: Vec<u32>,
    /// Sum of the boundary edge lengths.
    pub perimeter: f64,
    /// Mean of the loop's vertices.
    pub centroid: [f64; 3],
    /// Normal of the least-squares plane, oriented so that the loop winds counter-clockwise
    /// around it: the direction a patch filling the hole faces.
    pub normal: [f64; 3],
    /// Largest distance of a loop vertex from that plane, divided by the perimeter.
    pub planarity: f64,
    /// Area of the loop projected onto the plane (absolute).
    pub projected_area: f64,
    /// Whether that projection is a simple polygon (no self-crossing, no repeated vertex).
    pub projection_is_simple: bool,
    /// Mean length of the edges of the faces that touch the loop.
    pub ring_mean_edge_length: f64,
    /// Connected component (of faces across edges) the loop borders.
    pub component: usize,
    /// Whether this is the longest loop of its component: the outer border of an open
    /// surface, which users may want to leave open. On a closed surface with holes the
    /// longest hole carries this flag too; it is a hint, not a verdict.
    pub is_outer_border: bool,
    /// Size class by edge count.
    pub size_class: SizeClass,
}

impl Hole {
    /// Number of boundary edges.
    pub fn edge_count(&self) -> usize {
        self.vertices.len()
    }
}

/// A size class serialises as its [`SizeClass::name`].
impl Serialize for SizeClass {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// The loop's measures with [`Hole::edge_count`], without the half-edges (they index the
/// half-edge view, which the reader does not have).
impl Serialize for Hole {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("Hole", 13)?;
        s.serialize_field("vertices", &self.vertices)?;
        s.serialize_field("edge_count", &self.edge_count())?;
        s.serialize_field("pinch_vertices", &self.pinch_vertices)?;
        s.serialize_field("perimeter", &self.perimeter)?;
        s.serialize_field("centroid", &self.centroid)?;
        s.serialize_field("normal", &self.normal)?;
        s.serialize_field("planarity", &self.planarity)?;
        s.serialize_field("projected_area", &self.projected_area)?;
        s.serialize_field("projection_is_simple", &self.projection_is_simple)?;
        s.serialize_field("ring_mean_edge_length", &self.ring_mean_edge_length)?;
        s.serialize_field("component", &self.component)?;
        s.serialize_field("is_outer_border", &self.is_outer_border)?;
        s.serialize_field("size_class", &self.size_class)?;
        s.end()
    }
}

/// Finds every boundary loop of `mesh` and measures it.
///
/// Loops are correct through pinch vertices: the half-edge builder splits such vertices
/// per fan, so the boundary is traced along the surface, and a traced loop that passes the
/// same input vertex twice (an outer border touching a hole, two holes meeting at a
/// corner) is cut there into simple loops, one per hole, each listing the pinch vertex.
/// The reported ids are the input's. Holes come out in a deterministic order: by
/// component, then by their first boundary half-edge. Loops are measured in parallel.
///
/// ```
/// use holefill::{detect_holes, HalfEdgeMesh, Mesh, NonManifoldPolicy};
/// // an open square of two triangles has one loop of four edges, its outer border
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
///     vec![[0, 1, 2], [2, 1, 3]],
/// ).unwrap();
/// let holes = detect_holes(&HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap());
/// assert_eq!(holes.len(), 1);
/// assert_eq!(holes[0].edge_count(), 4);
/// assert!((holes[0].projected_area - 1.0).abs() < 1e-12);
/// assert!(holes[0].is_outer_border);
/// ```
pub fn detect_holes(mesh: &HalfEdgeMesh) -> Vec<Hole> {
    detect_holes_by_component(mesh, mesh.face_components().0)
}

/// [`detect_holes`] with the [`HalfEdgeMesh::face_components`] already computed.
pub(crate) fn detect_holes_by_component(mesh: &HalfEdgeMesh, face_component: &[u32]) -> Vec<Hole> {
    use rayon::prelude::*;
    let mut copies = vec![0u8; mesh.n_vertices()];
    for v in 0..mesh.n_vertices() as u32 {
        let c = &mut copies[mesh.original_vertex(v) as usize];
        *c = c.saturating_add(1);
    }
    let loops: Vec<Vec<u32>> = boundary_loops_through_pinches(mesh, &copies)
        .into_iter()
        .flat_map(|lp| split_at_repeated_vertices(mesh, lp))
        .collect();
    let mut holes: Vec<Hole> = loops
        .into_par_iter()
        .map(|half_edges| measure_loop(mesh, face_component, &copies, half_edges))
        .collect();
    holes.sort_by_key(|h| (h.component, h.half_edges[0]));
    let mut i = 0;
    while i < holes.len() {
        let mut j = i;
        let mut longest = i;
        while j < holes.len() && holes[j].component == holes[i].component {
            if holes[j].perimeter > holes[longest].perimeter {
                longest = j;
            }
            j += 1;
        }
        holes[longest].is_outer_border = true;
        i = j;
    }
    holes
}

/// The boundary loops of `mesh`, where at a pinch vertex (`copies` > 1 of an input vertex)
/// whose fans face one way each loop goes on around the gap between two fans, not around
/// a fan: the half-edge view's own loops follow the boundary of each fan, so two holes
/// that touch at two vertices (the strip of mesh between them pinched at both) would come
/// out as loops that run half around one hole and half around the other. Around such a
/// vertex the outgoing and incoming boundary edges are ordered by angle in the plane of
/// its mean normal, and each incoming edge continues along the nearest outgoing edge
/// clockwise of it (the far side of the empty gap). Elsewhere, and where the fans do not
/// face one way (two cones meeting at their tips), the view's own loops are kept.
fn boundary_loops_through_pinches(mesh: &HalfEdgeMesh, copies: &[u8]) -> Vec<Vec<u32>> {
    let first = 3 * mesh.n_faces() as u32;
    let boundary = first..mesh.n_half_edges() as u32;
    let pinched = |v: u32| copies[mesh.original_vertex(v) as usize] > 1;
    if !boundary.clone().any(|h| pinched(mesh.origin(h))) {
        return mesh.boundary_loops();
    }
    // the boundary half-edges around each pinched input vertex: outgoing and incoming
    let mut at: std::collections::BTreeMap<u32, (Vec<u32>, Vec<u32>)> = Default::default();
    for h in boundary.clone() {
        let (o, d) = (mesh.origin(h), mesh.dest(h));
        if pinched(o) {
            at.entry(mesh.original_vertex(o)).or_default().0.push(h);
        }
        if pinched(d) {
            at.entry(mesh.original_vertex(d)).or_default().1.push(h);
        }
    }
    let mut next: Vec<u32> = boundary.clone().map(|h| mesh.next(h)).collect();
    let face_normal = |f: u32| {
        let [a, b, c] = mesh.face_vertices(f).map(|v| mesh.position(v));
        (b - a).cross(c - a)
    };
    for (outgoing, incoming) in at.values() {
        if outgoing.len() != incoming.len() || outgoing.len() < 2 {
            continue;
        }
        // each fan's normal, and the mean
        let fans: Vec<DVec3> = outgoing
            .iter()
            .map(|&h| {
                mesh.outgoing_half_edges(mesh.origin(h))
                    .filter_map(|e| mesh.face(e))
                    .map(face_normal)
                    .sum::<DVec3>()
                    .normalize_or_zero()
            })
            .collect();
        let normal = fans.iter().sum::<DVec3>().normalize_or_zero();
        if fans.iter().any(|n| n.dot(normal) < 0.5) {
            continue;
        }
        let centre = mesh.position(mesh.origin(outgoing[0]));
        let u = normal.any_orthonormal_vector();
        let w = normal.cross(u);
        let angle = |p: DVec3| {
            let d = p - centre;
            d.dot(w).atan2(d.dot(u))
        };
        let mut out: Vec<(f64, u32)> = outgoing.iter().map(|&h| (angle(mesh.position(mesh.dest(h))), h)).collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        // the outgoing edge with the largest angle not above each incoming one's,
        // cyclically
        let chosen: Vec<usize> = incoming
            .iter()
            .map(|&h| {
                let a = angle(mesh.position(mesh.origin(h)));
                let k = out.partition_point(|e| e.0 <= a);
                if k == 0 { out.len() - 1 } else { k - 1 }
            })
            .collect();
        // only a one-to-one pairing keeps every loop closed (two incoming edges at one
        // angle, slivers, would both take one outgoing edge): otherwise the view's own
        let mut taken = vec![false; out.len()];
        if chosen.iter().all(|&k| !std::mem::replace(&mut taken[k], true)) {
            for (&h, &k) in incoming.iter().zip(&chosen) {
                next[(h - first) as usize] = out[k].1;
            }
        }
    }
    let mut seen = vec![false; next.len()];
    let mut loops = Vec::new();
    for start in boundary {
        if seen[(start - first) as usize] {
            continue;
        }
        let mut lp = Vec::new();
        let mut h = start;
        while !seen[(h - first) as usize] {
            seen[(h - first) as usize] = true;
            lp.push(h);
            h = next[(h - first) as usize];
        }
        loops.push(lp);
    }
    loops
}

/// Cuts a traced boundary loop at every input vertex it visits twice, into loops that
/// visit each input vertex once (a stack walk, linear in the loop length).
fn split_at_repeated_vertices(mesh: &HalfEdgeMesh, half_edges: Vec<u32>) -> Vec<Vec<u32>> {
    let vertex = |h: u32| mesh.original_vertex(mesh.origin(h));
    let mut ids: Vec<u32> = half_edges.iter().map(|&h| vertex(h)).collect();
    ids.sort_unstable();
    ids.dedup();
    if ids.len() == half_edges.len() {
        return vec![half_edges];
    }
    let mut loops = Vec::new();
    let mut stack: Vec<u32> = Vec::with_capacity(half_edges.len());
    let mut position: std::collections::HashMap<u32, usize> = std::collections::HashMap::new();
    for &h in &half_edges {
        let v = vertex(h);
        if let Some(&i) = position.get(&v) {
            let closed: Vec<u32> = stack.drain(i..).collect();
            for &e in &closed {
                position.remove(&vertex(e));
            }
            loops.push(closed);
        }
        position.insert(v, stack.len());
        stack.push(h);
    }
    if !stack.is_empty() {
        loops.push(stack);
    }
    loops
}

fn measure_loop(mesh: &HalfEdgeMesh, face_component: &[u32], copies: &[u8], half_edges: Vec<u32>) -> Hole {
    let points: Vec<DVec3> = half_edges.iter().map(|&h| mesh.position(mesh.origin(h))).collect();
    let n = points.len();
    let perimeter: f64 = (0..n).map(|i| (points[(i + 1) % n] - points[i]).length()).sum();
    let plane = fit_plane(&points);
    let max_dist = points.iter().map(|&p| plane.distance(p).abs()).fold(0.0, f64::max);
    let poly: Vec<DVec2> = points.iter().map(|&p| plane.project(p)).collect();
    let inner = mesh.twin(half_edges[0]);
    let component = face_component[mesh.face(inner).expect("boundary twin has a face") as usize] as usize;
    let vertices: Vec<u32> = half_edges.iter().map(|&h| mesh.original_vertex(mesh.origin(h))).collect();
    Hole {
        pinch_vertices: vertices.iter().copied().filter(|&v| copies[v as usize] > 1).collect(),
        vertices,
        perimeter,
        centroid: plane.point.to_array(),
        normal: plane.normal.to_array(),
        planarity: if perimeter > 0.0 { max_dist / perimeter } else { 0.0 },
        projected_area: signed_area(&poly).abs(),
        projection_is_simple: is_simple_polygon(&poly),
        ring_mean_edge_length: ring_mean_edge_length(mesh, &half_edges),
        component,
        is_outer_border: false,
        size_class: SizeClass::of(n),
        half_edges,
    }
}

/// Mean length of the distinct edges of the faces around the loop's vertices.
fn ring_mean_edge_length(mesh: &HalfEdgeMesh, half_edges: &[u32]) -> f64 {
    let mut edges: Vec<u32> = Vec::new();
    for &b in half_edges {
        for h in mesh.outgoing_half_edges(mesh.origin(b)) {
            if let Some(f) = mesh.face(h) {
                for k in 0..3 {
                    let e = 3 * f + k;
                    edges.push(e.min(mesh.twin(e)));
                }
            }
        }
    }
    edges.sort_unstable();
    edges.dedup();
    if edges.is_empty() {
        return 0.0;
    }
    let total: f64 = edges.iter().map(|&e| (mesh.position(mesh.dest(e)) - mesh.position(mesh.origin(e))).length()).sum();
    total / edges.len() as f64
}
