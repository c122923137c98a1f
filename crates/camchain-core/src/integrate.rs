//! Explicit symplectic integration (velocity Verlet, kick-drift-kick) with one
//! force evaluation per step, the step rule, and the divergence check.
//!
//! Velocity Verlet is symplectic for the conservative part of the forces, so
//! an undamped model shows no secular energy drift, only a bounded O(dt^2)
//! wobble; damping forces use the half-step velocity.
//!
//! Step rule: for each stiff element, an oscillator of stiffness k, damping
//! c and mass m:
//!     links:    k = 4 k_b + 2 k_c,           c = 4 c_b + 2 c_c,  m = m_pin
//!     plungers: k = k_c + k_s + K A^2/V_min, c = c_pl + c_c,     m = m_pl
//!     links turning on pin friction anchors: k = 4 k_b r_pin^2, m = I
//! where k_b, c_b are the bushing stiffness and damping (4 k/m is the top
//! mode of a chain of equal masses on springs), k_c the larger of the tangent
//! contact stiffness at the reference depth and the friction anchor's
//! stiffness and c_c the contact's damping ceiling there (two contact points
//! per link; a contact at rest, or one pressed after it closed slowly, is
//! damped at its ceiling, `forces::contact`: tw550 links 100 N s/m each, the
//! pad 389), m_pin the link mass seen at a pin transverse to the link,
//! 1/m_pin = 1/m + (p/2)^2/I, and for a plunger its springs, oil spring at
//! the smallest chamber and damper. Velocity Verlet with the damping taken
//! at the half-step velocity is stable for
//!     dt < (2 / omega) (sqrt(1 + zeta^2) - zeta),  omega^2 = k/m, zeta = c / (2 m omega)
//! (2/omega undamped; 2 m / c for a damper alone), so
//!     dt = safety * min over elements,  safety = DEFAULT_SAFETY unless given,
//! and never above dt_resolve = 1 / omega_c, omega_c^2 = 2 k_c / m_pin: the
//! link pin on its two contacts alone, resolved in 2 pi steps per period
//! whatever the bushing (`Simulation::new` says why).
//! RecurDyn laws' damping is left out (their own law, not a ceiling).
//! Guides are left out of the bound: their contacts share the load of many
//! links, which move with them. The guide contact law counts only in a drive
//! with guides.

use crate::contacts::{apply_contacts, detect_guide_contacts, detect_tooth_contacts};
use crate::data::{Data, Status, WHERE_GUIDE, WHERE_PLUNGER, WHERE_TOOTH};
use crate::evaluate::{guide_and_sprocket_motion, kinematics, tensioners};
use crate::forces::bushing::pin_anchor_stiffness;
use crate::forces::contact::ContactLaw;
use crate::forces::drive::driver_motion;
use crate::geometry::vec2::turn_small;
use crate::joints::bushings;
use crate::model::{Model, SprocketMotion, DIVERGED_STRETCH_PER_PITCH};
use crate::state;

/// Fraction of the stability limit used by default: all of it, as the limit
/// (the step rule above) now counts every damping a link or plunger can
/// carry, the contacts' ceiling beside the bushings' (tw550 link pins:
/// 2.16 us, 2.54 without the contacts). Before (0.8), contact damping was
/// capped at m / dt_limit, left out of the bound, and at 1.0 contacts at the
/// cap pushed the links' top mode past velocity Verlet's damped bound: the
/// links on the tensioner arm's shoe chattered and the plunger's pad, damped
/// at 5900 N s/m, lost its force (1000 rpm: 0.80 of the samples in full
/// contact). With the ceiling (100 N s/m per link contact, 389 on the pad)
/// that is gone at the limit itself, also where review3 F1 lost the pad
/// (bushings 1e7 N/m, contacts 2e8 N/m: 1.0000 at 2.55 / 1.77 us). On tw550
/// the rule's step is its contact resolution (`StepRule::dt_resolve`,
/// 2.12 us), 2.0 us after fitting to the 20 us sample interval, the step of
/// 0.8 before. Paired ensembles of tw550 at the default against half its step
/// (tests/test_drive_step_convergence.py: 12 x 8 turns at 6000 rpm, 6 x 3 at
/// 1000 rpm; 95 % intervals): span RMS within -0.39..+0.23 %, per-turn peaks
/// within -1.14..+0.24 %, plunger in full contact 1.0000 at both, mean
/// plunger force within 0.44 %, travel p-p within 7.1 % (a run's extreme).
pub const DEFAULT_SAFETY: f64 = 1.0;

/// The step the solver uses and why.
#[derive(Clone, Debug)]
pub struct StepRule {
    /// Undamped angular frequency of the limiting element [rad/s].
    pub omega_max: f64,
    /// Stability limit [s] (2 / omega_max, less with damping).
    pub dt_limit: f64,
    /// Which element sets omega_max.
    pub limiting: String,
    /// Longest step that resolves a link pin on its two contacts alone,
    /// 1 / omega_c with omega_c^2 = 2 k_contact / m_pin [s] (infinite without
    /// contacts): the rule's step never exceeds it (`Simulation::new`).
    pub dt_resolve: f64,
}

/// Stability limit of velocity Verlet for an oscillator (k, c, m), and its
/// undamped angular frequency.
pub fn stable_step(k: f64, c: f64, m: f64) -> (f64, f64) {
    let omega = (k / m).sqrt();
    let zeta = c / (2.0 * m * omega);
    (2.0 / omega * ((1.0 + zeta * zeta).sqrt() - zeta), omega)
}

pub fn step_rule(m: &Model) -> StepRule {
    let kb = m.bushing.stiffness;
    let cb = m.bushing.damping;
    // A contact law no element uses (guides of a drive without any) has no say.
    // A stuck friction anchor acts across the normal: the stiffer of the two.
    let stiffest = |c: &ContactLaw| c.linear_stiffness().max(c.anchor_stiffness);
    let mut kc = stiffest(&m.tooth_contact);
    let mut cc = m.tooth_contact.rest_damping;
    if !m.guides.is_empty() {
        kc = kc.max(stiffest(&m.guide_contact));
        cc = cc.max(m.guide_contact.rest_damping);
    }
    let mp = m.link_pin_mass();
    let (mut dt_limit, mut omega_max) = stable_step(4.0 * kb + 2.0 * kc, 4.0 * cb + 2.0 * cc, mp);
    let mut limiting = format!(
        "link pins: (4 k_bushing + 2 k_contact) / m_pin = (4 * {kb:.3e} + 2 * {kc:.3e}) N/m / \
         {mp:.3e} kg, damping 4 c_bushing + 2 c_contact = 4 * {cb:.3e} + 2 * {cc:.3e} N s/m"
    );
    if m.bushing.pin_friction > 0.0 {
        // Link rotation on the pin friction anchors (top mode: 4 k / I).
        let k = pin_anchor_stiffness(&m.bushing);
        let (dt, omega) = stable_step(4.0 * k, 0.0, m.link_inertia);
        if dt < dt_limit {
            (dt_limit, omega_max) = (dt, omega);
            limiting = format!(
                "link rotation on the pin friction anchors: 4 k_anchor / I = 4 * {k:.3e} \
                 N m/rad / {:.3e} kg m^2",
                m.link_inertia
            );
        }
    }
    for t in &m.tensioners {
        let k_oil = t.oil.map_or(0.0, |o| o.oil_stiffness(0.0));
        let k = t.contact.linear_stiffness() + t.law.spring_rate() + k_oil;
        let c = t.law.springs_and_damping().1 + t.contact.rest_damping;
        let (dt, omega) = stable_step(k, c, t.mass);
        if dt < dt_limit {
            (dt_limit, omega_max) = (dt, omega);
            limiting = format!(
                "tensioner '{}' plunger on its pad: k {k:.3e} N/m (contact, springs, oil), \
                 damping {c:.3e} N s/m (plunger, contact), mass {:.3e} kg",
                t.name, t.mass
            );
        }
    }
    StepRule {
        omega_max,
        dt_limit,
        limiting,
        dt_resolve: 1.0 / (2.0 * kc / mp).sqrt(),
    }
}

/// Set the driver angles and speeds for time t (or hold them).
pub(crate) fn drive(m: &Model, d: &mut Data, t: f64) {
    let a0 = m.layout.sprocket_angle.start;
    for (k, sp) in m.sprockets.iter().enumerate() {
        if let SprocketMotion::Driver {
            omega,
            harmonics,
            ramp_time,
        } = &sp.motion
        {
            if d.hold_drivers {
                d.v[a0 + k] = 0.0;
            } else {
                let angle0 = m.initial.sprocket_angle[k];
                let (a, w) = driver_motion(*omega, harmonics, m.sense, angle0, t, *ramp_time);
                d.q[a0 + k] = a;
                d.v[a0 + k] = w;
            }
        }
    }
}

/// The stages of a step, in their order in `step_with`: the run's kernel
/// (`Kernel`), the profile's with every stage outlined (`staged`) and the
/// reference kernels (`reference`) differ only in which function does a
/// stage. Each default is the run's stage.
pub trait Stages {
    #[inline(always)]
    fn kick(m: &Model, d: &mut Data, h: f64) {
        kick(m, d, h);
    }
    #[inline(always)]
    fn drift(m: &Model, d: &mut Data, dt: f64) {
        drift(m, d, dt);
    }
    #[inline(always)]
    fn kinematics(m: &Model, d: &mut Data) {
        kinematics(m, d);
    }
    #[inline(always)]
    fn bushings(m: &Model, d: &mut Data) {
        bushings(m, d);
    }
    #[inline(always)]
    fn tooth_detection(m: &Model, d: &mut Data) {
        detect_tooth_contacts(m, d);
    }
    #[inline(always)]
    fn guide_detection(m: &Model, d: &mut Data) {
        detect_guide_contacts(m, d);
    }
    #[inline(always)]
    fn apply_contacts(m: &Model, d: &mut Data) {
        apply_contacts(m, d);
    }
    #[inline(always)]
    fn tensioners(m: &Model, d: &mut Data) {
        tensioners(m, d);
    }
    #[inline(always)]
    fn guide_and_sprocket_motion(m: &Model, d: &mut Data) {
        guide_and_sprocket_motion(m, d);
    }
}

/// The run's stages.
pub struct Kernel;
impl Stages for Kernel {}

/// What `step_with` has done when it calls its `lap` with k: `STAGES[k]`.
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

/// Evaluate all forces at the current state: kinematics -> bushings ->
/// contact detection -> contact forces -> tensioners -> accelerations of the
/// free sprockets, sliders and guides. Link accelerations are the force sums
/// over mass, taken by the kick.
pub fn evaluate(m: &Model, d: &mut Data) {
    evaluate_with::<Kernel>(m, d, &mut |_| {});
}

/// `evaluate` with stages `S`, `lap` called after each (`STAGES` 2-8).
#[inline(always)]
pub fn evaluate_with<S: Stages>(m: &Model, d: &mut Data, lap: &mut impl FnMut(usize)) {
    d.extremes.max_stretch = 0.0;
    d.extremes.max_depth_share = 0.0;
    d.extremes.max_depth = 0.0;
    S::kinematics(m, d);
    lap(2);
    S::bushings(m, d);
    lap(3);
    d.contacts.clear();
    S::tooth_detection(m, d);
    lap(4);
    S::guide_detection(m, d);
    lap(5);
    S::apply_contacts(m, d);
    lap(6);
    S::tensioners(m, d);
    lap(7);
    S::guide_and_sprocket_motion(m, d);
    lap(8);
}

/// Bring forces in line with the state (before the first step).
pub fn prepare(m: &Model, d: &mut Data) {
    prepare_with::<Kernel>(m, d);
}

/// `prepare` with stages `S` (a kernel variant).
pub fn prepare_with<S: Stages>(m: &Model, d: &mut Data) {
    d.sync_orientation();
    drive(m, d, d.time);
    evaluate_with::<S>(m, d, &mut |_| {});
}

/// Velocities by half a step of the current rates (every block of the layout).
pub(crate) fn kick(m: &Model, d: &mut Data, h: f64) {
    state::kick(&m.layout, &mut d.v, &d.f, h);
}

/// Positions by a step of the velocities; the link unit vectors turn with
/// their angles. A driver's angle is reset by `drive` afterwards.
pub(crate) fn drift(m: &Model, d: &mut Data, dt: f64) {
    drift_oil(m, d, dt);
    state::drift(&m.layout, &mut d.q, &d.v, &d.f, dt);
    let w = &d.v[m.layout.link_angle.clone()];
    for ((c, s), w) in d.cs.iter_mut().zip(&mut d.sn).zip(w) {
        (*c, *s) = turn_small(*c, *s, dt * w);
    }
}

/// Hydraulic tensioners: valve and chamber pressure over the step, with the
/// plunger at its drift speed (so the volume change is exactly -A v dt of the
/// drift that follows); the ratchet notes the furthest extension. While the
/// drive is held (static pre-load) the chamber stays at supply pressure: at
/// rest valve and leak settle it there.
fn drift_oil(m: &Model, d: &mut Data, dt: f64) {
    let l = &m.layout;
    for (t, ten) in m.tensioners.iter().enumerate() {
        let (x, v) = (d.q[l.plunger_x.start + t], d.v[l.plunger_x.start + t]);
        if let Some(oil) = &ten.oil {
            if d.hold_drivers {
                d.pl_pressure[t] = oil.supply_pressure;
                d.pl_valve_open[t] = 0.0;
            } else {
                let p = d.pl_pressure[t];
                let open = oil.advance_valve(d.pl_valve_open[t], p, dt);
                d.pl_valve_open[t] = open;
                d.pl_pressure[t] = oil.advance_pressure(x, v, p, open, dt);
            }
        }
        d.pl_reached[t] = d.pl_reached[t].max(x + dt * v);
    }
}

/// One step of size dt. Requires forces evaluated at the current state
/// (`prepare`). Returns false (and sets `d.status`) if the run diverged.
pub fn step(m: &Model, d: &mut Data, dt: f64) -> bool {
    step_with::<Kernel>(m, d, dt, &mut |_| {})
}

/// `step` with stages `S` (a kernel variant), `lap` called after each of
/// `STAGES` (the driver is set before the evaluation, the check after it).
#[inline(always)]
pub fn step_with<S: Stages>(m: &Model, d: &mut Data, dt: f64, lap: &mut impl FnMut(usize)) -> bool {
    let h = 0.5 * dt;
    S::kick(m, d, h);
    lap(0);
    S::drift(m, d, dt);
    if !d.hold_drivers {
        d.time += dt;
    }
    d.steps += 1;
    drive(m, d, d.time);
    lap(1);
    evaluate_with::<S>(m, d, lap);
    S::kick(m, d, h);
    let ok = check(m, d);
    lap(9);
    ok
}

pub(crate) fn check(m: &Model, d: &mut Data) -> bool {
    let t = d.time;
    let e = &d.extremes;
    if e.max_stretch > DIVERGED_STRETCH_PER_PITCH * m.pitch {
        d.status = Status::Diverged {
            time: t,
            element: format!("bushing at joint {}", e.max_stretch_joint),
            detail: format!(
                "pin offset beyond clearance {:.4e} m exceeds {} pitch: the step is too large \
                 for the stiffness, or the chain is overloaded",
                e.max_stretch, DIVERGED_STRETCH_PER_PITCH
            ),
        };
        return false;
    }
    // Deeper than this share of the detection depth, a contact is about to
    // pass through (beyond it, it is taken for the far side and dropped).
    if e.max_depth_share > 0.9 {
        let (kind, body, link) = e.max_depth_where;
        let element = match kind {
            WHERE_TOOTH => format!("link {link} on sprocket '{}'", m.sprockets[body].name),
            WHERE_GUIDE => format!("link {link} on guide '{}'", m.guides[body].name),
            WHERE_PLUNGER => format!("plunger of tensioner '{}'", m.tensioners[body].name),
            _ => unreachable!("a contact share > 0 has a place"),
        };
        d.status = Status::Diverged {
            time: t,
            element,
            detail: format!(
                "contact penetration {:.4e} m reaches the detection depth: the contact \
                 is passing through",
                e.max_depth
            ),
        };
        return false;
    }
    if d.steps.is_multiple_of(64) {
        let (vx, _, w) = state::links(&m.layout, &d.v);
        let bad = (0..m.n_links).find(|&i| !(vx[i].is_finite() && w[i].is_finite()));
        if let Some(i) = bad {
            d.status = Status::Diverged {
                time: t,
                element: format!("link {i}"),
                detail: "velocity is not finite".into(),
            };
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regression_an_unused_guide_contact_does_not_set_the_step() {
        // Bug: the stiffer of tooth and guide contact set the step even in a
        // drive without guides, so a stiff default guide law halved its step.
        let law = |k: f64| {
            serde_json::json!({"normal": {"kind": "hunt_crossley", "stiffness": k,
                "exponent": 1.0, "restitution": 1.0}})
        };
        let spec = |guides: serde_json::Value| {
            serde_json::json!({
                "chain": {"n_links": 1, "pitch": 6.35e-3, "link_mass": 2.2e-3,
                    "link_inertia": 1.5e-8, "closed": false,
                    "shape": {"kind": "roller", "roller_radius": 2e-3, "back_offset": 2e-3,
                              "back_half_length": 3e-3},
                    "bushing": {"stiffness": 5e7, "clearance": 2e-5, "damping": 0.0}},
                "travel_sense": 1.0,
                "guides": guides,
                "tooth_contact": law(1e8),
                "guide_contact": law(1e10),
                "plunger_contact": law(1e8),
                "initial": {"link_x": [0.0], "link_y": [0.0], "link_angle": [0.0],
                            "sprocket_angle": [], "guide_angle": []},
            })
        };
        let bare = Model::from_json(&spec(serde_json::json!([])).to_string()).unwrap();
        let rule = step_rule(&bare);
        let kb = 5e7;
        let expect = ((4.0 * kb + 2.0 * 1e8) / bare.link_pin_mass()).sqrt();
        assert!((rule.omega_max - expect).abs() < 1e-9 * expect);
        let mut with = spec(
            serde_json::json!([{"name": "shoe", "shoes": [{"centre": [0.0, 1.0],
            "radius": 1.0, "mid_angle": -1.5, "half_angle": 0.1}]}]),
        );
        with["initial"]["guide_angle"] = serde_json::json!([0.0]);
        let guided = Model::from_json(&with.to_string()).unwrap();
        assert!(step_rule(&guided).omega_max > 5.0 * rule.omega_max);
    }

    #[test]
    fn regression_a_contact_past_its_own_detection_depth_stops_the_run() {
        // Bug: only the deepest contact was compared with its law's limit, so
        // a guide contact past a small guide max_depth went unseen while a
        // deeper tooth contact (with a larger max_depth) was still fine.
        let law = |max_depth: f64| {
            serde_json::json!({"normal": {"kind": "hunt_crossley", "stiffness": 1e8,
                "exponent": 1.0, "restitution": 1.0}, "max_depth": max_depth})
        };
        let spec = serde_json::json!({
            "chain": {"n_links": 1, "pitch": 6.35e-3, "link_mass": 2.2e-3,
                "link_inertia": 1.5e-8, "closed": false,
                "shape": {"kind": "roller", "roller_radius": 2e-3, "back_offset": 2e-3,
                          "back_half_length": 3e-3},
                "bushing": {"stiffness": 5e7, "clearance": 2e-5, "damping": 0.0}},
            "travel_sense": 1.0,
            "guides": [{"name": "shoe", "shoes": [{"centre": [0.0, 1.0], "radius": 1.0,
                "mid_angle": -1.5, "half_angle": 0.1}]}],
            "tooth_contact": law(0.5e-3),
            "guide_contact": law(0.1e-3),
            "plunger_contact": law(0.5e-3),
            "initial": {"link_x": [0.0], "link_y": [0.0], "link_angle": [0.0],
                        "sprocket_angle": [], "guide_angle": [0.0]},
        });
        let m = Model::from_json(&spec.to_string()).unwrap();
        let mut d = Data::new(&m);
        d.extremes.note_depth(0.2e-3, 0.5e-3, WHERE_TOOTH, 0, 0);
        d.extremes.note_depth(0.095e-3, 0.1e-3, WHERE_GUIDE, 0, 0);
        assert!(!check(&m, &mut d));
        match &d.status {
            Status::Diverged { element, .. } => assert!(element.contains("guide 'shoe'")),
            s => panic!("{s:?}"),
        }
    }
}
