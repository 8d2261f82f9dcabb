//! numpy arrays in and out: an input is a 1-D (or, where said, 2-D) float64 array, borrowed
//! without a copy when it is contiguous; anything else is a `TypeError` naming the argument, its
//! dtype and shape. Outputs are new arrays owning the Rust vectors (no copy).

use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// The samples of a 1-D float64 argument: the array itself when contiguous, else a copy.
pub(crate) enum Samples<'py> {
    Borrowed(PyReadonlyArray1<'py, f64>),
    Copied(Vec<f64>),
}

impl Samples<'_> {
    /// The samples as a slice.
    pub(crate) fn as_slice(&self) -> &[f64] {
        match self {
            Samples::Borrowed(a) => a.as_slice().expect("checked contiguous when borrowed"),
            Samples::Copied(v) => v,
        }
    }
}

fn wrong_array(name: &str, expected: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    if let Ok(array) = obj.cast::<PyUntypedArray>() {
        let dtype = array
            .dtype()
            .str()
            .map(|s| s.to_string())
            .unwrap_or_else(|_| "?".into());
        PyTypeError::new_err(format!(
            "{name}: expected {expected}, got a {}-D array of dtype {dtype} with shape {}",
            array.ndim(),
            python_shape(array.shape())
        ))
    } else {
        let type_name = obj
            .get_type()
            .name()
            .map(|s| s.to_string())
            .unwrap_or_else(|_| "?".into());
        PyTypeError::new_err(format!(
            "{name}: expected {expected}, got {type_name} (convert with \
             numpy.asarray({name}, dtype=numpy.float64))"
        ))
    }
}

/// A shape as Python prints it: `(3,)`, `(2, 3)`.
fn python_shape(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    }
}

fn borrowed_elsewhere(name: &str) -> PyErr {
    PyValueError::new_err(format!(
        "{name}: the array is being written elsewhere (a mutable borrow is active)"
    ))
}

/// A 1-D float64 argument called `name` in messages.
pub(crate) fn samples<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Samples<'py>> {
    let Ok(array) = obj.cast::<PyArray1<f64>>() else {
        return Err(wrong_array(name, "a 1-D numpy array of float64", obj));
    };
    let readonly = array.try_readonly().map_err(|_| borrowed_elsewhere(name))?;
    if readonly.as_slice().is_ok() {
        Ok(Samples::Borrowed(readonly))
    } else {
        Ok(Samples::Copied(readonly.as_array().to_vec()))
    }
}

/// A 2-D float64 argument as (rows, columns, row-major values).
pub(crate) fn matrix(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(usize, usize, Vec<f64>)> {
    let Ok(array) = obj.cast::<PyArray2<f64>>() else {
        return Err(wrong_array(name, "a 2-D numpy array of float64", obj));
    };
    let readonly: PyReadonlyArray2<'_, f64> =
        array.try_readonly().map_err(|_| borrowed_elsewhere(name))?;
    let view = readonly.as_array();
    let (rows, columns) = view.dim();
    Ok((rows, columns, view.iter().copied().collect()))
}

/// A new 1-D array owning `values`.
pub(crate) fn vector<'py>(py: Python<'py>, values: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, values)
}

/// A new C-ordered array of shape `shape` owning `values` (`values.len()` = the product).
pub(crate) fn shaped<'py, T: numpy::Element>(
    py: Python<'py>,
    values: Vec<T>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, values)
        .reshape(shape.to_vec())?
        .into_any())
}
