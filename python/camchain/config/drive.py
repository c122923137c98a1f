"""Schema of the ``[drive]`` section: the timing chain drive (DESIGN.md 4, 7.2).

Coordinates are in the engine front view seen from the chain side, crank
centre usually at the origin, x to the right, y up. Every length, mass, force
... is a string with its unit, converted to SI at validation.
"""

from __future__ import annotations

import itertools
import math
import re
from typing import Annotated, Literal

from pydantic import (
    BeforeValidator,
    Field,
    PlainSerializer,
    field_serializer,
    field_validator,
    model_serializer,
    model_validator,
)

from camchain.config.base import ConfigError, StrictModel
from camchain.config.plate import PlateConfig
from camchain.config.tensioner import TensionerConfig
from camchain.config.units import (
    Angle,
    Damping,
    Force,
    Inertia,
    Length,
    Mass,
    RotationalDamping,
    Speed,
    Stiffness,
    Time,
    Torque,
)

Point = tuple[Length, Length]

_NUMBER_AND_UNIT = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(\S.*?)\s*")


def law_quantity(value: object, unit: str, what: str) -> float:
    """A value such as ``"1e8 N/m"`` or ``"3.2e10 N/m^1.5"`` in SI `unit`, for
    the parameters whose unit follows a law's exponents (``N/m^e``), gravity
    and joint stiffness. A bare 0 is zero of any unit; any other bare number
    is refused: it would hide the unit the value was meant in."""
    from camchain.config.units import registry, shorten

    ureg = registry()
    if isinstance(value, int | float) and not isinstance(value, bool) and value == 0:
        return 0.0
    example = f"'1.5 {unit.replace('**', '^')}'"
    if not isinstance(value, str):
        raise ValueError(f"{what} = {shorten(value)}: missing unit, e.g. {example}")
    match = _NUMBER_AND_UNIT.fullmatch(value)
    if match is None or len(value) > 100:
        raise ValueError(
            f"{what} = {shorten(value)}: expected a finite number and a unit, e.g. {example}"
        )
    number = float(match[1])
    try:
        given = ureg.parse_units(match[2].replace("^", "**"))
    except Exception:  # pint raises several types for unknown names
        raise ValueError(f"{what} = {shorten(value)}: unknown unit, e.g. {example}") from None
    q = ureg.Quantity(number, given)
    target = ureg.Quantity(1.0, unit)
    if q.dimensionality != target.dimensionality:
        raise ValueError(
            f"{what} = {shorten(value)}: wrong unit, needs {target.dimensionality} (e.g. {example})"
        )
    si = float(q.to(unit).magnitude)
    if not math.isfinite(si):
        raise ValueError(f"{what} = {shorten(value)}: must be finite")
    return si


def _per_length(unit: str, power: float) -> str:
    """``N/m``, ``N/m**1.5``: `unit` over metres to `power`."""
    return f"{unit}/m" if power == 1 else f"{unit}/m**{power:g}"


def _law_unit(unit: str, what: str, shown: str):
    return Annotated[
        float,
        BeforeValidator(lambda v: law_quantity(v, unit, what)),
        PlainSerializer(lambda v: f"{v:.12g} {shown}", return_type=str, when_used="json"),
    ]


Acceleration = _law_unit("m/s**2", "gravity", "m/s^2")
RotationalStiffness = _law_unit("N*m/rad", "rot_stiffness", "N m/rad")


def _positive(name: str, value: float, unit: str = "") -> None:
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be > 0{unit}, got {value}")


class BushingConfig(StrictModel):
    """Pin joint: radial spring with clearance, damping (thesis 4.3.1)."""

    #: Real chains are 1e7-1e9 N/m; far stiffer makes the explicit step absurdly small.
    stiffness: Annotated[Stiffness, Field(le=1e11)]
    clearance: Length
    damping: Damping
    #: Half-width of the band over which the clearance edge is smoothed
    #: (default a twentieth of the clearance). Elongation is exactly c + T/k for
    #: T above stiffness * smoothing.
    smoothing: Length | None = None
    rot_stiffness: RotationalStiffness = 0.0
    rot_damping: RotationalDamping = 0.0
    #: Joint friction: the pin turning in its bush against a torque mu |T| r.
    pin_friction: float = Field(0.0, ge=0, le=1)
    pin_radius: Length = 0.0

    @model_validator(mode="after")
    def _check(self) -> BushingConfig:
        _positive("bushing.stiffness", self.stiffness, " N/m")
        if self.clearance < 0:
            raise ValueError(f"bushing.clearance must be >= 0, got {self.clearance} m")
        if self.damping < 0:
            raise ValueError(f"bushing.damping must be >= 0, got {self.damping} N s/m")
        if self.smoothing is not None and not 0 <= self.smoothing <= self.clearance:
            raise ValueError(
                f"bushing.smoothing = {self.smoothing * 1e3:g} mm must lie in [0, clearance = "
                f"{self.clearance * 1e3:g} mm]"
            )
        if self.pin_friction > 0 and not self.pin_radius > 0:
            raise ValueError(
                f"bushing.pin_friction = {self.pin_friction:g} needs pin_radius > 0 (the "
                f"friction torque is mu |T| r), got {self.pin_radius * 1e3:g} mm"
            )
        return self


class ChainConfig(StrictModel):
    kind: Literal["silent", "roller"] = "silent"
    pitch: Length
    links: int = Field(ge=4)
    #: Refuse more links than this (memory and time are spent per link); raise it on purpose.
    max_links: int = Field(2000, ge=4, le=1_000_000)
    #: Mass of one link row (plates + pin share).
    link_mass: Mass
    #: Polar inertia of a link row about its centre; default m (p^2 + h^2) / 12.
    link_inertia: Inertia | None = None
    plate_height: Length
    #: Distance from the pin line out to the straight plate back (guide side).
    back_offset: Length
    #: Silent chain: outside flank angle from the link normal (30 deg usual).
    flank_angle: Angle = math.radians(30.0)
    #: Silent chain: the straight flank runs from flank_start to flank_end
    #: along the flank, measured from the pin.
    flank_start: Length = 0.3e-3
    flank_end: Length | None = None
    #: Roller chain: roller diameter d1 (ISO 606).
    roller_diameter: Length | None = None
    bushing: BushingConfig
    #: Link plate for the stress study (silent chain).
    plate: PlateConfig = PlateConfig()

    @model_validator(mode="after")
    def _check(self) -> ChainConfig:
        if self.links > self.max_links:
            raise ValueError(
                f"chain.links = {self.links} exceeds chain.max_links = {self.max_links}; "
                "set max_links higher to allow more on purpose"
            )
        _positive("chain.pitch", self.pitch, " m")
        _positive("chain.link_mass", self.link_mass, " kg")
        _positive("chain.plate_height", self.plate_height, " m")
        if not 0 <= self.back_offset < self.plate_height:
            raise ValueError(
                f"chain.back_offset = {self.back_offset * 1e3:g} mm must lie in "
                f"[0, plate_height = {self.plate_height * 1e3:g} mm)"
            )
        if self.kind == "roller" and self.roller_diameter is None:
            raise ValueError("chain.roller_diameter is required for kind = 'roller'")
        if self.kind == "silent" and not 0.1 < self.flank_angle < 1.4:
            raise ValueError(
                f"chain.flank_angle = {math.degrees(self.flank_angle):g} deg: allowed "
                f"{math.degrees(0.1):.1f} < angle < {math.degrees(1.4):.1f} deg"
            )
        if self.kind == "silent":
            if not self.flank_start >= 0:
                raise ValueError(
                    f"chain.flank_start = {self.flank_start * 1e3:g} mm: must be >= 0 (along "
                    "the flank from the pin)"
                )
            end = self.flank_length_end
            if not end > self.flank_start:
                given = "" if self.flank_end is not None else " (from plate_height)"
                raise ValueError(
                    f"chain.flank_end = {end * 1e3:g} mm{given} must exceed chain.flank_start "
                    f"= {self.flank_start * 1e3:g} mm"
                )
        return self

    @property
    def inertia(self) -> float:
        if self.link_inertia is not None:
            return self.link_inertia
        return self.link_mass * (self.pitch**2 + self.plate_height**2) / 12.0

    @property
    def flank_length_end(self) -> float:
        """End of the straight flank along the flank from the pin [m]."""
        if self.flank_end is not None:
            return self.flank_end
        inside = self.plate_height - self.back_offset
        return 0.85 * inside / math.cos(self.flank_angle)


class HarmonicConfig(StrictModel):
    """Crank speed fluctuation: amplitude * cos(order * crank angle + phase)."""

    order: float = Field(gt=0, le=100)
    amplitude: Speed
    phase: Angle = 0.0


class ConstantLoad(StrictModel):
    kind: Literal["constant"]
    torque: Torque


class TableLoad(StrictModel):
    """Torque versus cam angle (periodic over one turn)."""

    kind: Literal["table"]
    angle_deg: list[float] = Field(max_length=100_000)
    torque_nm: list[float] = Field(max_length=100_000)

    @model_validator(mode="after")
    def _check(self) -> TableLoad:
        if len(self.angle_deg) != len(self.torque_nm) or len(self.angle_deg) < 4:
            raise ValueError("load table: angle_deg and torque_nm need the same length >= 4")
        return self


class ValveTrainLoad(StrictModel):
    """Camshaft load from the valve-train model: tables J, J', V' by name."""

    kind: Literal["valve_train"]
    camshaft: str


Load = Annotated[ConstantLoad | TableLoad | ValveTrainLoad, Field(discriminator="kind")]


class SliderConfig(StrictModel):
    """Sprocket centre on a spring-loaded slider (tensioning sprocket)."""

    axis_angle: Angle
    mass: Annotated[Mass, Field(gt=0)]
    stiffness: Annotated[Stiffness, Field(ge=0)]
    preload: Force
    damping: Annotated[Damping, Field(ge=0)] = 0.0


class SprocketConfig(StrictModel):
    name: str
    teeth: int = Field(ge=6, le=200)
    centre: Point
    #: The crank is the driver (prescribed speed); the others are free.
    driver: bool = False
    #: Driver: fluctuation harmonics on top of the run speed.
    harmonics: list[HarmonicConfig] = []
    #: Free sprocket: inertia of sprocket + camshaft.
    inertia: Inertia | None = None
    load: Load | None = None
    #: Cam angle (valve-train convention) of this sprocket at the start.
    cam_angle_at_start: Angle = 0.0
    friction_torque: Annotated[Torque, Field(ge=0)] = 0.0
    viscous_torque: Annotated[RotationalDamping, Field(ge=0)] = 0.0
    #: Silent: tooth tip below the pitch circle; root depth below it.
    tip_depth: Annotated[Length, Field(ge=0)] = 0.6e-3
    root_depth: Annotated[Length, Field(gt=0)] = 3.0e-3
    #: Flank clearance per side.
    backlash: Annotated[Length, Field(ge=0)] = 20e-6
    slider: SliderConfig | None = None
    #: Roller chain: the tooth space as a polyline of points (radial offset
    #: from the seated roller centre, distance along the travel), w increasing,
    #: in place of the ISO 606 seat.
    tooth_outline: list[Point] | None = None

    @model_validator(mode="after")
    def _check(self) -> SprocketConfig:
        if self.driver:
            if self.load is not None or self.slider is not None:
                raise ValueError(f"sprocket '{self.name}': a driver takes no load or slider")
        else:
            if self.inertia is None or not self.inertia > 0:
                raise ValueError(
                    f"sprocket '{self.name}': a free sprocket needs inertia > 0, got {self.inertia}"
                )
        if self.root_depth <= self.tip_depth:
            raise ValueError(
                f"sprocket '{self.name}': root_depth = {self.root_depth * 1e3:g} mm must "
                f"exceed tip_depth = {self.tip_depth * 1e3:g} mm"
            )
        return self


class ShoeConfig(StrictModel):
    """An arc shoe, convex towards the chain, through two points on its surface."""

    start: Point
    end: Point
    radius: Annotated[Length, Field(gt=0)]

    @model_validator(mode="after")
    def _check(self) -> ShoeConfig:
        chord = math.dist(self.start, self.end)
        if chord <= 0 or self.radius <= chord / 2:
            raise ValueError(
                f"shoe radius {self.radius * 1e3:g} mm must exceed half the distance "
                f"between start and end ({chord * 5e2:g} mm)"
            )
        return self


class GuideConfig(StrictModel):
    name: str
    #: Absent: fixed guide. Present: pivots about this point.
    pivot: Point | None = None
    mass: Annotated[Mass, Field(ge=0)] = 0.0
    inertia: Annotated[Inertia, Field(ge=0)] | None = None
    #: Mass centre (gravity torque), world coordinates as drawn.
    mass_centre: Point | None = None
    rot_damping: Annotated[RotationalDamping, Field(ge=0)] = 0.0
    shoe: ShoeConfig

    @model_validator(mode="after")
    def _check(self) -> GuideConfig:
        if self.pivot is not None and not (self.inertia and self.inertia > 0):
            raise ValueError(f"guide '{self.name}': a pivoting guide needs inertia > 0")
        return self


#: Contact keys of earlier versions, refused with what replaced them.
OBSOLETE_CONTACT_KEYS = {
    "impact_speed": "Hunt-Crossley damping is referenced to each contact's own impact speed",
    "slip_velocity": "friction sticks (an anchor of tangential_stiffness holding up to mu N), "
    "it has no slip speed",
}


class ContactConfig(StrictModel):
    """Contact law: k delta^e with Hunt-Crossley damping giving the restitution
    coefficient at each contact's own impact speed, or RecurDyn's
    k delta^m1 + c sign(v)|v|^m2 delta^m3 (``exponent`` is m1). Friction
    sticks up to ``friction`` times the normal force on an anchor of
    ``tangential_stiffness`` (default: the normal stiffness at 10 um).

    The stiffness carries the unit of its law, ``N/m^e``: ``"1e8 N/m"`` for a
    linear law, ``"3.2e10 N/m^1.5"`` for a Hertz-type one; RecurDyn's damping
    ``c`` is in ``N s^m2 / m^(m2 + m3)`` (``"1e4 N s/m^2"`` for m2 = m3 = 1)."""

    law: Literal["hunt_crossley", "recurdyn"] = "hunt_crossley"
    stiffness: float = Field(1e8, gt=0)  # SI: N/m^exponent
    exponent: float = Field(1.0, gt=0)
    #: Hunt-Crossley law; > 0 (0 would need infinite damping).
    restitution: float = Field(0.8, gt=0, le=1)
    #: RecurDyn law only.
    damping: float = Field(0.0, ge=0)  # SI: N s^m2 / m^(m2 + m3)
    m2: float = Field(1.0, gt=0)
    m3: float = Field(1.0, gt=0)
    friction: float = Field(0.1, ge=0)
    tangential_stiffness: Annotated[Stiffness, Field(gt=0)] | None = None
    max_depth: Length = 0.5e-3

    @model_validator(mode="before")
    @classmethod
    def _units(cls, data):
        if not isinstance(data, dict):
            return data
        data = dict(data)
        for key, why in OBSOLETE_CONTACT_KEYS.items():
            if key in data:
                raise ValueError(f"{key} = {data[key]!r}: no longer used: {why}; remove it")
        law = data.get("law", "hunt_crossley")
        numbers = {}
        for key in ("exponent", "m2", "m3"):
            v = data.get(key, 1.0)
            if (
                isinstance(v, bool)
                or not isinstance(v, int | float)
                or not (math.isfinite(v) and v > 0)
            ):
                raise ValueError(f"{key} = {v!r}: must be a finite number > 0")
            numbers[key] = float(v)
        if law == "hunt_crossley":
            given = [k for k in ("damping", "m2", "m3") if k in data]
            if given:
                raise ValueError(
                    f"{', '.join(given)}: parameters of law = 'recurdyn'; under "
                    "'hunt_crossley' the damping follows from restitution and each impact's speed"
                )
        e = numbers["exponent"]
        if "stiffness" in data:
            data["stiffness"] = law_quantity(data["stiffness"], _per_length("N", e), "stiffness")
        if "damping" in data:
            m2, m3 = numbers["m2"], numbers["m3"]
            time = "s" if m2 == 1 else f"s**{m2:g}"
            data["damping"] = law_quantity(
                data["damping"], _per_length(f"N*{time}", m2 + m3), "damping"
            )
        return data

    @model_serializer(mode="wrap")
    def _only_this_law(self, handler):
        out = handler(self)
        if self.law == "hunt_crossley":  # so that a dump loads again
            for key in ("damping", "m2", "m3"):
                out.pop(key, None)
        return out

    @field_serializer("stiffness", when_used="json")
    def _stiffness_unit(self, v: float) -> str:
        return f"{v:.12g} {_per_length('N', self.exponent).replace('**', '^')}"

    @field_serializer("damping", when_used="json")
    def _damping_unit(self, v: float) -> str:
        time = "s" if self.m2 == 1 else f"s**{self.m2:g}"
        return f"{v:.12g} {_per_length(f'N*{time}', self.m2 + self.m3).replace('**', '^')}"


class RunConfig(StrictModel):
    """Defaults of a simulation run; the CLI and API may override them."""

    crank_speed: Annotated[Speed, Field(gt=0)] = 6000 * 2 * math.pi / 60
    crank_revs: float = Field(4.0, gt=0, le=1e6)
    settle_time: Annotated[Time, Field(ge=0)] = 0.01
    sample_interval: Annotated[Time, Field(gt=0)] = 2e-5
    #: Explicit step; default from the stiffest element (see camchain-core integrate.rs).
    dt: Annotated[Time, Field(gt=0)] | None = None
    #: Fraction of the stability limit (camchain-core integrate::DEFAULT_SAFETY,
    #: chosen by ensemble study; tests/test_drive_step_convergence.py holds it).
    step_safety: float = Field(1.0, gt=0, le=1.0)
    #: Start-up: the crank speeds up from rest over this time (the run starts
    #: from the static pre-load at rest instead of at belt speed).
    ramp_time: Time | None = Field(None, gt=0)


class DriveConfig(StrictModel):
    #: Crank rotation seen from the chain side.
    crank_rotation: Literal["cw", "ccw"] = "cw"
    #: Gravity vector, engine front view: ``["0 m/s^2", "-9.81 m/s^2"]``.
    gravity: tuple[Acceleration, Acceleration] = (0.0, -9.81)
    chain: ChainConfig
    sprockets: list[SprocketConfig] = Field(max_length=50)
    guides: list[GuideConfig] = Field([], max_length=50)
    tensioners: list[TensionerConfig] = Field([], max_length=50)
    tooth_contact: ContactConfig = ContactConfig()
    guide_contact: ContactConfig = ContactConfig()
    #: Plunger tip on its pad (and the stroke stops); default the guide contact.
    plunger_contact: ContactConfig | None = None
    run: RunConfig = RunConfig()

    @field_validator("sprockets")
    @classmethod
    def _one_driver(cls, v: list[SprocketConfig]) -> list[SprocketConfig]:
        drivers = [s.name for s in v if s.driver]
        if len(drivers) != 1:
            raise ValueError(f"need exactly one driver sprocket, got {drivers or 'none'}")
        names = [s.name for s in v]
        if len(set(names)) != len(names):
            raise ValueError(f"sprocket names must be unique, got {names}")
        return v

    @model_validator(mode="after")
    def _check(self) -> DriveConfig:
        guides = {g.name: g for g in self.guides}
        for t in self.tensioners:
            if t.guide not in guides:
                raise ValueError(
                    f"tensioner '{t.name}'.guide = '{t.guide}': no such guide "
                    f"(have {sorted(guides)})"
                )
            if guides[t.guide].pivot is None:
                raise ValueError(f"tensioner '{t.name}' pushes guide '{t.guide}', which is fixed")
        radii = [self.chain.pitch / (2 * math.sin(math.pi / s.teeth)) for s in self.sprockets]
        for i, a in enumerate(self.sprockets):
            for j in range(i):
                b = self.sprockets[j]
                apart, need = math.dist(a.centre, b.centre), radii[i] + radii[j]
                if apart <= need:
                    raise ValueError(
                        f"sprockets '{b.name}' and '{a.name}' overlap: centres "
                        f"{apart * 1e3:.4g} mm apart, their pitch circles need more than "
                        f"{need * 1e3:.4g} mm"
                    )
        for s in self.sprockets:
            if s.tooth_outline is not None and self.chain.kind != "roller":
                raise ValueError(
                    f"sprocket '{s.name}'.tooth_outline: only for chain.kind = 'roller' (a "
                    "silent chain's teeth follow its links' flanks)"
                )
            outline = s.tooth_outline or []
            if s.tooth_outline is not None and (
                len(outline) < 2 or any(b[1] <= a[1] for a, b in itertools.pairwise(outline))
            ):
                raise ValueError(
                    f"sprocket '{s.name}'.tooth_outline: needs at least 2 points with the "
                    "distance along the travel (second value) increasing"
                )
        if self.chain.kind == "silent":
            for s in self.sprockets:
                half = self.chain.flank_angle - math.pi / s.teeth
                if half < 0.05:
                    raise ValueError(
                        f"sprocket '{s.name}': teeth = {s.teeth} too few for the "
                        f"{math.degrees(self.chain.flank_angle):g} deg flank angle (the tooth "
                        f"half-angle flank_angle - 180/teeth must be at least "
                        f"{math.degrees(0.05):.1f} deg: teeth >= "
                        f"{math.ceil(math.pi / (self.chain.flank_angle - 0.05))})"
                    )
                # The backlash moves the flanks apart from the tooth's centre
                # line: they meet b / tan(half) along the flank (the core's
                # ToothShape), which must lie above the root.
                most = s.root_depth * math.tan(half) / math.cos(half)
                if s.backlash >= most:
                    raise ValueError(
                        f"sprocket '{s.name}': backlash = {s.backlash * 1e3:g} mm leaves no "
                        f"flank above root_depth = {s.root_depth * 1e3:g} mm (the flanks "
                        f"meet below the root): allowed < {most * 1e3:.4g} mm"
                    )
        return self

    @property
    def sense(self) -> float:
        """+1: chain travels counter-clockwise round the loop."""
        return 1.0 if self.crank_rotation == "ccw" else -1.0


def load_drive(data: dict, source: str = "drive") -> DriveConfig:
    """Validate a ``[drive]`` table; bad input raises ConfigError naming the field."""
    from pydantic import ValidationError

    from camchain.config.base import describe

    try:
        return DriveConfig.model_validate(data)
    except ValidationError as exc:
        raise describe(exc, source) from None


__all__ = ["ConfigError", "DriveConfig", "load_drive"]
