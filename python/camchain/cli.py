"""Command line: parse, call the API, print. Bad input exits with status 2."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from camchain.config.base import ConfigError

EXIT_BAD_INPUT = 2


def _rpm_list(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--rpm {text!r}: expected engine speeds in rpm separated by commas, e.g. 4000,6000"
        ) from None
    if not values or any(v <= 0 for v in values):
        raise argparse.ArgumentTypeError(f"--rpm {text!r}: speeds must be positive rpm")
    return values


def _grid_points(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 90:
        raise argparse.ArgumentTypeError(f"--points {text!r}: need an integer of at least 90")
    return n


def _cmd_show(args) -> int:
    from camchain.engine import read_config_text

    text, _, _ = read_config_text(args.config)
    load_config(args.config)  # validate before printing
    sys.stdout.write(text)
    return 0


def load_config(source):
    from camchain.engine import load

    return load(source)


def _cmd_torque(args) -> int:
    from camchain.report.staging import staged_folder
    from camchain.report.torque import summary_table, torque_json, write_outputs
    from camchain.valvetrain.analysis import analyse_engine

    engine = load_config(args.config)
    results = analyse_engine(engine, args.rpm, n_points=args.points)
    if args.out:
        with staged_folder(Path(args.out)) as scratch:
            write_outputs(results, scratch)
        print(f"wrote {args.out}", file=sys.stderr)
    if args.json:
        payload = {"engine": engine.name, "camshafts": [torque_json(r) for r in results]}
        json.dump(payload, sys.stdout)
        sys.stdout.write("\n")
    else:
        print(f"engine '{engine.name}': {engine.config.description}")
        for r in results:
            print(summary_table(r))
    return 0


def _cmd_optimize(args) -> int:
    from camchain.report.optimize import design_json, summary_table, toml_names, write_outputs
    from camchain.report.staging import staged_folder
    from camchain.valvetrain.design import (
        design_settings,
        parse_lift_at,
        parse_range,
        parse_rpm_list,
        run_design,
    )

    engine = load_config(args.config)
    limits = parse_rpm_list(args.limit_rpm, "--limit-rpm")
    speed_range = None if args.range is None else parse_range(args.range)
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


def _cmd_demo(args) -> int:
    from camchain.demo import run_demo

    return 0 if run_demo(Path(args.out)) else 1


def _cmd_simulate(args) -> int:
    import warnings

    from camchain.drive import DriveDiverged, compile_engine_drive, save, simulate, summary
    from camchain.report.drive import drive_plot, summary_table
    from camchain.report.staging import staged_folder
    from camchain.valvetrain.analysis import cam_load_tables

    engine = load_config(args.config)
    cams = None if args.cams is None else cam_load_tables(load_config(args.cams))
    model = compile_engine_drive(engine, cam_loads=cams)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DriveDiverged)
        ds = simulate(model, t_end=args.time, crank_revs=args.revs, rpm=args.rpm, dt=args.dt)
    diverged = [w for w in caught if issubclass(w.category, DriveDiverged)]
    if diverged:
        if args.out:  # keep what was computed, named so it cannot pass for a result
            Path(args.out).mkdir(parents=True, exist_ok=True)
            save(ds, Path(args.out) / "drive_diverged_partial.nc")
        print(
            f"camchain: error: simulation diverged: {diverged[0].message} (step "
            f"{ds.attrs['dt']:.3g} s; default rule: {ds.attrs['dt_rule']})",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    stats = summary(ds, model)
    if args.out:
        with staged_folder(Path(args.out)) as scratch:
            save(ds, scratch / "drive.nc")
            drive_plot(ds, scratch / "drive.png")
            (scratch / "summary.txt").write_text(summary_table(stats, ds) + "\n")
        print(f"wrote {args.out}", file=sys.stderr)
    if args.json:
        json.dump(
            {
                "engine": engine.name,
                "summary": stats,
                "attrs": {k: (v.item() if hasattr(v, "item") else v) for k, v in ds.attrs.items()},
            },
            sys.stdout,
        )
        sys.stdout.write("\n")
    else:
        print(summary_table(stats, ds))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="camchain",
        description="Engine valve-train and timing-drive design: camshaft torque, "
        "torque-minimising cam design, chain-drive dynamics.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("demo", help="run the main job on the built-in engines sc400 and tw550")
    p.add_argument("--out", default="demo-out", help="output folder (default: demo-out)")
    p.set_defaults(func=_cmd_demo)

    p = sub.add_parser("show", help="print an engine as TOML (a start for a new one)")
    p.add_argument("config", help="TOML file or built-in engine name (sc400, tw550)")
    p.set_defaults(func=_cmd_show)

    p = sub.add_parser(
        "torque",
        help="valve-train kinematics, forces and camshaft torque",
        description="Camshaft torque versus cam angle at engine speeds; RMS, peaks, "
        "float speed, Hertz stress and the design checks per camshaft.",
    )
    p.add_argument("config", help="TOML file or built-in engine name (sc400, tw550)")
    p.add_argument(
        "--rpm",
        type=_rpm_list,
        default=None,
        help="engine speeds in rpm, e.g. 4000,6000,8000 (default: the engine's)",
    )
    p.add_argument(
        "--points", type=_grid_points, default=720, help="cam-angle grid points (default 720)"
    )
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", help="write CSV tables, PNG plots and netCDF here")
    p.set_defaults(func=_cmd_torque)

    p = sub.add_parser(
        "optimize",
        help="torque-minimising cam design (Bezier lifts of every lobe of a camshaft)",
        description="Find the lifts whose camshaft torque fluctuates least, keeping max lift "
        "and its angle, the event ends, lift area, float speed >= SL, Hertz stress, curvature "
        "radii and pressure angle; the written engine is checked by the torque analysis.",
    )
    p.add_argument("config", help="TOML file or built-in engine name (sc400, tw550)")
    p.add_argument("--design-rpm", type=float, required=True, help="design engine speed, rpm")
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
    p.add_argument("--degree", type=int, default=16, help="Bezier degree of the design (16)")
    p.add_argument(
        "--check-timing-tol",
        type=float,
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
    p.set_defaults(func=_cmd_optimize)

    p = sub.add_parser(
        "simulate",
        help="multibody dynamics of the chain timing drive",
        description="Simulate the engine's [drive]: chain links on bushings with clearance, "
        "sprockets, guides, tensioner, loaded by the valve-train torque of its camshafts; "
        "chain tension, guide and tensioner forces, sprocket speeds.",
    )
    p.add_argument("config", help="TOML file or built-in engine name with a [drive] (tw550)")
    p.add_argument("--rpm", type=float, default=None, help="crank speed, rpm (default: config)")
    p.add_argument(
        "--revs",
        type=float,
        default=None,
        help="crank revolutions recorded after settling (default: config)",
    )
    p.add_argument(
        "--time",
        type=float,
        default=None,
        help="end time in s instead of --revs (settling included)",
    )
    p.add_argument(
        "--dt",
        type=float,
        default=None,
        help="time step in s (default: half the explicit stability limit)",
    )
    p.add_argument(
        "--cams",
        default=None,
        help="take the cam loads from this engine instead, e.g. an optimized.toml",
    )
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--out", help="write drive.nc (netCDF), drive.png and summary.txt here")
    p.set_defaults(func=_cmd_simulate)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"camchain: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # output piped into `head` and the like
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
