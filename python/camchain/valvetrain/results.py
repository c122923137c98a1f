"""Valve-train results as xarray Datasets: SI data, coordinates labelled in
engineering units (cam angle in deg, engine speed in rpm)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from camchain.valvetrain.analysis import CamshaftAnalysis


def _var(dims, data, units: str, long_name: str) -> xr.Variable:
    return xr.Variable(dims, np.asarray(data), {"units": units, "long_name": long_name})


def camshaft_dataset(result: CamshaftAnalysis) -> xr.Dataset:
    cam, tables = result.camshaft, result.tables
    omega = result.speeds_rpm / (30.0 * cam.crank_to_cam_ratio) * np.pi
    lobes = [lobe.name for lobe in cam.lobes]
    la = ("lobe", "cam_angle")
    sla = ("speed", "lobe", "cam_angle")
    resp = tables.responses

    def per_lobe(attr):
        return np.stack([getattr(lift, attr) for lift in tables.lifts])

    def optional(attr):
        return np.stack(
            [
                np.full_like(tables.theta, np.nan) if getattr(r, attr) is None else getattr(r, attr)
                for r in resp
            ]
        )

    w2 = omega[:, None, None] ** 2
    tip = (
        np.stack([r.tip_force_static for r in resp])[None]
        + w2 * np.stack([r.tip_force_inertial for r in resp])[None]
    )
    pivot = []
    for r in resp:
        if r.pivot_static is None:
            pivot.append(np.full((len(omega), len(tables.theta)), np.nan))
        else:
            vec = r.pivot_static[None] + omega[:, None, None] ** 2 * r.pivot_inertial[None]
            pivot.append(np.hypot(vec[:, 0], vec[:, 1]))
    data = {
        "lift": _var(la, per_lobe("s"), "m", "valve lift"),
        "velocity": _var(la, per_lobe("ds"), "m/rad", "valve velocity per cam angle"),
        "acceleration": _var(la, per_lobe("d2s"), "m/rad^2", "valve acceleration per cam angle^2"),
        "jerk": _var(la, per_lobe("d3s"), "m/rad^3", "valve jerk per cam angle^3"),
        "rocker_angle": _var(la, optional("rocker_angle"), "rad", "rocker angle from base circle"),
        "profile_x": _var(la, np.stack([r.profile_x for r in resp]), "m", "cam profile x"),
        "profile_y": _var(la, np.stack([r.profile_y for r in resp]), "m", "cam profile y"),
        "profile_radius": _var(
            la,
            np.stack([r.profile_radius for r in resp]),
            "m",
            "profile curvature radius (negative: concave)",
        ),
        "pressure_angle": _var(la, optional("pressure_angle"), "rad", "pressure angle"),
        "face_excursion": _var(
            la, optional("face_excursion"), "m", "contact offset on the tappet face"
        ),
        "contact_force": _var(
            sla, np.stack(result.contact_forces, axis=1), "N", "cam-follower contact force"
        ),
        "tip_force": _var(sla, tip, "N", "valve-side force (valve tip or tappet)"),
        "pivot_reaction": _var(sla, np.stack(pivot, axis=1), "N", "rocker pivot reaction"),
        "hertz_stress": _var(sla, np.stack(result.hertz, axis=1), "Pa", "max Hertz pressure"),
        "torque": _var(("speed", "cam_angle"), result.torque, "N m", "camshaft drive torque"),
        "torque_static": _var(
            ("cam_angle",), tables.spring_torque, "N m", "static (spring) torque A = V'"
        ),
        "torque_inertial": _var(
            ("speed", "cam_angle"),
            omega[:, None] ** 2 * tables.inertial_coefficient,
            "N m",
            "inertial torque omega^2 J'/2",
        ),
        "torque_friction": _var(("speed", "cam_angle"), result.friction, "N m", "friction torque"),
        "J": _var(("cam_angle",), tables.inertia, "kg m^2", "equivalent inertia J(theta)"),
        "dJ_dtheta": _var(("cam_angle",), tables.inertia_slope, "kg m^2/rad", "J'(theta)"),
        "dV_dtheta": _var(("cam_angle",), tables.spring_torque, "N m", "V'(theta)"),
    }
    coords = {
        "cam_angle": (
            "cam_angle",
            np.rad2deg(tables.theta),
            {"units": "deg", "long_name": "cam angle"},
        ),
        "speed": ("speed", result.speeds_rpm, {"units": "rpm", "long_name": "engine speed"}),
        "lobe": ("lobe", lobes),
    }
    s = result.summary
    attrs = {
        "camshaft": cam.name,
        "float_speed_rpm": s.float_speed_rpm,
        "crank_to_cam_ratio": cam.crank_to_cam_ratio,
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)
