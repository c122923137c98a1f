"""Base of every config model: frozen, unknown keys forbidden, errors that name the field."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, ValidationError


class StrictModel(BaseModel):
    """A config block: immutable once validated, no unknown keys."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class ConfigError(ValueError):
    """Bad input, reported as one message; the CLI maps it to exit status 2."""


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
    "greater_than": "must be > {gt}",
    "greater_than_equal": "must be >= {ge}",
    "less_than": "must be < {lt}",
    "less_than_equal": "must be <= {le}",
}


def describe(
    error: ValidationError, source: str = "config", tags: frozenset[str] = frozenset()
) -> ConfigError:
    """Turn a pydantic ValidationError into one ConfigError naming field, value and rule
    (limits of quantities are in SI units)."""
    lines = []
    for item in error.errors():
        where = _location(item["loc"], tags)
        rule = _RULES.get(item["type"])
        msg = rule.format(**item["ctx"]) if rule else item["msg"].removeprefix("Value error, ")
        if item["type"] == "extra_forbidden":
            lines.append(f"{source}: unknown key '{where}' (not a field of this block)")
        elif item["type"] == "missing":
            lines.append(f"{source}: missing required key '{where}'")
        else:
            lines.append(f"{source}: {where} = {item.get('input')!r}: {msg}")
    return ConfigError("\n".join(lines))
