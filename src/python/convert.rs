//! Conversions between numpy arrays and the core's types: meshes, points, index arrays,
//! reports as dicts.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::{Hole, Mesh};

use super::guard::mesh_error;

/// Copies `(n, 3)` arrays into a validated [`Mesh`].
pub(super) fn mesh_from_arrays(
    py: Python<'_>,
    vertices: PyReadonlyArray2<'_, f64>,
    faces: PyReadonlyArray2<'_, i64>,
) -> PyResult<Mesh> {
    for (name, shape) in [("vertices", vertices.shape()), ("faces", faces.shape())] {
        if shape[1] != 3 {
            return Err(mesh_error(py, format!("{name} must have shape (n, 3), got ({}, {})", shape[0], shape[1])));
        }
    }
    let v = vertices.as_array();
    // a C-contiguous array (the usual case) is read as one slice, others row by row
    let positions: Vec<[f64; 3]> = match v.as_slice() {
        Some(flat) => flat.chunks_exact(3).map(|r| [r[0], r[1], r[2]]).collect(),
        None => v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect(),
    };
    let f = faces.as_array();
    let built = match f.as_slice() {
        Some(flat) => Mesh::from_index_rows(positions, flat.chunks_exact(3).map(|r| [r[0], r[1], r[2]])),
        None => Mesh::from_index_rows(positions, f.rows().into_iter().map(|r| [r[0], r[1], r[2]])),
    };
    built.map_err(|e| mesh_error(py, e.to_string()))
}

/// A mesh as numpy arrays: vertices float64 (n, 3), faces int64 (m, 3).
pub(super) type MeshArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

/// `(vertices float64 (n,3), faces int64 (m,3))` numpy arrays of a mesh.
/// The positions move into the array without a copy; the faces are widened to int64.
pub(super) fn mesh_to_arrays<'py>(py: Python<'py>, mesh: Mesh) -> PyResult<MeshArrays<'py>> {
    let n = mesh.positions.len();
    let m = mesh.triangles.len();
    let flat_f: Vec<i64> = mesh.triangles.iter().flatten().map(|&i| i as i64).collect();
    drop(mesh.triangles);
    let flat_v: Vec<f64> = mesh.positions.into_flattened();
    let v = PyArray1::from_vec(py, flat_v).reshape([n, 3])?;
    let f = PyArray1::from_vec(py, flat_f).reshape([m, 3])?;
    Ok((v, f))
}

/// A report (anything `Serialize`) as a Python dict: its JSON, the schema of
/// `docs/REPORTS.md`, read back by Python's `json`.
pub(super) fn report_dict<'py>(py: Python<'py>, report: &impl serde::Serialize) -> PyResult<Bound<'py, PyDict>> {
    let text = serde_json::to_string(report).map_err(|e| mesh_error(py, format!("report not serialisable: {e}")))?;
    py.import("json")?
        .call_method1("loads", (text,))?
        .cast_into::<PyDict>()
        .map_err(PyErr::from)
}

/// A hole's dict, its `vertices` as an int64 array.
pub(super) fn hole_dict<'py>(py: Python<'py>, hole: &Hole) -> PyResult<Bound<'py, PyDict>> {
    let d = report_dict(py, hole)?;
    d.set_item("vertices", PyArray1::from_iter(py, hole.vertices.iter().map(|&v| v as i64)))?;
    Ok(d)
}

/// Copies an `(n, 2)` float64 array into points, checking the shape and finiteness.
pub(super) fn points_2d(py: Python<'_>, name: &str, array: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 2]>> {
    let shape = array.shape();
    if shape[1] != 2 {
        return Err(mesh_error(py, format!("{name} must have shape (n, 2), got ({}, {})", shape[0], shape[1])));
    }
    let points: Vec<[f64; 2]> = array.as_array().rows().into_iter().map(|r| [r[0], r[1]]).collect();
    if let Some(i) = points.iter().position(|p| !(p[0].is_finite() && p[1].is_finite())) {
        return Err(mesh_error(py, format!("{name}: point {i} has a non-finite coordinate")));
    }
    Ok(points)
}

/// `(n, 3)` float64 points as a vector (`name` in the error message).
pub(super) fn points_3d(py: Python<'_>, name: &str, array: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 3]>> {
    if array.shape()[1] != 3 {
        return Err(mesh_error(py, format!("{name} must have shape (n, 3), got ({}, {})", array.shape()[0], array.shape()[1])));
    }
    Ok(array.as_array().rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// `(rows, cols)` int64 array from a flat vector.
pub(super) fn index_array<'py>(py: Python<'py>, flat: Vec<i64>, cols: usize) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let rows = flat.len() / cols;
    PyArray1::from_vec(py, flat).reshape([rows, cols])
}
