"""`camchain optimize`: torque-minimising cam design."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from camchain.cli.arguments import (
    CONFIG_HELP,
    MAX_DEGREE,
    add_size_limit,
    bezier_degree,
    load_config,
    parse_rpm_list,
    parse_rpm_range,
    positive,
    rpm,
)
from camchain.config.base import ConfigError, check_size


def parse_lift_at(engine, items: list[str] | None):
    """``"inlet:400:2.5"`` -> lift 2.5 mm of lobe 'inlet' at crank angle 400 deg."""
    from camchain.camdesign.settings import PrecisionPoint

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
        if not (np.isfinite(angle) and np.isfinite(lift)) or abs(angle) > 720:
            raise ConfigError(
                f"--lift-at {item!r}: angle and lift must be finite, |angle| <= 720 crank deg"
            )
        if lift < 0:
            raise ConfigError(f"--lift-at {item!r}: lift must be >= 0 mm")
        out.append(PrecisionPoint(lobe, float(np.deg2rad(angle)), lift * 1e-3))
    return tuple(out)


def run(args) -> int:
    from camchain.camdesign.run import run_design
    from camchain.camdesign.settings import design_settings
    from camchain.report.optimize import design_json, summary_table, toml_names, write_outputs
    from camchain.report.staging import staged_folder

    check_size("--degree", args.degree, args.max_degree, "--max-degree N")
    engine = load_config(args.config)
    limits = parse_rpm_list(args.limit_rpm, "--limit-rpm")
    speed_range = None if args.range is None else parse_rpm_range(args.range)
    precision_points = parse_lift_at(engine, args.lift_at)
    runs = []
    for limit in limits:
        settings = design_settings(
            engine,
            design_rpm=args.design_rpm,
            limit_rpm=limit,
            speed_range_rpm=speed_range,
            objective=args.objective,
            degree=args.degree,
            check_timing_tol_deg=args.check_timing_tol,
            precision_points=precision_points,
        )
        print(f"optimising '{engine.name}' for SL {limit:.0f} rpm", file=sys.stderr)
        runs.append(run_design(engine, settings, bound=args.bound))
    paths = [None] * len(runs)
    if args.out:
        out = Path(args.out)
        with staged_folder(out) as scratch:
            write_outputs(runs, scratch)
        paths = [str((out / name).resolve()) for name in toml_names(runs)]
        print(f"wrote {args.out}", file=sys.stderr)
    if args.json:
        json.dump(design_json(runs, paths), sys.stdout)
        sys.stdout.write("\n")
    else:
        print("\n\n".join(summary_table(r) for r in runs))
    if not all(r.all_hold for r in runs):
        print(
            "camchain: the optimised design fails a rule in the independent check", file=sys.stderr
        )
        return 1
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "optimize",
        help="torque-minimising cam design (Bezier lifts of every lobe of a camshaft)",
        description="Find the lifts whose camshaft torque fluctuates least, keeping max lift "
        "and its angle, the event ends, lift area, float speed >= SL, Hertz stress, curvature "
        "radii and pressure angle; the written engine is checked by the torque analysis.",
    )
    p.add_argument("config", help=CONFIG_HELP)
    p.add_argument("--design-rpm", type=rpm, required=True, help="design engine speed, rpm")
    p.add_argument(
        "--limit-rpm",
        required=True,
        help="speed limit SL, engine rpm; a list such as 8000,9000,10000 runs each",
    )
    p.add_argument(
        "--range",
        default=None,
        help="speed interval N1:N2 in engine rpm (default: the engine's range)",
    )
    p.add_argument(
        "--objective",
        default="rms",
        choices=["rms", "rms-range", "peak", "mix"],
        help="rms at the design speed (default), rms averaged over --range, "
        "peak at the design speed, or a mix of rms and peak",
    )
    p.add_argument(
        "--degree", type=bezier_degree, default=16, help="Bezier degree of the design (16)"
    )
    add_size_limit(p, "--max-degree", MAX_DEGREE, "a --degree")
    p.add_argument(
        "--check-timing-tol",
        type=positive("crank deg", allow_zero=True),
        default=None,
        metavar="DEG",
        help="hold the 1 mm check-lift timing within DEG crank deg (0: fixed; "
        "default: free, the report says how far it moved)",
    )
    p.add_argument(
        "--lift-at",
        action="append",
        metavar="LOBE:CRANK_DEG:MM",
        help="precision point: lift of a lobe at a crank angle (repeatable)",
    )
    p.add_argument(
        "--bound",
        action="store_true",
        help="also solve with a degree-40 Bezier: how close the design gets to "
        "the best any profile can do",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", help="write optimized.toml, profiles (CSV, DXF), table and plots")
    p.set_defaults(func=run)
