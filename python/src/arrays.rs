//! numpy arrays in and out: vectors of the library (`Joints`, `Vector4`) as float64 arrays,
//! and the checks of what comes back from Python (shape, finite values), with messages that
//! name what was wrong.

use nalgebra::Vector4;
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods, ToPyArray};
use pyo3::prelude::*;
use visuomotor::robot::Joints;

/// A 3-vector as a float64 array (3,).
pub fn to_py3<'py>(py: Python<'py>, v: &Joints) -> Bound<'py, PyArray1<f64>> {
    v.as_slice().to_pyarray(py)
}

/// A 4-vector as a float64 array (4,).
pub fn to_py4<'py>(py: Python<'py>, v: &Vector4<f64>) -> Bound<'py, PyArray1<f64>> {
    v.as_slice().to_pyarray(py)
}

/// `n` finite floats from any array-like of shape (n,) (a numpy array, a list, a tuple); the
/// reason otherwise.
pub fn floats(obj: &Bound<'_, PyAny>, n: usize) -> Result<Vec<f64>, String> {
    let py = obj.py();
    let np = py.import("numpy").map_err(|e| e.to_string())?;
    let arr = np
        .call_method1("asarray", (obj, "float64"))
        .map_err(|e| format!("not an array of numbers ({})", e.value(py)))?;
    let arr = arr
        .cast_into::<numpy::PyArrayDyn<f64>>()
        .map_err(|e| e.to_string())?;
    if arr.shape() != [n] {
        return Err(format!("expected shape ({n},), got {:?}", arr.shape()));
    }
    let v: Vec<f64> = arr.to_vec().map_err(|e| e.to_string())?;
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(format!("element {i} is {x}, not a finite number"));
    }
    Ok(v)
}

/// 3 joint angles (rad) from Python, checked.
pub fn joints_from(obj: &Bound<'_, PyAny>) -> Result<Joints, String> {
    let v = floats(obj, 3).map_err(|e| format!("returned {e}"))?;
    Ok(Joints::new(v[0], v[1], v[2]))
}
