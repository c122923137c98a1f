"""Compile a validated DriveConfig (+ valve-train cam loads) into the typed
model spec of the Rust core (`drive.spec`, all SI), with its initial wrap.
One small function per spec type."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np

from camchain._core import Simulation
from camchain.config.base import ConfigError
from camchain.config.drive import (
    ChainConfig,
    ContactConfig,
    DriveConfig,
    GuideConfig,
    SprocketConfig,
    TensionerConfig,
)
from camchain.drive import spec
from camchain.drive.equilibrium import Rest, rest_note, rest_state, wrap_at_rest
from camchain.drive.layout import Wrap, assemble, guide_arc, interior_point, pitch_radius
from camchain.drive.tensioner import law_spec

#: Points of the uniform periodic grid the load tables are resampled to.
TABLE_POINTS = 3600

#: Default half-width of the bushing smoothing band as a share of the clearance.
#: Below k h the joint is softer than k (at a quarter of the clearance the band
#: covered every tension below 250 N on tw550, so a static 125 N joint had 0.71 k);
#: at c/20 it ends at 50 N, under every span's tension at rest.
SMOOTHING_SHARE = 0.05

#: A plunger at rest this far [m] past a stop is on it (the stop contact gives).
STOP_TOLERANCE = 1e-4


class CamLoad(Protocol):
    """What the valve-train model provides per camshaft (DESIGN.md 3.1)."""

    name: str
    cam_angle_rad: np.ndarray
    J: np.ndarray
    dJ_dtheta: np.ndarray
    dV_dtheta: np.ndarray


def resample_periodic(angle, values, n: int = TABLE_POINTS) -> tuple[float, ...]:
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
    return tuple(np.interp(grid, angle % (2 * np.pi), values, period=2 * np.pi).tolist())


def contact_law(c: ContactConfig, friction: float | None = None) -> spec.ContactLaw:
    if c.law == "hunt_crossley":
        # The core references the damping to each contact's impact speed.
        normal: spec.HuntCrossley | spec.RecurDyn = spec.HuntCrossley(
            c.stiffness, c.exponent, c.restitution
        )
    else:
        normal = spec.RecurDyn(c.stiffness, c.exponent, c.damping, c.m2, c.m3)
    return spec.ContactLaw(
        normal=normal,
        friction=c.friction if friction is None else friction,
        max_depth=c.max_depth,
        tangential_stiffness=c.tangential_stiffness,
    )


def link_shape(chain: ChainConfig) -> spec.SilentLink | spec.RollerLink:
    if chain.kind == "silent":
        return spec.SilentLink(
            flank_angle=chain.flank_angle,
            back_offset=chain.back_offset,
            back_half_length=chain.pitch / 2,
            flank_t_min=chain.flank_start,
            flank_t_max=chain.flank_length_end,
        )
    return spec.RollerLink(
        roller_radius=chain.roller_diameter / 2,
        back_offset=chain.back_offset,
        back_half_length=chain.pitch / 2,
    )


def chain_spec(chain: ChainConfig) -> spec.Chain:
    b = chain.bushing
    return spec.Chain(
        n_links=chain.links,
        pitch=chain.pitch,
        link_mass=chain.link_mass,
        link_inertia=chain.inertia,
        shape=link_shape(chain),
        bushing=spec.Bushing(
            stiffness=b.stiffness,
            clearance=b.clearance,
            damping=b.damping,
            smoothing=b.smoothing if b.smoothing is not None else b.clearance * SMOOTHING_SHARE,
            rot_stiffness=b.rot_stiffness,
            rot_damping=b.rot_damping,
            pin_friction=b.pin_friction,
            pin_radius=b.pin_radius,
        ),
    )


def driver(s: SprocketConfig, omega: float, ramp_time: float | None) -> spec.Driver:
    return spec.Driver(
        omega=omega,
        harmonics=tuple(spec.Harmonic(h.order, h.amplitude, h.phase) for h in s.harmonics),
        ramp_time=ramp_time or 0.0,
    )


def load_spec(s: SprocketConfig, phase: float, cam_loads: Mapping[str, CamLoad]):
    """The load of a free sprocket and the bearing friction its camshaft brings."""
    load = s.load
    if load is None:
        return spec.NoLoad(), 0.0, 0.0
    if load.kind == "constant":
        return spec.ConstantLoad(load.torque), 0.0, 0.0
    if load.kind == "table":
        torque = resample_periodic(np.radians(load.angle_deg), load.torque_nm)
        return spec.TableLoad(torque, phase), 0.0, 0.0
    if load.camshaft not in cam_loads:
        raise ConfigError(
            f"sprocket '{s.name}': load camshaft '{load.camshaft}' not given "
            f"(cam loads available: {sorted(cam_loads) or 'none'})"
        )
    c = cam_loads[load.camshaft]
    tables = spec.ValveTrainLoad(
        j=resample_periodic(c.cam_angle_rad, c.J),
        dj_dtheta=resample_periodic(c.cam_angle_rad, c.dJ_dtheta),
        dv_dtheta=resample_periodic(c.cam_angle_rad, c.dV_dtheta),
        phase=phase,
    )
    # The camshaft's own bearing friction travels with its tables.
    friction = float(getattr(c, "bearing_friction", 0.0))
    viscous = float(getattr(c, "bearing_viscous", 0.0))
    return tables, friction, viscous


def free(s: SprocketConfig, phi0: float, sense: float, cam_loads) -> spec.Free:
    # Cam angle = sense * sprocket angle + phase, equal to cam_angle_at_start at t = 0.
    load, friction, viscous = load_spec(s, s.cam_angle_at_start - sense * phi0, cam_loads)
    return spec.Free(
        inertia=s.inertia,
        load=load,
        friction_torque=s.friction_torque + friction,
        viscous_torque=s.viscous_torque + viscous,
    )


def slider(s: SprocketConfig) -> spec.Slider | None:
    sl = s.slider
    if sl is None:
        return None
    return spec.Slider(
        axis=(math.cos(sl.axis_angle), math.sin(sl.axis_angle)),
        mass=sl.mass,
        stiffness=sl.stiffness,
        preload=sl.preload,
        damping=sl.damping,
    )


def sprocket_spec(s: SprocketConfig, motion: spec.Driver | spec.Free) -> spec.Sprocket:
    return spec.Sprocket(
        name=s.name,
        teeth=s.teeth,
        centre=tuple(s.centre),
        motion=motion,
        tip_depth=s.tip_depth,
        root_depth=s.root_depth,
        backlash=s.backlash,
        slider=slider(s),
        tooth_outline=None if s.tooth_outline is None else tuple(map(tuple, s.tooth_outline)),
    )


def guide_spec(g: GuideConfig, inside: tuple[float, float]) -> spec.Guide:
    """The guide in its own frame: origin at the pivot (world origin if fixed)."""
    arc = guide_arc(g, 0.0, inside)
    ox, oy = g.pivot if g.pivot is not None else (0.0, 0.0)
    mc = g.mass_centre
    if mc is None:
        mc = (0.5 * (g.shoe.start[0] + g.shoe.end[0]), 0.5 * (g.shoe.start[1] + g.shoe.end[1]))
    return spec.Guide(
        name=g.name,
        pivot=tuple(g.pivot) if g.pivot is not None else None,
        inertia=g.inertia or 0.0,
        mass=g.mass,
        mass_centre=(mc[0] - ox, mc[1] - oy),
        rot_damping=g.rot_damping,
        shoes=(
            spec.Shoe(
                (arc.centre[0] - ox, arc.centre[1] - oy), arc.radius, arc.mid_angle, arc.half_angle
            ),
        ),
    )


def tensioner_spec(t: TensionerConfig, cfg: DriveConfig) -> spec.Tensioner:
    gi = next(i for i, g in enumerate(cfg.guides) if g.name == t.guide)
    pivot = cfg.guides[gi].pivot
    return spec.Tensioner(
        name=t.name,
        guide=gi,
        pad=(t.pad[0] - pivot[0], t.pad[1] - pivot[1]),
        tip_origin=tuple(t.tip_origin),
        axis=tuple(t.axis),
        mass=t.mass,
        stroke=t.stroke,
        law=law_spec(t),
    )


def initial_spec(wrap: Wrap) -> spec.Initial:
    return spec.Initial(
        link_x=tuple(wrap.link_x.tolist()),
        link_y=tuple(wrap.link_y.tolist()),
        link_angle=tuple(wrap.link_angle.tolist()),
        sprocket_angle=tuple(wrap.sprocket_angle),
        guide_angle=tuple(wrap.guide_angle),
        plunger_x=tuple(wrap.plunger_x),
        sprocket_slide=tuple(wrap.sprocket_slide),
    )


def check_plunger(t: TensionerConfig, x: float, at_rest: bool) -> str:
    """The assembled plunger position, checked; its note. At rest the plunger
    lies within its stroke or on a stop (noted by the run); the taut
    geometric wrap, before the chain settles and stretches, is only checked
    to within a stroke either side."""
    slack = 0.0 if at_rest else t.stroke
    if not -slack - STOP_TOLERANCE <= x <= t.stroke + slack + STOP_TOLERANCE:
        where = "at rest" if at_rest else "before it settles"
        raise ConfigError(
            f"tensioner '{t.name}': the assembled chain puts the plunger {where} at "
            f"{x * 1e3:.2f} mm, outside its stroke [0, {t.stroke * 1e3:g}] mm"
            f"{'' if at_rest else ' by more than a stroke'}; change installed_extension or "
            "installed_position, the link count or the sprocket centres"
        )
    return f"tensioner '{t.name}': assembled with the plunger at {x * 1e3:.2f} mm"


@dataclass
class DriveModel:
    """A compiled drive: the typed core spec and what was assembled."""

    config: DriveConfig
    spec: spec.ModelSpec
    wrap: Wrap
    notes: list[str] = field(default_factory=list)
    #: TOML of the engine whose [drive] this is (None for a drive alone).
    engine_config_text: str | None = None
    #: How the wrap was brought to rest (None: the geometric wrap).
    rest: Rest | None = None

    @property
    def n_links(self) -> int:
        return self.config.chain.links

    @property
    def sprocket_names(self) -> list[str]:
        return [s.name for s in self.config.sprockets]

    @property
    def guide_names(self) -> list[str]:
        return [g.name for g in self.config.guides]

    @property
    def tensioner_names(self) -> list[str]:
        return [t.name for t in self.config.tensioners]

    @property
    def driver_index(self) -> int:
        return next(i for i, s in enumerate(self.config.sprockets) if s.driver)

    @property
    def pitch_radius(self) -> list[float]:
        return [pitch_radius(self.config.chain.pitch, s.teeth) for s in self.config.sprockets]

    def spec_json(self, crank_speed: float | None = None) -> str:
        """The spec as JSON, with the driver at `crank_speed` [rad/s] if given."""
        s = self.spec if crank_speed is None else self.spec.with_driver_speed(crank_speed)
        return s.to_json()

    @property
    def free_plunger_travel(self) -> list[float]:
        """Remaining stroke of each plunger in the assembled wrap [m]."""
        pairs = zip(self.config.tensioners, self.wrap.plunger_x, strict=True)
        return [t.stroke - x for t, x in pairs]


def _cam_loads(cam_loads: Mapping[str, CamLoad] | Iterable[CamLoad] | None) -> dict[str, CamLoad]:
    if cam_loads is None:
        return {}
    if isinstance(cam_loads, Mapping):
        return dict(cam_loads)
    return {c.name: c for c in cam_loads}


def compile_drive(
    cfg: DriveConfig,
    cam_loads: Mapping[str, CamLoad] | Iterable[CamLoad] | None = None,
    at_rest: bool = True,
) -> DriveModel:
    """Assemble the initial wrap and compile the typed core model spec. The
    wrap is the chain at rest (`camchain.drive.equilibrium`) unless `at_rest`
    is false (the taut geometric wrap the rest state starts from)."""
    loads = _cam_loads(cam_loads)
    wrap = assemble(cfg)
    notes = [f"assembled: path {wrap.path_length * 1e3:.2f} mm, touching {', '.join(wrap.touched)}"]
    sprockets = tuple(
        sprocket_spec(
            s,
            driver(s, cfg.run.crank_speed, cfg.run.ramp_time)
            if s.driver
            else free(s, wrap.sprocket_angle[i], cfg.sense, loads),
        )
        for i, s in enumerate(cfg.sprockets)
    )
    inside = interior_point(cfg)
    model_spec = spec.ModelSpec(
        chain=chain_spec(cfg.chain),
        travel_sense=cfg.sense,
        sprockets=sprockets,
        guides=tuple(guide_spec(g, inside) for g in cfg.guides),
        tensioners=tuple(tensioner_spec(t, cfg) for t in cfg.tensioners),
        gravity=tuple(cfg.gravity),
        tooth_contact=contact_law(cfg.tooth_contact),
        guide_contact=contact_law(cfg.guide_contact),
        plunger_contact=contact_law(cfg.plunger_contact or cfg.guide_contact, friction=0.0),
        initial=initial_spec(wrap),
    )
    try:
        sim = Simulation(model_spec.to_json())
    except ValueError as exc:
        # The core checks the assembled model too (chain.shape, sprocket
        # teeth): what it refuses that the config did not is still bad input.
        raise ConfigError(f"drive: the assembled model is refused: {exc}") from None
    rest = None
    if at_rest:
        rest = rest_state(sim, cfg)
        if sim.status != "running":
            # No rest state exists to start from (a plunger through its stop, a
            # contact passing through): a layout error, not a drive to run.
            names = ", ".join(f"'{t.name}'" for t in cfg.tensioners) or "none"
            raise ConfigError(
                f"the chain cannot come to rest in this layout: the static solve diverged "
                f"({sim.diagnostic}); tensioners: {names}; check their installed_position, "
                "installed_extension and spring preloads, the link count and the sprocket centres"
            )
        wrap = wrap_at_rest(wrap, rest, cfg.chain.pitch)
        model_spec = replace(model_spec, initial=initial_spec(wrap))
        notes.append(rest_note(rest))
    settled = rest is not None and rest.converged
    notes += [
        check_plunger(t, x, settled) for t, x in zip(cfg.tensioners, wrap.plunger_x, strict=True)
    ]
    return DriveModel(config=cfg, spec=model_spec, wrap=wrap, notes=notes, rest=rest)
