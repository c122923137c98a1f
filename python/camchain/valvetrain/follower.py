"""What every follower mechanism reports for a lobe, on a cam-angle grid.

All quantities here are geometric (independent of speed); forces follow from them
at any speed because the contact force is ``Fc = a + omega^2 b`` (DESIGN.md 3.3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FollowerResponse:
    """One lobe's follower on the grid. Lengths in m, angles in rad, derivatives
    with respect to cam angle theta."""

    inertia: np.ndarray  # J(theta) of this lobe's moving parts, kg m^2
    inertia_slope: np.ndarray  # dJ/dtheta, kg m^2/rad
    spring_torque: np.ndarray  # dV/dtheta, N m (the static torque)
    force_static: np.ndarray  # a(theta) of Fc = a + omega^2 b, N
    force_inertial: np.ndarray  # b(theta), N s^2
    loaded: np.ndarray  # bool: valve off its seat, the spring holds the follower on the cam
    moment_arm: np.ndarray  # torque / Fc from the contact geometry, m
    friction_arm: np.ndarray  # torque / tangential contact force, m
    profile_x: np.ndarray  # cam profile in the cam frame, m
    profile_y: np.ndarray
    profile_radius: np.ndarray  # signed curvature radius of the profile (<0 concave), m
    follower_radius: float  # radius of the follower surface at the contact (inf: flat)
    contact_width: float  # m
    pressure_angle: np.ndarray | None  # rad (roller followers)
    face_excursion: np.ndarray | None  # contact point offset from the tappet axis, m
    face_limit: float | None  # allowed |face_excursion|, m
    rocker_angle: np.ndarray | None  # rad, 0 on the base circle
    tip_force_static: np.ndarray  # valve-side force a-part (spring), N
    tip_force_inertial: np.ndarray  # valve-side force b-part, N s^2
    pivot_static: np.ndarray | None  # pivot reaction a-part, (2, N) N
    pivot_inertial: np.ndarray | None  # pivot reaction b-part, (2, N) N s^2
