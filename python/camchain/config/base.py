"""Base of every config model: frozen, unknown keys forbidden, errors that name the field."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, ValidationError

from camchain.config.units import UnitError, parse_quantity, registry, shorten, unit_of


class StrictModel(BaseModel):
    """A config block: immutable once validated, no unknown keys."""

    # allow_inf_nan=False: a plain float field refuses nan and inf like a quantity does.
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class ConfigError(ValueError):
    """Bad input, reported as one message; the CLI maps it to exit status 2."""


def check_size(what: str, value: float, limit: int, raise_flag: str) -> None:
    """Refuse a size above `limit` before memory or time is spent on it."""
    if value > limit:
        raise ConfigError(
            f"{what} = {value:.4g} exceeds the limit {limit:g}; "
            f"give {raise_flag} to allow more on purpose"
        )


def _location(loc: tuple, tags: frozenset[str]) -> str:
    out = ""
    for part in loc:
        if part in tags:  # the tag of a tagged union (e.g. follower type) is not a key
            continue
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out or "(top level)"


_RULES = {
    "greater_than": ("must be >", "gt"),
    "greater_than_equal": ("must be >=", "ge"),
    "less_than": ("must be <", "lt"),
    "less_than_equal": ("must be <=", "le"),
}


def _limit(limit: float, value: object) -> str:
    """A rule's SI limit in the unit the value was written in: '720 deg', not 12.566."""
    if isinstance(value, str):
        try:
            _, text = parse_quantity(value)
            unit = unit_of(text)
            ureg = registry()
            si = ureg.Quantity(limit, ureg.Quantity(1.0, unit).to_base_units().units)
            return f"{si.to(unit).magnitude:.6g} {text.strip()}"
        except (UnitError, ArithmeticError, ValueError):
            pass
    return f"{limit:g}"


def describe(
    error: ValidationError, source: str = "config", tags: frozenset[str] = frozenset()
) -> ConfigError:
    """Turn a pydantic ValidationError into one ConfigError naming field, value and rule
    (limits of quantities are in SI units)."""
    lines = []
    for item in error.errors():
        where = _location(item["loc"], tags)
        rule = _RULES.get(item["type"])
        value = item.get("input")
        if rule:
            msg = f"{rule[0]} {_limit(item['ctx'][rule[1]], value)}"
        else:
            msg = item["msg"].removeprefix("Value error, ")
        if item["type"] == "extra_forbidden":
            lines.append(f"{source}: unknown key '{where}' (not a field of this block)")
        elif item["type"] == "missing":
            lines.append(f"{source}: missing required key '{where}'")
        elif isinstance(value, dict | list):  # a whole table: the reason says enough
            lines.append(f"{source}: {where}: {msg}")
        else:
            lines.append(f"{source}: {where} = {shorten(value)}: {msg}")
    # One message: the first problem, and how many more there are (fix one, rerun).
    more = f" (and {len(lines) - 1} more problems)" if len(lines) > 1 else ""
    return ConfigError(lines[0] + more)
