"""Design checks of a lobe (DESIGN.md 3.3). A failed check is a result, not an exception."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from camchain.valvetrain.follower import FollowerResponse

RPM = 60.0 / (2.0 * np.pi)


@dataclass(frozen=True)
class Check:
    """One design rule: ``value`` against ``limit`` (both in ``unit``), worst at ``angle_deg``."""

    name: str
    lobe: str
    value: float
    limit: float | None
    unit: str
    holds: bool
    angle_deg: float | None
    kind: str  # "min" (value must be >= limit), "max" (<= limit) or "info"

    def as_dict(self) -> dict:
        return asdict(self)


def float_speed(response: FollowerResponse) -> tuple[float, int | None]:
    """Cam speed (rad/s) at which ``Fc = a + omega^2 b`` first reaches zero while the
    valve is open, and where. (On the base circle and lash ramps no valve spring holds
    the follower; what holds it there, if anything, is not modelled.)"""
    a, b = response.force_static, response.force_inertial
    losing = (b < 0) & response.loaded
    if not np.any(losing):
        return np.inf, None
    omega = np.full_like(a, np.inf)
    omega[losing] = np.sqrt(np.maximum(a[losing], 0.0) / -b[losing])
    k = int(np.argmin(omega))
    return float(omega[k]), k


def hertz_stress(
    force: np.ndarray,
    profile_radius: np.ndarray,
    follower_radius: float,
    width: float,
    modulus: float,
) -> np.ndarray:
    """Line-contact Hertz pressure ``sqrt(Fc E* / (pi w R))``, ``1/R = 1/rho + 1/r``
    (concave profile: rho < 0). Zero where the contact is lost."""
    with np.errstate(divide="ignore"):
        curvature = 1.0 / profile_radius + 1.0 / follower_radius
    # A flat face on a concave flank (curvature < 0) is a cusp, reported by its check.
    load_curvature = np.where(force > 0.0, force * np.maximum(curvature, 0.0), 0.0)
    return np.sqrt(load_curvature * modulus / (np.pi * width))


def curvature_checks(
    lobe: str,
    response: FollowerResponse,
    theta_deg: np.ndarray,
    min_convex: float,
    min_concave: float,
) -> list[Check]:
    """Cusp (undercut), convex radius and concave flank radius of the profile.
    A roller's pitch curve is ``rho + r``; where it is convex (> 0) the profile radius
    rho must stay positive, else the profile has a cusp. A flat follower sees every
    point as convex."""
    rho = response.profile_radius
    convex = rho + response.follower_radius > 0
    k = int(np.argmin(np.where(convex, rho, np.inf)))
    smallest = float(rho[k])
    angle = float(theta_deg[k])
    out = [
        Check("profile_cusp", lobe, smallest, 0.0, "m", smallest > 0, angle, "min"),
        Check(
            "min_convex_radius",
            lobe,
            smallest,
            min_convex,
            "m",
            smallest >= min_convex,
            angle,
            "min",
        ),
    ]
    concave = ~convex
    if np.any(concave):
        j = int(np.argmax(np.where(concave, rho, -np.inf)))  # smallest |rho|
        flank = float(-rho[j])
        out.append(
            Check(
                "min_concave_radius",
                lobe,
                flank,
                min_concave,
                "m",
                flank >= min_concave,
                float(theta_deg[j]),
                "min",
            )
        )
    else:
        out.append(Check("min_concave_radius", lobe, np.inf, min_concave, "m", True, None, "min"))
    return out
