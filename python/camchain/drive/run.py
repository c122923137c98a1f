"""Run a compiled drive: static pre-load, start at running speed, integrate,
record; progress on stderr."""

from __future__ import annotations

import math
import sys
import time as wallclock
import warnings

import xarray as xr

from camchain._core import Simulation
from camchain.config.base import ConfigError
from camchain.drive.compile import DriveModel
from camchain.drive.equilibrium import RELAX_RATE, RELAX_SPEED_TOL, RELAX_TIME
from camchain.drive.results import coordinates, field_variables, to_dataset

#: Progress line on stderr at most this often [s of wall time]; steps per chunk.
PROGRESS_INTERVAL = 1.0
CHUNK_STEPS = 20000


class DriveDiverged(RuntimeWarning):
    """A run stopped early; its Dataset holds what was computed."""


def build(model: DriveModel, rpm: float | None = None, dt: float | None = None, safety=None):
    """The core simulation of `model` at `rpm` (crank, default from the config)."""
    run = model.config.run
    omega = run.crank_speed if rpm is None else rpm * 2 * math.pi / 60
    return Simulation(
        model.spec_json(crank_speed=omega),
        dt=dt if dt is not None else run.dt,
        safety=safety if safety is not None else run.step_safety,
    ), omega


def planned_steps(
    model: DriveModel,
    rpm: float | None = None,
    revs: float | None = None,
    t_end: float | None = None,
    dt: float | None = None,
) -> tuple[float, float]:
    """(time steps, step [s]) a run at `rpm` takes, its pre-load's relaxation
    included, from the step the core chooses (checked before a run starts)."""
    run = model.config.run
    sim, omega = build(model, rpm, dt)
    if t_end is None:
        revs = run.crank_revs if revs is None else revs
        t_end = run.settle_time + revs * 2 * math.pi / abs(omega)
    return (t_end + RELAX_TIME) / sim.dt, sim.dt


def preload(sim: Simulation, rate: float = RELAX_RATE) -> tuple[int, float, bool]:
    """Static pre-load by dynamic relaxation, drivers held. The assembly at
    rest (`camchain.drive.equilibrium`) takes no step; a wrap that is not
    (the static solve failed, or friction holds it elsewhere) is relaxed."""
    steps = int(RELAX_TIME / sim.dt)
    return sim.relax(rate, steps, RELAX_SPEED_TOL)


def rest_notes(model: DriveModel, plunger_x) -> list[str]:
    """The compile notes and where each plunger rests after the pre-load."""
    notes = list(model.notes)
    for t, x in zip(model.config.tensioners, plunger_x, strict=True):
        stop = ""
        if x <= 0:
            stop = " (on its inner stop: it no longer takes up slack)"
        elif x >= t.stroke:
            stop = " (on its outer stop: the chain is slack)"
        notes.append(
            f"tensioner '{t.name}' at rest: plunger at {x * 1e3:.2f} mm, free travel "
            f"{(t.stroke - x) * 1e3:.2f} mm{stop}"
        )
    return notes


def whole_steps(sim: Simulation, interval: float, model: DriveModel, rpm, dt, safety):
    """A step that divides the sample interval: the rule's step shortened to
    interval / ceil(interval / dt), so samples are exactly `interval` apart. A
    user step is kept and the interval becomes a whole number of it. Returns
    the simulation, the steps per sample and why the step is what it is."""
    if dt is not None or model.config.run.dt is not None:
        return sim, max(1, round(interval / sim.dt)), sim.dt_reason
    every = max(1, math.ceil(interval / sim.dt * (1 - 1e-12)))
    rule = sim.dt_reason
    sim, _ = build(model, rpm, interval / every, safety)
    return sim, every, f"{rule}; shortened to {sim.dt:.4e} s, the sample interval / {every}"


def static_preload(
    model: DriveModel, dt: float | None = None, rate: float = RELAX_RATE
) -> xr.Dataset:
    """Chain at rest under the tensioner and the static cam loads (thesis
    5.3.1): tension per joint, plunger position and force, guide forces. A
    hydraulic tensioner pushes with its springs and p_s A (the chamber at
    supply pressure, where valve and leak leave it at rest). A relaxation
    that diverged warns (DriveDiverged): its state is no rest state."""
    # Crank at rest: the step that evaluates the relaxed state releases the
    # drivers, and at running speed it would turn the crank under the chain.
    sim, _ = build(model, rpm=0.0, dt=dt)
    steps, speed, converged = preload(sim, rate)
    sim.run(1)
    state = sim.state()
    ds = xr.Dataset(
        field_variables(state),
        coords=coordinates(model),
        attrs={
            "relaxation_steps": steps,
            "max_link_speed": speed,
            "converged": int(converged),
            "dt": sim.dt,
            "status": sim.status,
            "diagnostic": sim.diagnostic or "",
            "notes": "; ".join(rest_notes(model, state["plunger_displacement"])),
        },
    )
    if sim.status != "running":
        warnings.warn(sim.diagnostic, DriveDiverged, stacklevel=2)
    return ds


def simulate(
    model: DriveModel,
    t_end: float | None = None,
    crank_revs: float | None = None,
    rpm: float | None = None,
    dt: float | None = None,
    safety: float | None = None,
    settle_time: float | None = None,
    sample_interval: float | None = None,
    progress: bool = True,
    relax: bool = True,
) -> xr.Dataset:
    """Simulate the drive; record from `settle_time` to `t_end` [s], or for
    `crank_revs` crank revolutions after settling. Returns an xarray Dataset;
    a diverged run warns (DriveDiverged) and returns what it computed.

    The run starts from the static pre-load (the assembly at rest, or a
    dynamic relaxation with the crank held if it is not) with every body at
    the velocity of the chain running at the crank speed, so it begins
    without a start-up shock. A hydraulic chamber still leaves its supply
    pressure over the first milliseconds (the plunger moves about 0.3 mm), so
    the first turns are not yet the running state: record after settling.

    Step: `dt` if given, else `safety` (default ``run.step_safety`` = 1.0)
    times the stability limit of velocity Verlet, 2 / omega_max less with
    damping (the bushings' and the contacts' ceiling), with
    omega_max^2 = (4 k_bushing + 2 k_contact) / m_pin from the stiffest
    elements (m_pin: link mass seen at a pin, 1/m_pin = 1/m + (p/2)^2 / I),
    but never above 1 / omega_c, omega_c^2 = 2 k_contact / m_pin (a pin on its
    contacts resolved in 2 pi steps, whatever the bushing);
    ``attrs["dt_rule"]`` says which. Forces in the Dataset are means over each
    sample interval, states are sampled at its end."""
    run = model.config.run
    sim, omega = build(model, rpm, dt, safety)
    settle = run.settle_time if settle_time is None else settle_time
    if t_end is None:
        revs = run.crank_revs if crank_revs is None else crank_revs
        if omega == 0:
            raise ValueError("crank_revs needs a non-zero crank speed; give t_end")
        t_end = settle + revs * 2 * math.pi / abs(omega)
    if not t_end > settle:
        raise ConfigError(
            f"t_end = {t_end:g} s (--time) must exceed the settle time {settle:g} s "
            "(run.settle_time), after which the results are recorded"
        )
    interval = run.sample_interval if sample_interval is None else sample_interval
    sim, every, dt_rule = whole_steps(sim, interval, model, rpm, dt, safety)
    if t_end - settle < every * sim.dt:
        # Nothing would be recorded, and every figure of the summary is of no samples.
        raise ConfigError(
            f"the run records {t_end - settle:.3g} s after settling, less than one sample "
            f"interval ({every * sim.dt:.3g} s); give more --revs or a longer --time"
        )
    relaxed = preload(sim) if relax else (0, 0.0, True)
    if not relaxed[2] and sim.status == "running":  # a divergence reports itself
        print(
            f"drive: warning: the static pre-load did not converge in {relaxed[0]} steps "
            f"(largest link speed {relaxed[1]:.3g} m/s, wanted < {RELAX_SPEED_TOL:g} m/s); "
            "the run starts from that state",
            file=sys.stderr,
        )
    rest = sim.state()
    if not run.ramp_time:  # a ramp starts from rest
        sim.set_belt_velocity()
    sim.set_recording(every, settle)
    total = math.ceil(t_end / sim.dt)
    chunk = max(1, min(total, CHUNK_STEPS))
    start, start_cpu = wallclock.perf_counter(), wallclock.thread_time()
    last_report = start
    done = 0
    while done < total:
        n = min(chunk, total - done)
        taken = sim.run(n)
        done += taken
        if taken < n:
            break
        now = wallclock.perf_counter()
        if progress and now - last_report >= PROGRESS_INTERVAL:
            last_report = now
            print(
                f"\rdrive: t = {sim.time:.4f} / {t_end:.4f} s ({100 * done / total:.0f} %), "
                f"real-time factor {sim.time / (now - start):.3f}",
                end="",
                file=sys.stderr,
                flush=True,
            )
    wall = wallclock.perf_counter() - start
    cpu = wallclock.thread_time() - start_cpu
    if progress and last_report > start:
        print(file=sys.stderr)
    attrs = {
        "crank_speed_rpm": omega * 60 / (2 * math.pi),
        "dt": sim.dt,
        "dt_rule": dt_rule,
        "sample_every_steps": every,
        "sample_interval": every * sim.dt,
        "settle_time": settle,
        "t_end": t_end,
        "status": sim.status,
        "diagnostic": sim.diagnostic or "",
        "preload_steps": relaxed[0],
        "preload_converged": int(relaxed[2]),
        "wall_time_s": wall,
        "cpu_time_s": cpu,  # this thread's: the core steps on it, the GIL released
        "steps": sim.steps,
        "n_links": model.n_links,
        "notes": "; ".join(rest_notes(model, rest["plunger_displacement"])),
    }
    ds = to_dataset(sim.records(), model, attrs, reference_angle=rest["sprocket_angle"])
    if sim.status != "running":
        warnings.warn(sim.diagnostic, DriveDiverged, stacklevel=2)
    return ds
