"""Quantities with units at the edge of the program, SI floats inside.

Config values are strings such as ``"8.5 mm"``, ``"45 N/mm"``, ``"110 deg"`` or
``"3.0e-5 kg m^2"``. Each field declares its dimension; the value is converted to
SI once, at validation, and a wrong or missing unit is an error naming both.
"""

from __future__ import annotations

from functools import cache
from typing import Annotated

import pint
from pydantic import BeforeValidator, PlainSerializer

# name -> (SI unit used inside, example for messages)
DIMENSIONS: dict[str, tuple[str, str]] = {
    "length": ("m", "8.5 mm"),
    "angle": ("rad", "110 deg"),
    "mass": ("kg", "46 g"),
    "force": ("N", "200 N"),
    "stiffness": ("N/m", "45 N/mm"),
    "damping": ("N*s/m", "50 N s/m"),
    "inertia": ("kg*m^2", "3.0e-5 kg m^2"),
    "torque": ("N*m", "0.1 N m"),
    "rotational_damping": ("N*m*s", "1e-4 N m s"),
    "pressure": ("Pa", "0.25 MPa"),
    "speed": ("rad/s", "6000 rpm"),
    "time": ("s", "0.1 s"),
    "volume": ("m^3", "2000 mm^3"),
    "viscosity": ("Pa*s", "0.01 Pa s"),
    "velocity": ("m/s", "1 m/s"),
    "density": ("kg/m^3", "7850 kg/m^3"),
    "mass_per_length": ("kg/m", "0.35 kg/m"),
}


@cache
def registry() -> pint.UnitRegistry:
    """The one unit registry of the package."""
    return pint.UnitRegistry()


class UnitError(ValueError):
    """A value whose unit is missing, unknown or of the wrong dimension."""


def to_si(value: object, dimension: str) -> float:
    """Convert ``"8.5 mm"`` to SI; a bare 0 is accepted as zero of any dimension."""
    si_unit, example = DIMENSIONS[dimension]
    if isinstance(value, bool):
        raise UnitError(f"expected a {dimension} with a unit such as '{example}', got {value!r}")
    if isinstance(value, int | float):
        if value == 0:
            return 0.0
        raise UnitError(
            f"missing unit: {value!r} needs a {dimension} unit, for example '{example}'"
        )
    if not isinstance(value, str):
        raise UnitError(f"expected a {dimension} such as '{example}', got {value!r}")
    ureg = registry()
    try:
        q = ureg.Quantity(value.strip())
    except Exception as exc:  # pint raises several unrelated types for bad text
        raise UnitError(f"cannot read {value!r} as a {dimension} such as '{example}'") from exc
    if isinstance(q, int | float) or q.unitless:
        raise UnitError(
            f"missing unit: {value!r} needs a {dimension} unit, for example '{example}'"
        )
    if dimension == "speed" and not any(
        word in str(q.units) for word in ("revolution", "radian", "degree", "turn")
    ):
        # pint counts radians as dimensionless, so "1/min" would silently mean rad/min.
        raise UnitError(
            f"ambiguous speed {value!r}: give a rotation unit such as rpm, turn/s or rad/s"
        )
    if dimension == "angle":
        if not q.dimensionless:
            raise UnitError(f"wrong unit: {value!r} is not an angle (use e.g. '{example}')")
        return float(q.to("rad").magnitude)
    target = ureg.Quantity(1.0, si_unit)
    if q.dimensionality != target.dimensionality:
        raise UnitError(
            f"wrong unit: {value!r} is [{q.dimensionality}], a {dimension} needs "
            f"[{target.dimensionality}], for example '{example}'"
        )
    return float(q.to(si_unit).magnitude)


def from_si(value_si: float, unit: str, digits: int = 12) -> str:
    """Format an SI value in an engineering unit, e.g. ``from_si(0.0085, 'mm') -> '8.5 mm'``."""
    ureg = registry()
    base = ureg.Quantity(1.0, unit).to_base_units()
    magnitude = value_si / base.magnitude
    return f"{magnitude:.{digits}g} {unit}"


def _validator(dimension: str):
    def parse(value: object) -> float:
        return to_si(value, dimension)

    return BeforeValidator(parse)


def _serializer(unit: str):
    return PlainSerializer(lambda v: from_si(v, unit), return_type=str, when_used="json")


def quantity(dimension: str, unit: str):
    """An annotated float field: parsed from a string with units, kept in SI,
    written back (``model_dump(mode='json')``) in ``unit``."""
    return Annotated[float, _validator(dimension), _serializer(unit)]


Length = quantity("length", "mm")
Angle = quantity("angle", "deg")
Mass = quantity("mass", "g")
Force = quantity("force", "N")
Stiffness = quantity("stiffness", "N/mm")
Damping = quantity("damping", "N*s/m")
Inertia = quantity("inertia", "kg*m^2")
Torque = quantity("torque", "N*m")
RotationalDamping = quantity("rotational_damping", "N*m*s")
Pressure = quantity("pressure", "MPa")
Speed = quantity("speed", "rpm")
Time = quantity("time", "s")
Volume = quantity("volume", "mm^3")
Viscosity = quantity("viscosity", "Pa*s")
Velocity = quantity("velocity", "m/s")
MassPerLength = quantity("mass_per_length", "kg/m")
