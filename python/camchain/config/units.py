"""Quantities with units at the edge of the program, SI floats inside.

Config values are strings such as ``"8.5 mm"``, ``"45 N/mm"``, ``"110 deg"`` or
``"3.0e-5 kg m^2"``. Each field declares its dimension; the value is converted to
SI once, at validation, and a wrong or missing unit is an error naming both.
"""

from __future__ import annotations

import math
import re
from functools import cache, lru_cache
from typing import Annotated

import pint
from pydantic import BeforeValidator, PlainSerializer

#: Engine speeds accepted anywhere [rpm] (config, command line, API).
MAX_RPM = 100_000.0

# name -> (SI unit used inside, example for messages, largest magnitude accepted in SI).
# The limit is a physical plausibility bound for any machine this tool models (an
# engine or a chain drive), not a design rule: beyond it a value is a typo.
DIMENSIONS: dict[str, tuple[str, str, float]] = {
    "length": ("m", "8.5 mm", 100.0),
    "angle": ("rad", "110 deg", 100.0),  # about 16 turns
    "mass": ("kg", "46 g", 1e4),
    "force": ("N", "200 N", 1e8),
    "stiffness": ("N/m", "45 N/mm", 1e13),
    "damping": ("N*s/m", "50 N s/m", 1e8),
    "inertia": ("kg*m^2", "3.0e-5 kg m^2", 1e4),
    "torque": ("N*m", "0.1 N m", 1e7),
    "rotational_damping": ("N*m*s", "1e-4 N m s", 1e6),
    "pressure": ("Pa", "0.25 MPa", 1e13),
    "speed": ("rad/s", "6000 rpm", MAX_RPM * 2 * math.pi / 60),
    "time": ("s", "0.1 s", 1e5),
    "volume": ("m^3", "2000 mm^3", 10.0),
    "viscosity": ("Pa*s", "0.01 Pa s", 1e4),
    "velocity": ("m/s", "1 m/s", 1e4),
    "density": ("kg/m^3", "7850 kg/m^3", 1e5),
    "mass_per_length": ("kg/m", "0.35 kg/m", 1e4),
    "flow_conductance": ("m^3/Pa/s", "300 mm^3/s/kPa", 1.0),
}


@cache
def registry() -> pint.UnitRegistry:
    """The one unit registry of the package. Unit names are case-sensitive (mPa is
    not MPa); "RPM", as engine engineers write it, is the one alias added."""
    ureg = pint.UnitRegistry()
    ureg.define("RPM = revolution / minute")
    return ureg


class UnitError(ValueError):
    """A value whose unit is missing, unknown or of the wrong dimension."""


def clip(text: str, limit: int = 40) -> str:
    """`text` cut to about `limit` characters, saying how long it was."""
    return text if len(text) <= limit else f"{text[: limit - 12]}...({len(text)} chars)"


def shorten(value: object, limit: int = 40) -> str:
    """``repr`` of a value cut to `limit` characters, so a 300-digit number or a
    pasted file is not echoed back whole."""
    return clip(repr(value), limit)


# A quantity, not an expression: a number, then unit names joined by '*', '/' or
# spaces, each with an optional small integer power ('^2', '**-1'). Nothing is
# evaluated, so "9**9**9 mm" or "2*3 mm" is refused instead of computed.
_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_NAME = r"(?:[A-Za-z_\u00b5\u00b0\u03a9][A-Za-z_0-9\u00b5\u00b0\u03a9]*|1)"
_POWER = r"(?:\s*(?:\^|\*\*)\s*[+-]?\d)?"
_FACTOR = _NAME + _POWER
_UNIT = rf"{_FACTOR}(?:\s*[*/]\s*{_FACTOR}|\s+{_FACTOR})*"
_QUANTITY = re.compile(rf"\s*(?P<number>{_NUMBER})\s*(?P<unit>{_UNIT})?\s*")
_TOKEN = re.compile(
    rf"\s*(?P<op>[*/]?)\s*(?P<name>{_NAME})\s*(?:(?:\^|\*\*)\s*(?P<power>[+-]?\d))?"
)
MAX_TEXT = 100


def _a(dimension: str) -> str:
    """'a length', 'an angle', 'an inertia'."""
    words = dimension.replace("_", " ")
    return f"{'an' if words[0] in 'aeiou' else 'a'} {words}"


def parse_quantity(text: str, dimension: str = "quantity", example: str = "8.5 mm"):
    """``"3.0e-5 kg m^2"`` -> (3.0e-5, "kg m^2"): the number and the unit text of a
    quantity; UnitError for text that is not a finite number and a unit expression.
    Messages leave the value out: the caller names the field and shows the value."""
    what = _a(dimension)
    if len(text) > MAX_TEXT:
        raise UnitError(f"not {what}: at most {MAX_TEXT} characters, e.g. '{example}'")
    if "," in text:
        raise UnitError(
            f"a decimal comma is not read; write the decimal point as '.' "
            f"(e.g. {text.strip().replace(',', '.', 1)!r}), one value per string"
        )
    match = _QUANTITY.fullmatch(text)
    if match is None and re.match(r"\s*[+-]?(nan|inf)", text, re.IGNORECASE):
        raise UnitError(f"{what} must be a finite number, e.g. '{example}'")
    if match is None:
        raise UnitError(
            f"cannot read it as {what}: expected a number and a unit such as "
            f"'{example}' (units joined by *, / or spaces, powers ^2)"
        )
    magnitude = float(match["number"])
    if not math.isfinite(magnitude):
        raise UnitError(f"the number is too large for {what}")
    return magnitude, match["unit"] or ""


@lru_cache(maxsize=1024)
def unit_of(text: str, dimension: str = "quantity", example: str = "8.5 mm") -> pint.Unit:
    """The pint unit of a unit expression read by the grammar (``"N s/m"``)."""
    ureg = registry()
    unit = ureg.dimensionless
    for token in _TOKEN.finditer(text):
        name = token["name"]
        if name == "1":
            factor = ureg.dimensionless
        else:
            try:
                factor = ureg.Unit(name)
            except Exception:  # pint raises several types for unknown names
                raise UnitError(
                    f"unknown unit '{name}' ({_a(dimension)} such as '{example}')"
                ) from None
        factor = factor ** int(token["power"] or 1)
        unit = unit / factor if token["op"] == "/" else unit * factor
    return unit


@lru_cache(maxsize=1024)
def _factor(unit_text: str, dimension: str, target: str | None = None) -> float:
    """What one `unit_text` is in `target` (default SI) after checking that it is
    a unit of `dimension`; cached, since a config repeats a few units many times."""
    si_unit, example, _ = DIMENSIONS[dimension]
    what = _a(dimension)
    ureg = registry()
    unit = unit_of(unit_text, dimension, example)
    q = ureg.Quantity(1.0, unit)
    if unit == ureg.dimensionless or q.unitless:
        raise UnitError(f"missing unit: {what} needs a unit, for example '{example}'")
    # pint counts radians as dimensionless, so "1/min" would silently mean rad/min
    # and "1 deg deg" an angle: an angle or a speed has exactly one angle unit.
    angle_power = q.to_root_units().units._units.get("radian", 0)
    if dimension == "speed" and angle_power != 1:
        raise UnitError("ambiguous speed: give a rotation unit such as rpm, turn/s or rad/s")
    if dimension == "angle" and angle_power != 1:
        raise UnitError(f"wrong unit: not an angle (one angle unit, e.g. '{example}')")
    if dimension == "angle":
        if not q.dimensionless:
            raise UnitError(f"wrong unit: not an angle (use e.g. '{example}')")
    elif q.dimensionality != ureg.Quantity(1.0, si_unit).dimensionality:
        raise UnitError(
            f"wrong unit: {q.dimensionality}, {what} needs "
            f"{ureg.Quantity(1.0, si_unit).dimensionality}, for example '{example}'"
        )
    return float(q.to(target or ("rad" if dimension == "angle" else si_unit)).magnitude)


def convert(value: object, dimension: str, unit: str | None = None) -> float:
    """A config value such as ``"8.5 mm"`` in `unit` (default SI): the unit of the
    right dimension, the number finite and within the dimension's plausibility
    bound. A bare 0 is zero of any dimension."""
    _, example, largest = DIMENSIONS[dimension]
    if isinstance(value, bool) or not isinstance(value, str | int | float):
        raise UnitError(f"expected {_a(dimension)} with a unit such as '{example}'")
    if not isinstance(value, str):
        if value == 0:
            return 0.0
        raise UnitError(f"missing unit: {_a(dimension)} needs a unit, for example '{example}'")
    magnitude, unit_text = parse_quantity(value, dimension, example)
    si = magnitude * _factor(unit_text, dimension)
    if not abs(si) <= largest:
        shown = {"speed": "rpm", "angle": "deg"}.get(dimension, DIMENSIONS[dimension][0])
        raise UnitError(
            f"beyond any plausible {dimension.replace('_', ' ')}: allowed magnitude "
            f"<= {largest / _factor(shown, dimension):g} {shown}"
        )
    return si if unit is None else magnitude * _factor(unit_text, dimension, unit)


def to_si(value: object, dimension: str) -> float:
    """Convert ``"8.5 mm"`` to SI (see `convert`)."""
    return convert(value, dimension)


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
FlowConductance = quantity("flow_conductance", "mm^3/MPa/s")
