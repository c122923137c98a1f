"""Pointwise follower terms and their exact derivatives with respect to the lift.

At every cam angle the quantities the optimiser needs (torque coefficients, contact
force coefficients, curvature, pressure angle, face excursion) depend only on the
lift and its first two cam-angle derivatives at that angle, ``(s, s', s'')``. The
lift is linear in the control points, so the chain rule
``dq/dc = dq/ds B0 + dq/ds' B1 + dq/ds'' B2`` needs only three pointwise partials.
They come from the complex step ``dq/dx = Im q(x + i h) / h``, exact to rounding
(no subtraction, so no truncation or cancellation error), which is why the terms
below are written with analytic functions only (no abs, hypot or clip).

The formulas restate those of ``rocker.py`` and ``bucket.py`` in a form that is
smooth where the design rules are evaluated (``respond`` uses hypot, abs, clip and
raises on an out-of-reach rocker, so it cannot be complex-stepped; the geometry and
the planar helpers are shared); ``tests/test_optimize.py`` pins them against
``respond`` of both followers.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from camchain.valvetrain.bucket import BucketTappet
from camchain.valvetrain.rocker import RollerRocker, _cross, _perp, _rotate

# Complex step (absolute; s, s', s'' are of order 1e-3 to 1e-2 in SI, so it is far
# below any rounding of them and still far above underflow).
_STEP = 1e-30


@dataclass(frozen=True)
class PointTerms:
    """One lobe's terms on a grid (per lobe, copies not included). SI units.

    ``hertz_radius`` R is the equivalent radius of the line contact,
    ``p^2 = Fc E* / (pi w R)`` with ``1/R = 1/rho + 1/r_follower``; written through the
    pitch curvature it stays finite wherever the curvature rules hold.
    """

    spring_torque: np.ndarray  # A = V', N m
    inertial_torque: np.ndarray  # B = J'/2, N m s^2
    force_static: np.ndarray  # a of Fc = a + omega^2 b, N
    force_inertial: np.ndarray  # b, N s^2
    friction_arm: np.ndarray  # follower friction torque per tangential force, m
    hertz_radius: np.ndarray  # R, m
    pitch_curvature: np.ndarray | None  # roller: 1 / pitch radius, 1/m (> 0 convex)
    profile_radius: np.ndarray | None  # flat follower: rho = Rb + s + s'', m
    pressure_cos2: np.ndarray | None  # roller: cos^2 of the pressure angle
    face_excursion: np.ndarray | None  # flat follower: contact offset on the face, m


def _rocker_terms(f: RollerRocker, rotation, mass, rate, x0, s, s1, s2, ramp) -> PointTerms:
    # The rocker follows lift + lash ramp; the valve (mass, spring) the lift only.
    sf, sf1, sf2 = s + ramp[0], s1 + ramp[1], s2 + ramp[2]
    length, d0 = f.tip_geometry
    # f.rocker_angle without its reach check: an iterate out of reach gives NaN here
    phi = np.sign(d0) * np.arccos(sf / length + np.cos(d0)) - d0
    ds_dphi = -length * np.sin(d0 + phi)
    d2s_dphi2 = -length * np.cos(d0 + phi)
    phi1 = sf1 / ds_dphi
    phi2 = (sf2 - d2s_dphi2 * phi1**2) / ds_dphi

    c_rel = _rotate(f.roller_centre - f.pivot, phi)
    c = f.pivot[:, None] + c_rel
    dc_dphi = _perp(c_rel)
    w = dc_dphi * phi1
    wd = dc_dphi * phi2 - c_rel * phi1**2
    v = w - rotation * _perp(c)  # pitch-curve tangent seen in the cam frame
    vd = wd - 2.0 * rotation * _perp(w) - c
    speed2 = v[0] ** 2 + v[1] ** 2
    speed = np.sqrt(speed2)
    normal = rotation * _perp(v) / speed
    curvature = -rotation * _cross(v, vd) / (speed2 * speed)
    transmission = normal[0] * dc_dphi[0] + normal[1] * dc_dphi[1]
    r = f.roller_radius
    contact = c - r * normal
    return PointTerms(
        spring_torque=rate * (x0 + s) * s1,
        inertial_torque=mass * s1 * s2 + f.inertia * phi1 * phi2,
        force_static=rate * (x0 + s) * ds_dphi / transmission,
        force_inertial=(mass * s2 * ds_dphi + f.inertia * phi2) / transmission,
        friction_arm=contact[0] * normal[0] + contact[1] * normal[1],
        hertz_radius=r * (1.0 - r * curvature),
        pitch_curvature=curvature,
        profile_radius=None,
        pressure_cos2=transmission**2 / (dc_dphi[0] ** 2 + dc_dphi[1] ** 2),
        face_excursion=None,
    )


def _bucket_terms(f: BucketTappet, rotation, mass, rate, x0, s, s1, s2, ramp) -> PointTerms:
    sf, sf1, sf2 = s + ramp[0], s1 + ramp[1], s2 + ramp[2]
    rho = f.base_circle_radius + sf + sf2
    return PointTerms(
        spring_torque=rate * (x0 + s) * s1,
        inertial_torque=mass * s1 * s2 + f.mass * sf1 * sf2,
        force_static=rate * (x0 + s),
        force_inertial=mass * s2 + f.mass * sf2,
        friction_arm=f.base_circle_radius + sf,
        hertz_radius=rho,
        pitch_curvature=None,
        profile_radius=rho,
        pressure_cos2=None,
        face_excursion=rotation * sf1 - f.offset,
    )


def point_terms(lobe, s, s1, s2, ramp=(0.0, 0.0, 0.0)) -> PointTerms:
    """Terms of ``lobe`` (a camshaft.Lobe) at lift samples ``s, s', s''`` (real or
    complex) inside its valve event, where the spring acts; ``ramp`` the lash-ramp
    travel (r, r', r'') there (constant: a ramp is not a design variable)."""
    f = lobe.follower
    args = (lobe.rotation, lobe.mass, lobe.rate, lobe.preload_length, s, s1, s2, ramp)
    if isinstance(f, RollerRocker):
        return _rocker_terms(f, *args)
    if isinstance(f, BucketTappet):
        return _bucket_terms(f, *args)
    raise TypeError(f"no design terms for follower type {type(f).__name__}")


@dataclass(frozen=True)
class TermsWithPartials:
    """Values (real) and the partials with respect to s, s' and s'' of each term."""

    value: PointTerms
    d_s: PointTerms
    d_s1: PointTerms
    d_s2: PointTerms


def map_terms(terms: PointTerms, fn) -> PointTerms:
    """Apply ``fn`` to every array term (None stays None)."""
    return PointTerms(
        **{
            f.name: None if getattr(terms, f.name) is None else fn(getattr(terms, f.name))
            for f in fields(PointTerms)
        }
    )


def terms_with_partials(lobe, s, s1, s2, ramp=(0.0, 0.0, 0.0)) -> TermsWithPartials:
    """Terms and their exact pointwise partials by the complex step: the three steps
    (in s, s' and s'') go through one evaluation, the samples repeated three times."""
    value = map_terms(point_terms(lobe, s, s1, s2, ramp), np.real)
    n = len(s)
    stepped = [np.tile(np.asarray(x, dtype=complex), 3) for x in (s, s1, s2)]
    for k in range(3):
        stepped[k][k * n : (k + 1) * n] += 1j * _STEP
    ramp3 = tuple(np.tile(r, 3) if np.ndim(r) else r for r in ramp)
    imag = map_terms(point_terms(lobe, *stepped, ramp3), lambda q: np.imag(q) / _STEP)
    partials = [map_terms(imag, lambda q, k=k: q[k * n : (k + 1) * n]) for k in range(3)]
    return TermsWithPartials(value, *partials)
