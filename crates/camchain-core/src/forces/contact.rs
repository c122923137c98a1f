//! Continuous contact law: penetration-based normal force with damping that
//! never pulls, and Coulomb friction that sticks.
//!
//! Hunt-Crossley (J. Appl. Mech. 42, 1975, 440-445): `f = k d^e (1 + chi d')`
//! with `chi = alpha(r) / v_impact`, v_impact the normal approach speed of each
//! contact when it closed (kept in `contact_memory`). With X = d^(e+1)/(e+1)
//! and the speed scaled by v_impact the impact obeys v dv/dX = -(1 + alpha v)
//! whatever k, e and the mass, so the restitution r of this law is exactly
//!     ln((1 + alpha) / (1 - alpha r)) = alpha (1 + r),
//! solved for alpha here (`damping_factor`); its first-order term about r = 1
//! is Hunt and Crossley's own alpha = 3 (1 - r) / 2, which gives r = 0.83 for
//! 0.8 and 0.58 for 0.3.
//!
//! Friction: an elastic anchor in the spirit of Cundall and Strack
//! (Geotechnique 29, 1979, 47-65): the tangential offset u of the two material
//! points that met, against a spring k_t, up to mu N, beyond which the anchor
//! slips to the Coulomb limit. A resting contact holds its load with zero
//! creep; a sliding one carries mu N.

use serde::Deserialize;

use crate::error::ModelError;

#[derive(Deserialize, Clone, Debug)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum NormalLaw {
    /// `f = k delta^e (1 + chi d(delta)/dt)`, chi = alpha(restitution) /
    /// v_impact (Hunt-Crossley, module text).
    HuntCrossley {
        stiffness: f64,
        exponent: f64,
        restitution: f64,
    },
    /// RecurDyn chain toolkit: `f = k delta^m1 + c sign(v) |v|^m2 delta^m3`, v = d(delta)/dt.
    RecurDyn {
        stiffness: f64,
        m1: f64,
        damping: f64,
        m2: f64,
        m3: f64,
    },
}

#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct ContactLaw {
    pub normal: NormalLaw,
    /// Coulomb coefficient.
    #[serde(default)]
    pub friction: f64,
    /// Stiffness of the friction anchor [N/m]; default the normal tangent
    /// stiffness at `REFERENCE_DEPTH` (then it leaves the step rule as it is).
    #[serde(default)]
    pub tangential_stiffness: Option<f64>,
    /// Deeper points are taken to be on the far side of the body and ignored [m].
    #[serde(default = "default_depth")]
    pub max_depth: f64,
    /// Compiled: Hunt-Crossley alpha of the restitution (chi v_impact), 0 for RecurDyn.
    #[serde(skip)]
    pub damping_factor: f64,
    /// Compiled: the anchor stiffness in use [N/m].
    #[serde(skip)]
    pub anchor_stiffness: f64,
    /// Set by the simulation: the largest damping coefficient chi k delta^e
    /// [N s/m] a contact may reach (`Model::cap_contact_damping`).
    #[serde(skip, default = "unbounded")]
    pub damping_cap: f64,
}

fn unbounded() -> f64 {
    f64::INFINITY
}

/// Approach speeds below this are taken as this at a contact's onset [m/s]:
/// only a guard against dividing by zero; at such speeds the damping cap rules.
pub const MIN_IMPACT_SPEED: f64 = 1e-9;

/// Hunt-Crossley alpha = chi v_impact giving restitution r in (0, 1]: the
/// root in (0, 1/r) of ln((1 + alpha) / (1 - alpha r)) = alpha (1 + r).
pub fn damping_factor(r: f64) -> f64 {
    if 1.0 - r < 1e-4 {
        // The series about r = 1 (the root's leading terms, within 1e-7 of it
        // here, where the bisection below loses digits: g ~ alpha^3).
        return 3.0 * (1.0 - r) / (2.0 * (1.0 - r + r * r));
    }
    let g = |a: f64| a.ln_1p() - (-a * r).ln_1p() - a * (1.0 + r);
    // g < 0 just above 0 (g ~ -(1 - r^2) a^2 / 2) and -> +inf at 1/r.
    let (mut lo, mut hi) = (0.0, 1.0 / r);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn default_depth() -> f64 {
    0.5e-3
}

/// Penetration at which a non-linear law is linearised for the step rule [m].
pub const REFERENCE_DEPTH: f64 = 10e-6;

#[inline(always)]
fn pow(x: f64, e: f64) -> f64 {
    if e == 1.0 {
        x
    } else {
        x.powf(e)
    }
}

impl ContactLaw {
    /// Check the parameters (named as `name.field`) and fill the compiled ones.
    pub fn compiled(mut self, name: &str) -> Result<ContactLaw, ModelError> {
        let check = |what: &str, v: f64, zero_ok: bool| {
            if v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0)) {
                Ok(())
            } else {
                let rule = if zero_ok { ">= 0" } else { "> 0" };
                Err(ModelError(format!(
                    "{name}.{what} = {v}: must be finite and {rule}"
                )))
            }
        };
        match self.normal {
            NormalLaw::HuntCrossley {
                stiffness,
                exponent,
                restitution,
            } => {
                check("normal.stiffness", stiffness, false)?;
                check("normal.exponent", exponent, false)?;
                if !(restitution > 0.0 && restitution <= 1.0) {
                    return Err(ModelError(format!(
                        "{name}.normal.restitution = {restitution}: must be in (0, 1] \
                         (0 would need infinite damping)"
                    )));
                }
                self.damping_factor = damping_factor(restitution);
            }
            NormalLaw::RecurDyn {
                stiffness,
                m1,
                damping,
                m2,
                m3,
            } => {
                check("normal.stiffness", stiffness, false)?;
                check("normal.m1", m1, false)?;
                check("normal.damping", damping, true)?;
                // m2 > 0: the damping term vanishes at zero rate (sign(0) is taken as 1).
                check("normal.m2", m2, false)?;
                check("normal.m3", m3, false)?;
            }
        }
        check("friction", self.friction, true)?;
        if let Some(k) = self.tangential_stiffness {
            check("tangential_stiffness", k, false)?;
        }
        self.anchor_stiffness = self
            .tangential_stiffness
            .unwrap_or_else(|| self.linear_stiffness());
        check("max_depth", self.max_depth, false)?;
        Ok(self)
    }

    /// Normal force for penetration `depth` > 0 growing at `rate`, of a contact
    /// that closed at `impact_speed` (>= MIN_IMPACT_SPEED); never negative.
    #[inline(always)]
    pub fn normal_force(&self, depth: f64, rate: f64, impact_speed: f64) -> f64 {
        let f = match self.normal {
            NormalLaw::HuntCrossley {
                stiffness,
                exponent,
                ..
            } => {
                let elastic = stiffness * pow(depth, exponent);
                let c = (self.damping_factor / impact_speed * elastic).min(self.damping_cap);
                elastic + c * rate
            }
            NormalLaw::RecurDyn {
                stiffness,
                m1,
                damping,
                m2,
                m3,
            } => {
                stiffness * pow(depth, m1)
                    + damping * rate.signum() * pow(rate.abs(), m2) * pow(depth, m3)
            }
        };
        f.max(0.0)
    }

    /// Friction force on the link along the tangent for normal force `fn_` and
    /// anchor offset `u` (link point minus body point along the tangent): the
    /// anchor spring up to mu N; beyond it the Coulomb force and the offset the
    /// anchor slips to.
    #[inline(always)]
    pub fn friction_force(&self, fn_: f64, u: f64) -> (f64, Option<f64>) {
        let k = self.anchor_stiffness;
        let held = -k * u;
        let limit = self.friction * fn_;
        if held.abs() <= limit {
            (held, None)
        } else {
            let f = limit.copysign(held);
            (f, Some(-f / k))
        }
    }

    /// Elastic energy stored at penetration `depth` [J].
    pub fn energy(&self, depth: f64) -> f64 {
        match self.normal {
            NormalLaw::HuntCrossley {
                stiffness,
                exponent,
                ..
            } => stiffness * depth.powf(exponent + 1.0) / (exponent + 1.0),
            NormalLaw::RecurDyn { stiffness, m1, .. } => {
                stiffness * depth.powf(m1 + 1.0) / (m1 + 1.0)
            }
        }
    }

    /// Tangent stiffness at the reference depth [N/m] (step rule).
    pub fn linear_stiffness(&self) -> f64 {
        let (k, e) = match self.normal {
            NormalLaw::HuntCrossley {
                stiffness,
                exponent,
                ..
            } => (stiffness, exponent),
            NormalLaw::RecurDyn { stiffness, m1, .. } => (stiffness, m1),
        };
        k * e * REFERENCE_DEPTH.powf(e - 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(k: f64, restitution: f64) -> ContactLaw {
        ContactLaw {
            normal: NormalLaw::HuntCrossley {
                stiffness: k,
                exponent: 1.0,
                restitution,
            },
            friction: 0.1,
            tangential_stiffness: None,
            max_depth: 1e-3,
            damping_factor: 0.0,
            anchor_stiffness: 0.0,
            damping_cap: f64::INFINITY,
        }
        .compiled("c")
        .unwrap()
    }

    #[test]
    fn linear_spring_force_and_energy() {
        let c = linear(1e8, 1.0);
        assert!((c.normal_force(1e-5, 0.0, 1.0) - 1e3).abs() < 1e-9);
        assert!((c.energy(1e-5) - 0.5 * 1e8 * 1e-10).abs() < 1e-15);
        assert!((c.linear_stiffness() - 1e8).abs() < 1e-6);
        assert_eq!(c.anchor_stiffness, 1e8);
    }

    #[test]
    fn damping_factor_solves_the_restitution_relation() {
        for r in [0.05, 0.3, 0.5, 0.8, 0.95, 0.999, 0.9999999, 1.0] {
            let a = damping_factor(r);
            // The relation changes sign across alpha (to 1e-6: near r = 1 it is
            // flat, g ~ alpha^3).
            let g = |a: f64| a.ln_1p() - (-a * r).ln_1p() - a * (1.0 + r);
            if r < 1.0 - 1e-4 {
                let up = a * (1.0 + 1e-6);
                assert!(g(a * (1.0 - 1e-6)) < 0.0, "r {r}: {a}");
                assert!(up * r >= 1.0 || g(up) > 0.0, "r {r}: {a}");
            }
        }
        // Hunt and Crossley's first-order alpha near r = 1; 0.3731 at 0.8.
        assert!((damping_factor(0.99) / (1.5 * 0.01) - 1.0).abs() < 0.02);
        // The series branch joins the root.
        let (below, above) = (damping_factor(1.0 - 1.01e-4), damping_factor(1.0 - 0.99e-4));
        assert!((below / above - 1.01 / 0.99).abs() < 1e-5);
        assert!((damping_factor(0.8) - 0.3731).abs() < 1e-4);
        assert_eq!(damping_factor(1.0), 0.0);
        // Low restitution: alpha -> 1 / r (1 - alpha r ~ e^(-1/r) underflows).
        assert!((damping_factor(0.01) * 0.01 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_named_with_their_value_and_rule() {
        let mut c = linear(1e8, 1.0);
        c.tangential_stiffness = Some(0.0);
        let e = c.compiled("tooth_contact").unwrap_err().0;
        assert_eq!(
            e,
            "tooth_contact.tangential_stiffness = 0: must be finite and > 0"
        );
        let mut c = linear(1e8, 1.0);
        c.normal = NormalLaw::HuntCrossley {
            stiffness: 1e8,
            exponent: 1.0,
            restitution: 0.0,
        };
        let e = c.compiled("guide_contact").unwrap_err().0;
        assert!(e.starts_with("guide_contact.normal.restitution = 0: must be in (0, 1]"));
    }

    #[test]
    fn damping_never_pulls_and_is_capped() {
        let mut c = linear(1e8, 0.5);
        // Separating fast: elastic + damping would be negative.
        assert_eq!(c.normal_force(1e-6, -10.0, 1.0), 0.0);
        assert!(c.normal_force(1e-6, 1.0, 1.0) > c.normal_force(1e-6, 0.0, 1.0));
        // A slower impact is damped harder, up to the cap.
        let chi = damping_factor(0.5);
        let f = |c: &ContactLaw, v0: f64| c.normal_force(1e-6, 1e-3, v0) - 100.0;
        assert!((f(&c, 0.1) - chi / 0.1 * 100.0 * 1e-3).abs() < 1e-9);
        c.damping_cap = 50.0;
        assert!((f(&c, 1e-3) - 50.0 * 1e-3).abs() < 1e-9);
        let r = ContactLaw {
            normal: NormalLaw::RecurDyn {
                stiffness: 1e8,
                m1: 1.0,
                damping: 1e4,
                m2: 1.0,
                m3: 1.0,
            },
            ..linear(1.0, 1.0)
        }
        .compiled("r")
        .unwrap();
        assert_eq!(r.normal_force(1e-6, -1e5, 1.0), 0.0);
        assert!((r.normal_force(1e-6, -1e3, 1.0) - 90.0).abs() < 1e-9);
    }

    #[test]
    fn hertz_exponent_matches_linear_at_ten_microns() {
        // k1 delta = k15 delta^1.5 at 10 um.
        let k15 = 1e8 / (10e-6f64).sqrt();
        let h = ContactLaw {
            normal: NormalLaw::HuntCrossley {
                stiffness: k15,
                exponent: 1.5,
                restitution: 1.0,
            },
            ..linear(1.0, 1.0)
        }
        .compiled("h")
        .unwrap();
        assert!((h.normal_force(10e-6, 0.0, 1.0) - 1e3).abs() < 1e-6);
        assert!((h.linear_stiffness() - 1.5e8).abs() < 1e-2);
        assert!((h.anchor_stiffness - 1.5e8).abs() < 1e-2);
    }

    #[test]
    fn friction_holds_up_to_coulomb_then_slips_to_it() {
        let c = linear(1e8, 1.0);
        // Held: the anchor spring, opposing the offset.
        assert_eq!(c.friction_force(100.0, 5e-8), (-5.0, None));
        // Past mu N: the Coulomb force, the anchor moved to where it holds it.
        let (f, u) = c.friction_force(100.0, -1e-6);
        assert_eq!(f, 10.0);
        assert!((u.unwrap() + 1e-7).abs() < 1e-20);
        let mut free = linear(1e8, 1.0);
        free.friction = 0.0;
        assert_eq!(free.friction_force(100.0, 1e-6).0, 0.0);
    }
}
