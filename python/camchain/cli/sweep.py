"""`camchain sweep`: the full factorial of config changes times crank speeds,
on local worker processes or a Dask cluster, resumable."""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from camchain.cli.arguments import CONFIG_HELP, add_size_limit, positive, rpm_list
from camchain.cli.simulate import MAX_STEPS

EXIT_CASES_FAILED = 1
#: Sub-folder of --out with the combined result, written when every case is finished.
RESULT = "result"


def start(args, rpms: list[float] | None, vary: list[str]):
    """Grid and source of a sweep (bad input raises ConfigError before any case runs)."""
    from camchain.config.base import ConfigError
    from camchain.studies.sweep_grid import build_grid, read_source

    source, cfg = read_source(args.config)
    run = cfg.drive.run
    if rpms is None:
        rpms = [run.crank_speed * 60 / (2 * 3.141592653589793)]
    revs = run.crank_revs if args.revs is None else args.revs
    if revs < 1:
        # Every case's figures are per whole crank turn; refuse before any case runs.
        where = "drive.run.crank_revs" if args.revs is None else "--revs"
        raise ConfigError(
            f"{where} = {revs:g}: a sweep case needs at least 1 crank revolution "
            f"(its peak figures are per whole turn)"
        )
    return build_grid(cfg, vary, rpms), source, revs


def execute(args, grid, source, revs, kind: str):
    """Run or resume the sweep in args.out; write the combined Dataset, table
    and plots when every case is finished."""
    from camchain.studies.sweep_run import run_sweep

    identity = {"kind": kind, "config": source.label, "data": source.data, "revs": revs}
    store, report = run_sweep(
        grid,
        source,
        revs,
        Path(args.out),
        workers=args.workers,
        scheduler=args.scheduler,
        identity=json.loads(json.dumps(identity, default=str)),
        max_steps=args.max_steps,
    )
    rows = store.finished()
    combined = None
    if len(rows) == len(grid.cases):
        combined = store.combined()
    status = 0
    if report.lost:
        print(
            f"camchain: {len(report.lost)} case(s) lost with their workers; run the same "
            f"command again to resume (finished cases are kept in {args.out})",
            file=sys.stderr,
        )
        status = EXIT_CASES_FAILED
    failed = [i for i, r in rows.items() if r["status"] != "ok"]
    if failed:
        print(
            f"camchain: {len(failed)} of {len(grid.cases)} case(s) failed or diverged: "
            + "; ".join(f"{grid.cases[i].key}: {rows[i]['error']}" for i in failed[:5]),
            file=sys.stderr,
        )
        status = EXIT_CASES_FAILED
    return status, combined, report, rows


def described(source, kind: str, grid) -> dict:
    """Provenance of a combined result: what it is and the config it started from."""
    import tomli_w

    from camchain.provenance import provenance

    what = ", ".join(a.path for a in grid.axes) or "crank speed"
    return provenance(f"camchain {kind} of {source.label} over {what}", tomli_w.dumps(source.data))


def summary_lines(grid, rows: dict) -> list[str]:
    names = [a.name for a in grid.axes]
    head = ["case", *names, "rpm", "status", "peak/link N", "RMS N", "static max N"]
    lines = ["  ".join(f"{h:>12}" for h in head)]
    for case in grid.cases:
        r = rows.get(case.index, {})
        cells = [case.key, *case.labels, f"{case.rpm:g}", r.get("status", "missing")]
        for key in ("tension_peak_per_link [N]", "tension_rms_all [N]", "static_tension_max [N]"):
            value = r.get(key)
            cells.append("" if value is None else f"{value:.1f}")
        lines.append("  ".join(f"{c:>12}" for c in cells))
    return lines


def run(args) -> int:
    from camchain.report.staging import staged_folder
    from camchain.studies.sweep_plots import sweep_plots

    grid, source, revs = start(args, args.rpm, args.vary)
    status, combined, report, rows = execute(args, grid, source, revs, "sweep")
    out = Path(args.out)
    if combined is not None:
        from camchain.drive.results import save

        combined.attrs.update(described(source, "sweep", grid))
        with staged_folder(out / RESULT) as scratch:
            save(combined, scratch / "sweep.nc")
            shutil.copyfile(out / "table.csv", scratch / "table.csv")
            sweep_plots(combined, scratch)
        print(f"wrote {out / RESULT}: sweep.nc, table.csv and plots", file=sys.stderr)
    if args.json:
        json.dump(
            {
                "out": str(out),
                "cases": len(grid.cases),
                "ran": [grid.cases[i].key for i in report.ran],
                "skipped": [grid.cases[i].key for i in report.skipped],
                "failed": [grid.cases[i].key for i in report.failed],
                "lost": [grid.cases[i].key for i in report.lost],
                "wall_time_s": report.wall_time,
                "rows": [rows[i] for i in sorted(rows)],
            },
            sys.stdout,
        )
        sys.stdout.write("\n")
    else:
        print("\n".join(summary_lines(grid, rows)))
    return status


def add_run_arguments(p: argparse.ArgumentParser, out_default: str) -> None:
    """Arguments a sweep and a run-up share."""
    p.add_argument("config", help=CONFIG_HELP + " with a [drive]")
    p.add_argument(
        "--revs",
        type=revolutions,
        default=None,
        help="crank revolutions recorded per case after settling (default: config)",
    )
    p.add_argument(
        "--workers",
        type=_workers,
        default=None,
        help="local worker processes (default: the cores of this machine)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDR",
        help="run on the Dask cluster of this scheduler, e.g. tcp://10.0.0.5:8786",
    )
    p.add_argument(
        "--out",
        default=out_default,
        help=f"sweep folder (cases, table, result/); a rerun with the same folder resumes "
        f"(default {out_default})",
    )
    p.add_argument("--json", action="store_true", help="print what ran and the table as JSON")
    add_size_limit(p, "--max-steps", MAX_STEPS, "time steps of a case")


#: Crank revolutions per case at most (a typo such as 1e6 is refused before work).
MAX_REVS = 10_000.0


def revolutions(text: str) -> float:
    value = positive("crank revolutions")(text)
    if value > MAX_REVS:
        raise argparse.ArgumentTypeError(f"{text!r}: at most {MAX_REVS:g} revolutions per case")
    return value


def _workers(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if not 1 <= n <= 256:
        raise argparse.ArgumentTypeError(f"--workers {text!r}: need a whole number 1..256")
    return n


def register(sub) -> None:
    p = sub.add_parser(
        "sweep",
        help="design study: runs over config changes and speeds, local or on Dask",
        description="Run the full factorial of --vary values times the speeds. PATH is a "
        "config path (drive.tensioners[0].installed_extension, drive.tensioners[0].springs[0]); "
        "VALUES a list with a unit ('-2,-1,0,1,2 mm'), a range start:stop:count ('-4:4:9 mm') "
        "or on,off for a removable part. Each finished case is written at once; a rerun with "
        "the same --out resumes.",
    )
    add_run_arguments(p, "sweep-out")
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="PATH=VALUES",
        help="a swept config value; repeat for more dimensions",
    )
    p.add_argument("--rpm", type=rpm_list, default=None, help="crank speeds, e.g. 1000,6000")
    p.set_defaults(func=run, out_container=True)
