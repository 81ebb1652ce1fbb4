//! Plain data (`shellflow_session::Plain`) as Python objects: numeric arrays as numpy arrays of
//! their shape, maps as dicts (in their key order), lists, tuples, numbers, text; and Python
//! values given to `set=` as `SetValue`s.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use shellflow_session::{Plain, SetValue};

/// `plain` as a Python object.
pub fn to_python(py: Python<'_>, plain: Plain) -> PyResult<Bound<'_, PyAny>> {
    Ok(match plain {
        Plain::None => py.None().into_bound(py),
        Plain::Bool(b) => PyBool::new(py, b).to_owned().into_any(),
        Plain::Int(i) => i.into_pyobject(py)?.into_any(),
        Plain::Float(x) => PyFloat::new(py, x).into_any(),
        Plain::Text(t) => PyString::new(py, &t).into_any(),
        Plain::List(items) => {
            let items: Vec<Bound<'_, PyAny>> = items.into_iter().map(|p| to_python(py, p)).collect::<PyResult<_>>()?;
            PyList::new(py, items)?.into_any()
        }
        Plain::Tuple(items) => {
            let items: Vec<Bound<'_, PyAny>> = items.into_iter().map(|p| to_python(py, p)).collect::<PyResult<_>>()?;
            PyTuple::new(py, items)?.into_any()
        }
        Plain::Map(entries) => {
            let dict = PyDict::new(py);
            for (key, value) in entries {
                dict.set_item(key, to_python(py, value)?)?;
            }
            dict.into_any()
        }
        Plain::Floats { shape, data } => PyArray1::from_vec(py, data).reshape(shape)?.into_any(),
        Plain::Ints { shape, data } => PyArray1::from_vec(py, data).reshape(shape)?.into_any(),
        Plain::Bools(data) => PyArray1::from_vec(py, data).into_any(),
        Plain::Texts(texts) => {
            // numpy's own string array (dtype `<U…`), so `piece["move_type"] == "wall"` works.
            let list = PyList::new(py, texts)?;
            py.import("numpy")?.call_method1("asarray", (list,))?
        }
    })
}

/// A Python value given for a parameter: bool, int, float, str, None, or a tuple / list of them.
pub fn set_value(value: &Bound<'_, PyAny>) -> PyResult<SetValue> {
    if value.is_none() {
        Ok(SetValue::Absent)
    } else if value.is_instance_of::<PyBool>() {
        Ok(SetValue::Bool(value.extract()?))
    } else if value.is_instance_of::<PyInt>() {
        Ok(SetValue::Int(value.extract()?))
    } else if value.is_instance_of::<PyFloat>() {
        Ok(SetValue::Float(value.extract()?))
    } else if value.is_instance_of::<PyString>() {
        Ok(SetValue::Text(value.extract()?))
    } else if value.is_instance_of::<PyTuple>() || value.is_instance_of::<PyList>() {
        let items: Vec<SetValue> = value.try_iter()?.map(|item| set_value(&item?)).collect::<PyResult<_>>()?;
        Ok(SetValue::Tuple(items))
    } else if value.hasattr("__index__")? {
        // numpy's integers and other integral numbers.
        Ok(SetValue::Int(value.call_method0("__index__")?.extract()?))
    } else if let Ok(x) = value.extract::<f64>() {
        // numpy's other scalars and other real numbers.
        Ok(SetValue::Float(x))
    } else {
        Err(PyTypeError::new_err(format!(
            "a parameter value must be a bool, int, float, str, None, or a tuple of them; got {}",
            value.get_type().name()?
        )))
    }
}
