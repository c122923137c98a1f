"""`camchain torque`: valve-train kinematics, forces and camshaft torque."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from camchain.cli.arguments import (
    CONFIG_HELP,
    MAX_POINTS,
    add_size_limit,
    grid_points,
    load_config,
    rpm_list,
)
from camchain.config.base import check_size


def run(args) -> int:
    from camchain.report.staging import staged_folder
    from camchain.report.torque import summary_table, torque_json, write_outputs
    from camchain.valvetrain.analysis import analyse_engine

    check_size("--points", args.points, args.max_points, "--max-points N")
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


def register(sub) -> None:
    p = sub.add_parser(
        "torque",
        help="valve-train kinematics, forces and camshaft torque",
        description="Camshaft torque versus cam angle at engine speeds; RMS, peaks, "
        "float speed, Hertz stress and the design checks per camshaft.",
    )
    p.add_argument("config", help=CONFIG_HELP)
    p.add_argument(
        "--rpm",
        type=rpm_list,
        default=None,
        help="engine speeds in rpm, e.g. 4000,6000,8000 (default: the engine's)",
    )
    p.add_argument(
        "--points", type=grid_points, default=720, help="cam-angle grid points (default 720)"
    )
    add_size_limit(p, "--max-points", MAX_POINTS, "a --points")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", help="write CSV tables, PNG plots and netCDF here")
    p.set_defaults(func=run)
