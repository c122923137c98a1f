//! Thin PyO3 binding of camchain-core: conversions and errors, no physics.
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use camchain_core::{Model, Simulation as CoreSimulation, Status};

/// A compiled chain-drive model with its state, step and recorder.
#[pyclass(module = "camchain._core")]
struct Simulation {
    inner: CoreSimulation,
}

fn array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// Row-major samples x columns as a 2-D array.
fn table<'py>(
    py: Python<'py>,
    v: &[f64],
    rows: usize,
    columns: usize,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_slice(py, v)
        .reshape([rows, columns])?
        .into_any())
}

#[pymethods]
impl Simulation {
    /// Build from the JSON model spec (SI units); `dt` overrides the step rule,
    /// `safety` scales its stability limit.
    #[new]
    #[pyo3(signature = (spec_json, dt=None, safety=None))]
    fn new(spec_json: &str, dt: Option<f64>, safety: Option<f64>) -> PyResult<Self> {
        let model = Model::from_json(spec_json).map_err(|e| PyValueError::new_err(e.0))?;
        if let Some(dt) = dt {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(PyValueError::new_err(format!("dt = {dt}: must be > 0")));
            }
        }
        if let Some(s) = safety {
            if !(s.is_finite() && s > 0.0) {
                return Err(PyValueError::new_err(format!("safety = {s}: must be > 0")));
            }
        }
        Ok(Simulation {
            inner: CoreSimulation::new(model, dt, safety),
        })
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }

    #[getter]
    fn dt_reason(&self) -> String {
        self.inner.dt_reason.clone()
    }

    #[getter]
    fn dt_limit(&self) -> f64 {
        self.inner.rule.dt_limit
    }

    #[getter]
    fn time(&self) -> f64 {
        self.inner.data.time
    }

    #[getter]
    fn steps(&self) -> u64 {
        self.inner.data.steps
    }

    #[getter]
    fn n_links(&self) -> usize {
        self.inner.model.n_links
    }

    #[getter]
    fn pitch_radii(&self) -> Vec<f64> {
        self.inner
            .model
            .sprockets
            .iter()
            .map(|s| s.pitch_radius)
            .collect()
    }

    /// "running" or "diverged".
    #[getter]
    fn status(&self) -> &'static str {
        match self.inner.data.status {
            Status::Running => "running",
            Status::Diverged { .. } => "diverged",
        }
    }

    /// What diverged, where and when; None while running.
    #[getter]
    fn diagnostic(&self) -> Option<String> {
        match &self.inner.data.status {
            Status::Running => None,
            Status::Diverged {
                time,
                element,
                detail,
            } => Some(format!(
                "diverged at t = {time:.6e} s in {element}: {detail}"
            )),
        }
    }

    /// Sample every `every` steps from `start_time` on (clears earlier records).
    fn set_recording(&mut self, every: u64, start_time: f64) {
        self.inner.set_recording(every, start_time);
    }

    /// Static pre-load by dynamic relaxation: (steps, max link speed, converged).
    fn relax(
        &mut self,
        py: Python<'_>,
        damping_rate: f64,
        max_steps: u64,
        speed_tol: f64,
    ) -> (u64, f64, bool) {
        let inner = &mut self.inner;
        let r = py.detach(|| inner.relax(damping_rate, max_steps, speed_tol));
        (r.steps, r.max_speed, r.converged)
    }

    /// Start every body at the velocity of the chain running at driver speed.
    fn set_belt_velocity(&mut self) {
        self.inner.set_belt_velocity();
    }

    /// Run up to n steps without the GIL; returns the steps taken (fewer if diverged).
    fn run(&mut self, py: Python<'_>, n_steps: u64) -> u64 {
        let inner = &mut self.inner;
        py.detach(|| inner.run(n_steps))
    }

    /// Kinetic + bushing + gravity + tensioner spring energy [J] (no contacts).
    fn energy(&self) -> f64 {
        self.inner.energy()
    }

    /// Current state as 1-D arrays.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = &self.inner.data;
        let out = PyDict::new(py);
        for (k, v) in [
            ("link_x", &d.x),
            ("link_y", &d.y),
            ("link_angle", &d.phi),
            ("link_vx", &d.vx),
            ("link_vy", &d.vy),
            ("link_omega", &d.w),
            ("tension", &d.tension),
            ("sprocket_angle", &d.sp_angle),
            ("sprocket_omega", &d.sp_omega),
            ("sprocket_chain_torque", &d.sp_chain_torque),
            ("sprocket_slide", &d.sp_slide),
            ("guide_angle", &d.g_angle),
            ("guide_force", &d.g_normal_force),
            ("plunger_x", &d.pl_x),
            ("plunger_v", &d.pl_v),
            ("plunger_force", &d.pl_force),
        ] {
            out.set_item(k, array(py, v))?;
        }
        out.set_item("time", d.time)?;
        Ok(out)
    }

    /// Set link positions and velocities (length n_links each).
    #[pyo3(signature = (x, y, angle, vx=None, vy=None, omega=None))]
    fn set_links(
        &mut self,
        x: Vec<f64>,
        y: Vec<f64>,
        angle: Vec<f64>,
        vx: Option<Vec<f64>>,
        vy: Option<Vec<f64>>,
        omega: Option<Vec<f64>>,
    ) -> PyResult<()> {
        let n = self.inner.model.n_links;
        let d = &mut self.inner.data;
        let check = |name: &str, v: &Vec<f64>| {
            if v.len() == n {
                Ok(())
            } else {
                Err(PyValueError::new_err(format!(
                    "{name} has {} values, the chain has {n} links",
                    v.len()
                )))
            }
        };
        check("x", &x)?;
        check("y", &y)?;
        check("angle", &angle)?;
        d.x = x;
        d.y = y;
        d.phi = angle;
        for (name, src, dst) in [
            ("vx", vx, &mut d.vx),
            ("vy", vy, &mut d.vy),
            ("omega", omega, &mut d.w),
        ] {
            if let Some(v) = src {
                check(name, &v)?;
                *dst = v;
            }
        }
        self.inner.state_changed();
        Ok(())
    }

    /// Recorded samples: time (n,), per-joint and per-body 2-D arrays (n, k).
    fn records<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.inner.recorder;
        let m = &self.inner.model;
        let out = PyDict::new(py);
        out.set_item("time", array(py, &r.time))?;
        let (nl, ns, ng, nt) = (
            m.n_links,
            m.sprockets.len(),
            m.guides.len(),
            m.tensioners.len(),
        );
        for (k, v, c) in [
            ("tension", &r.tension, nl),
            ("link_x", &r.link_x, nl),
            ("link_y", &r.link_y, nl),
            ("sprocket_angle", &r.sp_angle, ns),
            ("sprocket_omega", &r.sp_omega, ns),
            ("sprocket_chain_torque", &r.sp_chain_torque, ns),
            ("sprocket_load_torque", &r.sp_load_torque, ns),
            ("sprocket_slide", &r.sp_slide, ns),
            ("guide_angle", &r.g_angle, ng),
            ("guide_force", &r.g_force, ng),
            ("plunger_x", &r.pl_x, nt),
            ("plunger_v", &r.pl_v, nt),
            ("plunger_force", &r.pl_force, nt),
        ] {
            out.set_item(k, table(py, v, r.time.len(), c)?)?;
        }
        Ok(out)
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", camchain_core::VERSION)?;
    m.add_class::<Simulation>()?;
    Ok(())
}
