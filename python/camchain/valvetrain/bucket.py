"""Direct-acting flat-faced (bucket) tappet (tw550), translating along the valve axis.

The cam's support function is ``p = Rb + s``; the contact point lies ``s'`` off the
cam-axis line on the tappet face, the profile is ``p e + p_psi e'`` and its
curvature radius ``Rb + s + s''`` (DESIGN.md 3.2). The torque is ``Fc s'``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from camchain.valvetrain.follower import FollowerResponse
from camchain.valvetrain.lift import LiftSamples


@dataclass(frozen=True)
class BucketTappet:
    base_circle_radius: float
    face_radius: float  # tappet radius, m
    face_margin: float  # kept clear at the face edge, m
    offset: float  # tappet axis offset from the cam centre, m
    lobe_width: float
    mass: float  # tappet mass (added to the valve side), kg
    friction_coefficient: float  # sliding

    @property
    def face_limit(self) -> float:
        return self.face_radius - self.face_margin

    def respond(
        self,
        lift: LiftSamples,
        theta: np.ndarray,
        rotation: float,
        mass: float,
        rate: float,
        preload_length: float,
    ) -> FollowerResponse:
        s, s1, s2 = lift.s, lift.ds, lift.d2s
        # The tappet follows the cam through the lash ramps; the valve only in the event.
        sf, sf1, sf2 = lift.follower_travel()
        spring = np.where(lift.loaded, rate * (preload_length + s), 0.0)
        support = self.base_circle_radius + sf
        # Follower along +y of the cam frame at theta = 0; the cam turns under it.
        psi = 0.5 * np.pi - rotation * theta
        dsupport = -rotation * sf1
        x = support * np.cos(psi) - dsupport * np.sin(psi)
        y = support * np.sin(psi) + dsupport * np.cos(psi)
        return FollowerResponse(
            inertia=mass * s1**2 + self.mass * sf1**2,
            inertia_slope=2.0 * (mass * s1 * s2 + self.mass * sf1 * sf2),
            spring_torque=rate * (preload_length + s) * s1,
            force_static=spring,
            force_inertial=mass * s2 + self.mass * sf2,
            loaded=lift.loaded,
            moment_arm=sf1,
            friction_arm=support,
            profile_x=x,
            profile_y=y,
            profile_radius=support + sf2,
            follower_radius=np.inf,
            contact_width=self.lobe_width,
            pressure_angle=None,
            face_excursion=rotation * sf1 - self.offset,
            face_limit=self.face_limit,
            rocker_angle=None,
            tip_force_static=spring,
            tip_force_inertial=mass * s2,
            pivot_static=None,
            pivot_inertial=None,
        )
