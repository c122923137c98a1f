"""A cam design run on a whole engine: optimise every camshaft, write the optimised
engine as TOML, load it back and check every rule with the analysis that
``camchain torque`` uses (not with the optimiser's own numbers).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import tomli_w

from camchain.config.base import ConfigError
from camchain.config.units import from_si
from camchain.engine import Engine, compile_engine, parse_config
from camchain.valvetrain.analysis import DEFAULT_POINTS, CamshaftAnalysis, analyse_camshaft
from camchain.valvetrain.camshaft import Camshaft
from camchain.valvetrain.checks import RPM, Check
from camchain.valvetrain.lift import DENSE, TWO_PI, check_lift_angles
from camchain.valvetrain.optimize import (
    CamshaftDesign,
    DesignSettings,
    PrecisionPoint,
    bound_camshaft,
    optimize_camshaft,
)

REPORT_STEP_RPM = 250.0
# Rounding allowance of the independent check on quantities the design holds exactly
# (written to 12 significant digits): a nanometre of lift, a micro-radian of angle.
LIFT_TOL = 1e-9
ANGLE_TOL = 1e-6


def design_settings(
    engine: Engine,
    *,
    design_rpm: float,
    limit_rpm: float,
    speed_range_rpm: tuple[float, float] | None = None,
    objective: str = "rms",
    degree: int = 16,
    check_timing_tol_deg: float | None = None,
    area_tolerance: float = 0.0,
    precision_points: tuple[PrecisionPoint, ...] = (),
    **extra,
) -> DesignSettings:
    """Validated settings from engineering inputs (engine rpm, crank deg); a bad
    request is a ConfigError naming the input, its value and what is allowed."""
    sp = engine.config.speeds
    idle = sp.idle * RPM
    if speed_range_rpm is None:
        speed_range_rpm = (sp.range[0] * RPM, sp.range[1] * RPM)
    n1, n2 = (float(v) for v in speed_range_rpm)
    if not 0 < n1 < n2:
        raise ConfigError(f"--range {n1:g}:{n2:g}: needs 0 < N1 < N2 (engine rpm)")
    if design_rpm <= 0:
        raise ConfigError(f"--design-rpm {design_rpm:g}: must be a positive engine speed")
    if limit_rpm <= idle:
        raise ConfigError(
            f"--limit-rpm {limit_rpm:g}: the speed limit SL must be above idle ({idle:.0f} rpm)"
        )
    if design_rpm > limit_rpm:
        raise ConfigError(
            f"--design-rpm {design_rpm:g} is above --limit-rpm {limit_rpm:g}: the valves "
            "would float at the design speed; SL must be >= the design speed"
        )
    if objective == "rms-range" and n2 > limit_rpm:
        raise ConfigError(
            f"--range {n1:g}:{n2:g} reaches above --limit-rpm {limit_rpm:g}: the valves would "
            "float in the range the objective averages over"
        )
    if check_timing_tol_deg is not None and check_timing_tol_deg < 0:
        raise ConfigError(
            f"--check-timing-tol {check_timing_tol_deg:g}: must be >= 0 crank deg "
            "(0 holds the timing fixed)"
        )
    if not 0.0 <= area_tolerance < 1.0:
        raise ConfigError(f"area tolerance {area_tolerance:g}: must be in [0, 1)")
    tol = None if check_timing_tol_deg is None else float(np.deg2rad(check_timing_tol_deg))
    return DesignSettings(
        design_rpm=float(design_rpm),
        limit_rpm=float(limit_rpm),
        idle_rpm=float(idle),
        speed_range_rpm=(n1, n2),
        objective=objective,
        degree=int(degree),
        check_timing_tol=tol,
        area_tolerance=float(area_tolerance),
        precision_points=tuple(precision_points),
        **extra,
    )


@dataclass(frozen=True)
class TimingShift:
    """Check-lift valve timing of a lobe, crank deg in the engine convention."""

    lobe: str
    opening_baseline_deg: float
    opening_optimized_deg: float
    closing_baseline_deg: float
    closing_optimized_deg: float

    @property
    def opening_shift_deg(self) -> float:
        return self.opening_optimized_deg - self.opening_baseline_deg

    @property
    def closing_shift_deg(self) -> float:
        return self.closing_optimized_deg - self.closing_baseline_deg

    @property
    def max_shift_deg(self) -> float:
        return max(abs(self.opening_shift_deg), abs(self.closing_shift_deg))


@dataclass(frozen=True)
class CamshaftOutcome:
    name: str
    design: CamshaftDesign  # the optimiser's result
    baseline: CamshaftAnalysis  # analysis of the baseline engine
    optimized: CamshaftAnalysis  # analysis of the engine loaded back from the TOML
    checks: tuple[Check, ...]  # every rule, from the independent check
    timing: tuple[TimingShift, ...]
    bound: CamshaftDesign | None = None
    bound_analysis: CamshaftAnalysis | None = None

    @property
    def all_hold(self) -> bool:
        return all(c.holds for c in self.checks)


@dataclass(frozen=True)
class DesignRun:
    """One optimisation of an engine at one SL, checked independently."""

    settings: DesignSettings
    engine: Engine
    optimized_engine: Engine  # compiled from ``toml_text``
    toml_text: str
    speeds_rpm: np.ndarray
    camshafts: tuple[CamshaftOutcome, ...]
    wall_s: float
    notes: list[str] = field(default_factory=list)

    @property
    def all_hold(self) -> bool:
        return all(c.all_hold for c in self.camshafts)


def report_speeds(settings: DesignSettings) -> np.ndarray:
    """The speed grid of the report: the range every 250 rpm, plus the design speed."""
    n1, n2 = settings.speed_range_rpm
    grid = np.arange(n1, n2 + 0.5 * REPORT_STEP_RPM, REPORT_STEP_RPM)
    return np.unique(np.append(grid, settings.design_rpm))


def optimized_toml(engine: Engine, cams: tuple[Camshaft, ...], settings: DesignSettings) -> str:
    """The engine with every lobe's lift replaced by its optimised Bezier (quantities
    to 12 significant digits, so a lift that sits on a limit stays on it), SL set to
    the design's."""
    data = engine.config.model_dump(mode="json", exclude_none=True)
    ratio = engine.config.crank_to_cam_ratio
    for cam_data, cam in zip(data["camshafts"], cams, strict=True):
        for lobe_data, lobe in zip(cam_data["lobes"], cam.lobes, strict=True):
            lobe_data["lift"] = {
                "law": "bezier",
                "duration_crank": from_si(lobe.lift.duration * ratio, "deg"),
                "control_points": [from_si(c, "mm") for c in lobe.lift.control_points],
            }
    data["speeds"]["limit"] = f"{settings.limit_rpm:.12g} rpm"
    timing = timing_rule_text(settings.check_timing_tol)
    data.setdefault("notes", []).append(
        f"camchain optimize: objective {settings.objective} at {settings.design_rpm:.0f} rpm "
        f"(range {settings.speed_range_rpm[0]:.0f}-{settings.speed_range_rpm[1]:.0f} rpm), "
        f"SL {settings.limit_rpm:.0f} rpm, degree {settings.degree}, check-lift timing {timing}"
    )
    return tomli_w.dumps(data)


def timing_rule_text(tol: float | None) -> str:
    """How the check-lift timing is held, in words (tol in crank rad)."""
    if tol is None:
        return "free"
    return "fixed" if tol == 0 else f"within {np.rad2deg(tol):g} crank deg"


def _crank_deg(theta_cam: float, ratio: float) -> float:
    """Cam angle as crank deg within one cycle (``ratio`` crank turns)."""
    return float(np.rad2deg(np.mod(theta_cam * ratio, TWO_PI * ratio)))


def _dense(lift) -> tuple[np.ndarray, np.ndarray]:
    theta = np.mod(lift.start + np.linspace(0.0, lift.duration, DENSE), TWO_PI)
    return theta, lift.sample(theta).s


def design_checks(
    baseline: Camshaft, loaded: Camshaft, design: Camshaft, settings: DesignSettings
) -> tuple[list[Check], list[TimingShift]]:
    """The rules the analysis does not cover, measured on the loaded engine's lifts by
    dense sampling (not by the optimiser's formulas)."""
    checks, timing = [], []
    ratio = baseline.crank_to_cam_ratio
    for base, lobe, des in zip(baseline.lobes, loaded.lobes, design.lobes, strict=True):
        name = lobe.name
        base_angle, base_max = base.lift.peak()
        angle, top = lobe.lift.peak()
        checks.append(
            Check(
                "max_lift", name, top, base_max, "m", abs(top - base_max) <= LIFT_TOL, None, "equal"
            )
        )
        d_angle = float(np.mod(angle - base_angle + np.pi, TWO_PI) - np.pi)
        checks.append(
            Check(
                "max_lift_angle",
                name,
                base_angle + d_angle,
                base_angle,
                "rad",
                abs(d_angle) <= ANGLE_TOL,
                None,
                "equal",
            )
        )
        # The file places the event by its angle of max lift, so the check above holds
        # by construction; a maximum that moved inside the event moves the event ends.
        d_start = float(np.mod(lobe.lift.start - base.lift.start + np.pi, TWO_PI) - np.pi)
        d_end = d_start + lobe.lift.duration - base.lift.duration
        checks.append(
            Check(
                "event_ends",
                name,
                max(abs(d_start), abs(d_end)),
                0.0,
                "rad",
                max(abs(d_start), abs(d_end)) <= ANGLE_TOL,
                None,
                "max",
            )
        )
        theta, s = _dense(lobe.lift)
        _, s_base = _dense(base.lift)
        area = np.trapezoid(s) / np.trapezoid(s_base) * lobe.lift.duration / base.lift.duration
        checks.append(
            Check(
                "lift_area",
                name,
                float(area),
                1.0 - settings.area_tolerance,
                "ratio",
                bool(area >= 1.0 - settings.area_tolerance),
                None,
                "min",
            )
        )
        k = int(np.argmin(s))
        checks.append(
            Check(
                "lift_nonnegative",
                name,
                float(s[k]),
                0.0,
                "m",
                bool(s[k] >= -LIFT_TOL),
                float(np.rad2deg(theta[k])),
                "min",
            )
        )
        written = float(np.max(np.abs(s - des.lift.sample(theta).s)))
        checks.append(
            Check("written_lift", name, written, LIFT_TOL, "m", written <= LIFT_TOL, None, "max")
        )
        for p in settings.precision_points:
            if p.lobe == name:
                at = np.array([np.mod(p.crank_angle / ratio, TWO_PI)])
                got = float(lobe.lift.sample(at).s[0])
                checks.append(
                    Check(
                        "precision_point",
                        name,
                        got,
                        p.lift,
                        "m",
                        abs(got - p.lift) <= LIFT_TOL,
                        _crank_deg(at[0], ratio),
                        "equal",
                    )
                )
        shift, check = _timing_check(base, lobe, settings, ratio)
        timing.append(shift)
        checks.append(check)
    return checks, timing


def _timing_check(base, lobe, settings: DesignSettings, ratio: float) -> tuple[TimingShift, Check]:
    """How far the check-lift timing of ``lobe`` moved from ``base`` (crank rad), as a
    rule when it is held, else for information."""
    o0, c0 = check_lift_angles(base.lift, settings.check_lift)
    o1, c1 = check_lift_angles(lobe.lift, settings.check_lift)
    shift = TimingShift(
        lobe.name,
        _crank_deg(o0, ratio),
        _crank_deg(o0, ratio) + np.rad2deg(o1 - o0) * ratio,
        _crank_deg(c0, ratio),
        _crank_deg(c0, ratio) + np.rad2deg(c1 - c0) * ratio,
    )
    moved = float(np.deg2rad(shift.max_shift_deg))
    tol = settings.check_timing_tol
    if tol is None:
        return shift, Check("check_lift_timing", lobe.name, moved, None, "rad", True, None, "info")
    # a hair over the tolerance for the dense-sample crossing estimate
    holds = moved <= tol + ANGLE_TOL * ratio
    return shift, Check("check_lift_timing", lobe.name, moved, tol, "rad", holds, None, "max")


def run_design(
    engine: Engine,
    settings: DesignSettings,
    bound: bool = False,
    n_check_points: int = DEFAULT_POINTS,
) -> DesignRun:
    """Optimise every camshaft of ``engine``, write and reload the optimised engine,
    and check it; with ``bound`` also the far more flexible lift (an estimate of the
    best any profile can do)."""
    start = time.perf_counter()
    designs = [optimize_camshaft(cam, settings) for cam in engine.camshafts]
    text = optimized_toml(engine, tuple(d.optimized for d in designs), settings)
    loaded = compile_engine(parse_config(text, "optimized.toml"), None, "optimized.toml")
    speeds = report_speeds(settings)

    def analyse(cam: Camshaft) -> CamshaftAnalysis:
        return analyse_camshaft(cam, speeds, n_check_points, settings.idle_rpm, settings.limit_rpm)

    outcomes = []
    for cam, design, cam_loaded in zip(engine.camshafts, designs, loaded.camshafts, strict=True):
        base_a = analyse(cam)
        opt_a = analyse(cam_loaded)
        extra, timing = design_checks(cam, cam_loaded, design.optimized, settings)
        b_design = b_analysis = None
        if bound:
            b_design = bound_camshaft(cam, design, settings)
            b_analysis = analyse(b_design.optimized)
        outcomes.append(
            CamshaftOutcome(
                cam.name,
                design,
                base_a,
                opt_a,
                tuple(opt_a.summary.checks) + tuple(extra),
                tuple(timing),
                b_design,
                b_analysis,
            )
        )
    return DesignRun(
        settings, engine, loaded, text, speeds, tuple(outcomes), time.perf_counter() - start
    )


# ---------------------------------------------------------------- command-line inputs


def parse_rpm_list(text: str, flag: str) -> list[float]:
    """``"8000,9000"`` -> [8000.0, 9000.0] (engine rpm)."""
    try:
        values = [float(v) for v in str(text).split(",") if v.strip()]
    except ValueError:
        raise ConfigError(
            f"{flag} {text!r}: expected engine speeds in rpm separated by commas, e.g. 8000,9000"
        ) from None
    if not values or any(v <= 0 for v in values):
        raise ConfigError(f"{flag} {text!r}: speeds must be positive engine rpm")
    return values


def parse_range(text: str) -> tuple[float, float]:
    """``"4000:8000"`` -> (4000.0, 8000.0) (engine rpm)."""
    parts = str(text).split(":")
    try:
        n1, n2 = (float(v) for v in parts)
    except ValueError:
        raise ConfigError(
            f"--range {text!r}: expected N1:N2 in engine rpm, e.g. 4000:8000"
        ) from None
    return n1, n2


def parse_lift_at(engine: Engine, items: list[str] | None) -> tuple[PrecisionPoint, ...]:
    """``"inlet:400:2.5"`` -> lift 2.5 mm of lobe 'inlet' at crank angle 400 deg."""
    names = [lobe.name for cam in engine.camshafts for lobe in cam.lobes]
    out = []
    for item in items or []:
        parts = item.split(":")
        try:
            if len(parts) != 3:
                raise ValueError
            lobe, angle, lift = parts[0], float(parts[1]), float(parts[2])
        except ValueError:
            raise ConfigError(
                f"--lift-at {item!r}: expected LOBE:CRANK_DEG:LIFT_MM, e.g. inlet:400:2.5"
            ) from None
        if lobe not in names:
            raise ConfigError(f"--lift-at {item!r}: no lobe '{lobe}' (has: {', '.join(names)})")
        if lift < 0:
            raise ConfigError(f"--lift-at {item!r}: lift must be >= 0 mm")
        out.append(PrecisionPoint(lobe, float(np.deg2rad(angle)), lift * 1e-3))
    return tuple(out)
