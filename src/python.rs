//! The Python extension module `holefill_rs._core`: thin conversions between numpy arrays
//! and the Rust core. The friendly API lives in `python/holefill_rs/`; the stub
//! `_core.pyi` documents this module's view.

use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple, PyType};

use crate::{CleanOptions, Error, Fairing, FillMethod, FillOptions, HalfEdgeMesh, Hole, Mesh, NonManifoldPolicy};

/// Raises `holefill_rs.errors.MeshError` with `message`.
fn mesh_error(py: Python<'_>, message: String) -> PyErr {
    match py
        .import("holefill_rs.errors")
        .and_then(|m| m.getattr("MeshError"))
        .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from))
    {
        Ok(cls) => PyErr::from_type(cls, message),
        Err(_) => pyo3::exceptions::PyValueError::new_err(message),
    }
}

/// The `MeshError` of a caught panic, its message included.
fn panic_error(py: Python<'_>, what: &str) -> PyErr {
    mesh_error(py, format!("internal error in holefill (please report): {what}"))
}

/// The message of a panic's payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "unknown".into())
}

/// Runs `work` without the GIL on a worker thread and turns both errors and panics into
/// `MeshError`. The calling thread waits for it and checks for signals every 50 ms: on
/// Ctrl-C it raises the work's [`Cancel`](crate::cancel::Cancel) flag (the fill stops at its
/// next check), gives it a second to stop and raises `KeyboardInterrupt` (a stage that is
/// not between checks by then finishes on its own and its result is dropped).
fn run<T: Send + 'static>(py: Python<'_>, work: impl FnOnce() -> Result<T, Error> + Send + 'static) -> PyResult<T> {
    use std::sync::mpsc::RecvTimeoutError;
    use std::time::Duration;
    let flag = crate::cancel::Cancel::new();
    let (done, outcome) = std::sync::mpsc::sync_channel(1);
    let worker = flag.clone();
    let spawned = std::thread::Builder::new().name("holefill".into()).stack_size(64 << 20).spawn(move || {
        let result = worker.run(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)));
        let _ = done.send(result);
    });
    if let Err(e) = spawned {
        return Err(pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start a worker thread: {e}")));
    }
    let waited: PyResult<std::thread::Result<Result<T, Error>>> = py.detach(move || loop {
        match outcome.recv_timeout(Duration::from_millis(50)) {
            Ok(result) => return Ok(result),
            Err(RecvTimeoutError::Timeout) => {
                if let Err(signal) = Python::attach(|py| py.check_signals()) {
                    flag.cancel();
                    let _ = outcome.recv_timeout(Duration::from_secs(1));
                    return Err(signal);
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(pyo3::exceptions::PyRuntimeError::new_err("the worker thread stopped without a result"))
            }
        }
    });
    match waited? {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(err)) => Err(mesh_error(py, err.to_string())),
        Err(panic) => Err(panic_error(py, &panic_message(panic.as_ref()))),
    }
}

// An exported function as the module hands it out: a panic outside `run` (converting
// arrays, building results), which PyO3 would raise as `PanicException`, is caught here
// and raised as `MeshError`, so that no export, present or added later, lets one through.
// `__wrapped__` is the function itself (`inspect.signature` follows it), `__doc__` its
// documentation (a `///` comment here would take its place).
#[pyclass(module = "holefill_rs._core", frozen)]
struct Guarded {
    function: Py<PyAny>,
}

#[pymethods]
impl Guarded {
    #[pyo3(signature = (*args, **kwargs))]
    fn __call__(&self, py: Python<'_>, args: &Bound<'_, PyTuple>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Py<PyAny>> {
        // fetching the PanicException resumes the panic (PyO3's rule), so it is caught here
        let called = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.function.bind(py).call(args, kwargs)));
        match called {
            Ok(result) => result.map(Bound::unbind),
            Err(panic) => Err(panic_error(py, &panic_message(panic.as_ref()))),
        }
    }

    #[getter]
    fn __wrapped__(&self, py: Python<'_>) -> Py<PyAny> {
        self.function.clone_ref(py)
    }

    #[getter]
    fn __doc__(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(self.function.bind(py).getattr("__doc__")?.unbind())
    }

    #[getter]
    fn __name__(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(self.function.bind(py).getattr("__name__")?.unbind())
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("<holefill_rs._core.{}>", self.__name__(py)?))
    }
}

/// Panics on purpose, inside [`run`] (`where_ = "run"`) or outside it (`"outside"`), so
/// that a test can check that the panic arrives as `MeshError`. Not part of the API.
#[pyfunction]
fn _panic_for_test(py: Python<'_>, where_: &str) -> PyResult<()> {
    match where_ {
        "run" => run(py, || -> Result<(), Error> { panic!("a panic inside run, on purpose") }),
        _ => panic!("a panic outside run, on purpose"),
    }
}

/// Replaces every function of module `m` by its [`Guarded`] wrapper.
fn guard_functions(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let builtin = py.import("types")?.getattr("BuiltinFunctionType")?;
    let functions: Vec<_> = m.dict().iter().filter(|(_, value)| value.is_instance(&builtin).unwrap_or(false)).collect();
    for (name, function) in functions {
        m.setattr(name.cast_into::<pyo3::types::PyString>()?, Guarded { function: function.unbind() })?;
    }
    Ok(())
}

/// Copies `(n, 3)` arrays into a validated [`Mesh`].
fn mesh_from_arrays(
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
type MeshArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

/// `(vertices float64 (n,3), faces int64 (m,3))` numpy arrays of a mesh.
/// The positions move into the array without a copy; the faces are widened to int64.
fn mesh_to_arrays<'py>(py: Python<'py>, mesh: Mesh) -> PyResult<MeshArrays<'py>> {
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
fn report_dict<'py>(py: Python<'py>, report: &impl serde::Serialize) -> PyResult<Bound<'py, PyDict>> {
    let text = serde_json::to_string(report).map_err(|e| mesh_error(py, format!("report not serialisable: {e}")))?;
    py.import("json")?
        .call_method1("loads", (text,))?
        .cast_into::<PyDict>()
        .map_err(PyErr::from)
}

/// A hole's dict, its `vertices` as an int64 array.
fn hole_dict<'py>(py: Python<'py>, hole: &Hole) -> PyResult<Bound<'py, PyDict>> {
    let d = report_dict(py, hole)?;
    d.set_item("vertices", PyArray1::from_iter(py, hole.vertices.iter().map(|&v| v as i64)))?;
    Ok(d)
}

/// Checks a mesh's invariants (faces present, finite coordinates, indices in range).
#[pyfunction]
fn validate_mesh(py: Python<'_>, vertices: PyReadonlyArray2<'_, f64>, faces: PyReadonlyArray2<'_, i64>) -> PyResult<()> {
    mesh_from_arrays(py, vertices, faces).map(|_| ())
}

/// Boundary loops of a mesh: `{"holes": [dict, ...], "nonmanifold": dict}`.
#[pyfunction]
fn detect_holes<'py>(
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
fn clean<'py>(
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
fn clean_maps<'py>(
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
fn fill_holes<'py>(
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

/// What [`fill_file`] did: the report's JSON when it wrote the output, or the arrays of
/// the input (as [`read_mesh`] gives them) when the file carries attributes.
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
fn fill_file<'py>(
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
fn repair<'py>(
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
fn self_intersections(py: Python<'_>, vertices: PyReadonlyArray2<'_, f64>, faces: PyReadonlyArray2<'_, i64>) -> PyResult<usize> {
    let mesh = mesh_from_arrays(py, vertices, faces)?;
    run(py, move || Ok(crate::self_intersections(&mesh).len()))
}

/// Copies an `(n, 2)` float64 array into points, checking the shape and finiteness.
fn points_2d(py: Python<'_>, name: &str, array: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 2]>> {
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

/// `(rows, cols)` int64 array from a flat vector.
fn index_array<'py>(py: Python<'py>, flat: Vec<i64>, cols: usize) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let rows = flat.len() / cols;
    PyArray1::from_vec(py, flat).reshape([rows, cols])
}

/// The (constrained) Delaunay triangulation of planar points, for the planar workflow:
/// `triangles int64 (k, 3)`, counter-clockwise, over the input's indices, covering the
/// convex hull. Every constraint edge is an edge of the result (split at input points
/// that lie exactly on it). Duplicate points, crossing constraints, bad indices and
/// collinear input raise `MeshError`.
#[pyfunction]
fn planar_cdt<'py>(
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
fn advancing_front_planar<'py>(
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

/// The cotangent Laplacian of a mesh as `(rows int64, cols int64, values float64)`
/// triplets, sorted, symmetric, rows summing to zero (`crate::fair::cotangent_laplacian`).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn laplacian_triplets<'py>(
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
fn voronoi_areas<'py>(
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
fn harmonic_interpolation<'py>(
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
fn vertex_normals<'py>(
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
fn patch_borders<'py>(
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

/// An RGB picture `uint8 (height, width, 3)` of the mesh with flat-shaded faces in
/// `face_colors uint8 (m, 3)`, seen from `elevation`/`azimuth` degrees (`crate::render::render_faces`).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn render_faces<'py>(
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
type FileArrays<'py> = (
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
fn read_mesh<'py>(py: Python<'py>, path: String) -> PyResult<FileArrays<'py>> {
    let file = run(py, move || crate::io::read_mesh(&path))?;
    file_arrays(py, file)
}

/// The arrays of a file read (see [`FileArrays`]).
fn file_arrays<'py>(py: Python<'py>, file: crate::io::MeshFile) -> PyResult<FileArrays<'py>> {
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
fn encode_mesh<'py>(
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

/// The compiled core of holefill.
/// `(n, 3)` float64 points as a vector (`name` in the error message).
fn points_3d(py: Python<'_>, name: &str, array: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 3]>> {
    if array.shape()[1] != 3 {
        return Err(mesh_error(py, format!("{name} must have shape (n, 3), got ({}, {})", array.shape()[0], array.shape()[1])));
    }
    Ok(array.as_array().rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// Farthest-point sampling (`crate::points::farthest_point_sampling`): int64 `(count,)` in sampling order.
#[pyfunction]
#[pyo3(signature = (points, count, start = 0))]
fn farthest_point_sampling<'py>(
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
fn k_nearest<'py>(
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

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(validate_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(detect_holes, m)?)?;
    m.add_function(wrap_pyfunction!(clean, m)?)?;
    m.add_function(wrap_pyfunction!(clean_maps, m)?)?;
    m.add_function(wrap_pyfunction!(harmonic_interpolation, m)?)?;
    m.add_function(wrap_pyfunction!(vertex_normals, m)?)?;
    m.add_function(wrap_pyfunction!(patch_borders, m)?)?;
    m.add_function(wrap_pyfunction!(fill_holes, m)?)?;
    m.add_function(wrap_pyfunction!(fill_file, m)?)?;
    m.add_function(wrap_pyfunction!(repair, m)?)?;
    m.add_function(wrap_pyfunction!(laplacian_triplets, m)?)?;
    m.add_function(wrap_pyfunction!(voronoi_areas, m)?)?;
    m.add_function(wrap_pyfunction!(self_intersections, m)?)?;
    m.add_function(wrap_pyfunction!(planar_cdt, m)?)?;
    m.add_function(wrap_pyfunction!(advancing_front_planar, m)?)?;
    m.add_function(wrap_pyfunction!(read_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(encode_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(render_faces, m)?)?;
    m.add_function(wrap_pyfunction!(farthest_point_sampling, m)?)?;
    m.add_function(wrap_pyfunction!(k_nearest, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    // last: every function above, and any added before this line, raises MeshError on a panic
    guard_functions(m)
}
