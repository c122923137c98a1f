//! The kernel stages as they were before the speed work of issue 10, kept to
//! check that each restructure leaves every bit of the results as it was, and
//! to time old against new in one run (`examples/kernels.rs`). Not used by a
//! run: built for tests and with the `reference` feature.
//!
//! One module per kind of stage: the detection stages in `detection`, the
//! kinematics and bushings here, with the variants and the side-by-side tests.

use crate::data::Data;
use crate::data::{Extremes, Pins};
use crate::forces::bushing;
use crate::integrate::{self, step_with, Stages};
use crate::model::Model;
use crate::state::{links, links_mut};

mod detection;
pub use detection::*;

/// A kernel variant: one whole step (as `integrate::step`).
pub type Step = fn(&Model, &mut Data, f64) -> bool;

/// The step with stages `S`.
fn step<S: Stages>(m: &Model, d: &mut Data, dt: f64) -> bool {
    step_with::<S>(m, d, dt, &mut |_| {})
}

/// The kernel from the reference to today's, one change at a time, each
/// variant with the stages of the one before and one change more: what
/// `examples/kernels.rs` times against each other.
pub const VARIANTS: &[(&str, Step)] = &[
    ("reference", step::<Reference>),
    (
        "detection on slices, last tooth kept (main at 05:27)",
        step::<NewDetection>,
    ),
    ("two-pass bushings", step::<TwoPassBushings>),
    (
        "kinematics without bounds checks (main at 08:01)",
        step::<BoundsFreeKinematics>,
    ),
    (
        "flank pairs skip the tooth ends when clear",
        step::<ClearPairsSkipped>,
    ),
    (
        "tooth tip corners meet the link plate (today)",
        integrate::step,
    ),
];

/// The stages before issue 10, every one as it was.
struct Reference;
impl Stages for Reference {
    fn kinematics(m: &Model, d: &mut Data) {
        kinematics(m, d);
    }
    fn bushings(m: &Model, d: &mut Data) {
        bushings(m, d);
    }
    fn tooth_detection(m: &Model, d: &mut Data) {
        detect_tooth_contacts(m, d);
    }
    fn guide_detection(m: &Model, d: &mut Data) {
        detect_guide_contacts(m, d);
    }
}

/// The reference with today's guide detection and the tooth detection
/// before the flank pairs skipped clear ends.
struct NewDetection;
impl Stages for NewDetection {
    fn kinematics(m: &Model, d: &mut Data) {
        kinematics(m, d);
    }
    fn bushings(m: &Model, d: &mut Data) {
        bushings(m, d);
    }
    fn tooth_detection(m: &Model, d: &mut Data) {
        detect_tooth_contacts_every_end(m, d);
    }
}

/// And today's bushings.
struct TwoPassBushings;
impl Stages for TwoPassBushings {
    fn kinematics(m: &Model, d: &mut Data) {
        kinematics(m, d);
    }
    fn tooth_detection(m: &Model, d: &mut Data) {
        detect_tooth_contacts_every_end(m, d);
    }
}

/// And today's kinematics.
struct BoundsFreeKinematics;
impl Stages for BoundsFreeKinematics {
    fn tooth_detection(m: &Model, d: &mut Data) {
        detect_tooth_contacts_every_end(m, d);
    }
}

/// And the flank pairs skipping the ends of a clear pair: main before the
/// tooth's tip corners met the link plate.
struct ClearPairsSkipped;
impl Stages for ClearPairsSkipped {
    fn tooth_detection(m: &Model, d: &mut Data) {
        detect_tooth_contacts_without_corners(m, d);
    }
}

/// Pin positions and velocities from the link states; force sums reset to gravity.
/// Inlined: as an outlined call (it has two callers) the tw550 step ran 17 %
/// slower (56 vs 48 ns per link-step).
#[inline(always)]
pub fn kinematics(m: &Model, d: &mut Data) {
    let hp = m.half_pitch;
    let (gx, gy) = (m.gravity[0] * m.link_mass, m.gravity[1] * m.link_mass);
    let l = &m.layout;
    let (xs, ys, _) = links(l, &d.q);
    let (vxs, vys, ws) = links(l, &d.v);
    let (fx, fy, tq, _) = links_mut(l, &mut d.f);
    let p = &mut d.pins;
    for i in 0..m.n_links {
        let (c, s) = (d.cs[i], d.sn[i]);
        let (ax, ay) = (hp * c, hp * s);
        let (x, y, w) = (xs[i], ys[i], ws[i]);
        p.front[i] = [x + ax, y + ay];
        p.rear[i] = [x - ax, y - ay];
        p.front_v[i] = [vxs[i] - w * ay, vys[i] + w * ax];
        p.rear_v[i] = [vxs[i] + w * ay, vys[i] - w * ax];
        fx[i] = gx;
        fy[i] = gy;
        tq[i] = 0.0;
    }
}

/// What the bushing stage reads and writes.
struct Joints<'a> {
    m: &'a Model,
    pins: &'a Pins,
    cs: &'a [f64],
    sn: &'a [f64],
    fx: &'a mut [f64],
    fy: &'a mut [f64],
    tq: &'a mut [f64],
    tension: &'a mut [f64],
    extremes: &'a mut Extremes,
}

/// Bushing between a pin point `pa` (velocity `va`) of body a and the rear pin
/// of link b; returns the radial force and adds the force on b. The caller
/// applies the reaction to a.
#[inline(always)]
fn bushing_on_rear(j: &mut Joints, pa: [f64; 2], va: [f64; 2], b: usize) -> [f64; 2] {
    let m = j.m;
    let dx = pa[0] - j.pins.rear[b][0];
    let dy = pa[1] - j.pins.rear[b][1];
    let r = (dx * dx + dy * dy).sqrt();
    if r < 1e-15 {
        j.tension[b] = 0.0;
        return [0.0, 0.0];
    }
    let inv = 1.0 / r;
    let (ux, uy) = (dx * inv, dy * inv);
    let r_dot = (va[0] - j.pins.rear_v[b][0]) * ux + (va[1] - j.pins.rear_v[b][1]) * uy;
    let f = bushing::radial_force(&m.bushing, r, r_dot);
    let stretch = r - m.bushing.clearance;
    if stretch > j.extremes.max_stretch {
        j.extremes.max_stretch = stretch;
        j.extremes.max_stretch_joint = b;
    }
    // The pin of a pressed forward in the bush of b: a compressed joint,
    // reported as negative tension.
    j.tension[b] = if ux * j.cs[b] + uy * j.sn[b] > 0.0 {
        -f
    } else {
        f
    };
    let (fx, fy) = (f * ux, f * uy);
    j.fx[b] += fx;
    j.fy[b] += fy;
    // Rear pin sits at -half pitch along the link.
    let (ax, ay) = (m.half_pitch * j.cs[b], m.half_pitch * j.sn[b]);
    j.tq[b] += -ax * fy + ay * fx;
    [fx, fy]
}

// Kept out of `evaluate`: inlined there (with the never-pushing clamp of the
// bushing force) the whole step ran ~17 % slower on tw550.
#[inline(never)]
pub fn bushings(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let hp = m.half_pitch;
    let first = if m.closed { 0 } else { 1 };
    let (_, _, ws) = links(&m.layout, &d.v);
    let (fx, fy, tq, _) = links_mut(&m.layout, &mut d.f);
    let mut j = Joints {
        m,
        pins: &d.pins,
        cs: &d.cs,
        sn: &d.sn,
        fx,
        fy,
        tq,
        tension: &mut d.tension,
        extremes: &mut d.extremes,
    };
    for b in first..n {
        let a = if b == 0 { n - 1 } else { b - 1 };
        let (pa, va) = (j.pins.front[a], j.pins.front_v[a]);
        let f = bushing_on_rear(&mut j, pa, va, b);
        j.fx[a] -= f[0];
        j.fy[a] -= f[1];
        let (ax, ay) = (hp * j.cs[a], hp * j.sn[a]);
        j.tq[a] -= ax * f[1] - ay * f[0];
    }
    if !m.closed {
        match m.anchor {
            Some(p) => {
                bushing_on_rear(&mut j, p, [0.0, 0.0], 0);
            }
            None => j.tension[0] = 0.0,
        }
        let last = n - 1;
        let f = m.end_force;
        j.fx[last] += f[0];
        j.fy[last] += f[1];
        let (ax, ay) = (hp * j.cs[last], hp * j.sn[last]);
        j.tq[last] += ax * f[1] - ay * f[0];
    }
    let (kr, cr) = (m.bushing.rot_stiffness, m.bushing.rot_damping);
    let friction = m.bushing.pin_friction > 0.0 && m.bushing.pin_radius > 0.0 && !d.frictionless;
    if kr > 0.0 || cr > 0.0 || friction {
        let angle = &d.q[m.layout.link_angle.clone()];
        for b in first..n {
            let a = if b == 0 { n - 1 } else { b - 1 };
            // sin of the relative angle: a potential k (1 - cos), no wrap-around.
            let s = j.cs[a] * j.sn[b] - j.sn[a] * j.cs[b];
            let w_rel = ws[b] - ws[a];
            let mut t = -kr * s - cr * w_rel;
            if friction {
                let turn = angle[b] - angle[a];
                t += bushing::pin_friction(&m.bushing, j.tension[b], turn, &mut d.pin_anchor[b]);
            }
            j.tq[b] += t;
            j.tq[a] -= t;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{step, Reference};
    use crate::integrate::{self, prepare_with, Kernel};
    use crate::{Model, Simulation};

    fn same(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    /// Old and new kernels from one relaxed start at belt speed, every state,
    /// rate and tension bit compared after every step.
    fn side_by_side(spec: &str, steps: usize) {
        let model = Model::from_json(spec).unwrap();
        let mut sim = Simulation::new(model, None, None);
        sim.relax(500.0, 300, 1e-3);
        sim.set_belt_velocity();
        let new = run_both(&sim, steps);
        assert!(!new.contacts.is_empty());
    }

    /// Both kernels from the state of `sim`, compared after every step; the
    /// new kernel's last state.
    fn run_both(sim: &Simulation, steps: usize) -> crate::Data {
        let (m, dt) = (&sim.model, sim.dt);
        let (mut new, mut old) = (sim.data.clone(), sim.data.clone());
        prepare_with::<Kernel>(m, &mut new);
        prepare_with::<Reference>(m, &mut old);
        for k in 0..steps {
            assert!(integrate::step(m, &mut new, dt));
            assert!(step::<Reference>(m, &mut old, dt));
            assert!(
                same(&new.q, &old.q)
                    && same(&new.v, &old.v)
                    && same(&new.f, &old.f)
                    && same(&new.tension, &old.tension),
                "kernels differ at step {k}"
            );
        }
        new
    }

    /// An open strand of n links along x under gravity, its rear end on an
    /// anchor (or free), pulled at the front end, with rotational stiffness,
    /// damping and pin friction, plucked sideways.
    fn strand(n: usize, anchor: bool) -> Simulation {
        let p = 6.35e-3;
        let law = serde_json::json!({"normal": {"kind": "hunt_crossley",
            "stiffness": 1e8, "exponent": 1.0, "restitution": 1.0}});
        let mut chain = serde_json::json!({
            "n_links": n, "pitch": p, "link_mass": 2.2e-3, "link_inertia": 1.54e-8,
            "closed": false, "end_force": [300.0, 20.0],
            "shape": {"kind": "silent", "flank_angle": 0.5, "back_offset": 2e-3,
                      "back_half_length": 3e-3, "flank_t_min": 0.3e-3, "flank_t_max": 4e-3},
            "bushing": {"stiffness": 5e7, "clearance": 2e-5, "damping": 50.0,
                        "smoothing": 1e-6, "rot_stiffness": 0.05, "rot_damping": 1e-5,
                        "pin_friction": 0.1, "pin_radius": 1.3e-3}});
        if anchor {
            chain["anchor"] = serde_json::json!([0.0, 0.0]);
        }
        let spec = serde_json::json!({
            "chain": chain, "travel_sense": 1.0, "gravity": [1.5, -9.81],
            "tooth_contact": law, "guide_contact": law, "plunger_contact": law,
            "initial": {
                "link_x": (0..n).map(|i| (i as f64 + 0.5) * (p + 2e-5)).collect::<Vec<_>>(),
                "link_y": vec![0.0; n], "link_angle": vec![0.0; n], "sprocket_angle": []},
        });
        let mut sim = Simulation::new(Model::from_json(&spec.to_string()).unwrap(), None, None);
        for i in 0..n {
            sim.data.vy_mut()[i] = 0.5 * (i as f64 * 0.7).sin();
            sim.data.w_mut()[i] = 20.0 * (i as f64 * 1.3).cos();
        }
        sim
    }

    #[test]
    fn new_kernel_equals_the_reference_step_for_step_on_open_strands() {
        for n in [1, 2, 3, 24] {
            for anchor in [true, false] {
                run_both(&strand(n, anchor), 2000);
            }
        }
    }

    #[test]
    fn new_kernel_equals_the_reference_step_for_step_on_tw550() {
        side_by_side(include_str!("../../tests/specs/tw550.json"), 1500);
    }

    #[test]
    fn new_kernel_equals_the_reference_step_for_step_on_tw550_hydraulic_with_pin_friction() {
        side_by_side(include_str!("../../tests/specs/tw550_hydraulic.json"), 1500);
    }

    #[test]
    fn new_kernel_equals_the_reference_step_for_step_on_a_roller_chain() {
        side_by_side(include_str!("../../tests/specs/roller.json"), 1500);
    }

    #[test]
    fn new_kernel_equals_the_reference_step_for_step_on_two_sprocket_drives() {
        side_by_side(include_str!("../../tests/specs/two_sprocket_40.json"), 1500);
        side_by_side(
            include_str!("../../tests/specs/two_sprocket_132.json"),
            1000,
        );
        side_by_side(include_str!("../../tests/specs/two_sprocket_528.json"), 400);
    }
}
