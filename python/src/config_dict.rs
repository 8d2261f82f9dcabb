//! A Python dict as TOML text, so that a configuration given as a dict goes through wvbi's own
//! reader (the same checks and messages as a file; the file is named `<dict>`).

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// The TOML value of a Python object (`at` names it in errors).
pub(crate) fn value(obj: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    // bool before int: Python's bool is an int.
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(obj.extract::<i64>().map_err(
            |_| PyTypeError::new_err(format!("`{at}`: the integer does not fit in 64 bits")),
        )?));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(toml::Value::Float(f.value()));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_str()?.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return table(d, at).map(toml::Value::Table);
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            items.push(value(&item?, &format!("{at}[{i}]"))?);
        }
        return Ok(toml::Value::Array(items));
    }
    // numpy scalars and arrays: through their Python values (`tolist` gives floats and lists).
    if obj.hasattr("tolist")? {
        return value(&obj.call_method0("tolist")?, at);
    }
    let type_name = obj.get_type().name()?.to_string();
    Err(PyTypeError::new_err(format!(
        "`{at}`: a {type_name} has no TOML form (expected bool, int, float, str, list or dict)"
    )))
}

fn table(dict: &Bound<'_, PyDict>, at: &str) -> PyResult<toml::Table> {
    let mut out = toml::Table::new();
    for (key, item) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| PyTypeError::new_err(format!("`{at}`: every key must be a str")))?;
        let path = if at.is_empty() {
            key.clone()
        } else {
            format!("{at}.{key}")
        };
        out.insert(key, value(&item, &path)?);
    }
    Ok(out)
}

/// The TOML text of a configuration dict.
pub(crate) fn toml_text(dict: &Bound<'_, PyDict>) -> PyResult<String> {
    let t = table(dict, "")?;
    toml::to_string(&t).map_err(|e| PyTypeError::new_err(format!("the dict has no TOML form: {e}")))
}
