//! The exports of the planar workflow: `planar_cdt`, `advancing_front_planar`.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use super::convert::{index_array, points_2d};
use super::guard::{mesh_error, run};

/// The (constrained) Delaunay triangulation of planar points, for the planar workflow:
/// `triangles int64 (k, 3)`, counter-clockwise, over the input's indices, covering the
/// convex hull. Every constraint edge is an edge of the result (split at input points
/// that lie exactly on it). Duplicate points, crossing constraints, bad indices and
/// collinear input raise `MeshError`.
#[pyfunction]
pub(super) fn planar_cdt<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    constraint_edges: PyReadonlyArray2<'py, i64>,
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
    let pts = points_2d(py, "points", &points)?;
    let shape = constraint_edges.shape();
    if shape[1] != 2 && shape[0] != 0 {
        return Err(mesh_error(py, format!("constraint_edges must have shape (m, 2), got ({}, {})", shape[0], shape[1])));
    }
    let n = pts.len();
    if n < 3 {
        return Err(mesh_error(py, format!("a triangulation needs at least 3 points, got {n}")));
    }
    let mut edges: Vec<[usize; 2]> = Vec::with_capacity(shape[0]);
    if shape[0] > 0 {
        for (k, r) in constraint_edges.as_array().rows().into_iter().enumerate() {
            let (a, b) = (r[0], r[1]);
            if a < 0 || b < 0 || a as usize >= n || b as usize >= n {
                return Err(mesh_error(py, format!("constraint edge {k} ({a}, {b}) refers to a point outside 0..{n}")));
            }
            if a == b {
                return Err(mesh_error(py, format!("constraint edge {k} joins point {a} to itself")));
            }
            edges.push([a as usize, b as usize]);
        }
    }
    let outcome = run(py, move || {
        Ok((|| -> Result<Vec<i64>, String> {
            let mut seen = std::collections::HashMap::with_capacity(n);
            for (i, p) in pts.iter().enumerate() {
                // +0.0 and -0.0 are the same point
                let key = ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits());
                if let Some(j) = seen.insert(key, i) {
                    return Err(format!("points {j} and {i} are identical ({}, {}); remove duplicates first", p[0], p[1]));
                }
            }
            let vertices: Vec<Point2<f64>> = pts.iter().map(|p| Point2::new(p[0], p[1])).collect();
            let mut conflicts = 0usize;
            let cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
                ConstrainedDelaunayTriangulation::try_bulk_load_cdt(vertices, edges, |_| conflicts += 1)
                    .map_err(|e| format!("the triangulation refused the points: {e:?}"))?;
            if conflicts > 0 {
                return Err(format!("{conflicts} constraint edge(s) cross another constraint edge"));
            }
            if cdt.num_vertices() != n {
                return Err(format!("{} of {n} points were merged by the triangulation", n - cdt.num_vertices()));
            }
            // the triangulation's vertex order is the input's when no point was dropped;
            // map by position anyway so that a reordering can never mislabel a vertex
            let mut index = vec![usize::MAX; n];
            for v in cdt.vertices() {
                let p = v.position();
                let key = ((p.x + 0.0).to_bits(), (p.y + 0.0).to_bits());
                match seen.get(&key) {
                    Some(&i) => index[v.fix().index()] = i,
                    None => return Err("the triangulation moved a point".into()),
                }
            }
            let mut flat = Vec::with_capacity(cdt.num_inner_faces() * 3);
            for face in cdt.inner_faces() {
                for v in face.vertices() {
                    flat.push(index[v.fix().index()] as i64);
                }
            }
            if flat.is_empty() {
                return Err(format!("the {n} points are collinear: nothing to triangulate"));
            }
            Ok(flat)
        })())
    })?;
    let flat = outcome.map_err(|m| mesh_error(py, m))?;
    index_array(py, flat, 3)
}

/// Fills the planar polygon `boundary` `(n, 2)` with the advancing front
/// (`crate::advancing_front_planar`; EAFM's corner rule when `corner_enhancement`):
/// `(points float64 (p, 2), triangles int64 (t, 3))`, the first `n` points being the
/// boundary in order. A polygon the front cannot fill raises `MeshError`.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub(super) fn advancing_front_planar<'py>(
    py: Python<'py>,
    boundary: PyReadonlyArray2<'py, f64>,
    edge_length: f64,
    corner_enhancement: bool,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>)> {
    let poly = points_2d(py, "boundary", &boundary)?;
    let outcome = run(py, move || Ok(crate::advancing_front_planar(&poly, edge_length, corner_enhancement)))?;
    let (points, triangles) = outcome.map_err(|d| mesh_error(py, format!("the advancing front declined: {}", d.reason)))?;
    let p = points.len();
    let flat_p: Vec<f64> = points.iter().flatten().copied().collect();
    let pa = PyArray1::from_vec(py, flat_p).reshape([p, 2])?;
    let flat_t: Vec<i64> = triangles.iter().flatten().map(|&i| i as i64).collect();
    Ok((pa, index_array(py, flat_t, 3)?))
}
