"""Compile a validated DriveConfig (+ valve-train cam loads) into the frozen
model spec of the Rust core (all SI, flat arrays), with its initial wrap."""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from camchain.config.base import ConfigError
from camchain.config.drive import ContactConfig, DriveConfig
from camchain.drive.layout import Wrap, assemble, guide_arc, interior_point, pitch_radius

#: Points of the uniform periodic grid the load tables are resampled to.
TABLE_POINTS = 3600


class CamLoad(Protocol):
    """What the valve-train model provides per camshaft (DESIGN.md 3.1)."""

    name: str
    cam_angle_rad: np.ndarray
    J: np.ndarray
    dJ_dtheta: np.ndarray
    dV_dtheta: np.ndarray


def resample_periodic(angle: np.ndarray, values: np.ndarray, n: int = TABLE_POINTS) -> list[float]:
    """Values on a uniform grid over [0, 2 pi), periodic linear interpolation."""
    angle = np.asarray(angle, dtype=float)
    values = np.asarray(values, dtype=float)
    if angle.shape != values.shape or angle.ndim != 1 or len(angle) < 4:
        raise ConfigError(
            f"cam load table: angle {angle.shape} and values {values.shape} must be equal 1-D "
            "arrays of at least 4 points"
        )
    if not np.all(np.isfinite(values)):
        raise ConfigError("cam load table: values must be finite")
    grid = np.arange(n) * (2 * np.pi / n)
    return np.interp(grid, angle % (2 * np.pi), values, period=2 * np.pi).tolist()


def _contact(c: ContactConfig) -> dict[str, Any]:
    if c.law == "hunt_crossley":
        normal = {
            "kind": "hunt_crossley",
            "stiffness": c.stiffness,
            "exponent": c.exponent,
            # Hunt & Crossley: chi = 3 (1 - e) / (2 v_impact).
            "damping": 1.5 * (1.0 - c.restitution) / c.impact_speed,
        }
    else:
        normal = {
            "kind": "recur_dyn",
            "stiffness": c.stiffness,
            "m1": c.exponent,
            "damping": c.damping,
            "m2": c.m2,
            "m3": c.m3,
        }
    return {
        "normal": normal,
        "friction": c.friction,
        "slip_velocity": c.slip_velocity,
        "max_depth": c.max_depth,
    }


@dataclass
class DriveModel:
    """A compiled drive: the core spec (JSON-able dict) and what was assembled."""

    config: DriveConfig
    spec: dict[str, Any]
    wrap: Wrap
    sprocket_names: list[str]
    guide_names: list[str]
    tensioner_names: list[str]
    driver_index: int
    pitch_radius: list[float]
    notes: list[str] = field(default_factory=list)

    @property
    def n_links(self) -> int:
        return self.config.chain.links

    def spec_json(self, crank_speed: float | None = None) -> str:
        """The spec as JSON, with the driver at `crank_speed` [rad/s] if given."""
        spec = self.spec
        if crank_speed is not None:
            spec = copy.deepcopy(spec)
            spec["sprockets"][self.driver_index]["motion"]["omega"] = float(crank_speed)
        return json.dumps(spec)

    @property
    def free_plunger_travel(self) -> list[float]:
        """Remaining stroke of each plunger in the assembled wrap [m]."""
        pairs = zip(self.config.tensioners, self.wrap.plunger_x, strict=True)
        return [t.stroke - x for t, x in pairs]


def _cam_loads(cam_loads: Mapping[str, CamLoad] | Iterable[CamLoad] | None) -> dict[str, Any]:
    if cam_loads is None:
        return {}
    if isinstance(cam_loads, Mapping):
        return dict(cam_loads)
    return {c.name: c for c in cam_loads}


def compile_drive(
    cfg: DriveConfig,
    cam_loads: Mapping[str, CamLoad] | Iterable[CamLoad] | None = None,
) -> DriveModel:
    """Assemble the initial wrap and compile the core model spec."""
    loads = _cam_loads(cam_loads)
    wrap = assemble(cfg)
    sense = cfg.sense
    chain = cfg.chain
    notes = [f"assembled: path {wrap.path_length * 1e3:.2f} mm, touching {', '.join(wrap.touched)}"]
    if chain.kind == "silent":
        shape = {
            "kind": "silent",
            "flank_angle": chain.flank_angle,
            "back_offset": chain.back_offset,
            "back_half_length": chain.pitch / 2,
            "flank_t_min": chain.flank_start,
            "flank_t_max": chain.flank_length_end,
        }
    else:
        shape = {
            "kind": "roller",
            "roller_radius": chain.roller_diameter / 2,
            "back_offset": chain.back_offset,
            "back_half_length": chain.pitch / 2,
        }
    b = chain.bushing
    chain_spec = {
        "n_links": chain.links,
        "pitch": chain.pitch,
        "link_mass": chain.link_mass,
        "link_inertia": chain.inertia,
        "shape": shape,
        "bushing": {
            "stiffness": b.stiffness,
            "clearance": b.clearance,
            "damping": b.damping,
            "smoothing": b.smoothing if b.smoothing is not None else b.clearance / 4,
            "rot_stiffness": b.rot_stiffness,
            "rot_damping": b.rot_damping,
        },
        "closed": True,
    }
    sprockets = []
    driver_index = 0
    for i, s in enumerate(cfg.sprockets):
        phi0 = wrap.sprocket_angle[i]
        if s.driver:
            driver_index = i
            motion = {
                "kind": "driver",
                "omega": cfg.run.crank_speed,
                "harmonics": [
                    {"order": h.order, "amplitude": h.amplitude, "phase": h.phase}
                    for h in s.harmonics
                ],
            }
        else:
            # Cam angle = sense * sprocket angle + phase, equal to cam_angle_at_start at t = 0.
            phase = s.cam_angle_at_start - sense * phi0
            load: dict[str, Any] = {"kind": "none"}
            if s.load is not None and s.load.kind == "constant":
                load = {"kind": "constant", "torque": s.load.torque}
            elif s.load is not None and s.load.kind == "table":
                load = {
                    "kind": "table",
                    "torque": resample_periodic(np.radians(s.load.angle_deg), s.load.torque_nm),
                    "phase": phase,
                }
            friction, viscous = s.friction_torque, s.viscous_torque
            if s.load is not None and s.load.kind == "valve_train":
                if s.load.camshaft not in loads:
                    raise ConfigError(
                        f"sprocket '{s.name}': load camshaft '{s.load.camshaft}' not given "
                        f"(cam loads available: {sorted(loads) or 'none'})"
                    )
                c = loads[s.load.camshaft]
                load = {
                    "kind": "valve_train",
                    "j": resample_periodic(c.cam_angle_rad, c.J),
                    "dj_dtheta": resample_periodic(c.cam_angle_rad, c.dJ_dtheta),
                    "dv_dtheta": resample_periodic(c.cam_angle_rad, c.dV_dtheta),
                    "phase": phase,
                }
                # The camshaft's own bearing friction travels with its tables.
                friction += float(getattr(c, "bearing_friction", 0.0))
                viscous += float(getattr(c, "bearing_viscous", 0.0))
            motion = {
                "kind": "free",
                "inertia": s.inertia,
                "load": load,
                "friction_torque": friction,
                "viscous_torque": viscous,
            }
        sp = {
            "name": s.name,
            "teeth": s.teeth,
            "centre": list(s.centre),
            "motion": motion,
            "tip_depth": s.tip_depth,
            "root_depth": s.root_depth,
            "backlash": s.backlash,
        }
        if s.slider is not None:
            sp["slider"] = {
                "axis": [math.cos(s.slider.axis_angle), math.sin(s.slider.axis_angle)],
                "mass": s.slider.mass,
                "stiffness": s.slider.stiffness,
                "preload": s.slider.preload,
                "damping": s.slider.damping,
            }
        sprockets.append(sp)
    inside = interior_point(cfg)
    guides = []
    for g in cfg.guides:
        arc = guide_arc(g, 0.0, inside)
        origin = g.pivot if g.pivot is not None else (0.0, 0.0)
        mc = g.mass_centre
        if mc is None:
            mc = (0.5 * (g.shoe.start[0] + g.shoe.end[0]), 0.5 * (g.shoe.start[1] + g.shoe.end[1]))
        guides.append(
            {
                "name": g.name,
                "pivot": list(g.pivot) if g.pivot is not None else None,
                "inertia": g.inertia or 0.0,
                "mass": g.mass,
                "mass_centre": [mc[0] - origin[0], mc[1] - origin[1]],
                "rot_damping": g.rot_damping,
                "shoes": [
                    {
                        "centre": [arc.centre[0] - origin[0], arc.centre[1] - origin[1]],
                        "radius": arc.radius,
                        "mid_angle": arc.mid_angle,
                        "half_angle": arc.half_angle,
                    }
                ],
            }
        )
    tensioners = []
    for t in cfg.tensioners:
        gi = next(i for i, g in enumerate(cfg.guides) if g.name == t.guide)
        g = cfg.guides[gi]
        tensioners.append(
            {
                "name": t.name,
                "guide": gi,
                "pad": [t.pad[0] - g.pivot[0], t.pad[1] - g.pivot[1]],
                "tip_origin": list(t.tip_origin),
                "axis": list(t.axis),
                "mass": t.mass,
                "stroke": t.stroke,
                "law": {
                    "kind": "spring",
                    "springs": [
                        {"preload": s.preload, "rate": s.rate, "x_ref": t.installed_extension}
                        for s in t.springs
                    ],
                    "damping": t.damping,
                },
            }
        )
        x = wrap.plunger_x[len(tensioners) - 1]
        if not 0 <= x <= t.stroke:
            raise ConfigError(
                f"tensioner '{t.name}': the assembled chain puts the plunger at "
                f"{x * 1e3:.2f} mm, outside its stroke [0, {t.stroke * 1e3:g}] mm; "
                "change installed_extension, the link count or the sprocket centres"
            )
        notes.append(
            f"tensioner '{t.name}': plunger at {x * 1e3:.2f} mm, free travel "
            f"{(t.stroke - x) * 1e3:.2f} mm"
        )
    plunger_contact = _contact(cfg.guide_contact)
    plunger_contact["friction"] = 0.0
    spec = {
        "chain": chain_spec,
        "travel_sense": sense,
        "sprockets": sprockets,
        "guides": guides,
        "tensioners": tensioners,
        "gravity": list(cfg.gravity),
        "tooth_contact": _contact(cfg.tooth_contact),
        "guide_contact": _contact(cfg.guide_contact),
        "plunger_contact": plunger_contact,
        "initial": {
            "link_x": wrap.link_x.tolist(),
            "link_y": wrap.link_y.tolist(),
            "link_angle": wrap.link_angle.tolist(),
            "sprocket_angle": list(wrap.sprocket_angle),
            "guide_angle": list(wrap.guide_angle),
            "plunger_x": list(wrap.plunger_x),
        },
    }
    return DriveModel(
        config=cfg,
        spec=spec,
        wrap=wrap,
        sprocket_names=[s.name for s in cfg.sprockets],
        guide_names=[g.name for g in cfg.guides],
        tensioner_names=[t.name for t in cfg.tensioners],
        driver_index=driver_index,
        pitch_radius=[pitch_radius(cfg.chain.pitch, s.teeth) for s in cfg.sprockets],
        notes=notes,
    )
