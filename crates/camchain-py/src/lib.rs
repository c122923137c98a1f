//! Thin PyO3 binding of camchain-core: conversions and errors, no physics.
use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", camchain_core::VERSION)?;
    Ok(())
}
