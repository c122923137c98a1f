//! The step with every stage an outlined function of its own name, so an
//! instruction profile (callgrind) counts each stage apart
//! (`examples/profile.rs`): `integrate::step_with` with the run's stages, each
//! behind an `#[inline(never)]` wrapper. Not used by a run: built for tests
//! and with the `reference` feature.

use crate::contacts;
use crate::data::Data;
use crate::evaluate;
use crate::integrate::{self, step_with, Stages};
use crate::joints;
use crate::model::Model;

pub use crate::integrate::STAGES;

/// The run's stages, outlined.
pub struct Outlined;

impl Stages for Outlined {
    #[inline(never)]
    fn kick(m: &Model, d: &mut Data, h: f64) {
        integrate::kick(m, d, h);
    }
    #[inline(never)]
    fn drift(m: &Model, d: &mut Data, dt: f64) {
        integrate::drift(m, d, dt);
    }
    #[inline(never)]
    fn kinematics(m: &Model, d: &mut Data) {
        evaluate::kinematics(m, d);
    }
    #[inline(never)]
    fn bushings(m: &Model, d: &mut Data) {
        joints::bushings(m, d);
    }
    #[inline(never)]
    fn tooth_detection(m: &Model, d: &mut Data) {
        contacts::detect_tooth_contacts(m, d);
    }
    #[inline(never)]
    fn guide_detection(m: &Model, d: &mut Data) {
        contacts::detect_guide_contacts(m, d);
    }
    #[inline(never)]
    fn apply_contacts(m: &Model, d: &mut Data) {
        contacts::apply_contacts(m, d);
    }
    #[inline(never)]
    fn tensioners(m: &Model, d: &mut Data) {
        evaluate::tensioners(m, d);
    }
    #[inline(never)]
    fn guide_and_sprocket_motion(m: &Model, d: &mut Data) {
        evaluate::guide_and_sprocket_motion(m, d);
    }
}

/// `integrate::step`, stage by stage.
pub fn step(m: &Model, d: &mut Data, dt: f64) -> bool {
    step_with::<Outlined>(m, d, dt, &mut |_| {})
}

/// `step` with the time stamp counter read between the stages: adds each
/// stage's cycles to `cycles` (x86-64; a native profile beside callgrind's
/// instruction counts, for what costs time rather than instructions).
#[cfg(target_arch = "x86_64")]
pub fn step_timed(m: &Model, d: &mut Data, dt: f64, cycles: &mut [u64; 10]) -> bool {
    use std::arch::x86_64::_rdtsc;
    // SAFETY: rdtsc has no preconditions on x86-64.
    let now = || unsafe { _rdtsc() };
    let mut t = now();
    step_with::<Outlined>(m, d, dt, &mut |k| {
        let t1 = now();
        cycles[k] += t1 - t;
        t = t1;
    })
}
