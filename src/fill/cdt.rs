//! Constrained Delaunay triangulation of a hole projected on its plane, with Delaunay
//! refinement for interior points (planar holes of the water-tight paper).

use glam::{DVec2, DVec3};
use spade::handles::FixedVertexHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation};

use crate::patch::{Declined, HoleLoop, Patch};
use crate::fair::{solve_spd, LowerColumns};
use crate::geometry::{is_simple_polygon, signed_area, Plane};
use crate::holes::Hole;
use crate::mesh::HalfEdgeMesh;

/// Smallest angle (degrees) the refinement aims for.
const ANGLE_LIMIT_DEGREES: f64 = 20.0;

/// A planar fill over a loop: new points and triangles over the numbering of [`Patch`]
/// (loop vertices first, then `interior`).
pub(crate) struct PlanarFill {
    /// Positions of the new points.
    pub interior: Vec<DVec3>,
    /// Triangles over the loop vertices and then the new points.
    pub triangles: Vec<[u32; 3]>,
}

/// Most interior points a fill of a loop with `n` edges may add.
pub(crate) fn point_budget(n: usize) -> usize {
    2 * n + 128
}

/// Triangulates the closed loop `points` (which must wind counter-clockwise around
/// `plane.normal` and project to a simple polygon) by a constrained Delaunay
/// triangulation of its projection, refined to triangles of about `target_edge` (when
/// given) with at most `budget` new points, which are lifted off the plane by a harmonic
/// interpolation of the loop's heights. Loop edges are never split; a diagonal between
/// loop vertices `i < k` for which `forbidden(i, k)` holds is split at its midpoint.
pub(crate) fn planar_fill(
    points: &[DVec3],
    plane: &Plane,
    target_edge: Option<f64>,
    budget: usize,
    forbidden: &dyn Fn(usize, usize) -> bool,
) -> Result<PlanarFill, Declined> {
    let n = points.len();
    if n < 3 {
        return Err(Declined::new("a loop needs three edges"));
    }
    let poly: Vec<DVec2> = points.iter().map(|&p| plane.project(p)).collect();
    if !poly.iter().all(|p| p.is_finite()) {
        return Err(Declined::new("projection is not finite"));
    }
    if !is_simple_polygon(&poly) {
        return Err(Declined::new(
            "projection on the plane is not a simple polygon",
        ));
    }
    let area = signed_area(&poly);
    if area <= 0.0 {
        return Err(Declined::new(
            "loop does not wind counter-clockwise around the plane's normal",
        ));
    }
    if n == 3 {
        return Ok(PlanarFill {
            interior: Vec::new(),
            triangles: vec![[0, 1, 2]],
        });
    }
    let vertices: Vec<Point2<f64>> = poly.iter().map(|p| Point2::new(p.x, p.y)).collect();
    let edges: Vec<[usize; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
    let mut conflicts = 0usize;
    let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
        ConstrainedDelaunayTriangulation::try_bulk_load_cdt(vertices, edges, |_| conflicts += 1)
            .map_err(|e| Declined::new(format!("triangulation refused the loop: {e:?}")))?;
    if conflicts > 0 || cdt.num_vertices() != n {
        return Err(Declined::new("projected loop touches itself"));
    }
    let mut params = RefinementParameters::<f64>::new()
        .exclude_outer_faces(true)
        .keep_constraint_edges()
        .with_max_additional_vertices(budget);
    match target_edge.filter(|&l| l > 0.0 && l.is_finite()) {
        Some(l) => {
            let ideal = 3f64.sqrt() / 4.0 * l * l;
            // with few points to spend on a large hole, larger triangles
            let max_area = ideal.max(2.0 * area / budget.max(1) as f64);
            params = params
                .with_angle_limit(spade::AngleLimit::from_deg(ANGLE_LIMIT_DEGREES))
                .with_max_allowed_area(max_area)
                .with_min_required_area(0.05 * max_area);
        }
        None => {
            params = params
                .with_angle_limit(spade::AngleLimit::from_deg(0.0))
                .with_max_additional_vertices(0)
        }
    }
    cdt.refine(params);
    // the loop must survive as constraint edges between the original vertices
    for i in 0..n {
        let (a, b) = (
            FixedVertexHandle::from_index(i),
            FixedVertexHandle::from_index((i + 1) % n),
        );
        match cdt.get_edge_from_neighbors(a, b) {
            Some(e) if e.is_constraint_edge() => {}
            _ => return Err(Declined::new("refinement split a loop edge")),
        }
    }
    // split every inner diagonal between loop vertices that the caller forbids (an edge
    // the mesh already has) at its midpoint
    let mut inside = inside_faces(&cdt);
    for _ in 0..=n {
        let bad: Vec<Point2<f64>> = cdt
            .inner_faces()
            .filter(|f| inside[f.fix().index()])
            .flat_map(|f| f.adjacent_edges())
            .filter(|e| {
                let (a, b) = (e.from().fix().index(), e.to().fix().index());
                a < b && b < n && !e.is_constraint_edge() && forbidden(a, b)
            })
            .map(|e| {
                let (p, q) = (e.from().position(), e.to().position());
                Point2::new(0.5 * (p.x + q.x), 0.5 * (p.y + q.y))
            })
            .collect();
        if bad.is_empty() {
            break;
        }
        for p in bad {
            cdt.insert(p)
                .map_err(|e| Declined::new(format!("triangulation refused a point: {e:?}")))?;
        }
        inside = inside_faces(&cdt);
    }
    // keep the inner faces; map vertices: loop first, new points after
    let mut local = vec![u32::MAX; cdt.num_vertices()];
    for (i, l) in local.iter_mut().enumerate().take(n) {
        *l = i as u32;
    }
    let mut interior_2d: Vec<DVec2> = Vec::new();
    let mut triangles = Vec::new();
    for face in cdt.inner_faces() {
        if !inside[face.fix().index()] {
            continue;
        }
        let vs = face.vertices();
        let mut t = [0u32; 3];
        for (k, v) in vs.iter().enumerate() {
            let id = v.fix().index();
            if local[id] == u32::MAX {
                local[id] = (n + interior_2d.len()) as u32;
                let p = v.position();
                interior_2d.push(DVec2::new(p.x, p.y));
            }
            t[k] = local[id];
        }
        triangles.push(t);
    }
    if triangles.len() < n - 2 {
        return Err(Declined::new("triangulation does not cover the loop"));
    }
    let heights = harmonic_heights(points, plane, &interior_2d, &triangles);
    let interior = interior_2d
        .iter()
        .zip(heights)
        .map(|(q, h)| plane.point + plane.u * q.x + plane.v * q.y + plane.normal * h)
        .collect();
    Ok(PlanarFill {
        interior,
        triangles,
    })
}

/// Which inner faces (by index) lie inside the constraint loop: those not reachable from
/// the outer face without crossing a constraint edge.
fn inside_faces(cdt: &ConstrainedDelaunayTriangulation<Point2<f64>>) -> Vec<bool> {
    let mut inside = vec![true; cdt.num_all_faces()];
    let mut stack = Vec::new();
    for face in cdt.inner_faces() {
        let outer = face
            .adjacent_edges()
            .iter()
            .any(|e| !e.is_constraint_edge() && e.rev().face().is_outer());
        if outer && inside[face.fix().index()] {
            inside[face.fix().index()] = false;
            stack.push(face.fix());
        }
    }
    while let Some(f) = stack.pop() {
        for e in cdt.face(f).adjacent_edges() {
            if e.is_constraint_edge() {
                continue;
            }
            if let Some(g) = e.rev().face().as_inner() {
                if inside[g.fix().index()] {
                    inside[g.fix().index()] = false;
                    stack.push(g.fix());
                }
            }
        }
    }
    inside
}

/// Heights above `plane` of the interior points: the harmonic function (uniform graph
/// Laplacian over `triangles`) that takes the loop's heights on the loop, solved by sparse
/// Cholesky (heights of zero, the plane itself, should that fail).
fn harmonic_heights(
    points: &[DVec3],
    plane: &Plane,
    interior: &[DVec2],
    triangles: &[[u32; 3]],
) -> Vec<f64> {
    let nb = points.len();
    let m = interior.len();
    if m == 0 {
        return Vec::new();
    }
    let fixed: Vec<f64> = points.iter().map(|&p| plane.distance(p)).collect();
    // neighbour lists of the interior points (CSR)
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(6 * triangles.len());
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push((a, b));
            edges.push((b, a));
        }
    }
    edges.sort_unstable();
    edges.dedup();
    let mut start = vec![0usize; m + 1];
    let mut nbrs: Vec<u32> = Vec::new();
    for i in 0..m {
        let v = (nb + i) as u32;
        let lo = edges.partition_point(|e| e.0 < v);
        let hi = edges.partition_point(|e| e.0 <= v);
        nbrs.extend(edges[lo..hi].iter().map(|e| e.1));
        start[i + 1] = nbrs.len();
    }
    // A x = b with A = degree on the diagonal minus interior neighbours, b = sum of loop
    // neighbours' heights; A is symmetric positive definite (every interior component
    // touches the loop)
    let mut a = LowerColumns::with_capacity(m, 4 * m);
    let mut b = vec![0.0; 3 * m];
    for i in 0..m {
        let row = &nbrs[start[i]..start[i + 1]];
        a.push(i, row.len() as f64);
        for &j in row {
            if j as usize > nb + i {
                a.push(j as usize - nb, -1.0);
            } else if (j as usize) < nb {
                b[i] += fixed[j as usize];
            }
        }
        a.end_column();
    }
    // one column of the three the solver takes
    match solve_spd(&a, &mut b) {
        Ok(()) => b.truncate(m),
        Err(_) => b = vec![0.0; m],
    }
    b
}

/// Fills `hole` by a constrained Delaunay triangulation of its loop projected on the
/// loop's least-squares plane ([`Hole::normal`]), refined with Steiner points to triangles
/// of about the ring's mean edge length ([`Hole::ring_mean_edge_length`]; at most
/// `2 n + 128` points), which are lifted back to 3-D by harmonic
/// interpolation of the loop's heights above the plane.
///
/// The planar-hole step of Liu, Burschka & Hirzinger, "Filling holes in triangular meshes
/// in engineering" (water-tight repair); refinement after Ruppert and Chew, as spade
/// implements it. Declines when the projection is not a simple polygon.
///
/// ```
/// use holefill::{detect_holes, fill::cdt, HalfEdgeMesh, Mesh, NonManifoldPolicy};
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.5, -1.0]],
///     vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]],
/// ).unwrap();
/// let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap();
/// let patch = cdt(&he, &detect_holes(&he)[0]).unwrap();
/// assert!(patch.triangles.len() >= 2);
/// ```
pub fn cdt(mesh: &HalfEdgeMesh, hole: &Hole) -> Result<Patch, Declined> {
    let lp = HoleLoop::new(mesh, hole)?;
    let normal = DVec3::from_array(hole.normal);
    if !normal.is_finite() || normal.length_squared() < 0.5 {
        return Err(Declined::new("hole has no plane"));
    }
    let plane = Plane::new(DVec3::from_array(hole.centroid), normal);
    let target = if hole.ring_mean_edge_length > 0.0 {
        hole.ring_mean_edge_length
    } else {
        lp.mean_edge_length()
    };
    let forbidden = |i: usize, k: usize| lp.is_mesh_edge(i, k);
    let fill = planar_fill(
        &lp.points,
        &plane,
        Some(target),
        point_budget(lp.len()),
        &forbidden,
    )?;
    Ok(Patch {
        boundary: hole.vertices.clone(),
        interior: fill.interior.iter().map(|p| p.to_array()).collect(),
        triangles: fill.triangles,
    })
}
