"""The smallest restitution a Hunt-Crossley contact can deliver at the step rule.

The core damps a contact with chi = alpha(r) / v_impact and caps the damping
coefficient chi k d^e at m_cap / dt_limit (`Model::cap_contact_damping`, m_cap
the link's mass at a pin, or the lightest plunger, dt_limit the stability
limit: the cap does not depend on the step actually taken). Scaled by the
impact speed v0, with X = k d^(e+1) / ((e+1) m v0^2), an impact of a mass m
obeys u du/dX = -(1 + alpha u): it reaches its deepest point at
    X_max = (alpha - ln(1 + alpha)) / alpha^2,
where the coefficient is largest,
    c_max = alpha k^(1/(e+1)) ((e+1) X_max m)^(e/(e+1)) v0^((e-1)/(e+1)).
While c_max <= m_cap / dt_limit the cap never engages and the rebound is r
exactly; beyond, the impact is damped less than asked (r = 0.3 rebounds as
0.32 on tw550's links). The largest c_max over the impacts a law serves sets
the smallest restitution it can deliver. A linear law (e = 1) does not depend
on v0; for other exponents the check covers IMPACT_SPEEDS.
"""

from __future__ import annotations

import math

from scipy.optimize import brentq

#: Impact speeds [m/s] covered for a law whose exponent is not 1: from a link
#: settling onto its seat to a link meeting a tooth at the chain speed of a
#: crank sprocket past 7000 rpm (tw550: 15 m/s at 6000 rpm).
IMPACT_SPEEDS = (1e-3, 20.0)


def damping_factor(r: float) -> float:
    """Hunt-Crossley alpha = chi v_impact of restitution r in (0, 1]: the root
    of ln((1 + alpha) / (1 - alpha r)) = alpha (1 + r) (as the core's
    `forces::contact::damping_factor`)."""
    if 1.0 - r < 1e-4:  # the series about r = 1, where the root loses digits
        return 3.0 * (1.0 - r) / (2.0 * (1.0 - r + r * r))

    def g(a):
        return math.log1p(a) - math.log1p(-a * r) - a * (1.0 + r)

    hi = (1.0 - 1e-12) / r
    if g(hi) <= 0.0:  # small r: the root is closer to 1/r than a double resolves
        return hi
    return brentq(g, 1.0 - r, hi, xtol=1e-14, rtol=1e-12)


def peak_damping(r: float, stiffness: float, exponent: float, mass: float) -> float:
    """Largest damping coefficient [N s/m] of an impact of `mass` with
    restitution r over IMPACT_SPEEDS (any speed for a linear law)."""
    alpha = damping_factor(r)
    if alpha == 0.0:
        return 0.0
    e = exponent
    deepest = (alpha - math.log1p(alpha)) / alpha**2
    c_at_1 = alpha * stiffness ** (1 / (e + 1)) * ((e + 1) * deepest * mass) ** (e / (e + 1))
    power = (e - 1) / (e + 1)
    return c_at_1 * max(v**power for v in IMPACT_SPEEDS)


def smallest_restitution(stiffness: float, exponent: float, mass: float, cap: float) -> float:
    """Smallest r whose impacts of `mass` stay below the damping cap [N s/m]."""

    def excess(r):
        return peak_damping(r, stiffness, exponent, mass) / cap - 1.0

    least = 1e-3
    if excess(least) <= 0.0:
        return least
    if excess(1.0) > 0.0:  # not even r = 1 (cannot happen: no damping at r = 1)
        return 1.0
    return brentq(excess, least, 1.0, xtol=1e-6)
