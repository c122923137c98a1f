//! Linearisation helpers: the state layout and the state rates at a given
//! state, for `camchain.studies.modes` (conversions only).
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use camchain_core::linearise::{free_states, rates};
use camchain_core::state::Inertia;

use crate::Simulation;

/// The current state (q, v) with the name of every entry, which entries move
/// freely and which are first-order states.
#[pyfunction]
pub fn linearisation<'py>(
    py: Python<'py>,
    sim: PyRef<'py, Simulation>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = &sim.inner;
    let l = &s.model.layout;
    let mut names = vec![String::new(); l.len];
    let mut first_order = vec![false; l.len];
    for b in &l.blocks {
        for (j, i) in b.range.clone().enumerate() {
            names[i] = format!("{}[{}]", b.name, j);
            first_order[i] = b.inertia == Inertia::FirstOrder;
        }
    }
    let out = PyDict::new(py);
    out.set_item("q", PyArray1::from_slice(py, &s.data.q))?;
    out.set_item("v", PyArray1::from_slice(py, &s.data.v))?;
    out.set_item("names", names)?;
    out.set_item("free", free_states(&s.model))?;
    out.set_item("first_order", first_order)?;
    Ok(out)
}

/// A pair of state vectors for Python.
type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// (dq/dt, dv/dt) at positions q and velocities v, without friction if
/// `frictionless`; the simulation is left there.
#[pyfunction]
#[pyo3(signature = (sim, q, v, frictionless=false))]
pub fn state_rates<'py>(
    py: Python<'py>,
    mut sim: PyRefMut<'py, Simulation>,
    q: Vec<f64>,
    v: Vec<f64>,
    frictionless: bool,
) -> PyResult<Pair<'py>> {
    let n = sim.inner.model.layout.len;
    if q.len() != n || v.len() != n {
        return Err(PyValueError::new_err(format!(
            "q has {} and v {} values, the state has {n}",
            q.len(),
            v.len()
        )));
    }
    let inner = &mut sim.inner;
    let (dq, dv) = rates(&inner.model, &mut inner.data, &q, &v, frictionless);
    inner.state_changed();
    Ok((PyArray1::from_vec(py, dq), PyArray1::from_vec(py, dv)))
}
