//! Getting a run started without a shock: static pre-load by dynamic
//! relaxation (drivers held, heavy velocity damping) and the belt velocity
//! field of a chain already running at the driver speed.

use crate::data::{Data, Status};
use crate::evaluate::kinematics;
use crate::integrate::{prepare, step};
use crate::model::{Model, SprocketMotion};
use crate::state::{links, links_mut};

/// Outcome of a relaxation.
#[derive(Clone, Debug)]
pub struct Relaxed {
    pub steps: u64,
    /// Largest link speed at the end [m/s].
    pub max_speed: f64,
    pub converged: bool,
}

/// Dynamic relaxation to the static equilibrium: drivers held still, every
/// velocity damped by exp(-rate dt) per step. Stops when the largest link
/// speed falls below `speed_tol` or after `max_steps`. Without friction:
/// with sticking friction any state inside the friction cone is at rest and
/// the path picks one (tw550: joint tensions 4 N apart, 25 N at one joint,
/// for rates 500 and 2000 /s); without it the rest is the one equilibrium of
/// the other forces.
/// The friction anchors then start at the rest state. A state already at
/// rest (the assembly at rest: links still, and no link force that the
/// damping would turn into a speed above `speed_tol`) takes no step.
pub fn relax(
    m: &Model,
    d: &mut Data,
    dt: f64,
    damping_rate: f64,
    max_steps: u64,
    speed_tol: f64,
) -> Relaxed {
    let hold = d.hold_drivers;
    d.hold_drivers = true;
    d.frictionless = true;
    prepare(m, d);
    let f = (-damping_rate * dt).exp();
    let max_link_speed = |d: &Data| {
        let (vx, vy, _) = links(&m.layout, &d.v);
        (0..m.n_links)
            .map(|i| (vx[i].powi(2) + vy[i].powi(2)).sqrt())
            .fold(0.0, f64::max)
    };
    let (fx, fy, _) = links(&m.layout, &d.f);
    let max_link_force = (0..m.n_links)
        .map(|i| (fx[i].powi(2) + fy[i].powi(2)).sqrt())
        .fold(0.0, f64::max);
    let at_rest =
        max_link_speed(d) < speed_tol && max_link_force < damping_rate * speed_tol * m.link_mass;
    let mut n = 0;
    while n < max_steps && !at_rest {
        if !step(m, d, dt) {
            break;
        }
        n += 1;
        d.v.iter_mut().for_each(|x| *x *= f);
        // Checked now and then: the scan costs as much as a step's kick.
        if n.is_multiple_of(256) && max_link_speed(d) < speed_tol {
            break;
        }
    }
    let max_speed = max_link_speed(d);
    d.hold_drivers = hold;
    d.frictionless = false;
    d.memory.clear();
    d.pin_anchor.fill(f64::NAN);
    d.steps = 0;
    let converged = max_speed < speed_tol && d.status == Status::Running;
    Relaxed {
        steps: n,
        max_speed,
        converged,
    }
}

/// Give every body the velocity of a chain running at the driver speed: links
/// on a sprocket turn with it, links in a span move along their pitch line.
pub fn set_belt_velocity(m: &Model, d: &mut Data) {
    let driver = m.sprockets.iter().position(|s| s.is_driver());
    let Some(k0) = driver else { return };
    let SprocketMotion::Driver { omega, .. } = m.sprockets[k0].motion else {
        unreachable!()
    };
    let v = omega * m.sprockets[k0].pitch_radius;
    kinematics(m, d);
    let tol = 0.25 * m.pitch;
    let (xs, ys, _) = links(&m.layout, &d.q);
    let (vx, vy, w, rest) = links_mut(&m.layout, &mut d.v);
    let pins = &d.pins;
    for i in 0..m.n_links {
        let mut on = None;
        for (k, sp) in m.sprockets.iter().enumerate() {
            let r = |p: [f64; 2]| {
                ((p[0] - sp.centre[0]).powi(2) + (p[1] - sp.centre[1]).powi(2)).sqrt()
            };
            if (r(pins.front[i]) - sp.pitch_radius).abs() < tol
                && (r(pins.rear[i]) - sp.pitch_radius).abs() < tol
            {
                on = Some(k);
            }
        }
        match on {
            Some(k) => {
                let sp = &m.sprockets[k];
                let omega = m.sense * v / sp.pitch_radius;
                vx[i] = -omega * (ys[i] - sp.centre[1]);
                vy[i] = omega * (xs[i] - sp.centre[0]);
                w[i] = omega;
            }
            None => {
                vx[i] = v * d.cs[i];
                vy[i] = v * d.sn[i];
                w[i] = 0.0;
            }
        }
    }
    let a0 = m.layout.sprocket_angle.start - 3 * m.n_links;
    for (k, sp) in m.sprockets.iter().enumerate() {
        rest[a0 + k] = m.sense * v / sp.pitch_radius;
    }
}
