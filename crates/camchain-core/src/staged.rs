//! The step with every stage an outlined function of its own name, so an
//! instruction profile (callgrind) counts each stage apart
//! (`examples/profile.rs`). Same arithmetic as `integrate::step`; not used by
//! a run: built for tests and with the `reference` feature.

use crate::contacts::{apply_contacts, detect_guide_contacts, detect_tooth_contacts};
use crate::data::Data;
use crate::evaluate::{guide_and_sprocket_motion, kinematics, tensioners};
use crate::integrate::{check, drift, drive, kick};
use crate::joints::bushings;
use crate::model::Model;

#[inline(never)]
pub fn stage_kick(m: &Model, d: &mut Data, h: f64) {
    kick(m, d, h);
}

#[inline(never)]
pub fn stage_drift(m: &Model, d: &mut Data, dt: f64) {
    drift(m, d, dt);
}

#[inline(never)]
pub fn stage_kinematics(m: &Model, d: &mut Data) {
    kinematics(m, d);
}

#[inline(never)]
pub fn stage_bushings(m: &Model, d: &mut Data) {
    bushings(m, d);
}

#[inline(never)]
pub fn stage_tooth_detection(m: &Model, d: &mut Data) {
    detect_tooth_contacts(m, d);
}

#[inline(never)]
pub fn stage_guide_detection(m: &Model, d: &mut Data) {
    detect_guide_contacts(m, d);
}

#[inline(never)]
pub fn stage_apply_contacts(m: &Model, d: &mut Data) {
    apply_contacts(m, d);
}

#[inline(never)]
pub fn stage_tensioners(m: &Model, d: &mut Data) {
    tensioners(m, d);
}

#[inline(never)]
pub fn stage_guide_and_sprocket_motion(m: &Model, d: &mut Data) {
    guide_and_sprocket_motion(m, d);
}

/// `integrate::step` stage by stage (the driver is set before the
/// evaluation, the check after it, as there).
pub fn step(m: &Model, d: &mut Data, dt: f64) -> bool {
    let h = 0.5 * dt;
    stage_kick(m, d, h);
    stage_drift(m, d, dt);
    if !d.hold_drivers {
        d.time += dt;
    }
    d.steps += 1;
    drive(m, d, d.time);
    d.extremes.max_stretch = 0.0;
    d.extremes.max_depth_share = 0.0;
    d.extremes.max_depth = 0.0;
    stage_kinematics(m, d);
    stage_bushings(m, d);
    d.contacts.clear();
    stage_tooth_detection(m, d);
    stage_guide_detection(m, d);
    stage_apply_contacts(m, d);
    stage_tensioners(m, d);
    stage_guide_and_sprocket_motion(m, d);
    stage_kick(m, d, h);
    check(m, d)
}

/// Names of the stages `step_timed` times, in its order.
pub const STAGES: [&str; 10] = [
    "kick",
    "drift",
    "kinematics",
    "bushings",
    "tooth_detection",
    "guide_detection",
    "apply_contacts",
    "tensioners",
    "guide_and_sprocket_motion",
    "kick, check",
];

/// `step` with the time stamp counter read between the stages: adds each
/// stage's cycles to `cycles` (x86-64; a native profile beside callgrind's
/// instruction counts, for what costs time rather than instructions).
#[cfg(target_arch = "x86_64")]
pub fn step_timed(m: &Model, d: &mut Data, dt: f64, cycles: &mut [u64; 10]) -> bool {
    use std::arch::x86_64::_rdtsc;
    // SAFETY: rdtsc has no preconditions on x86-64.
    let now = || unsafe { _rdtsc() };
    let mut t = now();
    let mut lap = |k: usize| {
        let t1 = now();
        cycles[k] += t1 - t;
        t = t1;
    };
    let h = 0.5 * dt;
    stage_kick(m, d, h);
    lap(0);
    stage_drift(m, d, dt);
    if !d.hold_drivers {
        d.time += dt;
    }
    d.steps += 1;
    drive(m, d, d.time);
    d.extremes.max_stretch = 0.0;
    d.extremes.max_depth_share = 0.0;
    d.extremes.max_depth = 0.0;
    lap(1);
    stage_kinematics(m, d);
    lap(2);
    stage_bushings(m, d);
    lap(3);
    d.contacts.clear();
    stage_tooth_detection(m, d);
    lap(4);
    stage_guide_detection(m, d);
    lap(5);
    stage_apply_contacts(m, d);
    lap(6);
    stage_tensioners(m, d);
    lap(7);
    stage_guide_and_sprocket_motion(m, d);
    lap(8);
    stage_kick(m, d, h);
    let ok = check(m, d);
    lap(9);
    ok
}
