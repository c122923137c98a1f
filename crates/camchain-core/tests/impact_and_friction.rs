//! Contact memory through the whole force pipeline: a link dropped flat onto
//! a guide shoe rebounds with the configured restitution at any impact speed,
//! a link on an inclined shoe sticks below the friction angle and slides
//! at g (sin - mu cos) above it, and a pin joint holds a moment up to
//! mu T r.

use camchain_core::{Model, Simulation};
use serde_json::{json, Value};
use std::f64::consts::PI;

const P: f64 = 6.35e-3;
const M: f64 = 2.2e-3;
const B: f64 = 2e-3;
const K: f64 = 1e8;

/// One link (angle pi, its plate back B above its centre, facing up) under a
/// nearly flat fixed shoe (radius 100 m) whose lowest point is at y = B.
fn under_a_shoe(restitution: f64, friction: f64, gravity: [f64; 2], y: f64) -> Value {
    let law = json!({"normal": {"kind": "hunt_crossley", "stiffness": K, "exponent": 1.0,
                                "restitution": restitution}, "friction": friction});
    json!({
        "chain": {
            "n_links": 1, "pitch": P, "link_mass": M, "link_inertia": 1.54e-8, "closed": false,
            "shape": {"kind": "silent", "flank_angle": 30f64.to_radians(), "back_offset": B,
                      "back_half_length": P / 2.0, "flank_t_min": 0.3e-3, "flank_t_max": 4.0e-3},
            "bushing": {"stiffness": 5e7, "clearance": 20e-6, "damping": 50.0, "smoothing": 5e-6},
        },
        "travel_sense": 1.0,
        "gravity": gravity,
        "guides": [{"name": "shoe", "shoes": [{"centre": [0.0, B + 100.0], "radius": 100.0,
                    "mid_angle": -PI / 2.0, "half_angle": 1e-3}]}],
        "tooth_contact": law.clone(),
        "guide_contact": law.clone(),
        "plunger_contact": law,
        "initial": {"link_x": [0.0], "link_y": [y], "link_angle": [PI],
                    "sprocket_angle": [], "guide_angle": [0.0]},
    })
}

/// Rebound speed over impact speed, and kinetic energy after over before,
/// of the link hitting the shoe flat at `v0` (no gravity), at `safety` of
/// the stability limit.
fn rebound(restitution: f64, v0: f64, safety: f64) -> (f64, f64) {
    let s = under_a_shoe(restitution, 0.1, [0.0, 0.0], -1e-9);
    let model = Model::from_json(&s.to_string()).unwrap();
    let mut sim = Simulation::new(model, None, Some(safety));
    sim.data.vy_mut()[0] = v0;
    sim.state_changed();
    let before = sim.energy();
    let mut touched = false;
    for _ in 0..1_000_000 {
        sim.run(1);
        let open = sim.data.contacts.is_empty();
        touched |= !open;
        if touched && open {
            return (-sim.data.vy()[0] / v0, sim.energy() / before);
        }
    }
    panic!("no rebound at {v0} m/s");
}

#[test]
fn a_link_rebounds_with_the_restitution_at_every_impact_speed() {
    // Damping chi = alpha(r) / v_impact of each contact: r = 0.8 holds from
    // 0.01 to 5 m/s. With chi fixed for 1 m/s (before) the same law gave
    // 0.998, 0.980, 0.833 and 0.488 at 0.01, 0.1, 1 and 5 m/s (from
    // ln((1 + a) / (1 - a r)) = a (1 + r), a = 0.3 s/m * v0).
    for r in [0.8, 0.5] {
        for v0 in [0.01, 0.1, 1.0, 5.0] {
            let (e, energy) = rebound(r, v0, 0.05);
            assert!((e / r - 1.0).abs() < 0.01, "r {r} at {v0} m/s: {e}");
            // Energy lost: (1 - r^2) of the impact's kinetic energy.
            assert!(
                (energy / (r * r) - 1.0).abs() < 0.02,
                "r {r} at {v0}: {energy}"
            );
        }
    }
    // At the drive's own step (half the limit) within 3 %.
    for v0 in [0.01, 5.0] {
        let (e, _) = rebound(0.8, v0, 0.5);
        assert!((e / 0.8 - 1.0).abs() < 0.03, "{v0} m/s: {e}");
    }
}

#[test]
fn a_low_restitution_holds_too() {
    // The damping ceiling is the peak of an impact of the link's mass at a
    // pin, m_pin = 0.9016 g (forces::contact); each of the harness's two
    // contacts stops half the link, 1.1 g, so near its deepest point the
    // ceiling takes a little damping out: r + 5e-4 at r = 0.8 (point-mass
    // closed form), 4e-4 at 0.3. (The cap m_pin / dt_limit this replaced,
    // 354 N s/m, held r only down to 0.4916 here: 0.3 rebounded at 0.329,
    // 0.1 at 0.293.)
    for r in [0.3, 0.1] {
        for v0 in [0.1, 1.0] {
            let (e, _) = rebound(r, v0, 0.01);
            assert!(e > r - 1e-5 && e < r + 5e-4, "r {r} at {v0} m/s: {e}");
        }
    }
}

/// The link pressed onto the shoe by g at `tilt` from the normal (x along
/// the shoe), started at its static depth.
fn on_incline(tilt: f64, friction: f64) -> Simulation {
    let g = 100.0;
    let gravity = [g * tilt.sin(), g * tilt.cos()];
    let depth = M * gravity[1] / (2.0 * K);
    // The back corners (x = -+P/2) sunk `depth` into the arc.
    let y = 100.0 - ((100.0 - depth).powi(2) - (P / 2.0).powi(2)).sqrt();
    let s = under_a_shoe(0.8, friction, gravity, y);
    Simulation::new(Model::from_json(&s.to_string()).unwrap(), None, None)
}

#[test]
fn a_link_below_the_friction_angle_stays_put() {
    // tan(tilt) = mu / 2. Regularised friction (slip speed 1 mm/s) let it
    // creep at 1 mm/s * 0.5 / sqrt(1 - 0.5^2) = 0.58 mm/s.
    let mu: f64 = 0.1;
    let tilt = (mu / 2.0f64).atan();
    let mut sim = on_incline(tilt, mu);
    let x0 = sim.data.x()[0];
    let steps = (1.0 / sim.dt) as u64;
    assert_eq!(sim.run(steps), steps);
    let crept = (sim.data.x()[0] - x0).abs();
    // Started with the anchors unloaded, it swings about the anchors'
    // static offset m g sin / (2 k_t) (5.5e-11 m): within twice that.
    let offset = M * 100.0 * tilt.sin() / (2.0 * K);
    assert!(crept < 2.0 * offset * 1.01, "crept {crept} m in 1 s");
    assert!(sim.data.contacts.len() == 2);
}

#[test]
fn a_link_above_the_friction_angle_slides_at_g_sin_minus_mu_cos() {
    let mu: f64 = 0.1;
    let tilt = (2.0 * mu).atan();
    let mut sim = on_incline(tilt, mu);
    let g = 100.0;
    let expect = g * (tilt.sin() - mu * tilt.cos());
    let steps = (0.01 / sim.dt) as u64;
    sim.run(steps);
    let (t1, v1) = (sim.data.time, sim.data.vx()[0]);
    sim.run(steps);
    let (t2, v2) = (sim.data.time, sim.data.vx()[0]);
    let a = (v2 - v1) / (t2 - t1);
    assert!((a / expect - 1.0).abs() < 0.01, "{a} vs {expect}");
    assert!(sim.data.contacts.len() == 2);
}

/// Two links in a straight strand along x, the rear pin of the first on an
/// anchor, the front pin of the second pulled by 300 N along x, gravity g
/// down, pin friction mu; the relative angle of the two links after 20 ms
/// from rest.
fn kink_after(g: f64, mu: f64) -> f64 {
    let law = json!({"normal": {"kind": "hunt_crossley", "stiffness": K, "exponent": 1.0,
                                "restitution": 1.0}});
    let c = 20e-6;
    let s = json!({
        "chain": {
            "n_links": 2, "pitch": P, "link_mass": M, "link_inertia": 1.54e-8, "closed": false,
            "anchor": [0.0, 0.0], "end_force": [300.0, 0.0],
            "shape": {"kind": "silent", "flank_angle": 30f64.to_radians(), "back_offset": B,
                      "back_half_length": P / 2.0, "flank_t_min": 0.3e-3, "flank_t_max": 4.0e-3},
            "bushing": {"stiffness": 5e7, "clearance": c, "damping": 50.0, "smoothing": 1e-6,
                        "pin_friction": mu, "pin_radius": 1.3e-3},
        },
        "travel_sense": 1.0,
        "gravity": [0.0, -g],
        "tooth_contact": law.clone(), "guide_contact": law.clone(), "plunger_contact": law,
        "initial": {"link_x": [P / 2.0 + c, 1.5 * P + 2.0 * c], "link_y": [0.0, 0.0],
                    "link_angle": [0.0, 0.0], "sprocket_angle": []},
    });
    let mut sim = Simulation::new(Model::from_json(&s.to_string()).unwrap(), None, None);
    let steps = (0.02 / sim.dt) as u64;
    assert_eq!(sim.run(steps), steps);
    sim.data.phi()[1] - sim.data.phi()[0]
}

#[test]
fn a_pin_joint_holds_a_moment_below_mu_t_r_and_turns_above_it() {
    // The strand swings about its anchor; kept straight, the second link
    // needs about m g p / 2 from its joint: 7e-3 N m at g = 1000, a fifth of
    // mu T r = 0.039 N m (held: the kink is the anchor's elastic turn, under
    // m g p / 2 / (k r^2) = 8e-5 rad), 0.14 N m at g = 20000 (it turns).
    let (held, free) = (kink_after(1000.0, 0.1), kink_after(1000.0, 0.0));
    assert!(held.abs() < 1e-4, "held {held}");
    assert!(free.abs() > 10.0 * held.abs(), "free {free} vs held {held}");
    // Past the limit the anchor slips: far beyond its largest elastic turn
    // mu T r / (k r^2) = 4.6e-4 rad.
    let slipping = kink_after(20000.0, 0.1);
    let elastic = 0.1 * 300.0 * 1.3e-3 / (5e7 * 1.3e-3f64.powi(2));
    assert!(slipping.abs() > 10.0 * elastic, "{slipping}");
}
