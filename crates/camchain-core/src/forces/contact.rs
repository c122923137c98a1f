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
//! Damping ceiling: an impact of a mass m is deepest at X_max = (alpha -
//! ln(1 + alpha)) / alpha^2 (X = k d^(e+1) / ((e+1) m v_impact^2)), and its
//! coefficient chi k d^e peaks there at alpha sqrt((e+1) X_max m k d^(e-1)),
//! d its deepest point. A contact's coefficient is held to that value at its
//! own depth (`ContactLaw::stopping`): an impact of m or less, at any speed and for
//! any exponent, never reaches it (along the impact chi k d^e grows as d^e,
//! the ceiling as d^((e-1)/2)), so it rebounds at r; a contact that closed
//! slowly or at rest (chi -> infinity as v_impact -> 0), e.g. a link on a
//! guide or a plunger on its pad from the static pre-load, is damped at the
//! ceiling, a Kelvin-Voigt contact of damping ratio
//!     zeta_rest = alpha sqrt((e+1) X_max / (4 e))
//! about its tangent stiffness e k d^(e-1), whatever its depth (0.167 at
//! r = 0.8, 0.92 at 0.3 for e = 1). m is the mass the law's contacts act on
//! (`Model::new`: a link at a pin, a plunger); an impact of a larger
//! effective mass m' meets the ceiling near its deepest point and rebounds a
//! little faster (linear, r = 0.8: +0.0005 at m' = 1.2 m, +0.014 at 2.4 m,
//! a whole tw550 link through one contact). The dt-free physics of a
//! contact at rest, which the step rule counts in its damping.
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
    /// Compiled for the mass a contact stops (`stopping`): alpha^2 (e+1) X_max m
    /// [kg], the ceiling's square over the secant stiffness k d^(e-1) (module text).
    #[serde(skip, default = "unbounded")]
    pub peak_scale: f64,
    /// Compiled with `peak_scale`: the damping ceiling [N s/m] at
    /// `REFERENCE_DEPTH` (at every depth for a linear law).
    #[serde(skip, default = "unbounded")]
    pub rest_damping: f64,
}

fn unbounded() -> f64 {
    f64::INFINITY
}

/// Approach speeds below this are taken as this at a contact's onset [m/s]:
/// only a guard against dividing by zero; at such speeds the damping ceiling rules.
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

    /// The law for contacts that stop at most `mass` [kg]: fills the damping
    /// ceiling (module text; RecurDyn laws have their own damping).
    pub fn stopping(mut self, mass: f64) -> ContactLaw {
        if let NormalLaw::HuntCrossley {
            stiffness,
            exponent,
            ..
        } = self.normal
        {
            let a = self.damping_factor;
            // X_max -> 1/2 as alpha -> 0 (the series, where the difference loses digits).
            let x_max = if a < 1e-4 {
                0.5 - a / 3.0
            } else {
                (a - a.ln_1p()) / (a * a)
            };
            self.peak_scale = a * a * (exponent + 1.0) * x_max * mass;
            self.rest_damping =
                (self.peak_scale * stiffness * REFERENCE_DEPTH.powf(exponent - 1.0)).sqrt();
        } else {
            // Its own damping law, left out of the step rule as before.
            self.rest_damping = 0.0;
        }
        self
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
                let ceiling = if exponent == 1.0 {
                    self.rest_damping
                } else {
                    (self.peak_scale * elastic / depth).sqrt()
                };
                let c = (self.damping_factor / impact_speed * elastic).min(ceiling);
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
    use std::f64::consts::PI;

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
            peak_scale: f64::INFINITY,
            rest_damping: f64::INFINITY,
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
    fn damping_never_pulls_and_stops_at_its_ceiling() {
        let c = linear(1e8, 0.5).stopping(2e-3);
        // Separating fast: elastic + damping would be negative.
        assert_eq!(c.normal_force(1e-6, -10.0, 1.0), 0.0);
        assert!(c.normal_force(1e-6, 1.0, 1.0) > c.normal_force(1e-6, 0.0, 1.0));
        // A slower impact is damped harder, up to the ceiling alpha sqrt(2 X_max k m).
        let a = damping_factor(0.5);
        let ceiling = a * (2.0 * (a - a.ln_1p()) / (a * a) * 1e8 * 2e-3).sqrt();
        assert!((c.rest_damping / ceiling - 1.0).abs() < 1e-12);
        let f = |c: &ContactLaw, v0: f64| c.normal_force(1e-6, 1e-3, v0) - 100.0;
        assert!((f(&c, 1.0) - a / 1.0 * 100.0 * 1e-3).abs() < 1e-9);
        assert!((f(&c, 1e-3) - ceiling * 1e-3).abs() < 1e-9);
        // No damping, no ceiling: r = 1.
        assert_eq!(linear(1e8, 1.0).stopping(2e-3).rest_damping, 0.0);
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

    /// One RK4 step of depth d and its rate v under acceleration `acc(d, v)`.
    fn rk4(acc: impl Fn(f64, f64) -> f64, d: f64, v: f64, h: f64) -> (f64, f64) {
        let rk = |d: f64, v: f64| (v, acc(d, v));
        let (a1, b1) = rk(d, v);
        let (a2, b2) = rk(d + 0.5 * h * a1, v + 0.5 * h * b1);
        let (a3, b3) = rk(d + 0.5 * h * a2, v + 0.5 * h * b2);
        let (a4, b4) = rk(d + h * a3, v + h * b3);
        (
            d + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
            v + h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
        )
    }

    /// A point mass `m` meeting the law at `v0` (no other force): rebound
    /// speed over v0, by RK4 at 1e-5 of the contact period.
    fn rebound(law: &ContactLaw, m: f64, v0: f64) -> f64 {
        let acc = |d: f64, v: f64| -law.normal_force(d, v, v0) / m;
        // Depth scale of the impact: k d^(e+1) / (e+1) ~ m v0^2 / 2.
        let d_max = (m * v0 * v0 / law.energy(1.0)).powf(1.0 / (1.0 + law_exponent(law)));
        let h = 1e-5 * d_max / v0;
        let (mut d, mut v) = (0.0, v0);
        while d >= 0.0 {
            (d, v) = rk4(|d, v| acc(d.max(1e-300), v), d, v, h);
        }
        -v / v0
    }

    fn law_exponent(law: &ContactLaw) -> f64 {
        match law.normal {
            NormalLaw::HuntCrossley { exponent, .. } => exponent,
            NormalLaw::RecurDyn { m1, .. } => m1,
        }
    }

    fn hertz(restitution: f64) -> ContactLaw {
        // 1e3 N at 10 um, as the linear law of 1e8 N/m.
        ContactLaw {
            normal: NormalLaw::HuntCrossley {
                stiffness: 1e8 / (10e-6f64).sqrt(),
                exponent: 1.5,
                restitution,
            },
            ..linear(1.0, 1.0)
        }
        .compiled("h")
        .unwrap()
    }

    #[test]
    fn an_impact_of_the_stopped_mass_rebounds_at_r_at_every_speed_and_exponent() {
        // The ceiling is the peak of an impact of m whose deepest point is
        // the contact's depth, so no impact of m or less reaches it: r holds
        // at any r, any speed, linear or Hertz. A heavier mass goes deeper
        // at a given damping and meets it: it rebounds faster than r.
        let m = 2.2e-3;
        for r in [0.1, 0.3, 0.8] {
            for law in [linear(1e8, r).stopping(m), hertz(r).stopping(m)] {
                let e = law_exponent(&law);
                for v0 in [1e-3, 0.1, 10.0] {
                    for mass in [m, 0.5 * m] {
                        let got = rebound(&law, mass, v0);
                        assert!((got - r).abs() < 1e-6, "r {r} e {e} at {v0} m/s: {got}");
                    }
                    let heavy = rebound(&law, 2.0 * m, v0);
                    assert!(heavy > r + 1e-3, "r {r} e {e} at {v0} m/s: {heavy}");
                }
            }
        }
    }

    /// A mass m pressed onto the law by `force`, the contact closed at rest,
    /// started `share` of the static depth deeper than it: the damping ratio
    /// from the decay of its first two depth maxima (log decrement).
    fn resting_damping_ratio(law: &ContactLaw, m: f64, force: f64, share: f64) -> f64 {
        let e = law_exponent(law);
        let d_static = (force / law.energy(1.0) / (e + 1.0)).powf(1.0 / e);
        let omega = (e * force / d_static / m).sqrt();
        let h = 2.0 * PI / omega * 1e-5;
        let acc = |d: f64, v: f64| (force - law.normal_force(d, v, MIN_IMPACT_SPEED)) / m;
        let (mut d, mut v) = (d_static * (1.0 + share), 0.0);
        let mut peaks = Vec::new();
        let mut last = (d, v);
        while peaks.len() < 2 {
            (d, v) = rk4(acc, d, v, h);
            if last.1 > 0.0 && v <= 0.0 {
                peaks.push(last.0.max(d) - d_static);
            }
            last = (d, v);
        }
        let delta = (peaks[0] / peaks[1]).ln();
        delta / (4.0 * PI * PI + delta * delta).sqrt()
    }

    #[test]
    fn a_mass_resting_on_the_contact_decays_at_the_rest_damping_ratio() {
        // zeta_rest = alpha sqrt((e+1) X_max / (4 e)), whatever the depth:
        // 0.167 at r = 0.8 and 0.916 at 0.3 (linear; underdamped decay is
        // measured, so r = 0.3 only for its ceiling value).
        let m = 2.2e-3;
        let zeta = |r: f64, e: f64| {
            let a = damping_factor(r);
            a * ((e + 1.0) * (a - a.ln_1p()) / (a * a) / (4.0 * e)).sqrt()
        };
        assert!((zeta(0.8, 1.0) - 0.1674).abs() < 1e-4);
        assert!((zeta(0.3, 1.0) - 0.9163).abs() < 1e-4);
        for r in [0.5, 0.8, 0.95] {
            let lin = linear(1e8, r).stopping(m);
            for force in [1.0, 100.0] {
                let got = resting_damping_ratio(&lin, m, force, 0.5);
                assert!(
                    (got / zeta(r, 1.0) - 1.0).abs() < 1e-4,
                    "r {r}, {force} N: {got}"
                );
                // Hertz: about its tangent stiffness, small motion.
                let got = resting_damping_ratio(&hertz(r).stopping(m), m, force, 1e-3);
                assert!(
                    (got / zeta(r, 1.5) - 1.0).abs() < 2e-3,
                    "r {r}, {force} N: {got}"
                );
            }
        }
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
