//! The exports of point clouds (for the learned completion): farthest-point sampling,
//! k nearest neighbours, and the k smallest entries of the rows of a ranking.

use numpy::{PyArray1, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use super::convert::{index_array, points_3d};
use super::guard::run;

/// Farthest-point sampling (`crate::points::farthest_point_sampling`): int64 `(count,)` in sampling order.
#[pyfunction]
#[pyo3(signature = (points, count, start = 0))]
pub(super) fn farthest_point_sampling<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    count: usize,
    start: usize,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let pts = points_3d(py, "points", &points)?;
    let chosen = run(py, move || crate::points::farthest_point_sampling(&pts, count, start))?;
    Ok(PyArray1::from_iter(py, chosen.into_iter().map(|i| i as i64)))
}

/// The `k` nearest `points` of every query (`crate::points::k_nearest`): int64 `(queries, k)`.
#[pyfunction]
pub(super) fn k_nearest<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    queries: PyReadonlyArray2<'py, f64>,
    k: usize,
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let pts = points_3d(py, "points", &points)?;
    let qs = points_3d(py, "queries", &queries)?;
    let rows = run(py, move || crate::points::k_nearest(&pts, &qs, k))?;
    index_array(py, rows.into_iter().flatten().map(|i| i as i64).collect(), k)
}

/// The columns of the `k` smallest entries of every row of `values` float32 `(rows, columns)`
/// (`crate::points::k_smallest_per_row`): int64 `(rows, k)`, smallest first.
#[pyfunction]
pub(super) fn k_smallest_per_row<'py>(
    py: Python<'py>,
    values: PyReadonlyArray2<'py, f32>,
    k: usize,
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let columns = values.shape()[1];
    let array = values.as_array();
    let flat: Vec<f32> = match array.as_slice() {
        Some(slice) => slice.to_vec(),
        None => array.iter().copied().collect(),
    };
    let chosen = run(py, move || crate::points::k_smallest_per_row(&flat, columns, k))?;
    index_array(py, chosen.into_iter().map(|i| i as i64).collect(), k)
}
