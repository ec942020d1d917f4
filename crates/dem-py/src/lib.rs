//! # dem-py
//!
//! The Python extension module `ceramdem` (built with maturin: `pip install ./crates/dem-py`):
//! materials, specimen genesis, pores, the UCS and bending lab tests and the low-level world
//! of the Rust crates, with numpy arrays in SI units and Rust errors as Python exceptions.
//! The Python-side documentation is in `README.md` and the stub `python/ceramdem/__init__.pyi`.

mod arrays;
mod errors;
mod lab;
mod lab_plus;
mod material;
mod specimen;
mod statics;
mod stepping;
mod study;
mod world;

use pyo3::prelude::*;

/// The native part of the `ceramdem` Python package (`ceramdem._native`).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // The workspace version, the one version of the package (pyproject.toml reads it too).
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("SimulationError", m.py().get_type::<errors::SimulationError>())?;
    m.add_class::<material::PyContact>()?;
    m.add_class::<material::PyBond>()?;
    m.add_class::<material::PyMaterial>()?;
    m.add_class::<specimen::PySpecimen>()?;
    m.add_class::<specimen::PyPore>()?;
    m.add_class::<specimen::PyCarveReport>()?;
    m.add_class::<world::PyWorld>()?;
    m.add_class::<lab::PyUcsTest>()?;
    m.add_class::<lab::UcsResultPy>()?;
    m.add_class::<lab::PyUcsSample>()?;
    m.add_class::<lab::PyBendTest>()?;
    m.add_class::<lab::BendResultPy>()?;
    m.add_class::<lab::PyBendSample>()?;
    m.add_class::<statics::PyStaticUcsResult>()?;
    m.add_function(wrap_pyfunction!(specimen::pack, m)?)?;
    m.add_function(wrap_pyfunction!(specimen::place_pores, m)?)?;
    m.add_function(wrap_pyfunction!(specimen::equal_content_b, m)?)?;
    m.add_function(wrap_pyfunction!(specimen::table4, m)?)?;
    m.add_function(wrap_pyfunction!(lab::ucs, m)?)?;
    m.add_function(wrap_pyfunction!(lab::three_point_bend, m)?)?;
    m.add_function(wrap_pyfunction!(lab::senb, m)?)?;
    m.add_function(wrap_pyfunction!(statics::static_ucs, m)?)?;
    m.add_function(wrap_pyfunction!(study::run_study, m)?)?;
    m.add_function(wrap_pyfunction!(statics::modulus_ratio, m)?)?;
    m.add_function(wrap_pyfunction!(study::calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(lab_plus::biaxial, m)?)?;
    m.add_function(wrap_pyfunction!(lab_plus::brazilian, m)?)?;
    m.add_function(wrap_pyfunction!(lab_plus::tension, m)?)?;
    Ok(())
}
