//! Closed-form checks of the chain model without sprockets (DESIGN.md 8).

use camchain_core::{Model, Simulation, Status};
use serde_json::{json, Value};
use std::f64::consts::PI;

const P: f64 = 6.35e-3;
const M: f64 = 2.2e-3;
const I: f64 = 1.54e-8;
const K: f64 = 5e7;
const C: f64 = 20e-6;
const SMOOTH: f64 = 5e-6;

fn contact() -> Value {
    json!({"normal": {"kind": "hunt_crossley", "stiffness": 1e8, "exponent": 1.0, "restitution": 1.0}})
}

fn spec(chain: Value, x: Vec<f64>, y: Vec<f64>, a: Vec<f64>) -> Value {
    json!({
        "chain": chain,
        "travel_sense": 1.0,
        "gravity": [0.0, 0.0],
        "tooth_contact": contact(),
        "guide_contact": contact(),
        "plunger_contact": contact(),
        "initial": {"link_x": x, "link_y": y, "link_angle": a, "sprocket_angle": []},
    })
}

fn chain(n: usize, damping: f64, closed: bool) -> Value {
    json!({
        "n_links": n, "pitch": P, "link_mass": M, "link_inertia": I, "closed": closed,
        "shape": {"kind": "silent", "flank_angle": 30f64.to_radians(), "back_offset": 2e-3,
                  "back_half_length": 3e-3, "flank_t_min": 0.3e-3, "flank_t_max": 4e-3},
        "bushing": {"stiffness": K, "clearance": C, "damping": damping, "smoothing": SMOOTH},
    })
}

#[test]
fn straight_strand_under_tension_carries_it_in_every_joint_and_stretches_n_c_plus_t_over_k() {
    let n = 10;
    let t = 500.0;
    let mut c = chain(n, 50.0, false);
    c["anchor"] = json!([0.0, 0.0]);
    c["end_force"] = json!([t, 0.0]);
    let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * P).collect();
    let s = spec(c, x, vec![0.0; n], vec![0.0; n]);
    let model = Model::from_json(&s.to_string()).unwrap();
    let mut sim = Simulation::new(model, None, None);
    let r = sim.relax(2e4, 200_000, 1e-7);
    assert!(r.converged, "{r:?}");
    sim.run(1);
    for (j, &f) in sim.data.tension.iter().enumerate() {
        assert!((f - t).abs() < 1e-6 * t, "joint {j}: {f} N");
    }
    let end = sim.data.pins.front[n - 1][0];
    let elongation = end - n as f64 * P;
    let expect = n as f64 * (C + t / K);
    assert!(
        (elongation - expect).abs() < 1e-4 * expect,
        "{elongation} vs {expect}"
    );
}

#[test]
fn hanging_strand_carries_the_weight_below_each_joint() {
    // Anchored at the top, hanging straight down under gravity: joint j
    // carries the weight of links j..n-1.
    let n = 12;
    let g = 9.81;
    let mut c = chain(n, 50.0, false);
    c["anchor"] = json!([0.0, 0.0]);
    let y: Vec<f64> = (0..n).map(|i| -(i as f64 + 0.5) * (P + C)).collect();
    let mut s = spec(c, vec![0.0; n], y, vec![-PI / 2.0; n]);
    s["gravity"] = json!([0.0, -g]);
    let model = Model::from_json(&s.to_string()).unwrap();
    let mut sim = Simulation::new(model, None, None);
    let r = sim.relax(2e4, 400_000, 1e-8);
    assert!(r.converged, "{r:?}");
    sim.run(1);
    for (j, &t) in sim.data.tension.iter().enumerate() {
        let weight = (n - j) as f64 * M * g;
        // Forces, not elongations: these loads sit inside the smoothing band
        // (k h = 250 N). Relaxation stops at 1e-8 m/s; the fastest modes
        // (1e5 rad/s) then still carry m v omega ~ 2e-6 N: allow 1e-5 N.
        assert!((t - weight).abs() < 1e-5, "joint {j}: {t} vs {weight}");
    }
}

#[test]
fn plucked_strand_vibrates_at_the_string_frequency() {
    // Fixed at the anchor, pulled by a constant force T along x at the other
    // end (transversally free): a fixed-free string, f1 = c / (4 L), c = sqrt(T/rho).
    let n = 24;
    let t = 500.0;
    let mut c = chain(n, 0.0, false);
    c["anchor"] = json!([0.0, 0.0]);
    c["end_force"] = json!([t, 0.0]);
    let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * P).collect();
    let s = spec(c, x, vec![0.0; n], vec![0.0; n]);
    let model = Model::from_json(&s.to_string()).unwrap();
    let mut sim = Simulation::new(model, None, None);
    sim.relax(2e4, 200_000, 1e-7);
    let length = sim.data.pins.front[n - 1][0];
    // Pluck: transverse velocity in the shape of the first mode, sin(pi x / 2L).
    for i in 0..n {
        sim.data.vy_mut()[i] = 0.05 * (PI * sim.data.x()[i] / (2.0 * length)).sin();
    }
    sim.state_changed();
    let end = n - 1;
    let mut crossings = vec![];
    let mut last = 0.0;
    // Downward zero crossings of the free end's displacement (its velocity
    // also carries the fast axial and link-rotation chatter).
    let mut prev_y = sim.data.y()[end];
    while sim.data.time < 0.1 {
        sim.run(1);
        let y = sim.data.y()[end];
        if prev_y > 0.0 && y <= 0.0 {
            let f = prev_y / (prev_y - y);
            crossings.push(last + f * sim.dt);
        }
        prev_y = y;
        last = sim.data.time;
    }
    assert!(crossings.len() >= 4);
    let periods = (crossings.len() - 1) as f64;
    let f = periods / (crossings[crossings.len() - 1] - crossings[0]);
    let rho = M / (length / n as f64);
    let expect = (t / rho).sqrt() / (4.0 * length);
    // A chain of 24 links is a string to within the discreteness of the
    // first mode, (pi / 4N)^2 / 6 ~ 7e-5, and the links' rotary inertia:
    // 0.2 % leaves room for both (measured 1.1e-4).
    assert!((f - expect).abs() < 2e-3 * expect, "{f} Hz vs {expect} Hz");
}

/// A ring of n links as a regular polygon turning at omega about the origin,
/// each joint opened by `gap`.
fn ring(n: usize, gap: f64, omega: f64, damping: f64) -> Simulation {
    let half = PI / n as f64;
    let r_pin = (P + gap) / (2.0 * half.sin());
    let mut x = vec![];
    let mut y = vec![];
    let mut a = vec![];
    for i in 0..n {
        let th = (2 * i + 1) as f64 * half;
        // Link centre at the chord middle, with its gap shared at both ends.
        let rc = r_pin * half.cos();
        x.push(rc * th.cos());
        y.push(rc * th.sin());
        a.push(th + PI / 2.0);
    }
    let s = spec(chain(n, damping, true), x, y, a);
    let model = Model::from_json(&s.to_string()).unwrap();
    let mut sim = Simulation::new(model, None, None);
    for i in 0..n {
        sim.data.vx_mut()[i] = -omega * sim.data.y()[i];
        sim.data.vy_mut()[i] = omega * sim.data.x()[i];
        sim.data.w_mut()[i] = omega;
    }
    sim
}

/// Largest |E(t) - E(0)| over `t_end` at `safety` times the stability limit.
fn energy_error(gap: f64, safety: f64, t_end: f64) -> (f64, f64) {
    let sim0 = ring(40, gap, 600.0, 0.0);
    let mut sim = Simulation::new(sim0.model.clone(), None, Some(safety));
    sim.data = sim0.data;
    let e0 = sim.energy();
    let mut worst: f64 = 0.0;
    while sim.data.time < t_end {
        sim.run(50);
        worst = worst.max((sim.energy() - e0).abs());
    }
    assert_eq!(sim.data.status, Status::Running);
    (worst, e0)
}

#[test]
fn free_spinning_loop_without_damping_conserves_energy() {
    // Velocity Verlet conserves a shadow energy: the true energy wobbles by
    // O((omega dt)^2) times the vibration energy and does not drift.
    // Near its spinning equilibrium (joints opened by about c + T/k) the ring
    // only breathes a little: the wobble must stay below 1e-6 of the total.
    let (worst, e0) = energy_error(2.7e-5, 0.5, 0.06);
    assert!(
        worst < 1e-6 * e0,
        "near equilibrium: {worst:.3e} J of {e0:.3e} J"
    );
    // Started with every joint slack, the ring flies out and rattles through
    // the bushing clearances (bands of +-5 um crossed in a few steps). The
    // error must stay below 1e-4 of the total (about 5 % of the vibration
    // energy) over 60 ms and shrink at least 3x when the step halves
    // (second order): an integration error, not an energy source.
    let (coarse, e0) = energy_error(0.0, 0.5, 0.06);
    let (fine, _) = energy_error(0.0, 0.25, 0.06);
    assert!(coarse < 1e-4 * e0, "rattling: {coarse:.3e} J of {e0:.3e} J");
    assert!(
        fine < coarse / 3.0,
        "halving the step: {coarse:.3e} -> {fine:.3e} J"
    );
}

#[test]
fn spinning_loop_carries_centrifugal_tension_m_prime_v_squared() {
    let n = 40;
    let omega = 600.0;
    let mut sim = ring(n, 0.0, omega, 50.0);
    sim.run(60_000);
    assert_eq!(sim.data.status, Status::Running);
    let d = &sim.data;
    // Measured pin radius and spin after the ring settled.
    let r_pin: f64 = d
        .pins
        .rear
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt())
        .sum::<f64>()
        / n as f64;
    // Ring spin from the link centres (the links also wobble about their own
    // centres in an undamped mode that leaves the tension alone).
    let w: f64 = (0..n)
        .map(|i| {
            (d.x()[i] * d.vy()[i] - d.y()[i] * d.vx()[i]) / (d.x()[i].powi(2) + d.y()[i].powi(2))
        })
        .sum::<f64>()
        / n as f64;
    let v = w * r_pin;
    let m_per_length = M / P;
    let t_mean: f64 = d.tension.iter().sum::<f64>() / n as f64;
    let string = m_per_length * v * v;
    assert!(
        (t_mean - string).abs() < 0.02 * string,
        "{t_mean} vs m'v^2 = {string}"
    );
    // Discrete polygon: 2 T sin(pi/n) = m w^2 r_centre.
    let half = PI / n as f64;
    let exact = M * w * w * r_pin * half.cos() / (2.0 * half.sin());
    // The pin radius includes the joint gaps, the link centre sits a little
    // inside the chord of the full polygon side: 1 % covers that geometry.
    assert!((t_mean - exact).abs() < 0.01 * exact, "{t_mean} vs {exact}");
    let spread = d
        .tension
        .iter()
        .fold(0.0f64, |a, &t| a.max((t - t_mean).abs()));
    assert!(
        spread < 0.01 * t_mean,
        "every joint carries it: spread {spread}"
    );
}

#[test]
fn a_too_large_step_stops_with_a_diagnostic_and_keeps_the_state() {
    let mut sim = ring(20, 0.0, 600.0, 0.0);
    let dt = 3.0 * sim.rule.dt_limit;
    let model = sim.model.clone();
    let data = sim.data.clone();
    sim = Simulation::new(model, Some(dt), None);
    sim.data = data;
    let taken = sim.run(100_000);
    assert!(taken < 100_000);
    match &sim.data.status {
        Status::Diverged { element, time, .. } => {
            assert!(
                element.contains("bushing") || element.contains("link"),
                "{element}"
            );
            assert!(*time > 0.0);
        }
        s => panic!("expected divergence, got {s:?}"),
    }
    // A stopped run refuses to go on.
    assert_eq!(sim.run(10), 0);
}

#[test]
fn regression_energy_counts_the_rotational_joint_springs() {
    // Bug: Simulation::energy left out the potential k_r (1 - cos) of the
    // rotational joint springs, so an undamped chain with them seemed to
    // gain or lose energy as they swung.
    let (kr, theta) = (0.05, 0.2f64);
    let mut c = chain(2, 0.0, false);
    c["bushing"]["rot_stiffness"] = json!(kr);
    // Link 1 turned by theta about the pin it shares with link 0.
    let x = vec![0.5 * P, P + 0.5 * P * theta.cos()];
    let y = vec![0.0, 0.5 * P * theta.sin()];
    let s = spec(c, x, y, vec![0.0, theta]);
    let mut sim = Simulation::new(Model::from_json(&s.to_string()).unwrap(), None, None);
    let e0 = sim.energy();
    assert!((e0 - kr * (1.0 - theta.cos())).abs() < 1e-15, "{e0}");
    // Released, the joint swings; the energy stays.
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        sim.run(50);
        worst = worst.max((sim.energy() - e0).abs());
    }
    assert!(worst < 1e-3 * e0, "{worst:.3e} J of {e0:.3e} J");
}

#[test]
fn a_smoothing_band_wider_than_the_clearance_is_refused_with_both_numbers() {
    let mut c = chain(3, 0.0, true);
    c["bushing"]["smoothing"] = json!(30e-6);
    let s = spec(c, vec![0.0; 3], vec![0.0; 3], vec![0.0; 3]);
    let e = Model::from_json(&s.to_string()).unwrap_err().0;
    assert!(
        e.contains("chain.bushing.smoothing = 0.00003 m") && e.contains("clearance = 0.00002 m"),
        "{e}"
    );
}

#[test]
fn regression_a_compressed_joint_is_reported_as_compression_not_tension() {
    // Bug: the joint force magnitude was reported whatever its sign, so a
    // joint whose pin is pressed forward in its bush read as tension.
    let reported = |offset: f64| {
        let mut c = chain(1, 0.0, false);
        c["anchor"] = json!([0.0, 0.0]);
        // Rear pin `offset` ahead of the anchor along the link (x).
        let s = spec(c, vec![offset + P / 2.0], vec![0.0], vec![0.0]);
        let model = Model::from_json(&s.to_string()).unwrap();
        let mut sim = Simulation::new(model, Some(1e-9), None);
        sim.run(1);
        sim.data.tension[0]
    };
    let stretch = 10e-6; // beyond the clearance and its smoothing band
    let pulled = reported(C + stretch);
    let pushed = reported(-(C + stretch));
    assert!(
        (pulled - K * stretch).abs() < 1e-3 * K * stretch,
        "{pulled}"
    );
    assert!(
        (pushed + K * stretch).abs() < 1e-3 * K * stretch,
        "{pushed}"
    );
}
