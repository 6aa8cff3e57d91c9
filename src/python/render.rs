//! The export of the thumbnails' rasteriser: `render_faces`.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use super::convert::mesh_from_arrays;
use super::guard::{mesh_error, run};

/// An RGB picture `uint8 (height, width, 3)` of the mesh with flat-shaded faces in
/// `face_colors uint8 (m, 3)`, seen from `elevation`/`azimuth` degrees (`crate::render::render_faces`).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(super) fn render_faces<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    face_colors: PyReadonlyArray2<'py, u8>,
    width: usize,
    height: usize,
    elevation: f64,
    azimuth: f64,
) -> PyResult<Bound<'py, PyArrayDyn<u8>>> {
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    if face_colors.shape()[1] != 3 {
        return Err(mesh_error(py, format!("face_colors must have shape (m, 3), got {:?}", face_colors.shape())));
    }
    let colors: Vec<[u8; 3]> = face_colors.as_array().rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
    let view = crate::render::View { width, height, elevation, azimuth };
    let picture = run(py, move || crate::render::render_faces(&mesh, &colors, view))?;
    PyArray1::from_vec(py, picture).reshape(vec![height, width, 3])
}
