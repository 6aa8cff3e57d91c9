//! The exports of mesh files: `read_mesh` and `encode_mesh`, with their attributes as
//! `(key, names, array)` tuples.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyList;

use super::convert::{index_array, mesh_from_arrays, mesh_to_arrays};
use super::guard::{mesh_error, run};

/// A property as `(key, names, array)`: the array `(rows,)` for one value per row, else
/// `(rows, width)`, in the property's stored type.
fn property_tuple<'py>(py: Python<'py>, p: crate::io::Property) -> PyResult<Bound<'py, PyAny>> {
    use crate::io::Column;
    let (rows, width) = (p.rows(), p.width());
    macro_rules! array {
        ($v:expr) => {{
            let a = PyArray1::from_vec(py, $v);
            if width == 1 { a.into_any() } else { a.reshape([rows, width])?.into_any() }
        }};
    }
    let values = match p.values {
        Column::I8(v) => array!(v),
        Column::U8(v) => array!(v),
        Column::I16(v) => array!(v),
        Column::U16(v) => array!(v),
        Column::I32(v) => array!(v),
        Column::U32(v) => array!(v),
        Column::F32(v) => array!(v),
        Column::F64(v) => array!(v),
    };
    Ok((p.key, p.names, values).into_pyobject(py)?.into_any())
}

/// The arrays of a file read by [`read_mesh`]: vertices, faces, vertex and face properties
/// as `(key, names, array)` lists, and the corner texture coordinates (or `None`).
pub(super) type FileArrays<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<i64>>,
    Bound<'py, PyList>,
    Bound<'py, PyList>,
    Option<Bound<'py, PyArray2<f64>>>,
    Option<Bound<'py, PyArray2<i64>>>,
);

/// Reads a mesh file (`crate::io::read_mesh`): `(vertices, faces, vertex_properties,
/// face_properties, texcoords, face_texcoords)`.
#[pyfunction]
pub(super) fn read_mesh<'py>(py: Python<'py>, path: String) -> PyResult<FileArrays<'py>> {
    let file = run(py, move || crate::io::read_mesh(&path))?;
    file_arrays(py, file)
}

/// The arrays of a file read (see [`FileArrays`]).
pub(super) fn file_arrays<'py>(py: Python<'py>, file: crate::io::MeshFile) -> PyResult<FileArrays<'py>> {
    let (v, f) = mesh_to_arrays(py, file.mesh)?;
    let attributes = file.attributes;
    let vertex = PyList::empty(py);
    for p in attributes.vertex {
        vertex.append(property_tuple(py, p)?)?;
    }
    let face = PyList::empty(py);
    for p in attributes.face {
        face.append(property_tuple(py, p)?)?;
    }
    let (texcoords, corners) = if attributes.corner_texcoords.is_empty() {
        (None, None)
    } else {
        let k = attributes.texcoords.len();
        let t = PyArray1::from_vec(py, attributes.texcoords.into_iter().flatten().collect()).reshape([k, 2])?;
        let c = index_array(py, attributes.corner_texcoords.into_iter().flatten().collect(), 3)?;
        (Some(t), Some(c))
    };
    Ok((v, f, vertex, face, texcoords, corners))
}

/// Copies `(key, names, array)` attribute tuples into properties; the array must be
/// C-contiguous, of one of the eight PLY types, with `len(names)` values per row.
fn properties_from_tuples(py: Python<'_>, tuples: Vec<(String, Vec<String>, Bound<'_, PyAny>)>) -> PyResult<Vec<crate::io::Property>> {
    use crate::io::{Column, Property};
    let mut out = Vec::with_capacity(tuples.len());
    for (key, names, array) in tuples {
        macro_rules! try_type {
            ($t:ty, $variant:ident) => {
                if let Ok(a) = array.extract::<PyReadonlyArrayDyn<'_, $t>>() {
                    let values = a
                        .as_slice()
                        .map_err(|_| mesh_error(py, format!("attribute '{key}' must be a C-contiguous array")))?
                        .to_vec();
                    out.push(Property { key, names, values: Column::$variant(values) });
                    continue;
                }
            };
        }
        try_type!(f64, F64);
        try_type!(f32, F32);
        try_type!(u8, U8);
        try_type!(i8, I8);
        try_type!(u16, U16);
        try_type!(i16, I16);
        try_type!(u32, U32);
        try_type!(i32, I32);
        return Err(mesh_error(py, format!("attribute '{key}' has a type no mesh format stores (use 8-, 16- or 32-bit integers or floats)")));
    }
    Ok(out)
}

/// Encodes a mesh and its attributes in the format of the extension `format` (`.ply`, …):
/// the file's bytes as a uint8 array (`crate::io::write_mesh_to_bytes`).
#[pyfunction]
#[pyo3(signature = (format, vertices, faces, vertex_attributes, face_attributes, texcoords=None, face_texcoords=None, ascii=false))]
#[allow(clippy::too_many_arguments)]
pub(super) fn encode_mesh<'py>(
    py: Python<'py>,
    format: &str,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    vertex_attributes: Vec<(String, Vec<String>, Bound<'py, PyAny>)>,
    face_attributes: Vec<(String, Vec<String>, Bound<'py, PyAny>)>,
    texcoords: Option<PyReadonlyArray2<'py, f64>>,
    face_texcoords: Option<PyReadonlyArray2<'py, i64>>,
    ascii: bool,
) -> PyResult<Bound<'py, PyArray1<u8>>> {
    let format = crate::io::Format::from_path(std::path::Path::new(&format!("mesh{format}")))
        .map_err(|e| mesh_error(py, e.to_string()))?;
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    let mut attributes = crate::io::Attributes {
        vertex: properties_from_tuples(py, vertex_attributes)?,
        face: properties_from_tuples(py, face_attributes)?,
        ..Default::default()
    };
    if let (Some(t), Some(c)) = (texcoords, face_texcoords) {
        if t.shape()[1] != 2 || c.shape()[1] != 3 {
            return Err(mesh_error(py, "texcoords must have shape (k, 2) and face_texcoords (m, 3)".into()));
        }
        attributes.texcoords = t.as_array().rows().into_iter().map(|r| [r[0], r[1]]).collect();
        attributes.corner_texcoords = c.as_array().rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
    }
    let file = crate::io::MeshFile { mesh, attributes };
    let bytes = run(py, move || crate::io::write_mesh_to_bytes(&file, format, ascii))?;
    Ok(PyArray1::from_vec(py, bytes))
}
