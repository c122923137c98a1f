"""Command line: parse, call the API, print. Bad input exits with status 2."""

from __future__ import annotations

import argparse
import json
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


def _cmd_demo(args) -> int:
    from camchain.report.staging import staged_folder
    from camchain.report.torque import summary_table, write_outputs
    from camchain.valvetrain.analysis import analyse_engine

    out = Path(args.out)
    for name in ("sc400", "tw550"):
        engine = load_config(name)
        results = analyse_engine(engine)
        print(f"== {name}: valve-train torque ({engine.config.description})")
        for r in results:
            print(summary_table(r))
        with staged_folder(out / name / "torque") as scratch:
            write_outputs(results, scratch)
    print(f"results in {out}/", file=sys.stderr)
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
    p.add_argument("--points", type=int, default=720, help="cam-angle grid points (default 720)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", help="write CSV tables, PNG plots and netCDF here")
    p.set_defaults(func=_cmd_torque)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"camchain: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
