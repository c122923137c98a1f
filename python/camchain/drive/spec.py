"""The model spec handed to the Rust core, typed: one frozen dataclass per
serde type of camchain-core (`spec.rs` and each law's own types), all SI.
`ModelSpec.to_json()` is what `camchain._core.Simulation` reads; the core
checks every value again and names the field it refuses."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from typing import Any, ClassVar

Vec2 = tuple[float, float]


def _plain(value: Any) -> Any:
    """JSON-able form: dataclasses become dicts (tagged ones with their
    serde ``kind``), tuples lists."""
    if dataclasses.is_dataclass(value):
        out = {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
        kind = getattr(type(value), "KIND", None)
        return {"kind": kind, **out} if kind else out
    if isinstance(value, list | tuple):
        if all(type(v) is float for v in value):  # tables: no walk per number
            return list(value)
        return [_plain(v) for v in value]
    return value


@dataclass(frozen=True)
class Bushing:
    stiffness: float
    clearance: float
    damping: float
    smoothing: float = 0.0
    rot_stiffness: float = 0.0
    rot_damping: float = 0.0
    pin_friction: float = 0.0
    pin_radius: float = 0.0


@dataclass(frozen=True)
class SilentLink:
    KIND: ClassVar[str] = "silent"
    flank_angle: float
    back_offset: float
    back_half_length: float
    flank_t_min: float
    flank_t_max: float


@dataclass(frozen=True)
class RollerLink:
    KIND: ClassVar[str] = "roller"
    roller_radius: float
    back_offset: float
    back_half_length: float


@dataclass(frozen=True)
class Chain:
    n_links: int
    pitch: float
    link_mass: float
    link_inertia: float
    shape: SilentLink | RollerLink
    bushing: Bushing
    closed: bool = True


@dataclass(frozen=True)
class Harmonic:
    order: float
    amplitude: float
    phase: float = 0.0


@dataclass(frozen=True)
class Driver:
    KIND: ClassVar[str] = "driver"
    omega: float
    harmonics: tuple[Harmonic, ...] = ()
    ramp_time: float = 0.0


@dataclass(frozen=True)
class NoLoad:
    KIND: ClassVar[str] = "none"


@dataclass(frozen=True)
class ConstantLoad:
    KIND: ClassVar[str] = "constant"
    torque: float


@dataclass(frozen=True)
class TableLoad:
    KIND: ClassVar[str] = "table"
    torque: tuple[float, ...]
    phase: float


@dataclass(frozen=True)
class ValveTrainLoad:
    KIND: ClassVar[str] = "valve_train"
    j: tuple[float, ...]
    dj_dtheta: tuple[float, ...]
    dv_dtheta: tuple[float, ...]
    phase: float


@dataclass(frozen=True)
class Free:
    KIND: ClassVar[str] = "free"
    inertia: float
    load: NoLoad | ConstantLoad | TableLoad | ValveTrainLoad = NoLoad()
    friction_torque: float = 0.0
    viscous_torque: float = 0.0


@dataclass(frozen=True)
class Slider:
    axis: Vec2
    mass: float
    stiffness: float
    preload: float
    damping: float


@dataclass(frozen=True)
class Sprocket:
    name: str
    teeth: int
    centre: Vec2
    motion: Driver | Free
    tip_depth: float
    root_depth: float
    backlash: float = 0.0
    slider: Slider | None = None
    tooth_outline: tuple[Vec2, ...] | None = None


@dataclass(frozen=True)
class Shoe:
    centre: Vec2
    radius: float
    mid_angle: float
    half_angle: float


@dataclass(frozen=True)
class Guide:
    name: str
    shoes: tuple[Shoe, ...]
    pivot: Vec2 | None = None
    inertia: float = 0.0
    mass: float = 0.0
    mass_centre: Vec2 = (0.0, 0.0)
    rot_damping: float = 0.0


@dataclass(frozen=True)
class PlungerSpring:
    preload: float
    rate: float
    x_ref: float


@dataclass(frozen=True)
class SpringLaw:
    KIND: ClassVar[str] = "spring"
    springs: tuple[PlungerSpring, ...]
    damping: float


@dataclass(frozen=True)
class Oil:
    diameter: float
    bulk_modulus: float
    volume: float
    x_ref: float
    supply_pressure: float
    crack_pressure: float
    valve_conductance: float
    valve_response_time: float
    leak_gap: float
    leak_length: float
    viscosity: float


@dataclass(frozen=True)
class HydraulicLaw:
    KIND: ClassVar[str] = "hydraulic"
    springs: tuple[PlungerSpring, ...]
    damping: float
    oil: Oil
    ratchet_backlash: float | None = None


@dataclass(frozen=True)
class Tensioner:
    name: str
    guide: int
    pad: Vec2
    tip_origin: Vec2
    axis: Vec2
    mass: float
    stroke: float
    law: SpringLaw | HydraulicLaw


@dataclass(frozen=True)
class HuntCrossley:
    KIND: ClassVar[str] = "hunt_crossley"
    stiffness: float
    exponent: float
    restitution: float


@dataclass(frozen=True)
class RecurDyn:
    KIND: ClassVar[str] = "recur_dyn"
    stiffness: float
    m1: float
    damping: float
    m2: float
    m3: float


@dataclass(frozen=True)
class ContactLaw:
    normal: HuntCrossley | RecurDyn
    friction: float
    max_depth: float
    tangential_stiffness: float | None = None


@dataclass(frozen=True)
class Initial:
    link_x: tuple[float, ...]
    link_y: tuple[float, ...]
    link_angle: tuple[float, ...]
    sprocket_angle: tuple[float, ...]
    guide_angle: tuple[float, ...] = ()
    plunger_x: tuple[float, ...] = ()
    #: Slide of each sprocket along its slider (empty: none moved).
    sprocket_slide: tuple[float, ...] = ()


@dataclass(frozen=True)
class ModelSpec:
    chain: Chain
    travel_sense: float
    sprockets: tuple[Sprocket, ...]
    tooth_contact: ContactLaw
    guide_contact: ContactLaw
    plunger_contact: ContactLaw
    initial: Initial
    guides: tuple[Guide, ...] = ()
    tensioners: tuple[Tensioner, ...] = ()
    gravity: Vec2 = (0.0, 0.0)

    def to_dict(self) -> dict[str, Any]:
        return _plain(self)

    def to_json(self) -> str:
        # NaN and inf are written as such: the core refuses them by field name.
        return json.dumps(self.to_dict())

    def with_driver_speed(self, omega: float) -> ModelSpec:
        """The same spec with every driver at mean speed `omega` [rad/s]."""
        sprockets = tuple(
            dataclasses.replace(s, motion=dataclasses.replace(s.motion, omega=float(omega)))
            if isinstance(s.motion, Driver)
            else s
            for s in self.sprockets
        )
        return dataclasses.replace(self, sprockets=sprockets)
