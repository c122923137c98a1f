//! Plane vector arithmetic on `[f64; 2]`.

#[inline(always)]
pub fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

#[inline(always)]
pub fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline(always)]
pub fn scale(a: [f64; 2], s: f64) -> [f64; 2] {
    [a[0] * s, a[1] * s]
}

#[inline(always)]
pub fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// z component of a x b.
#[inline(always)]
pub fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// omega z x r: velocity of a point at r on a body spinning at omega.
#[inline(always)]
pub fn spin(omega: f64, r: [f64; 2]) -> [f64; 2] {
    [-omega * r[1], omega * r[0]]
}

#[inline(always)]
pub fn rotate(a: [f64; 2], c: f64, s: f64) -> [f64; 2] {
    [c * a[0] - s * a[1], s * a[0] + c * a[1]]
}

/// atan2 to about 1e-5 rad (minimax polynomial on [0, 1] plus octant
/// folding): enough to pick the nearest tooth, far cheaper than libm.
#[inline(always)]
pub fn fast_atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ax < ay { (ax, ay) } else { (ay, ax) };
    if hi == 0.0 {
        return 0.0;
    }
    let a = lo / hi;
    let s = a * a;
    let mut r =
        ((((-0.0134804 * s + 0.0574773) * s - 0.1212391) * s + 0.1956359) * s - 0.3329946) * s * a
            + 0.9999956 * a;
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 {
        -r
    } else {
        r
    }
}

/// Turn the unit vector (c, s) by a small angle a (|a| << 1): the series of
/// cos and sin to a^5 is exact to rounding for |a| < 1e-2, then renormalised.
#[inline(always)]
pub fn turn_small(c: f64, s: f64, a: f64) -> (f64, f64) {
    let a2 = a * a;
    let ca = 1.0 - a2 * (0.5 - a2 / 24.0);
    let sa = a * (1.0 - a2 * (1.0 / 6.0 - a2 / 120.0));
    let (c1, s1) = (c * ca - s * sa, s * ca + c * sa);
    // One Newton step back to unit length.
    let k = 1.5 - 0.5 * (c1 * c1 + s1 * s1);
    (c1 * k, s1 * k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_atan2_is_within_1e_5_rad() {
        let mut worst: f64 = 0.0;
        for i in 0..10_000 {
            let t = i as f64 * std::f64::consts::TAU / 10_000.0 - 3.1;
            for r in [1e-3, 1.0, 50.0] {
                let (y, x) = (r * t.sin(), r * t.cos());
                worst = worst.max((fast_atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 1e-5, "{worst}");
    }

    #[test]
    fn small_turns_match_sin_cos() {
        let (mut c, mut s) = (1.0f64, 0.0f64);
        let a = 1.3e-3;
        for _ in 0..100_000 {
            (c, s) = turn_small(c, s, a);
        }
        let phi = 1.3e-3 * 100_000.0;
        assert!((c - f64::cos(phi)).abs() < 1e-9 && (s - f64::sin(phi)).abs() < 1e-9);
        assert!((c * c + s * s - 1.0).abs() < 1e-14);
    }
}
