//! The exports of the surface operators and the values of new vertices: the cotangent
//! Laplacian, Voronoi areas, harmonic interpolation, normals, patch borders.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use super::convert::{index_array, mesh_from_arrays};
use super::guard::run;

/// The cotangent Laplacian of a mesh as `(rows int64, cols int64, values float64)`
/// triplets, sorted, symmetric, rows summing to zero (`crate::fair::cotangent_laplacian`).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub(super) fn laplacian_triplets<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
) -> PyResult<(Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<f64>>)> {
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    let triplets = run(py, move || Ok(crate::fair::cotangent_laplacian(&mesh)))?;
    let rows = PyArray1::from_iter(py, triplets.iter().map(|t| t.0 as i64));
    let cols = PyArray1::from_iter(py, triplets.iter().map(|t| t.1 as i64));
    let values = PyArray1::from_iter(py, triplets.iter().map(|t| t.2));
    Ok((rows, cols, values))
}

/// The mixed Voronoi area of each vertex (`crate::fair::voronoi_areas`), float64 `(n,)`.
#[pyfunction]
pub(super) fn voronoi_areas<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    let areas = run(py, move || Ok(crate::fair::voronoi_areas(&mesh)))?;
    Ok(PyArray1::from_vec(py, areas))
}

/// The harmonic extension of `values` `float64 (n, k)` from the vertices where `fixed`
/// `bool (n,)` is true to the others (`crate::attributes::harmonic_interpolation`).
#[pyfunction]
pub(super) fn harmonic_interpolation<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    fixed: PyReadonlyArray1<'py, bool>,
    values: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    let fixed: Vec<bool> = fixed.as_array().iter().copied().collect();
    let shape = values.shape();
    let (rows, channels) = (shape[0], shape[1]);
    let flat: Vec<f64> = values.as_array().iter().copied().collect();
    let out = run(py, move || crate::attributes::harmonic_interpolation(&mesh, &fixed, &flat, channels))?;
    PyArray1::from_vec(py, out).reshape([rows, channels])
}

/// Unit area-weighted vertex normals `float64 (n, 3)` (`crate::attributes::area_weighted_normals`).
#[pyfunction]
pub(super) fn vertex_normals<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    let normals = run(py, move || Ok(crate::attributes::area_weighted_normals(&mesh)))?;
    let n = normals.len();
    PyArray1::from_vec(py, normals.into_iter().flatten().collect()).reshape([n, 3])
}

/// The patches among the faces after the first `original_faces` and the original corners
/// along their loops (`crate::attributes::patch_borders`): `(face_patch int64 (m - original_faces,),
/// border int64 (k, 3))` with rows `(patch, vertex, corner)`.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub(super) fn patch_borders<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    original_vertices: usize,
    original_faces: usize,
) -> PyResult<(Bound<'py, PyArray1<i64>>, Bound<'py, PyArray2<i64>>)> {
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    let borders = run(py, move || crate::attributes::patch_borders(&mesh, original_vertices, original_faces))?;
    let face_patch = PyArray1::from_iter(py, borders.face_patch.iter().map(|&p| p as i64));
    let flat: Vec<i64> = borders.border.iter().flat_map(|&(p, v, c)| [p as i64, v as i64, c as i64]).collect();
    Ok((face_patch, index_array(py, flat, 3)?))
}
