"""Argument types and checks shared by the commands: every number from the command
line is finite and within stated bounds, sizes are bounded before work starts."""

from __future__ import annotations

import argparse
import math
import re

from camchain.config.base import ConfigError
from camchain.config.units import MAX_RPM, UnitError, convert, shorten, to_si

EXIT_BAD_INPUT = 2
CONFIG_HELP = "TOML file or built-in engine name (sc400, tw550)"

#: At most this many engine speeds in a list (each at most MAX_RPM).
MAX_SPEEDS = 1000
#: Cam-angle grid of `torque`: fewer points miss the peaks, more cost memory.
MIN_POINTS = 90
MAX_POINTS = 100_000
#: Bezier degree of a cam design: C3 at both ends needs 8; cost grows as degree^3.
MIN_DEGREE = 8
MAX_DEGREE = 40


class Parser(argparse.ArgumentParser):
    """A parser whose errors are one line: the reason and where to find the usage."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # '-1e-6' and '-inf' are values to check (and refuse), not unknown options.
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$|^-(inf|nan)", re.IGNORECASE
        )

    def error(self, message: str):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _bad(message: str) -> argparse.ArgumentTypeError:
    return argparse.ArgumentTypeError(message)


def _speed(item: str) -> float:
    """One engine speed in rpm from ``"6000"`` or ``"6000 rpm"``/``"100 rad/s"``;
    ValueError unless 0 < speed <= MAX_RPM."""
    try:
        value = float(item)
    except ValueError:
        try:  # straight to rpm: "6000 rpm" is 6000, not 6000.000000000001
            value = convert(item, "speed", "rpm")
        except UnitError as exc:
            raise ValueError(str(exc)) from None
    if not (math.isfinite(value) and 0 < value <= MAX_RPM):
        raise ValueError(
            f"an engine speed must be a finite number in (0, {MAX_RPM:g}] rpm, e.g. 6000"
        )
    return value


def _speeds(text: str) -> list[float]:
    items = [v.strip() for v in str(text).split(",") if v.strip()]
    if not items:
        raise ValueError("expected engine speeds in rpm separated by commas, e.g. 4000,6000")
    if len(items) > MAX_SPEEDS:
        raise ValueError(f"{len(items)} speeds, at most {MAX_SPEEDS} in one run")
    speeds = [_speed(v) for v in items]
    if len(set(speeds)) < len(speeds):  # results are indexed by speed
        twice = next(v for v in speeds if speeds.count(v) > 1)
        raise ValueError(f"{twice:g} rpm is given twice; give each speed once")
    return speeds


def parse_rpm_list(text: str, flag: str = "--rpm") -> list[float]:
    """``"4000,6000"`` or ``"4000 rpm, 6000 rpm"`` -> [4000.0, 6000.0] (engine rpm):
    the one rpm-list parser of every command; bad text raises ConfigError naming `flag`."""
    try:
        return _speeds(text)
    except ValueError as exc:
        raise ConfigError(f"{flag} {shorten(text)}: {exc}") from None


def parse_rpm_range(text: str, flag: str = "--range") -> tuple[float, float]:
    """``"4000:8000"`` -> (4000.0, 8000.0) engine rpm, each through the speed parser."""
    parts = str(text).split(":")
    try:
        if len(parts) != 2:
            raise ValueError("expected N1:N2 in engine rpm, e.g. 4000:8000")
        low, high = (_speed(p.strip()) for p in parts)
    except ValueError as exc:
        raise ConfigError(f"{flag} {shorten(text)}: {exc}") from None
    if not low < high:
        raise ConfigError(f"{flag} {shorten(text)}: needs N1 < N2 (engine rpm)")
    return low, high


def rpm_list(text: str) -> list[float]:
    """argparse type of a list of engine speeds (``--rpm 4000,6000``)."""
    try:
        return _speeds(text)
    except ValueError as exc:
        raise _bad(f"{shorten(text)}: {exc}") from None


def rpm(text: str) -> float:
    """argparse type of one engine speed (``--rpm 6000``, ``--design-rpm "6000 rpm"``)."""
    try:
        return _speed(text.strip())
    except ValueError as exc:
        raise _bad(f"{shorten(text)}: {exc}") from None


def positive(unit: str, dimension: str | None = None, allow_zero: bool = False):
    """argparse type: a finite number > 0 (>= 0 with `allow_zero`), bare in `unit`
    or with a unit of `dimension` (``--dt 2e-5`` or ``--dt "20 us"``)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
            if dimension is None and not math.isfinite(value):
                raise ValueError
        except ValueError:
            if dimension is None:
                raise _bad(f"{shorten(text)}: expected a finite number ({unit})") from None
            try:
                value = to_si(text.strip(), dimension)
            except UnitError as exc:
                raise _bad(f"{shorten(text)}: {exc}") from None
        if not math.isfinite(value):
            raise _bad(f"{shorten(text)}: must be a finite number ({unit})")
        if value < 0 or (value == 0 and not allow_zero):
            rule = ">= 0" if allow_zero else "> 0"
            raise _bad(f"{shorten(text)}: must be {rule} ({unit})")
        return value

    return parse


def integer(minimum: int, what: str = "an integer"):
    """argparse type: a whole number >= `minimum`; ``1e9`` is read as 1000000000."""

    def parse(text: str) -> int:
        try:
            value = float(text)
            n = int(value) if value.is_integer() else None
        except (ValueError, OverflowError):
            n = None
        if n is None or n < minimum:
            raise _bad(f"{shorten(text)}: need {what} of at least {minimum}")
        return n

    return parse


grid_points = integer(MIN_POINTS)
bezier_degree = integer(MIN_DEGREE, "an integer Bezier degree")
count = integer(1, "a whole number")  # a size limit (--max-points, --max-steps)


def add_size_limit(parser, flag: str, default: int, what: str) -> None:
    """A ``--max-...`` flag: the size limit `default`, raised on purpose."""
    parser.add_argument(
        flag, type=count, default=default, help=f"refuse {what} above this (default {default:g})"
    )


def load_config(source):
    from camchain.engine import load

    return load(source)
