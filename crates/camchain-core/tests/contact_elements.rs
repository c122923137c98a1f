//! Contact elements through the whole force pipeline: a link seated on a
//! sprocket's teeth, a link lying on a guide shoe, each under a load whose
//! reaction is known.

use camchain_core::data::Against;
use camchain_core::{Model, Simulation};
use serde_json::{json, Value};
use std::f64::consts::PI;

const P: f64 = 6.35e-3;
const M: f64 = 2.2e-3;

fn contact(friction: f64) -> Value {
    json!({"normal": {"kind": "hunt_crossley", "stiffness": 1e8, "exponent": 1.0, "restitution": 0.8},
           "friction": friction})
}

fn one_link(shape: Value, x: f64, y: f64, angle: f64, gravity: [f64; 2]) -> Value {
    json!({
        "chain": {
            "n_links": 1, "pitch": P, "link_mass": M, "link_inertia": 1.54e-8, "closed": false,
            "shape": shape,
            "bushing": {"stiffness": 5e7, "clearance": 20e-6, "damping": 50.0, "smoothing": 5e-6},
        },
        "travel_sense": 1.0,
        "gravity": gravity,
        "tooth_contact": contact(0.1),
        "guide_contact": contact(0.1),
        "plunger_contact": contact(0.0),
        "initial": {"link_x": [x], "link_y": [y], "link_angle": [angle],
                    "sprocket_angle": [], "guide_angle": []},
    })
}

fn silent() -> Value {
    json!({"kind": "silent", "flank_angle": 30f64.to_radians(), "back_offset": 2e-3,
           "back_half_length": P / 2.0, "flank_t_min": 0.3e-3, "flank_t_max": 4.0e-3})
}

/// A held sprocket of z teeth at the origin and one link on top of it, its
/// pins on two neighbouring teeth, pressed down by gravity g.
fn on_sprocket(shape: Value, z: usize, g: f64) -> Simulation {
    let r = P / (2.0 * (PI / z as f64).sin());
    let half = PI / z as f64;
    // Counter-clockwise travel: the link points -x, rear pin at pi/2 + half.
    let rc = r * half.cos() + 0.02e-3;
    let mut s = one_link(shape, 0.0, rc, PI, [0.0, -g]);
    s["sprockets"] = json!([{
        "name": "s", "teeth": z, "centre": [0.0, 0.0],
        "motion": {"kind": "driver", "omega": 0.0},
        "tip_depth": 0.6e-3, "root_depth": 3.0e-3, "backlash": 0.0,
    }]);
    // Tooth 0 at the rear pin (angle pi/2 + half).
    s["initial"]["sprocket_angle"] = json!([PI / 2.0 + half]);
    let model = Model::from_json(&s.to_string()).unwrap();
    Simulation::new(model, None, None)
}

#[test]
fn silent_link_seated_on_two_teeth_carries_its_weight_through_both_flanks() {
    let g = 1000.0; // a heavy load so the contact is well engaged
    let mut sim = on_sprocket(silent(), 24, g);
    let r = sim.relax(5e3, 400_000, 1e-7);
    assert!(r.converged, "{r:?}");
    sim.run(1);
    let d = &sim.data;
    let w = M * g;
    // Reaction on the sprocket: the weight, straight down, no torque (symmetric).
    assert!(
        (d.sp_force[0][1] + w).abs() < 1e-3 * w,
        "{:?} vs {w}",
        d.sp_force[0]
    );
    assert!(d.sp_force[0][0].abs() < 1e-3 * w);
    assert!(d.sp_chain_torque[0].abs() < 1e-3 * w * 0.025);
    // Seated: the link stays centred on top and level.
    assert!(d.x()[0].abs() < 1e-6, "x = {}", d.x()[0]);
    assert!((d.phi()[0] - PI).abs() < 1e-4);
    // The contact list holds the flank contacts on both teeth; their forces
    // are the reaction on the sprocket, and the tooth force their normal sum.
    let on_teeth: Vec<_> = d
        .contacts
        .iter()
        .filter(|c| c.against == Against::Tooth(0))
        .collect();
    assert!(on_teeth.len() >= 2, "{:?}", d.contacts);
    let sum = on_teeth
        .iter()
        .fold([0.0, 0.0], |s, c| [s[0] + c.force[0], s[1] + c.force[1]]);
    assert!((sum[0] + d.sp_force[0][0]).abs() < 1e-9 * w);
    assert!((sum[1] + d.sp_force[0][1]).abs() < 1e-9 * w);
    let normal: f64 = on_teeth
        .iter()
        .map(|c| c.force[0] * c.contact.normal[0] + c.force[1] * c.contact.normal[1])
        .sum();
    assert!((normal - d.sp_tooth_force[0]).abs() < 1e-9 * w);
    // 30 deg flanks: the normal forces exceed the weight they carry.
    assert!(d.sp_tooth_force[0] > w);
}

#[test]
fn roller_link_rests_in_the_two_tooth_spaces() {
    let g = 1000.0;
    let shape = json!({"kind": "roller", "roller_radius": 2e-3, "back_offset": 2e-3,
                       "back_half_length": P / 2.0});
    let mut sim = on_sprocket(shape, 18, g);
    let r = sim.relax(5e3, 400_000, 1e-7);
    assert!(r.converged, "{r:?}");
    sim.run(1);
    let d = &sim.data;
    let w = M * g;
    assert!(
        (d.sp_force[0][1] + w).abs() < 1e-3 * w,
        "{:?}",
        d.sp_force[0]
    );
    assert!(d.x()[0].abs() < 1e-6);
}

#[test]
fn roller_link_rests_in_tooth_spaces_given_as_polylines() {
    // A space with a flat bottom under the seated roller (radius 2 mm, so the
    // bottom at -2 mm) and 45 deg flanks clear of it: the rollers rest on the
    // bottoms, the reaction is the link's weight.
    let g = 1000.0;
    let shape = json!({"kind": "roller", "roller_radius": 2e-3, "back_offset": 2e-3,
                       "back_half_length": P / 2.0});
    let z = 18;
    let r = P / (2.0 * (PI / z as f64).sin());
    let half = PI / z as f64;
    let mut s = one_link(shape, 0.0, r * half.cos() + 0.02e-3, PI, [0.0, -g]);
    s["sprockets"] = json!([{
        "name": "s", "teeth": z, "centre": [0.0, 0.0],
        "motion": {"kind": "driver", "omega": 0.0},
        "tip_depth": 0.6e-3, "root_depth": 3.0e-3,
        "tooth_outline": [[1.5e-3, -5.0e-3], [-2.0e-3, -1.5e-3],
                          [-2.0e-3, 1.5e-3], [1.5e-3, 5.0e-3]],
    }]);
    s["initial"]["sprocket_angle"] = json!([PI / 2.0 + half]);
    let mut sim = Simulation::new(Model::from_json(&s.to_string()).unwrap(), None, None);
    let rel = sim.relax(5e3, 400_000, 1e-7);
    assert!(rel.converged, "{rel:?}");
    sim.run(1);
    let d = &sim.data;
    let w = M * g;
    assert!(
        (d.sp_force[0][1] + w).abs() < 1e-3 * w,
        "{:?}",
        d.sp_force[0]
    );
    assert!(d.sp_force[0][0].abs() < 1e-3 * w);
    assert!(d.x()[0].abs() < 1e-6);
    // Each roller rests on a bottom segment, radial at +-10 deg from the top.
    assert_eq!(d.contacts.len(), 2, "{:?}", d.contacts);
    assert!(d.contacts.iter().all(|c| c.contact.normal[1] > 0.98));
    // A silent chain has no outline; an outline must run ahead.
    s["sprockets"][0]["tooth_outline"] = json!([[0.0, 1e-3], [0.0, -1e-3]]);
    let e = Model::from_json(&s.to_string()).unwrap_err().0;
    assert!(
        e.contains("sprockets[0] 's'") && e.contains("must increase"),
        "{e}"
    );
}

#[test]
fn link_back_on_a_fixed_shoe_carries_its_weight() {
    // Counter-clockwise travel with the link pointing -x: the inside of the
    // loop is -y and the back of the plate (eta = -2 mm) is up, under a shoe
    // whose lowest point is at y = 2 mm; gravity pulls up onto it.
    let g = 1000.0; // well above the relaxation residual m v omega
    let b = 2e-3;
    let mut s = one_link(silent(), 0.0, 0.0, PI, [0.0, g]);
    s["guides"] = json!([{
        "name": "shoe",
        "shoes": [{"centre": [0.0, b + 0.6], "radius": 0.6, "mid_angle": -PI / 2.0,
                   "half_angle": 0.2}],
    }]);
    s["initial"]["guide_angle"] = json!([0.0]);
    let model = Model::from_json(&s.to_string()).unwrap();
    let mut sim = Simulation::new(model, None, None);
    let r = sim.relax(5e3, 400_000, 1e-7);
    assert!(r.converged, "{r:?}");
    sim.run(1);
    let d = &sim.data;
    let w = M * g;
    assert!(
        (d.g_normal_force[0] - w).abs() < 1e-3 * w,
        "{} vs {w}",
        d.g_normal_force[0]
    );
    // The two back corners (x = -+p/2) share the weight, each sunk w / (2 k)
    // into the arc: R - sqrt((p/2)^2 + (R - y)^2) = w / (2 k).
    let (r, lb, depth) = (0.6f64, P / 2.0, w / 2e8);
    let y = r - ((r - depth).powi(2) - lb * lb).sqrt();
    assert!((d.y()[0] - y).abs() < 1e-9, "y {} vs {y}", d.y()[0]);
}

#[test]
fn regression_a_strand_without_bushings_is_not_declared_diverged() {
    // Bug: the largest bushing stretch started at -inf, and with no bushing
    // at all the divergence check took that for a blown-up run at step 1.
    let s = one_link(silent(), 0.0, 0.0, 0.0, [0.0, -9.81]);
    let mut sim = Simulation::new(Model::from_json(&s.to_string()).unwrap(), None, None);
    assert_eq!(sim.run(100), 100);
    // Free fall: y = -g t^2 / 2 (Verlet is exact for constant force).
    let t = sim.data.time;
    assert!((sim.data.y()[0] + 0.5 * 9.81 * t * t).abs() < 1e-12);
}

#[test]
fn regression_front_pin_of_the_last_link_of_a_strand_meets_the_teeth() {
    // Bug: only rear pins were tested against the teeth, so the front flank
    // of the last link of an open strand passed through the sprocket. Without
    // its front flank, a single link on the teeth tips over.
    let mut sim = on_sprocket(silent(), 24, 1000.0);
    sim.relax(5e3, 400_000, 1e-7);
    assert!(
        (sim.data.phi()[0] - PI).abs() < 1e-4,
        "tipped: {}",
        sim.data.phi()[0]
    );
}

#[test]
fn regression_a_shoe_end_under_the_middle_of_a_plate_back_carries_it() {
    // Bug: only the two corners of a plate back were tested against a shoe,
    // so a shoe end under the middle of a back went unseen and links sank
    // into the shoe ends and slammed out (tw550 peak tension 20 % high).
    // Here the shoe (2 mm long) is shorter than the back (6.35 mm): only its
    // ends can carry the link.
    let g = 1000.0;
    let b = 2e-3;
    let mut s = one_link(silent(), 0.0, 0.0, PI, [0.0, g]);
    s["guides"] = json!([{
        "name": "shoe",
        "shoes": [{"centre": [0.0, b + 0.6], "radius": 0.6, "mid_angle": -PI / 2.0,
                   "half_angle": 1e-3 / 0.6}],
    }]);
    s["initial"]["guide_angle"] = json!([0.0]);
    let model = Model::from_json(&s.to_string()).unwrap();
    let mut sim = Simulation::new(model, None, None);
    let r = sim.relax(5e3, 400_000, 1e-7);
    assert!(r.converged, "{r:?}");
    sim.run(1);
    let w = M * g;
    assert!((sim.data.g_normal_force[0] - w).abs() < 1e-3 * w);
    assert!(
        sim.data.y()[0] < 1e-6,
        "sank into the shoe: y = {}",
        sim.data.y()[0]
    );
}

#[test]
fn regression_a_link_near_the_end_of_a_strongly_curved_shoe_is_seen() {
    // Bug: links were tested against a shoe only within R sin(half angle) +
    // 2 pitches of its middle, but the ends lie 2 R sin(half / 2) away, which
    // is further for a curved shoe: links near its ends fell through.
    // Shoe of radius 100 mm over +-1.4 rad; the link rests at 1.3 rad from
    // its middle, 121 mm away (the old reach was 111 mm).
    let g = 1000.0;
    let (b, radius, theta) = (2e-3, 0.1, 1.3f64);
    // Travel sense +1: with the link at angle theta its inward normal points
    // radially out of the shoe centre at angle pi/2 + theta, so its back faces
    // the shoe; gravity pulls it onto the shoe.
    let u = [(PI / 2.0 + theta).cos(), (PI / 2.0 + theta).sin()];
    let rc = radius + b;
    let mut s = one_link(
        silent(),
        rc * u[0],
        rc * u[1],
        theta,
        [-g * u[0], -g * u[1]],
    );
    s["guides"] = json!([{
        "name": "shoe",
        "shoes": [{"centre": [0.0, 0.0], "radius": radius, "mid_angle": PI / 2.0,
                   "half_angle": 1.4}],
    }]);
    s["initial"]["guide_angle"] = json!([0.0]);
    let model = Model::from_json(&s.to_string()).unwrap();
    let mut sim = Simulation::new(model, None, None);
    let r = sim.relax(5e3, 400_000, 1e-7);
    assert!(r.converged, "{r:?}");
    sim.run(1);
    let w = M * g;
    assert!(
        (sim.data.g_normal_force[0] - w).abs() < 1e-3 * w,
        "{} vs {w}",
        sim.data.g_normal_force[0]
    );
}

#[test]
fn regression_relaxation_reports_the_speed_it_ends_with() {
    // Bug: the link speed was measured every 256 steps only, so a relaxation
    // of fewer steps reported an infinite speed and no convergence, and a
    // longer one the speed of its last multiple of 256 steps.
    let s = one_link(silent(), 0.0, 0.0, 0.0, [0.0, 0.0]);
    let mut sim = Simulation::new(Model::from_json(&s.to_string()).unwrap(), None, None);
    let r = sim.relax(5e3, 100, 1e-7);
    assert!(r.converged && r.max_speed == 0.0, "{r:?}");
    sim.data.vx_mut()[0] = 1.0;
    sim.state_changed();
    let r = sim.relax(1e3, 300, 1e-12);
    let expect = (-1e3 * sim.dt * 300.0).exp();
    assert!(
        (r.max_speed - expect).abs() < 1e-9 * expect,
        "{r:?} vs {expect}"
    );
}
