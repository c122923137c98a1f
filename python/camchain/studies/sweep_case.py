"""One case of a sweep, as a worker runs it: the case's config rebuilt through
the schema, the drive compiled, its static pre-load, the run, and the run
reduced to what a study compares (statistics per chain region, the static
state, gauge signals and their order spectra)."""

from __future__ import annotations

import math
import os
import socket
import time
import traceback
import warnings
from dataclasses import dataclass

import numpy as np
import xarray as xr

from camchain.studies.sweep_grid import Axis, Case, Source, case_config

#: Highest crank order kept in the spectra (the tw550 mesh order is 24).
MAX_ORDER = 60.0
#: The recorded turns are cut into this many windows of whole turns; a figure
#: per window gives its spread (impact-driven peaks differ from turn to turn).
WINDOWS = 4


@dataclass(frozen=True)
class CaseJob:
    source: Source
    axes: tuple[Axis, ...]
    case: Case
    revs: float
    max_order: float = MAX_ORDER
    #: Time steps a case may take (--max-steps), checked with its drive.
    max_steps: float = math.inf


@dataclass
class CaseOutcome:
    index: int
    status: str  # "ok", "failed" or "diverged"
    error: str
    result: xr.Dataset | None
    wall_time: float
    cpu_time: float
    worker: str = ""


def compile_case(job: CaseJob):
    """The compiled drive of a case (ConfigError names the case and field)."""
    from camchain.config.base import ConfigError, check_size
    from camchain.drive import compile_engine_drive
    from camchain.drive.run import planned_steps
    from camchain.engine import compile_engine

    cfg = case_config(job.source.data, list(job.axes), job.case, job.source.label)
    label = f"{job.source.label}: sweep case {job.case.index} ({job.case.title})"
    try:
        model = compile_engine_drive(compile_engine(cfg, job.source.base, label))
    except ConfigError as exc:
        raise ConfigError(f"{label}: {exc}") from None
    steps, dt = planned_steps(model, job.case.rpm, job.revs)
    check_size(
        f"{label}: time steps of the run (step {dt:.3g} s)", steps, job.max_steps, "--max-steps N"
    )
    return model


def run_case(job: CaseJob) -> CaseOutcome:
    """Run one case; any failure is caught and returned with its message."""
    from camchain.drive import DriveDiverged, simulate, static_preload

    wall, cpu = time.perf_counter(), time.process_time()
    status, error, result = "ok", "", None
    try:
        model = compile_case(job)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", DriveDiverged)
            # A diverged pre-load is no rest state: the case is diverged.
            static = static_preload(model)
            ds = simulate(model, crank_revs=job.revs, rpm=job.case.rpm, progress=False)
        diverged = [w for w in caught if issubclass(w.category, DriveDiverged)]
        if diverged:
            status, error = "diverged", str(diverged[0].message)
        else:
            result = reduce_run(ds, model, static, job.max_order)
    except Exception as exc:  # recorded with the case; the sweep goes on
        status = "failed"
        error = f"{type(exc).__name__}: {exc}".strip()
        if not error:
            error = traceback.format_exc(limit=1)
    return CaseOutcome(
        job.case.index,
        status,
        error,
        result,
        time.perf_counter() - wall,
        time.process_time() - cpu,
        f"{socket.gethostname()}:{os.getpid()}",
    )


def _var(dims, data, units: str, long_name: str) -> xr.Variable:
    return xr.Variable(
        dims, np.asarray(data, dtype=float), {"units": units, "long_name": long_name}
    )


def step_variable(dt: float) -> xr.Variable:
    """A case's integration step (its run's attrs["dt"])."""
    return _var((), dt, "s", "integration step taken")


def span_gauges(ds: xr.Dataset, model) -> dict[str, tuple[float, float]]:
    """A strain-gauge point in the middle of each span (between two sprockets),
    taken from the first sample."""
    from camchain.drive.results import joint_positions, regions

    first = ds.isel(time=[0])
    where = regions(first, model)[0]
    jx, jy = joint_positions(first)
    n = len(where)
    gauges = {}
    for name in dict.fromkeys(where):
        if "->" not in name:
            continue
        inside = where == name
        # Joints of the span in travel order, from the one after a joint outside it.
        start = next(j for j in range(n) if inside[j] and not inside[j - 1])
        run = [j % n for j in range(start, start + n) if inside[j % n]]
        middle = run[len(run) // 2]
        gauges[name] = (float(jx[0, middle]), float(jy[0, middle]))
    return gauges


def window_figures(tension: np.ndarray, crank: np.ndarray) -> dict[str, xr.Variable]:
    """RMS and mean per-joint peak tension in each window of whole crank turns."""
    from camchain.studies.orders import TURN, whole_turns

    turns = whole_turns(crank)
    count = min(WINDOWS, turns)
    per = turns // count
    edges = crank[-1] - TURN * per * np.arange(count, -1, -1)
    cuts = np.searchsorted(crank, edges)
    cuts[-1] = len(crank)
    parts = [tension[a:b] for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
    return {
        "window_tension_rms": _var(
            ("window",),
            [np.sqrt(np.mean(p**2)) for p in parts],
            "N",
            f"RMS chain tension over each window of {per} crank turns",
        ),
        "window_tension_peak_per_link": _var(
            ("window",),
            [p.max(axis=0).mean() for p in parts],
            "N",
            f"each joint's peak over a window of {per} crank turns, averaged over the joints",
        ),
    }


def reduce_run(ds: xr.Dataset, model, static: xr.Dataset, max_order: float = MAX_ORDER):
    """What a study keeps of one run (SI, with units)."""
    from camchain.drive import summary, tension_at
    from camchain.drive.results import regions
    from camchain.studies.orders import order_spectrum

    stats = summary(ds, model)
    names = [k.removeprefix("tension_rms_") for k in stats if k.startswith("tension_rms_")]
    at_rest = regions(static.expand_dims(time=[0.0]), model)[0]
    rest = static["tension"].values
    static_mean = [rest[at_rest == r].mean() if np.any(at_rest == r) else np.nan for r in names]
    free = [s for i, s in enumerate(model.sprocket_names) if i != model.driver_index]
    k0 = model.driver_index
    sense = model.config.sense
    crank = sense * (ds["sprocket_angle"].values[:, k0] - model.wrap.sprocket_angle[k0])
    gauges = span_gauges(ds, model)
    spans = list(gauges)
    span_tension = np.stack([tension_at(ds, gauges[s]).values for s in spans], axis=1)
    channels = {
        "span_tension": (("span",), span_tension, "N", "chain tension at the middle of the span"),
        "plunger_force": (
            ("tensioner",),
            ds["plunger_force"].values,
            "N",
            "force of the plunger on the pad",
        ),
        "sprocket_speed": (
            ("cam",),
            ds["sprocket_speed"].sel(sprocket=free).values,
            "rad/s",
            "cam sprocket speed",
        ),
        "timing_error": (
            ("cam",),
            ds["timing_error"].sel(sprocket=free).values,
            "rad",
            "cam timing error (lead over the ideal tooth ratio)",
        ),
    }
    data = {
        # Per case: a swept stiffness, damping or mass moves the step rule's step.
        "time_step": step_variable(ds.attrs["dt"]),
        "tension_peak": _var(
            ("region",),
            [stats[f"tension_peak_{r}"] for r in names],
            "N",
            "peak chain tension",
        ),
        "tension_rms": _var(
            ("region",), [stats[f"tension_rms_{r}"] for r in names], "N", "RMS chain tension"
        ),
        "tension_rms_all": _var((), stats["tension_rms"], "N", "RMS chain tension, all joints"),
        "tension_peak_per_link": _var(
            (),
            stats["tension_peak_per_link"],
            "N",
            "each joint's peak over the run, averaged over the joints",
        ),
        "static_tension": _var(
            ("region",), static_mean, "N", "chain tension at rest (mean over the region)"
        ),
        "static_tension_max": _var((), rest.max(), "N", "largest chain tension at rest"),
        "static_plunger_force": _var(
            ("tensioner",), static["plunger_force"].values, "N", "plunger force at rest"
        ),
        "plunger_force_max": _var(
            ("tensioner",), ds["plunger_force"].max("time").values, "N", "largest plunger force"
        ),
        "plunger_travel": _var(
            ("tensioner",),
            (
                ds["plunger_displacement"].max("time") - ds["plunger_displacement"].min("time")
            ).values,
            "m",
            "plunger travel range",
        ),
        "guide_force_max": _var(
            ("guide",), ds["guide_force"].max("time").values, "N", "largest chain force on guide"
        ),
        "speed_fluctuation": _var(
            ("cam",),
            [float(np.ptp(v)) for v in channels["sprocket_speed"][1].T],
            "rad/s",
            "cam sprocket speed range (max - min)",
        ),
        "timing_error_range": _var(
            ("cam",),
            [float(np.ptp(v)) for v in channels["timing_error"][1].T],
            "rad",
            "cam timing error range (max - min)",
        ),
        "span_tension_mean": _var(
            ("span",), span_tension.mean(axis=0), "N", "mean chain tension at the span middle"
        ),
        "crank_angle": _var(("time",), crank, "rad", "crank angle turned since the start"),
    }
    data.update(window_figures(ds["tension"].values, crank))
    orders = order_spectrum(crank, span_tension[:, 0], max_order=max_order)[0]
    for name, (dims, values, units, long_name) in channels.items():
        data[name] = _var(("time", *dims), values, units, long_name)
        spectra = []
        for column in np.asarray(values).T:
            spectra.append(order_spectrum(crank, column, max_order=max_order)[1])
        data[f"order_{name}"] = _var(
            (*dims, "order"),
            np.asarray(spectra).reshape(len(spectra), len(orders)),
            units,
            f"order amplitude of the {long_name}",
        )
    coords = {
        "region": ("region", names),
        "span": ("span", spans),
        "tensioner": ("tensioner", model.tensioner_names),
        "guide": ("guide", model.guide_names),
        "cam": ("cam", free),
        "order": xr.Variable(("order",), orders, {"units": "1", "long_name": "crank order"}),
        "time": ds["time"].variable,
    }
    return xr.Dataset(
        data,
        coords=coords,
        attrs={
            "dt": ds.attrs["dt"],
            "dt_rule": ds.attrs["dt_rule"],
            "settle_time": ds.attrs["settle_time"],
            "t_end": ds.attrs["t_end"],
        },
    )
