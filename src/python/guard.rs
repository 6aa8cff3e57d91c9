//! The panic-catching guard of the exports: the work of each call on a worker thread
//! without the GIL (errors and panics raised as `MeshError`, Ctrl-C as a cancellation),
//! and the wrapper that catches a panic anywhere else in an export.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple, PyType};

use crate::Error;

/// Raises `holefill_rs.errors.MeshError` with `message`.
pub(super) fn mesh_error(py: Python<'_>, message: String) -> PyErr {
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
pub(super) fn run<T: Send + 'static>(py: Python<'_>, work: impl FnOnce() -> Result<T, Error> + Send + 'static) -> PyResult<T> {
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
pub(super) fn _panic_for_test(py: Python<'_>, where_: &str) -> PyResult<()> {
    match where_ {
        "run" => run(py, || -> Result<(), Error> { panic!("a panic inside run, on purpose") }),
        _ => panic!("a panic outside run, on purpose"),
    }
}

/// Replaces every function of module `m` by its [`Guarded`] wrapper.
pub(super) fn guard_functions(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let builtin = py.import("types")?.getattr("BuiltinFunctionType")?;
    let functions: Vec<_> = m.dict().iter().filter(|(_, value)| value.is_instance(&builtin).unwrap_or(false)).collect();
    for (name, function) in functions {
        m.setattr(name.cast_into::<pyo3::types::PyString>()?, Guarded { function: function.unbind() })?;
    }
    Ok(())
}
