//! The exports of hole detection and filling: `detect_holes`, `fill_holes`, `fill_file`.

use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::{Fairing, FillMethod, FillOptions, HalfEdgeMesh, NonManifoldPolicy};

use super::convert::{hole_dict, mesh_from_arrays, mesh_to_arrays, report_dict};
use super::guard::{mesh_error, run};
use super::io::{file_arrays, FileArrays};

/// Boundary loops of a mesh: `{"holes": [dict, ...], "nonmanifold": dict}`.
#[pyfunction]
pub(super) fn detect_holes<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    let (holes, report) = run(py, move || {
        let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split)?;
        Ok((crate::detect_holes(&he), *he.report()))
    })?;
    let out = PyDict::new(py);
    let list = PyList::empty(py);
    for h in &holes {
        list.append(hole_dict(py, h)?)?;
    }
    out.set_item("holes", list)?;
    out.set_item("nonmanifold", report_dict(py, &report)?)?;
    Ok(out)
}

/// The [`FillOptions`] of the arguments of [`fill_holes`] and [`fill_file`], the method
/// and the fairing by their names.
#[allow(clippy::too_many_arguments)]
fn fill_options(
    py: Python<'_>,
    method: &str,
    max_hole_edges: Option<usize>,
    max_hole_diameter: Option<f64>,
    keep_borders: bool,
    holes: Option<Vec<usize>>,
    threads: Option<usize>,
    fair: &str,
    refine: bool,
    density: f64,
    clean_first: bool,
    fill_pierced_loops: bool,
) -> PyResult<FillOptions> {
    let Some(method) = FillMethod::from_name(method) else {
        let names: Vec<&str> = FillMethod::ALL.iter().map(|m| m.name()).collect();
        return Err(mesh_error(py, format!("unknown fill method '{method}' (choose from {})", names.join(", "))));
    };
    let Some(fairing) = Fairing::from_name(fair) else {
        let names: Vec<&str> = Fairing::ALL.iter().map(|f| f.name()).collect();
        return Err(mesh_error(py, format!("unknown fairing '{fair}' (choose from {})", names.join(", "))));
    };
    Ok(FillOptions {
        method,
        max_hole_edges,
        max_hole_diameter,
        keep_borders,
        holes,
        threads,
        fairing,
        refine,
        density,
        clean_first,
        fill_pierced_loops,
    })
}

/// Fills holes; returns `(vertices, faces, report_json)`. The first vertices and faces of
/// the result are the input's (cleaned with `clean_first`), unchanged and in order.
#[pyfunction]
#[pyo3(signature = (vertices, faces, *, method="auto", max_hole_edges=None, max_hole_diameter=None,
    keep_borders=false, holes=None, threads=None, fair="auto", refine=true, density=1.0,
    clean_first=false, fill_pierced_loops=true))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub(super) fn fill_holes<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    method: &str,
    max_hole_edges: Option<usize>,
    max_hole_diameter: Option<f64>,
    keep_borders: bool,
    holes: Option<Vec<usize>>,
    threads: Option<usize>,
    fair: &str,
    refine: bool,
    density: f64,
    clean_first: bool,
    fill_pierced_loops: bool,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>, String)> {
    let options = fill_options(
        py, method, max_hole_edges, max_hole_diameter, keep_borders, holes, threads, fair, refine, density,
        clean_first, fill_pierced_loops,
    )?;
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    let (filled, report) = run(py, move || crate::fill_holes(&mesh, &options))?;
    let (v, f) = mesh_to_arrays(py, filled)?;
    Ok((v, f, report.to_json()))
}

/// What [`fill_file`] did: the report's JSON when it wrote the output, or the arrays of the
/// input (as [`read_mesh`](super::io::read_mesh) gives them) when the file carries attributes.
type FilledFile<'py> = (Option<String>, Option<FileArrays<'py>>);

/// Reads the mesh file `input`, fills its holes and writes the result to `output`
/// atomically (binary PLY and STL), all in the core, the mesh never crossing into numpy:
/// `(report_json, None)`. A file that carries attributes (which the Python side carries
/// over to the new vertices) is neither filled nor written: `(None, arrays)`, its arrays
/// as [`read_mesh`] returns them. Options as for [`fill_holes`].
#[pyfunction]
#[pyo3(signature = (input, output, *, method="auto", max_hole_edges=None, max_hole_diameter=None,
    keep_borders=false, holes=None, threads=None, fair="auto", refine=true, density=1.0,
    clean_first=false, fill_pierced_loops=true))]
#[allow(clippy::too_many_arguments)]
pub(super) fn fill_file<'py>(
    py: Python<'py>,
    input: String,
    output: String,
    method: &str,
    max_hole_edges: Option<usize>,
    max_hole_diameter: Option<f64>,
    keep_borders: bool,
    holes: Option<Vec<usize>>,
    threads: Option<usize>,
    fair: &str,
    refine: bool,
    density: f64,
    clean_first: bool,
    fill_pierced_loops: bool,
) -> PyResult<FilledFile<'py>> {
    let options = fill_options(
        py, method, max_hole_edges, max_hole_diameter, keep_borders, holes, threads, fair, refine, density,
        clean_first, fill_pierced_loops,
    )?;
    let outcome = run(py, move || {
        let file = crate::io::read_mesh(&input)?;
        if !file.attributes.is_empty() {
            return Ok(Err(file));
        }
        let (filled, report) = crate::fill_holes(&file.mesh, &options)?;
        drop(file);
        crate::cancel::check()?;
        let written = crate::io::MeshFile { mesh: filled, attributes: crate::io::Attributes::default() };
        crate::io::write_mesh(&output, &written, false)?;
        Ok(Ok(report.to_json()))
    })?;
    match outcome {
        Ok(report) => Ok((Some(report), None)),
        Err(file) => Ok((None, Some(file_arrays(py, file)?))),
    }
}
