//! The exports that check and mend a mesh: `validate_mesh`, `clean`, `clean_maps`,
//! `repair`, `self_intersections`.

use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::CleanOptions;

use super::convert::{mesh_from_arrays, mesh_to_arrays, report_dict};
use super::guard::{mesh_error, run};

/// Checks a mesh's invariants (faces present, finite coordinates, indices in range).
#[pyfunction]
pub(super) fn validate_mesh(py: Python<'_>, vertices: PyReadonlyArray2<'_, f64>, faces: PyReadonlyArray2<'_, i64>) -> PyResult<()> {
    mesh_from_arrays(py, vertices, faces).map(|_| ())
}

/// Applies the `overrides` dictionary (option name → value, `None` for "off") to `options`.
fn apply_clean_overrides(py: Python<'_>, options: &mut CleanOptions, overrides: &Bound<'_, PyDict>) -> PyResult<()> {
    for (key, value) in overrides.iter() {
        let key: String = key.extract()?;
        let bad = |e: PyErr| mesh_error(py, format!("invalid option {key}: {e}"));
        match key.as_str() {
            "weld_tolerance" => options.weld_tolerance = value.extract().map_err(bad)?,
            "weld_only_joining_edges" => options.weld_only_joining_edges = value.extract().map_err(bad)?,
            "min_component_area_ratio" => options.min_component_area_ratio = value.extract().map_err(bad)?,
            "remove_degenerate_faces" => options.remove_degenerate_faces = value.extract().map_err(bad)?,
            "remove_duplicate_faces" => options.remove_duplicate_faces = value.extract().map_err(bad)?,
            "resolve_illegal_edges" => options.resolve_illegal_edges = value.extract().map_err(bad)?,
            "fix_orientation" => options.fix_orientation = value.extract().map_err(bad)?,
            "remove_non_orientable" => options.remove_non_orientable = value.extract().map_err(bad)?,
            "split_nonmanifold_vertices" => options.split_nonmanifold_vertices = value.extract().map_err(bad)?,
            "remove_unreferenced_vertices" => options.remove_unreferenced_vertices = value.extract().map_err(bad)?,
            _ => return Err(mesh_error(py, format!("unknown clean option '{key}'"))),
        }
    }
    Ok(())
}

/// The `CleanOptions` of a preset (`"default"` or `"non_destructive"`) with `options`
/// overriding single steps.
fn clean_options(py: Python<'_>, preset: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<CleanOptions> {
    let mut opts = match preset {
        "default" => CleanOptions::default(),
        "non_destructive" => CleanOptions::non_destructive(),
        other => return Err(mesh_error(py, format!("unknown clean preset '{other}' (default, non_destructive)"))),
    };
    if let Some(overrides) = options {
        apply_clean_overrides(py, &mut opts, overrides)?;
    }
    Ok(opts)
}

/// Cleans a mesh; returns `(vertices, faces, report)`. `preset` is `"default"` (every
/// step but small-component removal) or `"non_destructive"`; `options` overrides single
/// steps by their `CleanOptions` field names.
#[pyfunction]
#[pyo3(signature = (vertices, faces, *, preset="default", options=None))]
#[allow(clippy::type_complexity)]
pub(super) fn clean<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    preset: &str,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>, Bound<'py, PyDict>)> {
    let opts = clean_options(py, preset, options)?;
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    let (cleaned, report) = run(py, move || crate::clean(&mesh, &opts))?;
    let (v, f) = mesh_to_arrays(py, cleaned)?;
    Ok((v, f, report_dict(py, &report)?))
}

/// The output of [`clean_maps`]: vertices, faces, report, vertex map, face map, flipped.
type CleanedWithMaps<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<i64>>,
    Bound<'py, PyDict>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<bool>>,
);

/// [`clean`] that also returns where each output element comes from
/// (`crate::clean_with_maps`): `(vertices, faces, report, vertex_map int64 (n,), face_map
/// int64 (m,), flipped bool (m,))`.
#[pyfunction]
#[pyo3(signature = (vertices, faces, *, preset="default", options=None))]
pub(super) fn clean_maps<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    preset: &str,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<CleanedWithMaps<'py>> {
    let opts = clean_options(py, preset, options)?;
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    let (cleaned, report, maps) = run(py, move || crate::clean_with_maps(&mesh, &opts))?;
    let (v, f) = mesh_to_arrays(py, cleaned)?;
    Ok((
        v,
        f,
        report_dict(py, &report)?,
        PyArray1::from_iter(py, maps.vertex.iter().map(|&i| i as i64)),
        PyArray1::from_iter(py, maps.face.iter().map(|&i| i as i64)),
        PyArray1::from_vec(py, maps.flipped),
    ))
}

/// What `repair` hands Python: the mesh, the report's JSON, the vertex and face maps and
/// the faces' flips.
type RepairArrays<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<i64>>,
    String,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<bool>>,
);

/// Repairs a mesh; returns `(vertices, faces, report_json, vertex_map, face_map, flipped)`:
/// `vertex_map[i]` (`face_map[j]`) is the input vertex (face) of output vertex `i` (face
/// `j`), or -1 for one a patch added; `flipped[j]` whether the cleaning flipped face `j`.
#[pyfunction]
#[pyo3(signature = (vertices, faces, *, keep_borders=false, max_rounds=8, threads=None))]
#[allow(clippy::type_complexity)]
pub(super) fn repair<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    keep_borders: bool,
    max_rounds: usize,
    threads: Option<usize>,
) -> PyResult<RepairArrays<'py>> {
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    let options = crate::RepairOptions { keep_borders, max_rounds, threads };
    let (repaired, report) = run(py, move || crate::repair(&mesh, &options))?;
    let (v, f) = mesh_to_arrays(py, repaired)?;
    let signed = |map: &[u32]| -> Vec<i64> {
        map.iter().map(|&w| if w == crate::INVALID { -1 } else { w as i64 }).collect()
    };
    let (vertex_map, face_map) = (signed(&report.vertex_map), signed(&report.face_map));
    let flipped = PyArray1::from_vec(py, report.face_flipped.clone());
    Ok((v, f, report.to_json(), PyArray1::from_vec(py, vertex_map), PyArray1::from_vec(py, face_map), flipped))
}

/// Number of pairs of faces that intersect other than along shared vertices or edges
/// (`crate::self_intersections`), for the benchmark's breakage counts.
#[pyfunction]
pub(super) fn self_intersections(py: Python<'_>, vertices: PyReadonlyArray2<'_, f64>, faces: PyReadonlyArray2<'_, i64>) -> PyResult<usize> {
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    run(py, move || Ok(crate::self_intersections(&mesh).len()))
}
