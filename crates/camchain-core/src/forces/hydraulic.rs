//! Hydraulic tensioner (DESIGN.md 4.2, thesis 4.4): a plunger pushed out by
//! two springs and by the oil. Output force
//!     Fp = Fs_out + Fs_in + F_LPC + F_HPC,   F_LPC = p_s A,  F_HPC = (p - p_s) A,
//! so the oil pushes with p A in all. The high-pressure chamber (HPC) pressure
//! p is a state:
//!     dp/dt = (K / V(x)) (-A dx/dt + Q_in - Q_leak),   V(x) = V_ref + A (x - x_ref),
//! with a check valve from the supply and laminar leakage through the annular
//! plunger clearance. The valve ball opens when p < p_s - p_crack and closes
//! above, not at once but with a first-order response time (Krueger et al.,
//! SAE 2007-01-1461: the ball's lag matters); its open share s in [0, 1]
//! passes Q_in = s G_v (p_s - p_crack - p), G_v a linearised conductance, so
//! while the ball is still closing oil flows back out. The leak is
//!     Q_leak = pi d h^3 (p - p_s) / (12 mu L).
//! For small motions the chamber is the oil spring k_oil = K A^2 / V.
//!
//! Pressures are gauge (relative to the crankcase). Below absolute zero the
//! oil cavitates: the pressure is floored at `CAVITATION_PRESSURE`.
//!
//! The springs are those of the spring law (`tensioner.rs`), referenced to
//! the plunger extension in its body: a body moved towards the chain
//! compresses them more at the same pad position, a physical move.

use serde::Deserialize;
use std::f64::consts::PI;

/// Gauge pressure of absolute vacuum [Pa]: oil cannot be pulled below it.
pub const CAVITATION_PRESSURE: f64 = -1.0e5;

/// Smallest HPC volume as a share of the reference volume: the chamber never
/// closes completely (dead volume of the valve seat and passages).
pub const MIN_VOLUME_SHARE: f64 = 0.05;

/// The oil side of a hydraulic tensioner, as handed over (SI).
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct HydraulicSpec {
    /// Plunger diameter d [m].
    pub diameter: f64,
    /// Effective bulk modulus K of the oil in the chamber [Pa].
    pub bulk_modulus: f64,
    /// HPC volume at extension `x_ref` [m^3].
    pub volume: f64,
    /// Extension at which the chamber holds `volume` [m].
    pub x_ref: f64,
    /// Engine oil supply pressure p_s (gauge) [Pa].
    pub supply_pressure: f64,
    /// Check valve cracking pressure [Pa].
    pub crack_pressure: f64,
    /// Open check valve flow per pressure difference [m^3/(s Pa)].
    pub valve_conductance: f64,
    /// Time constant of the valve opening and closing [s]; 0: instantaneous.
    #[serde(default)]
    pub valve_response_time: f64,
    /// Radial clearance h between plunger and bore [m].
    pub leak_gap: f64,
    /// Length L of the clearance along the plunger [m].
    pub leak_length: f64,
    /// Dynamic viscosity mu of the oil [Pa s].
    pub viscosity: f64,
}

/// The oil chamber compiled: areas and conductances.
#[derive(Clone, Copy, Debug)]
pub struct Hydraulic {
    pub area: f64,
    pub bulk_modulus: f64,
    pub volume_ref: f64,
    pub x_ref: f64,
    pub supply_pressure: f64,
    pub crack_pressure: f64,
    pub valve_conductance: f64,
    pub valve_response_time: f64,
    /// pi d h^3 / (12 mu L) [m^3/(s Pa)].
    pub leak_conductance: f64,
}

/// Flows of the chamber at one state [m^3/s].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Flows {
    /// Through the check valve into the chamber.
    pub valve: f64,
    /// Out through the plunger clearance (negative: sucked in).
    pub leak: f64,
}

impl Hydraulic {
    /// Check the spec (naming the bad field) and compile it.
    pub fn new(name: &str, s: &HydraulicSpec) -> Result<Hydraulic, String> {
        let positive = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!(
                    "{name}.{what} = {v}: must be a finite positive number"
                ))
            }
        };
        positive("diameter", s.diameter)?;
        positive("bulk_modulus", s.bulk_modulus)?;
        positive("volume", s.volume)?;
        positive("valve_conductance", s.valve_conductance)?;
        positive("leak_length", s.leak_length)?;
        positive("viscosity", s.viscosity)?;
        for (what, v) in [
            ("leak_gap", s.leak_gap),
            ("supply_pressure", s.supply_pressure),
            ("crack_pressure", s.crack_pressure),
            ("valve_response_time", s.valve_response_time),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name}.{what} = {v}: must be finite and >= 0"));
            }
        }
        if !s.x_ref.is_finite() {
            return Err(format!("{name}.x_ref = {}: must be finite", s.x_ref));
        }
        let area = 0.25 * PI * s.diameter * s.diameter;
        Ok(Hydraulic {
            area,
            bulk_modulus: s.bulk_modulus,
            volume_ref: s.volume,
            x_ref: s.x_ref,
            supply_pressure: s.supply_pressure,
            crack_pressure: s.crack_pressure,
            valve_conductance: s.valve_conductance,
            valve_response_time: s.valve_response_time,
            leak_conductance: PI * s.diameter * s.leak_gap.powi(3)
                / (12.0 * s.viscosity * s.leak_length),
        })
    }

    /// HPC volume at extension x [m^3] (never below the dead volume).
    #[inline]
    pub fn volume(&self, x: f64) -> f64 {
        (self.volume_ref + self.area * (x - self.x_ref)).max(MIN_VOLUME_SHARE * self.volume_ref)
    }

    /// Equivalent oil stiffness K A^2 / V at extension x [N/m].
    pub fn oil_stiffness(&self, x: f64) -> f64 {
        self.bulk_modulus * self.area * self.area / self.volume(x)
    }

    /// Force of the oil on the plunger, F_LPC + F_HPC = p A [N].
    #[inline]
    pub fn force(&self, p: f64) -> f64 {
        self.area * p
    }

    /// Pressure below which the check valve opens [Pa].
    #[inline]
    pub fn valve_opens_below(&self) -> f64 {
        self.supply_pressure - self.crack_pressure
    }

    /// Valve and leak flows at pressure p with the valve open by share `open`.
    #[inline]
    pub fn flows(&self, p: f64, open: f64) -> Flows {
        Flows {
            valve: open * self.valve_conductance * (self.valve_opens_below() - p),
            leak: self.leak_conductance * (p - self.supply_pressure),
        }
    }

    /// dp/dt at extension x, extension speed v, pressure p, valve share `open` [Pa/s].
    pub fn pressure_rate(&self, x: f64, v: f64, p: f64, open: f64) -> f64 {
        let q = self.flows(p, open);
        self.bulk_modulus / self.volume(x) * (-self.area * v + q.valve - q.leak)
    }

    /// Valve open share after a step dt at pressure p: it moves towards open
    /// (p below the cracking point) or shut with its response time, taken
    /// implicitly (never past its target).
    #[inline]
    pub fn advance_valve(&self, open: f64, p: f64, dt: f64) -> f64 {
        let target = if p < self.valve_opens_below() {
            1.0
        } else {
            0.0
        };
        if self.valve_response_time <= 0.0 {
            return target;
        }
        let r = dt / self.valve_response_time;
        (open + r * target) / (1.0 + r)
    }

    /// Pressure after a step dt in which the plunger moves from x at speed v,
    /// the valve open by `open`. The volume change -A v dt enters exactly
    /// (the oil spring stays conservative with the drift of the plunger);
    /// valve and leak flows are linear in p and taken implicitly, so a stiff
    /// valve (K G_v / V dt >> 1) relaxes without overshoot.
    #[inline]
    pub fn advance_pressure(&self, x: f64, v: f64, p: f64, open: f64, dt: f64) -> f64 {
        let beta = self.bulk_modulus / self.volume(x + 0.5 * v * dt) * dt;
        let g_valve = open * self.valve_conductance;
        let gain = self.leak_conductance + g_valve;
        let inflow =
            self.leak_conductance * self.supply_pressure + g_valve * self.valve_opens_below();
        let p_new = (p + beta * (-self.area * v + inflow)) / (1.0 + beta * gain);
        p_new.max(CAVITATION_PRESSURE)
    }
}

/// Ratchet: the plunger cannot go back more than `backlash` from the
/// furthest extension it has reached. Returns the overlap with that stop [m]
/// (> 0: the stop bears).
#[inline]
pub fn ratchet_overlap(x: f64, reached: f64, backlash: f64) -> f64 {
    reached - backlash - x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// tw550 oil data (DESIGN.md 7.2).
    fn tw550_spec() -> HydraulicSpec {
        HydraulicSpec {
            diameter: 12e-3,
            bulk_modulus: 1.2e9,
            volume: 2000e-9,
            x_ref: 6e-3,
            supply_pressure: 0.25e6,
            crack_pressure: 0.02e6,
            valve_conductance: 3e-10,
            valve_response_time: 1e-4,
            leak_gap: 20e-6,
            leak_length: 20e-3,
            viscosity: 0.01,
        }
    }

    fn tw550() -> Hydraulic {
        Hydraulic::new("tensioner", &tw550_spec()).unwrap()
    }

    /// Plunger of mass m on the oil and springs under a constant outside
    /// force (pressing it in) stepped as the drive integrator does: kick,
    /// drift with the pressure advanced by the drift speed, kick.
    /// Spring pushing the plunger out, `rate (free_extension - x)`, never < 0.
    #[derive(Clone)]
    struct BodySpring {
        rate: f64,
        free_extension: f64,
    }

    impl BodySpring {
        fn force(&self, x: f64) -> f64 {
            (self.rate * (self.free_extension - x)).max(0.0)
        }
    }

    struct Rig {
        h: Hydraulic,
        springs: Vec<BodySpring>,
        mass: f64,
        push: f64,
        x: f64,
        v: f64,
        p: f64,
        open: f64,
    }

    impl Rig {
        fn accel(&self) -> f64 {
            let fs: f64 = self.springs.iter().map(|s| s.force(self.x)).sum();
            (fs + self.h.force(self.p) - self.push) / self.mass
        }
        fn step(&mut self, dt: f64) {
            self.v += 0.5 * dt * self.accel();
            self.open = self.h.advance_valve(self.open, self.p, dt);
            self.p = self
                .h
                .advance_pressure(self.x, self.v, self.p, self.open, dt);
            self.x += dt * self.v;
            self.v += 0.5 * dt * self.accel();
        }
    }

    #[test]
    fn small_motion_stiffness_is_k_a2_over_v() {
        // Sealed chamber: the valve is shut above p_s - p_crack; no leak.
        let mut h = tw550();
        h.leak_conductance = 0.0;
        let p0 = h.supply_pressure;
        let x0 = h.x_ref;
        let dx = 1e-6;
        let p1 = h.advance_pressure(x0, -dx / 1e-6, p0, 0.0, 1e-6);
        let k = (h.force(p1) - h.force(p0)) / dx;
        let expect = h.bulk_modulus * h.area * h.area / h.volume_ref;
        assert!(
            (k / expect - 1.0).abs() < 0.02,
            "k = {k:.4e}, K A^2/V = {expect:.4e}"
        );

        // Dynamically: a 15 g plunger on the oil spring rings at sqrt(k_oil / m).
        let mass = 15e-3;
        let mut rig = Rig {
            h,
            springs: vec![],
            mass,
            push: h.force(p0) + 50.0,
            x: x0,
            v: 0.0,
            p: p0,
            open: 0.0,
        };
        let dt = 1e-7;
        let (mut crossings, mut first, mut last) = (0, 0.0, 0.0);
        let mut prev = rig.v;
        let mut t = 0.0;
        while t < 20e-3 {
            rig.step(dt);
            t += dt;
            if prev < 0.0 && rig.v >= 0.0 {
                if crossings == 0 {
                    first = t;
                }
                last = t;
                crossings += 1;
            }
            prev = rig.v;
        }
        let period = (last - first) / (crossings - 1) as f64;
        let k_dyn = mass * (2.0 * PI / period).powi(2);
        // The mean extension sits 50 N / k_oil lower, where V is a little smaller.
        let x_mean = x0 - 50.0 / expect;
        let expect_here = rig.h.oil_stiffness(x_mean);
        assert!(
            (k_dyn / expect_here - 1.0).abs() < 0.02,
            "ringing gives {k_dyn:.4e} N/m, K A^2/V = {expect_here:.4e}"
        );
    }

    #[test]
    fn plunger_extends_freely_through_the_check_valve() {
        let h = tw550();
        // Drawn out at a steady 50 mm/s (a slackening chain) the valve opens
        // fully and the chamber sits below the cracking point by just what
        // drives A v through it.
        let v = 0.05;
        let (mut x, mut p, mut open) = (h.x_ref, h.supply_pressure, 0.0);
        let dt = 1e-6;
        for _ in 0..20_000 {
            open = h.advance_valve(open, p, dt);
            p = h.advance_pressure(x, v, p, open, dt);
            x += v * dt;
        }
        let q = h.flows(p, open);
        let expect = h.valve_opens_below() - (h.area * v - q.leak) / h.valve_conductance;
        assert!(open > 0.999);
        assert!(
            (p - expect).abs() < 0.02 * h.supply_pressure,
            "p = {p}, expected {expect}"
        );
        // The oil holds back only (p_s - p) A: a few newtons of the 40 N preload.
        let deficit = (h.supply_pressure - p) * h.area;
        assert!(
            deficit < 5.0,
            "the oil holds the plunger back by {deficit} N"
        );

        // With an instantaneous valve, a slack plunger pushed by its springs
        // alone extends 1 mm about as fast as with no oil at all: the valve
        // only takes the cracking pressure and its own small drop.
        let mut quick = h;
        quick.valve_response_time = 0.0;
        let springs = vec![
            BodySpring {
                rate: 2000.0,
                free_extension: 21e-3,
            },
            BodySpring {
                rate: 800.0,
                free_extension: 18.5e-3,
            },
        ];
        let time_to_extend = |h: Hydraulic, oil: bool| {
            let mut rig = Rig {
                h,
                springs: springs.clone(),
                mass: 15e-3,
                push: if oil { 0.0 } else { h.force(h.supply_pressure) },
                x: h.x_ref,
                v: 0.0,
                p: h.supply_pressure,
                open: 0.0,
            };
            if !oil {
                rig.h.bulk_modulus = 1e-30; // no pressure change: p A is the supply force only
            }
            let mut t = 0.0;
            while rig.x < h.x_ref + 1e-3 {
                rig.step(1e-7);
                t += 1e-7;
                assert!(t < 0.1, "the plunger does not extend");
            }
            t
        };
        let (with_oil, without) = (time_to_extend(quick, true), time_to_extend(quick, false));
        assert!(
            with_oil < 1.1 * without,
            "1 mm out in {with_oil:.3e} s with oil, {without:.3e} s on the springs alone"
        );
    }

    #[test]
    fn the_valve_follows_with_its_response_time_and_passes_oil_back_while_closing() {
        let h = tw550();
        let below = h.valve_opens_below() - 1e3;
        let mut open = 0.0;
        let dt = 1e-6;
        for _ in 0..100 {
            open = h.advance_valve(open, below, dt);
        }
        // After one time constant: 1 - 1/e open.
        assert!((open - (1.0 - (-1.0f64).exp())).abs() < 0.01, "open {open}");
        // Pressure back above the cracking point: oil flows out until it shuts.
        let q = h.flows(h.supply_pressure + 0.5e6, open);
        assert!(q.valve < 0.0);
        assert_eq!(h.advance_valve(0.0, h.supply_pressure, dt), 0.0);
    }

    #[test]
    fn leak_down_rate_is_pi_d_h3_dp_over_12_mu_l() {
        let h = tw550();
        // 300 N on the pad, no springs: the chamber carries (p - p_s) A =
        // 300 N - p_s A and the plunger sinks at Q_leak / A.
        let push = 300.0;
        // Started at the pressure that carries the push, so the oil spring
        // rings only by the 0.1 um the plunger needs to pick up its speed.
        let mut rig = Rig {
            h,
            springs: vec![],
            mass: 15e-3,
            push,
            x: h.x_ref,
            v: 0.0,
            p: push / h.area,
            open: 0.0,
        };
        let dt = 1e-6;
        // Over 0.2 s against the closed form.
        let x0 = rig.x;
        let n = 200_000;
        for _ in 0..n {
            rig.step(dt);
        }
        let speed = -(rig.x - x0) / (n as f64 * dt);
        let dp = (push - h.force(h.supply_pressure)) / h.area;
        let d: f64 = 12e-3;
        let expect = PI * d * (20e-6f64).powi(3) * dp / (12.0 * 0.01 * 20e-3) / h.area;
        assert!(
            (speed / expect - 1.0).abs() < 0.02,
            "leak-down {speed:.4e} m/s, closed form {expect:.4e} m/s"
        );
    }

    #[test]
    fn pressure_never_goes_below_cavitation() {
        let h = tw550();
        let p = h.advance_pressure(h.x_ref, 100.0, 0.0, 1.0, 1e-3);
        assert_eq!(p, CAVITATION_PRESSURE);
    }

    #[test]
    fn ratchet_bears_only_beyond_its_backlash() {
        assert!(ratchet_overlap(5.0e-3, 6.0e-3, 0.5e-3) > 0.0);
        assert!(ratchet_overlap(5.8e-3, 6.0e-3, 0.5e-3) < 0.0);
    }

    #[test]
    fn bad_oil_data_is_named() {
        let mut s = tw550_spec();
        s.viscosity = 0.0;
        let e = Hydraulic::new("tensioners[0].law", &s).unwrap_err();
        assert_eq!(
            e,
            "tensioners[0].law.viscosity = 0: must be a finite positive number"
        );
    }
}
