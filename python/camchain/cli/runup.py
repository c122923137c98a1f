"""`camchain runup`: a ladder of steady crank speeds (a sweep, run in
parallel), order analysis of chain tension, tensioner force, cam speed and
timing error, Campbell diagram and order cuts with the natural frequencies
of the drive at rest."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from camchain.cli.arguments import parse_rpm_range, positive
from camchain.cli.sweep import RESULT, add_run_arguments, described, execute, start

#: Speeds in a ladder at most (a typo such as --step 1 is refused).
MAX_SPEEDS = 400


def order_list(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        values = []
    if not values or any(not v > 0 for v in values):
        raise argparse.ArgumentTypeError(f"--orders {text!r}: expected orders > 0, e.g. 1,2,24")
    return values


def ladder(low: float, high: float, step: float) -> list[float]:
    from camchain.config.base import ConfigError

    count = int(np.floor((high - low) / step + 1e-9)) + 1
    if count > MAX_SPEEDS:
        raise ConfigError(
            f"--rpm {low:g}:{high:g} --step {step:g}: {count} speeds; at most {MAX_SPEEDS}"
        )
    speeds = [low + i * step for i in range(count)]
    if high - speeds[-1] > 1e-9 * high:
        speeds.append(high)
    return speeds


def default_orders(model) -> list[float]:
    """Cam orders (half orders of the crank on a four-stroke), low crank
    orders and the tooth-mesh order (teeth of the driver)."""
    mesh = float(model.config.sprockets[model.driver_index].teeth)
    return [0.5, 1.0, 1.5, 2.0, 3.0, 4.0, mesh]


def run(args) -> int:
    from camchain.drive.results import save
    from camchain.report.staging import staged_folder
    from camchain.studies.orders_plots import campbell_plot, crossings, order_cut_plot, speed_plot
    from camchain.studies.sweep_case import CaseJob, compile_case

    speeds = ladder(*parse_rpm_range(args.rpm, "--rpm"), args.step)
    grid, source, revs = start(args, speeds, [])
    model = compile_case(CaseJob(source, (), grid.cases[0], revs, max_steps=args.max_steps))
    orders = args.orders or default_orders(model)
    modes = natural_frequencies(model, args.modes)
    status, combined, report, rows = execute(args, grid, source, revs, "runup")
    out = Path(args.out)
    found = []
    if combined is not None:
        combined["natural_frequency"] = ("mode", np.asarray(modes, dtype=float))
        combined["natural_frequency"].attrs = {
            "units": "Hz",
            "long_name": "natural frequency of the drive linearised at rest",
        }
        combined.attrs.update(described(source, "run-up", grid))
        found = resonances(combined, orders, modes)
        with staged_folder(out / RESULT) as scratch:
            save(combined, scratch / "runup.nc")
            campbell_plot(combined, scratch / "campbell.png", orders, modes)
            # The cam orders and the lowest modes, without the mesh order's range.
            low = [k for k in orders if k < max(orders)] or orders
            f_low = 1.2 * max(max(low) * speeds[-1] / 60, *modes[:1])
            campbell_plot(combined, scratch / "campbell_low.png", low, modes, f_max=f_low)
            order_cut_plot(combined, scratch / "order_cuts.png", orders, modes)
            speed_plot(combined, scratch / "tension_vs_rpm.png", orders, modes)
        print(
            f"wrote {out / RESULT}: runup.nc, campbell.png, campbell_low.png, order_cuts.png, "
            "tension_vs_rpm.png",
            file=sys.stderr,
        )
    result = {
        "out": str(out),
        "speeds_rpm": speeds,
        "orders": orders,
        "natural_frequencies_hz": modes,
        "crossings": [
            {"order": k, "frequency_hz": f, "rpm": n}
            for k, f, n in crossings(orders, modes, (speeds[0], speeds[-1]))
        ],
        "resonances": found,
        "ran": len(report.ran),
        "skipped": len(report.skipped),
    }
    if args.json:
        json.dump(result, sys.stdout)
        sys.stdout.write("\n")
    else:
        print(f"natural frequencies at rest [Hz]: {', '.join(f'{f:.1f}' for f in modes)}")
        for r in found:
            print(
                f"{r['signal']:<28} order {r['order']:>5g}: largest {r['amplitude']:.4g} "
                f"{r['unit']} at {r['rpm']:.0f} rpm ({r['frequency_hz']:.0f} Hz)"
                + (f", near mode {r['mode_hz']:.1f} Hz" if r.get("mode_hz") else "")
            )
    return status


def natural_frequencies(model, count: int) -> list[float]:
    """The lowest `count` natural frequencies of the drive at rest [Hz]."""
    if count == 0:
        return []
    from camchain.studies.modes import drive_modes

    print("runup: linearising the drive at rest for its natural frequencies", file=sys.stderr)
    return [float(f) for f in drive_modes(model, count).frequency]


def mode_count(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = -1
    if not 0 <= n <= 100:
        raise argparse.ArgumentTypeError(f"--modes {text!r}: need a whole number 0..100")
    return n


def resonances(ds, orders, modes) -> list[dict]:
    """Per signal and order: the speed of the largest amplitude, and the
    natural frequency it is near (within 10 %), if any."""
    from camchain.studies.orders_plots import channels

    out = []
    rpm = ds["rpm"].values
    for name, dim, label, member, scale, unit in channels(ds):
        for k in orders:
            amp = ds[name].sel({dim: member}).sel(order=k, method="nearest").values * scale
            if not np.any(np.isfinite(amp)):
                continue
            i = int(np.nanargmax(amp))
            f = k * rpm[i] / 60
            near = [m for m in modes if abs(m - f) <= 0.1 * m]
            out.append(
                {
                    "signal": label,
                    "order": k,
                    "rpm": float(rpm[i]),
                    "frequency_hz": float(f),
                    "amplitude": float(amp[i]),
                    "unit": unit,
                    "mode_hz": float(min(near, key=lambda m: abs(m - f))) if near else None,
                }
            )
    return out


def register(sub) -> None:
    p = sub.add_parser(
        "runup",
        help="run-up over a speed range: order analysis, Campbell diagram, order cuts",
        description="Simulate a ladder of steady crank speeds (in parallel, resumable like "
        "sweep), analyse chain tension per span, tensioner force, cam speed and timing error "
        "in orders of crank speed, and draw the Campbell diagram with the drive's natural "
        "frequencies at rest and the order cuts.",
    )
    add_run_arguments(p, "runup-out")
    p.add_argument("--rpm", required=True, help="crank speed range N1:N2, e.g. 1000:8000")
    p.add_argument(
        "--step", type=positive("rpm"), default=250.0, help="speed step in rpm (default 250)"
    )
    p.add_argument(
        "--orders",
        type=order_list,
        default=None,
        help="orders for the cuts and lines (default 0.5,1,1.5,2,3,4 and the mesh order)",
    )
    p.add_argument(
        "--modes",
        type=mode_count,
        default=8,
        help="natural frequencies of the drive linearised at rest to draw (default 8, 0: none)",
    )
    p.set_defaults(func=run, out_container=True)
