//! Radial bushing at a pin joint: a spring with clearance, its edge smoothed
//! over a band of half-width h so the force is C1 (no impulse in the
//! integrator), plus radial damping once the pin bears. Its force is the chain
//! tension of the joint.

use serde::Deserialize;

use crate::error::{err, non_negative, positive, ModelError};

/// Radial bushing between neighbouring links (the pin joint with clearance).
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct BushingSpec {
    /// Radial stiffness beyond the clearance [N/m].
    pub stiffness: f64,
    /// Radial clearance [m].
    pub clearance: f64,
    /// Radial damping [N s/m], active once the pin bears.
    pub damping: f64,
    /// Half-width of the band over which the clearance edge is smoothed [m].
    #[serde(default)]
    pub smoothing: f64,
    /// Rotational stiffness between neighbouring links [N m/rad].
    #[serde(default)]
    pub rot_stiffness: f64,
    /// Rotational damping between neighbouring links [N m s/rad].
    #[serde(default)]
    pub rot_damping: f64,
    /// Coulomb coefficient of the pin turning in its bush, and the pin radius
    /// [m]: a friction torque mu |T| r against the relative rotation.
    #[serde(default)]
    pub pin_friction: f64,
    #[serde(default)]
    pub pin_radius: f64,
}

impl BushingSpec {
    pub fn validate(&self) -> Result<(), ModelError> {
        positive("chain.bushing.stiffness", self.stiffness)?;
        non_negative("chain.bushing.clearance", self.clearance)?;
        non_negative("chain.bushing.damping", self.damping)?;
        non_negative("chain.bushing.smoothing", self.smoothing)?;
        if self.smoothing > self.clearance {
            // The band would reach below zero offset: a force with no direction.
            return err(format!(
                "chain.bushing.smoothing = {} m: must not exceed chain.bushing.clearance = {} m",
                self.smoothing, self.clearance
            ));
        }
        non_negative("chain.bushing.rot_stiffness", self.rot_stiffness)?;
        non_negative("chain.bushing.rot_damping", self.rot_damping)?;
        non_negative("chain.bushing.pin_friction", self.pin_friction)?;
        non_negative("chain.bushing.pin_radius", self.pin_radius)
    }
}

/// Rotational stiffness of a pin's friction anchor [N m/rad]: the bush's
/// radial stiffness at the pin surface, k r^2.
#[inline(always)]
pub fn pin_anchor_stiffness(b: &BushingSpec) -> f64 {
    b.stiffness * b.pin_radius * b.pin_radius
}

/// Friction torque on link b (about +z; link a gets the opposite) of a pin
/// joint carrying `tension` [N], b turned by `turned` [rad] relative to a
/// since its anchor held: the anchor spring up to mu |T| r (it sticks);
/// beyond it that torque and the turn the anchor slips to.
#[inline(always)]
pub fn pin_friction_torque(b: &BushingSpec, tension: f64, turned: f64) -> (f64, Option<f64>) {
    let k = pin_anchor_stiffness(b);
    let held = -k * turned;
    let limit = b.pin_friction * tension.abs() * b.pin_radius;
    if held.abs() <= limit {
        (held, None)
    } else {
        let t = limit.copysign(held);
        (t, Some(-t / k))
    }
}

/// Pin friction of a joint whose links have turned by `turn` [rad] relative
/// to each other (unwrapped; a whole turn at a loop's closing joint cancels
/// against its anchor), its anchor kept in `anchor` (NaN: anchor here).
#[inline(always)]
pub fn pin_friction(b: &BushingSpec, tension: f64, turn: f64, anchor: &mut f64) -> f64 {
    if anchor.is_nan() {
        *anchor = turn;
    }
    let (t, slipped) = pin_friction_torque(b, tension, turn - *anchor);
    if let Some(u) = slipped {
        *anchor = turn - u;
    }
    t
}

/// Spring force [N] for a pin offset r [m].
/// x = r - c; 0 for x <= -h, k (x + h)^2 / (4 h) inside the band, k x beyond.
#[inline(always)]
pub fn spring_force(b: &BushingSpec, r: f64) -> f64 {
    let x = r - b.clearance;
    let h = b.smoothing;
    if x >= h {
        b.stiffness * x
    } else if x <= -h {
        0.0
    } else {
        b.stiffness * (x + h) * (x + h) / (4.0 * h)
    }
}

/// Share of the damping that acts (0 in free play, 1 once bearing).
#[inline(always)]
pub fn engagement(b: &BushingSpec, r: f64) -> f64 {
    let x = r - b.clearance;
    let h = b.smoothing;
    if x >= h {
        1.0
    } else if x <= -h {
        0.0
    } else {
        (x + h) / (2.0 * h)
    }
}

/// Radial force [N], positive pulling the pins together: spring + damping at
/// radial speed `r_dot`. Never negative: beyond the clearance the pin bears on
/// one side of its bush, a contact that presses but cannot hold, so damping
/// while the pin recoils may cancel the spring but not push the links apart.
#[inline(always)]
pub fn radial_force(b: &BushingSpec, r: f64, r_dot: f64) -> f64 {
    (spring_force(b, r) + b.damping * engagement(b, r) * r_dot).max(0.0)
}

/// Elastic energy [J] at offset r (the potential of `spring_force`).
pub fn energy(b: &BushingSpec, r: f64) -> f64 {
    let x = r - b.clearance;
    let h = b.smoothing;
    let k = b.stiffness;
    if x >= h {
        0.5 * k * x * x + k * h * h / 6.0
    } else if x <= -h {
        0.0
    } else {
        k * (x + h).powi(3) / (12.0 * h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(h: f64) -> BushingSpec {
        BushingSpec {
            stiffness: 5e7,
            clearance: 20e-6,
            damping: 50.0,
            smoothing: h,
            rot_stiffness: 0.0,
            rot_damping: 0.0,
            pin_friction: 0.1,
            pin_radius: 1.3e-3,
        }
    }

    #[test]
    fn pin_friction_holds_up_to_mu_t_r_then_slips_to_it() {
        let b = spec(1e-6);
        let k = 5e7 * 1.3e-3 * 1.3e-3;
        let coulomb = 0.1 * 200.0 * 1.3e-3;
        // Held: the anchor spring against the turn.
        let (t, slipped) = pin_friction_torque(&b, 200.0, 0.5 * coulomb / k);
        assert!((t + 0.5 * coulomb).abs() < 1e-12 && slipped.is_none());
        // Turned past it: mu |T| r, the anchor slipped to where it holds that.
        let (t, slipped) = pin_friction_torque(&b, 200.0, 10.0 * coulomb / k);
        assert!((t + coulomb).abs() < 1e-12, "{t}");
        assert!((slipped.unwrap() - coulomb / k).abs() < 1e-15);
        // A compressed joint (negative tension) rubs just as hard.
        assert_eq!(
            pin_friction_torque(&b, -200.0, -10.0 * coulomb / k).0,
            coulomb
        );
        // Anchored where first seen; turned on, it holds then slips along.
        let mut anchor = f64::NAN;
        assert_eq!(pin_friction(&b, 200.0, 1.0, &mut anchor), 0.0);
        assert_eq!(anchor, 1.0);
        let t = pin_friction(&b, 200.0, 1.0 + 3.0 * coulomb / k, &mut anchor);
        assert!((t + coulomb).abs() < 1e-12 && (anchor - (1.0 + 2.0 * coulomb / k)).abs() < 1e-12);
    }

    #[test]
    fn no_force_inside_the_clearance_linear_beyond() {
        let b = spec(2e-6);
        assert_eq!(spring_force(&b, 0.0), 0.0);
        assert_eq!(spring_force(&b, 17e-6), 0.0);
        assert!((spring_force(&b, 30e-6) - 5e7 * 10e-6).abs() < 1e-9);
        assert_eq!(radial_force(&b, 10e-6, 1.0), 0.0, "no damping in free play");
        assert!((radial_force(&b, 30e-6, 1.0) - (500.0 + 50.0)).abs() < 1e-9);
    }

    #[test]
    fn smoothing_band_is_continuous_in_force_and_slope() {
        let b = spec(2e-6);
        let eps = 1e-12;
        for x in [b.clearance - 2e-6, b.clearance + 2e-6] {
            let (lo, hi) = (spring_force(&b, x - eps), spring_force(&b, x + eps));
            assert!((lo - hi).abs() < 1e-3);
            let s_lo = (spring_force(&b, x - eps) - spring_force(&b, x - 2.0 * eps)) / eps;
            let s_hi = (spring_force(&b, x + 2.0 * eps) - spring_force(&b, x + eps)) / eps;
            assert!((s_lo - s_hi).abs() < 1e-3 * 5e7);
        }
    }

    #[test]
    fn energy_is_the_potential_of_the_force() {
        let b = spec(2e-6);
        let d = 1e-10;
        for r in [19e-6, 20e-6, 21.5e-6, 30e-6] {
            let f = (energy(&b, r + d) - energy(&b, r - d)) / (2.0 * d);
            assert!((f - spring_force(&b, r)).abs() < 1e-3, "r={r}");
        }
    }

    #[test]
    fn zero_smoothing_is_a_sharp_clearance() {
        let b = spec(0.0);
        assert_eq!(spring_force(&b, 20e-6), 0.0);
        assert!((spring_force(&b, 21e-6) - 50.0).abs() < 1e-9);
        assert_eq!(engagement(&b, 19e-6), 0.0);
    }

    #[test]
    fn regression_bushing_damping_never_pushes_the_pins_apart() {
        // Bug: spring + damping went negative while a bearing pin recoiled
        // from the bush wall (tw550 at 6000 rpm: joints down to -3.8 N).
        let b = spec(2e-6);
        let r = 23e-6; // bearing, spring force 150 N
        assert!((radial_force(&b, r, -1.0) - 100.0).abs() < 1e-9);
        assert_eq!(radial_force(&b, r, -10.0), 0.0, "recoil at 10 m/s");
        assert_eq!(radial_force(&b, 20.5e-6, -10.0), 0.0, "inside the band");
    }
}
