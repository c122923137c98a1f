//! State rates at a chosen state, for linearising a drive about its static
//! state: `camchain.studies.modes` differentiates them by central differences.

use crate::data::Data;
use crate::integrate::evaluate;
use crate::model::{Model, SprocketMotion};
use crate::state::Inertia;

/// Which entries of the state move freely: not a driver's angle, not the
/// slide of a sprocket without a slider, not the angle of a fixed guide.
pub fn free_states(m: &Model) -> Vec<bool> {
    let l = &m.layout;
    let mut free = vec![true; l.len];
    for (k, sp) in m.sprockets.iter().enumerate() {
        if matches!(sp.motion, SprocketMotion::Driver { .. }) {
            free[l.sprocket_angle.start + k] = false;
        }
        if sp.slider.is_none() {
            free[l.sprocket_slide.start + k] = false;
        }
    }
    for (g, guide) in m.guides.iter().enumerate() {
        if guide.pivot.is_none() {
            free[l.guide_angle.start + g] = false;
        }
    }
    free
}

/// (dq/dt, dv/dt) at positions `q` and velocities `v`, with the time and the
/// drivers as in `d` (a first-order state's rate is in dq/dt, its dv/dt is 0).
/// `frictionless`: without contact and pin friction, whose sticking anchors
/// depend on the path (the static solve's equilibrium of the other forces,
/// as the pre-load's). `d` is left at that state with its forces evaluated.
pub fn rates(
    m: &Model,
    d: &mut Data,
    q: &[f64],
    v: &[f64],
    frictionless: bool,
) -> (Vec<f64>, Vec<f64>) {
    d.q.copy_from_slice(q);
    d.v.copy_from_slice(v);
    d.sync_orientation();
    let friction_was = d.frictionless;
    d.frictionless = frictionless;
    evaluate(m, d);
    d.frictionless = friction_was;
    let mut dq = d.v.clone();
    let mut dv = vec![0.0; d.f.len()];
    for b in &m.layout.blocks {
        for i in b.range.clone() {
            match b.inertia {
                Inertia::Mass(mass) => dv[i] = d.f[i] / mass,
                Inertia::Acceleration => dv[i] = d.f[i],
                Inertia::FirstOrder => dq[i] = d.f[i],
            }
        }
    }
    (dq, dv)
}
