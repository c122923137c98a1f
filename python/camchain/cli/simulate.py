"""`camchain simulate`: multibody dynamics of the chain timing drive."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from camchain.cli.arguments import (
    EXIT_BAD_INPUT,
    add_size_limit,
    load_config,
    positive,
    rpm_list,
)
from camchain.config.base import check_size

#: Time steps a run may take unless --max-steps allows more (tw550: about 2 min).
MAX_STEPS = 20_000_000


def planned_steps(model, args, rpm) -> tuple[float, float]:
    """(time steps, step [s]) the run at `rpm` would take, from the step the core chooses."""
    from camchain.drive.run import planned_steps

    return planned_steps(model, rpm, args.revs, args.time, args.dt)


def _clean(value):
    """JSON without NaN: a figure that does not exist is null."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _static(name, model, args) -> int:
    import warnings

    from camchain.drive import DriveDiverged, static_preload
    from camchain.drive.headline import static_figures
    from camchain.report.drive import static_table

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DriveDiverged)
        rest = static_preload(model)
    diverged = [w for w in caught if issubclass(w.category, DriveDiverged)]
    if diverged:
        # Its state is no rest state: print none.
        print(
            f"camchain: error: the static pre-load diverged: {diverged[0].message} "
            f"(step {rest.attrs['dt']:.3g} s); check the layout (link count, sprocket "
            "centres, tensioner installed_position and installed_extension)",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    figures = static_figures(rest, model)
    if args.json:
        json.dump(_clean({"drive": name, "static": figures}), sys.stdout)
        sys.stdout.write("\n")
    else:
        print(static_table(figures, name))
    return 0


def run(args) -> int:
    import warnings

    from camchain.drive import DriveDiverged, save, simulate, summary
    from camchain.drive.headline import case, thesis_regions
    from camchain.drive.source import load_drive_model
    from camchain.report.drive import summary_table
    from camchain.report.drive_cycle import drive_cycle_plot
    from camchain.report.staging import staged_folder
    from camchain.valvetrain.analysis import cam_load_tables

    cams = None if args.cams is None else cam_load_tables(load_config(args.cams))
    model, name = load_drive_model(args.config, cam_loads=cams)
    if args.static:
        return _static(name, model, args)
    speeds = args.rpm if args.rpm else [None]
    for rpm in speeds:
        steps, dt = planned_steps(model, args, rpm)
        check_size(
            f"time steps of the run (step {dt:.3g} s)", steps, args.max_steps, "--max-steps N"
        )
        print(f"simulating '{name}': {steps:.3g} steps of {dt:.3g} s", file=sys.stderr)
    runs = []
    for rpm in speeds:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", DriveDiverged)
            ds = simulate(model, t_end=args.time, crank_revs=args.revs, rpm=rpm, dt=args.dt)
        diverged = [w for w in caught if issubclass(w.category, DriveDiverged)]
        if diverged:
            # Keep what was computed, named so it cannot pass for a result, and saying
            # the time reached, not the time planned.
            ds.attrs["t_end_planned"] = ds.attrs["t_end"]
            ds.attrs["t_end"] = ds.attrs["steps"] * ds.attrs["dt"]
            if args.out:
                with staged_folder(Path(args.out)) as scratch:
                    save(ds, scratch / "drive_diverged_partial.nc")
                kept = f"partial result in {args.out}/drive_diverged_partial.nc"
            else:
                kept = "rerun with --out DIR to keep the partial result"
            print(
                f"camchain: error: simulation diverged at t = {ds.attrs['t_end']:.4g} s: "
                f"{diverged[0].message} (step {ds.attrs['dt']:.3g} s; default rule: "
                f"{ds.attrs['dt_rule']}); {kept}",
                file=sys.stderr,
            )
            return EXIT_BAD_INPUT
        runs.append(ds)
    if args.out:
        with staged_folder(Path(args.out)) as scratch:
            for ds in runs:
                folder = scratch
                if len(runs) > 1:
                    folder = scratch / f"{ds.attrs['crank_speed_rpm']:.0f}rpm"
                    folder.mkdir()
                save(ds, folder / "drive.nc")
                speed = ds.attrs["crank_speed_rpm"]
                drive_cycle_plot(
                    ds,
                    thesis_regions(ds, model),
                    folder / "drive.png",
                    model.driver_index,
                    model.config.sprockets[model.driver_index].teeth,
                    f"{name} timing drive at {speed:.0f} crank rpm",
                )
                text = summary_table(summary(ds, model), ds)
                (folder / "summary.txt").write_text(text + "\n")
        print(f"wrote {args.out}", file=sys.stderr)
    if args.json:
        cases = [{**case(ds, model), "summary": summary(ds, model)} for ds in runs]
        payload = {"drive": name, "cases": cases}
        json.dump(_clean(payload), sys.stdout)
        sys.stdout.write("\n")
    else:
        print("\n\n".join(summary_table(summary(ds, model), ds) for ds in runs))
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "simulate",
        help="multibody dynamics of the chain timing drive",
        description="Simulate a chain drive: an engine's [drive] loaded by the valve-train "
        "torque of its camshafts, or a TOML with only a [drive] table (any machine's chain or "
        "roller-chain drive). Chain links on bushings with clearance, sprockets, guides, "
        "tensioners; chain tension, guide, tensioner and slider forces, sprocket speeds.",
    )
    p.add_argument(
        "config", help="TOML file ([drive]-only or an engine's) or built-in engine name (tw550)"
    )
    p.add_argument(
        "--rpm",
        type=rpm_list,
        default=None,
        help="crank speeds in rpm, e.g. 1000,6000 (default: the config's)",
    )
    p.add_argument(
        "--static",
        action="store_true",
        help="the chain at rest for the configured tensioner (thesis 5.3.1): tension per "
        "span, plunger position and force, guide forces",
    )
    length = p.add_mutually_exclusive_group()
    length.add_argument(
        "--revs",
        type=positive("crank revolutions"),
        default=None,
        help="crank revolutions recorded after settling (default: config)",
    )
    length.add_argument(
        "--time",
        type=positive("s", "time"),
        default=None,
        help="end time in s instead of --revs (settling included)",
    )
    p.add_argument(
        "--dt",
        type=positive("s", "time"),
        default=None,
        help="time step in s (default: run.step_safety times the explicit stability limit)",
    )
    p.add_argument(
        "--cams",
        default=None,
        help="take the cam loads from this engine instead, e.g. an optimized.toml",
    )
    add_size_limit(p, "--max-steps", MAX_STEPS, "time steps of a run")
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object with a 'cases' entry per speed (or 'static')",
    )
    p.add_argument("--out", help="write drive.nc (netCDF), drive.png and summary.txt here")
    p.set_defaults(func=run)
