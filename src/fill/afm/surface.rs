//! The advancing front on a mesh hole: the surface geometry and the driver that fills a
//! [`Hole`].

use glam::{DVec2, DVec3};

use super::front::AdvancingFront;
use super::geometry::{FrontGeometry, TangentFrame};
use super::rules::FrontOptions;
use crate::holes::Hole;
use crate::mesh::HalfEdgeMesh;
use crate::patch::{Declined, Patch};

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

/// Fills `hole` of `mesh` with the advancing front (AFM), with the EAFM corner rule when
/// `corner_enhancement` is set.
///
/// `hole` must come from [`crate::detect_holes`] on this `mesh`. New points are placed at
/// the hole's `ring_mean_edge_length` from the vertex they grow from, in its tangent plane:
/// the plane perpendicular to the vertex normal. A loop vertex's normal is the
/// area-weighted normal of its faces tilted halfway towards the hole's normal; a new
/// point's is that of the plane it was made in, again tilted halfway towards the hole's
/// normal, so that on a curved surface the patch flattens and closes (a small front is
/// measured in its own plane, see [`SMALL_FRONT`](crate::fill::afm::SMALL_FRONT)). Where a loop that does not project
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
