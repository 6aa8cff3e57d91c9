//! The Python extension module `holefill_rs._core`: thin conversions between numpy arrays
//! and the Rust core. The friendly API lives in `python/holefill_rs/`; the stub
//! `_core.pyi` documents this module's view.
//!
//! One file per area: the guard every export runs in (`guard.rs`), the numpy conversions
//! (`convert.rs`), and the exports of filling (`fill.rs`), cleaning and repair (`clean.rs`),
//! files (`io.rs`), the planar workflow (`planar.rs`), the surface operators and attributes
//! (`attributes.rs`), point clouds (`points.rs`) and thumbnails (`render.rs`).

mod attributes;
mod clean;
mod convert;
mod fill;
mod guard;
mod io;
mod planar;
mod points;
mod render;

use pyo3::prelude::*;

/// The compiled core of holefill.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(clean::validate_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(fill::detect_holes, m)?)?;
    m.add_function(wrap_pyfunction!(clean::clean, m)?)?;
    m.add_function(wrap_pyfunction!(clean::clean_maps, m)?)?;
    m.add_function(wrap_pyfunction!(attributes::harmonic_interpolation, m)?)?;
    m.add_function(wrap_pyfunction!(attributes::vertex_normals, m)?)?;
    m.add_function(wrap_pyfunction!(attributes::patch_borders, m)?)?;
    m.add_function(wrap_pyfunction!(fill::fill_holes, m)?)?;
    m.add_function(wrap_pyfunction!(fill::fill_file, m)?)?;
    m.add_function(wrap_pyfunction!(clean::repair, m)?)?;
    m.add_function(wrap_pyfunction!(attributes::laplacian_triplets, m)?)?;
    m.add_function(wrap_pyfunction!(attributes::voronoi_areas, m)?)?;
    m.add_function(wrap_pyfunction!(clean::self_intersections, m)?)?;
    m.add_function(wrap_pyfunction!(planar::planar_cdt, m)?)?;
    m.add_function(wrap_pyfunction!(planar::advancing_front_planar, m)?)?;
    m.add_function(wrap_pyfunction!(io::read_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(io::encode_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(render::render_faces, m)?)?;
    m.add_function(wrap_pyfunction!(points::farthest_point_sampling, m)?)?;
    m.add_function(wrap_pyfunction!(points::k_nearest, m)?)?;
    m.add_function(wrap_pyfunction!(points::k_smallest_per_row, m)?)?;
    m.add_function(wrap_pyfunction!(guard::_panic_for_test, m)?)?;
    // last: every function above, and any added before this line, raises MeshError on a panic
    guard::guard_functions(m)
}
