//! A model, its state, the step it uses and what it records: the object the
//! Python binding drives.

use crate::assembly::{relax, set_belt_velocity, Relaxed};
use crate::data::{Data, Status};
use crate::integrate::{prepare, step, step_rule, StepRule, DEFAULT_SAFETY};
use crate::model::Model;
use crate::record::Recorder;

pub struct Simulation {
    pub model: Model,
    pub data: Data,
    pub recorder: Recorder,
    pub rule: StepRule,
    pub dt: f64,
    /// Why this step: the rule or the user.
    pub dt_reason: String,
    prepared: bool,
}

impl Simulation {
    /// `dt`: a user step (overrides the rule); otherwise `safety` (default
    /// DEFAULT_SAFETY) times the stability limit of the step rule, but no
    /// longer than the rule's contact resolution `dt_resolve`: where the
    /// bushings are soft against the contacts the stability limit allows
    /// fewer than 2 pi steps per contact period. With contact damping capped
    /// at m / dt_limit the tensioner's pad then chattered at the mesh rate
    /// (review3 F1: tw550 on 1e7 N/m bushings at 2.5 us, 3 % of the samples
    /// off the pad); with the damping ceiling it holds at the limit (2.55 us),
    /// but the per-turn peaks are 2 % high there (tw550 on 2e8 N/m contacts
    /// at its limit 1.77 us, omega_c dt / 2 = 0.59: tight span +1.85 %, crank
    /// +2.04 % against half the step; at the resolution step +0.80 %, +0.77 %;
    /// 6 x 4 turns). tw550's own limit (2.16 us) is above it (2.12 us).
    pub fn new(model: Model, dt: Option<f64>, safety: Option<f64>) -> Simulation {
        let rule = step_rule(&model);
        let safety = safety.unwrap_or(DEFAULT_SAFETY);
        let (dt, dt_reason) = match dt {
            Some(dt) => (
                dt,
                format!(
                    "user step {dt:.4e} s ({:.2} of the stability limit {:.4e} s)",
                    dt / rule.dt_limit,
                    rule.dt_limit
                ),
            ),
            None if rule.dt_resolve < safety * rule.dt_limit => (
                rule.dt_resolve,
                format!(
                    "contact resolution 1/omega_c = {:.4e} s (omega_c^2 = 2 k_contact / m_pin: \
                     2 pi steps per period of a link pin on its contacts), below {safety} x \
                     stability limit {:.4e} s (omega_max = {:.4e} rad/s from {})",
                    rule.dt_resolve, rule.dt_limit, rule.omega_max, rule.limiting
                ),
            ),
            None => (
                safety * rule.dt_limit,
                format!(
                    "{safety} x stability limit {:.4e} s (2/omega_max, less with damping), \
                     omega_max = {:.4e} rad/s from {}",
                    rule.dt_limit, rule.omega_max, rule.limiting
                ),
            ),
        };
        let data = Data::new(&model);
        Simulation {
            model,
            data,
            recorder: Recorder::new(1, 0.0),
            rule,
            dt,
            dt_reason,
            prepared: false,
        }
    }

    pub fn set_recording(&mut self, every: u64, start_time: f64) {
        self.recorder = Recorder::new(every, start_time);
    }

    pub fn relax(&mut self, damping_rate: f64, max_steps: u64, speed_tol: f64) -> Relaxed {
        let r = relax(
            &self.model,
            &mut self.data,
            self.dt,
            damping_rate,
            max_steps,
            speed_tol,
        );
        self.prepared = false;
        r
    }

    pub fn set_belt_velocity(&mut self) {
        set_belt_velocity(&self.model, &mut self.data);
        self.prepared = false;
    }

    /// Call after changing `data` from outside (forces are re-evaluated).
    pub fn state_changed(&mut self) {
        self.prepared = false;
    }

    /// Run up to n steps; stops early if the run diverges. Returns steps taken.
    pub fn run(&mut self, n: u64) -> u64 {
        if self.data.status != Status::Running {
            return 0;
        }
        if !self.prepared {
            prepare(&self.model, &mut self.data);
            self.prepared = true;
        }
        for k in 0..n {
            let ok = step(&self.model, &mut self.data, self.dt);
            if !ok {
                return k;
            }
            self.recorder.after_step(&self.model, &self.data);
        }
        n
    }

    /// Total energy: kinetic + bushing (radial and rotational) + gravity of the
    /// links + plunger springs [J]. Contact energy is left out (the energy
    /// tests run without contacts).
    pub fn energy(&self) -> f64 {
        let m = &self.model;
        let d = &self.data;
        let mut e = d.kinetic_energy(m);
        let hp = m.half_pitch;
        let (x, y, phi) = (d.x(), d.y(), d.phi());
        let pin = |i: usize, s: f64| {
            let (sn, cs) = phi[i].sin_cos();
            [x[i] + s * hp * cs, y[i] + s * hp * sn]
        };
        let n = m.n_links;
        let first = if m.closed { 0 } else { 1 };
        for b in first..n {
            let a = if b == 0 { n - 1 } else { b - 1 };
            let (pa, pb) = (pin(a, 1.0), pin(b, -1.0));
            let r = ((pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2)).sqrt();
            e += crate::forces::bushing::energy(&m.bushing, r);
            // Potential of the joint torque -k_r sin(relative angle).
            e += m.bushing.rot_stiffness * (1.0 - (phi[b] - phi[a]).cos());
        }
        for i in 0..n {
            e -= m.link_mass * (m.gravity[0] * x[i] + m.gravity[1] * y[i]);
        }
        for (t, ten) in m.tensioners.iter().enumerate() {
            e += crate::forces::tensioner::plunger_energy(&ten.law, d.pl_x()[t]);
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One roller link with bushing stiffness `kb` [N/m] (undamped) and tooth
    /// contacts of 1e8 N/m.
    fn one_link(kb: f64) -> Model {
        let law = serde_json::json!({"normal": {"kind": "hunt_crossley", "stiffness": 1e8,
            "exponent": 1.0, "restitution": 0.8}});
        let spec = serde_json::json!({
            "chain": {"n_links": 1, "pitch": 6.35e-3, "link_mass": 2.2e-3,
                "link_inertia": 1.5e-8, "closed": false,
                "shape": {"kind": "roller", "roller_radius": 2e-3, "back_offset": 2e-3,
                          "back_half_length": 3e-3},
                "bushing": {"stiffness": kb, "clearance": 2e-5, "damping": 0.0}},
            "travel_sense": 1.0,
            "guides": [],
            "tooth_contact": law,
            "guide_contact": law,
            "plunger_contact": law,
            "initial": {"link_x": [0.0], "link_y": [0.0], "link_angle": [0.0],
                        "sprocket_angle": [], "guide_angle": []},
        });
        Model::from_json(&spec.to_string()).unwrap()
    }

    #[test]
    fn the_rule_step_resolves_a_pin_on_its_contacts_whatever_the_bushing() {
        let safety = 0.8;
        // Stiff bushings: the stability limit is the tighter.
        let stiff = Simulation::new(one_link(5e8), None, Some(safety));
        assert_eq!(stiff.dt, safety * stiff.rule.dt_limit);
        assert!(stiff.dt < stiff.rule.dt_resolve);
        // Soft bushings: safety x limit would leave fewer than 2 pi steps per
        // period of the pin on its two contacts, sqrt(2 k_c / m_pin).
        let soft = Simulation::new(one_link(5e6), None, Some(safety));
        let omega_c = (2.0 * 1e8 / soft.model.link_pin_mass()).sqrt();
        assert!(safety * soft.rule.dt_limit > 1.0 / omega_c);
        assert!((soft.dt * omega_c - 1.0).abs() < 1e-12);
        assert!(
            soft.dt_reason.starts_with("contact resolution"),
            "{}",
            soft.dt_reason
        );
        // A user step is the user's.
        let user = Simulation::new(one_link(5e6), Some(3e-6), None);
        assert_eq!(user.dt, 3e-6);
    }
}
