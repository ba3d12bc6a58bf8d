use pyo3::prelude::*;
#[pymodule]
fn _sesp(_m: &Bound<'_, PyModule>) -> PyResult<()> { Ok(()) }
