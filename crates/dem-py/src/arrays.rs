//! numpy conversions: vectors as float64 arrays of shape (n, 2), scalars as 1-D arrays, and
//! the reading of (n, 2) and (n,) inputs with their shapes checked, and serialisable values
//! as Python objects.

use crate::errors::invalid;
use dem_core::DVec2;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;

/// `v` as a float64 array of shape `(len, 2)`.
pub(crate) fn vec2s<'py>(
    py: Python<'py>,
    v: impl ExactSizeIterator<Item = DVec2>,
) -> Bound<'py, PyArray2<f64>> {
    let n = v.len();
    let mut a = Array2::<f64>::zeros((n, 2));
    for (k, p) in v.enumerate() {
        a[[k, 0]] = p.x;
        a[[k, 1]] = p.y;
    }
    a.into_pyarray(py)
}

/// `v` as a 1-D float64 array.
pub(crate) fn f64s<'py>(py: Python<'py>, v: impl Iterator<Item = f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v.collect())
}

/// `v` as a 1-D int64 array.
pub(crate) fn i64s<'py>(py: Python<'py>, v: impl Iterator<Item = i64>) -> Bound<'py, PyArray1<i64>> {
    PyArray1::from_vec(py, v.collect())
}

/// `v` as a 1-D bool array.
pub(crate) fn bools<'py>(py: Python<'py>, v: impl Iterator<Item = bool>) -> Bound<'py, PyArray1<bool>> {
    PyArray1::from_vec(py, v.collect())
}

/// `v` as a numpy array of str (dtype `<U..`).
pub(crate) fn strs<'py>(py: Python<'py>, v: Vec<&'static str>) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    np.call_method1("array", (v, "U"))
}

/// The rows of an `(n, 2)` array-like as vectors; `field` names it in the error.
pub(crate) fn read_vec2s(field: &str, a: &PyArrayLike2<'_, f64, AllowTypeChange>) -> PyResult<Vec<DVec2>> {
    let v = a.as_array();
    if v.ncols() != 2 {
        return Err(invalid(&format!("{field}.shape[1]"), v.ncols(), "2 (an (n, 2) array of x, y)"));
    }
    Ok(v.rows().into_iter().map(|r| DVec2::new(r[0], r[1])).collect())
}

/// Disk centres `positions` (n, 2) and `radii` (n,), their lengths checked against each
/// other (an error naming `radii.shape[0]`).
pub(crate) fn read_disks(
    positions: &PyArrayLike2<'_, f64, AllowTypeChange>,
    radii: &PyArrayLike1<'_, f64, AllowTypeChange>,
) -> PyResult<(Vec<DVec2>, Vec<f64>)> {
    let pos = read_vec2s("positions", positions)?;
    let r = read_f64s(radii);
    if r.len() != pos.len() {
        return Err(invalid("radii.shape[0]", r.len(), &format!("{} (one radius per position)", pos.len())));
    }
    Ok((pos, r))
}

/// A 1-D array-like as a vector.
pub(crate) fn read_f64s(a: &PyArrayLike1<'_, f64, AllowTypeChange>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

/// A point or vector given as `(x, y)`.
pub(crate) fn dvec(p: (f64, f64)) -> DVec2 {
    DVec2::new(p.0, p.1)
}

/// Converts a serialisable value to Python objects through JSON.
pub(crate) fn to_python<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text =
        serde_json::to_string(v).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}
