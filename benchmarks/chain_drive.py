"""Chain-drive speed: the tw550 timing drive (DESIGN.md 7.2), 132-link silent
chain on a 24-tooth crank at 6000 rpm and two 48-tooth cam sprockets.

Prints the step and its rule, link-steps per second, and as the last line
``real_time_factor=X`` (simulated seconds per wall second, one core, at the
default step). With ``--convergence`` it first reruns at half the step and
prints how much the peak and RMS tension move. Not a test: nothing is asserted.

    .venv/bin/python benchmarks/chain_drive.py [simulated_seconds] [--convergence]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from camchain.drive import compile_drive
from camchain.drive.cases import tw550_drive
from camchain.drive.run import build, preload


def run(model, simulated: float, safety: float | None = None):
    sim, _ = build(model, rpm=6000.0, safety=safety)
    preload(sim)
    sim.set_belt_velocity()
    sim.set_recording(max(1, round(2e-5 / sim.dt)), 0.01)
    steps = round(simulated / sim.dt)
    start = time.perf_counter()
    done = sim.run(steps)
    wall = time.perf_counter() - start
    if sim.status != "running":
        print(sim.diagnostic, file=sys.stderr)
    return sim, done, wall


def tension_figures(sim) -> tuple[float, float, float]:
    t = sim.records()["tension"]
    return float(t.max()), float(t.max(axis=0).mean()), float(np.sqrt(np.mean(t**2)))


def main(simulated: float = 0.1, convergence: bool = False) -> None:
    model = compile_drive(tw550_drive())
    if convergence:
        base = model.config.run.step_safety
        rows = []
        for safety in (base, base / 2):
            sim, _, _ = run(model, simulated, safety)
            rows.append((sim.dt, *tension_figures(sim)))
        for (dt, *a), (dt2, *b) in [(rows[0], rows[1])]:
            names = ("peak", "peak per link", "RMS")
            change = ", ".join(
                f"{n} {x:.1f} -> {y:.1f} N ({100 * (y - x) / x:+.2f} %)"
                for n, x, y in zip(names, a, b, strict=True)
            )
            print(f"dt {dt:.4e} -> {dt2:.4e} s: {change}")
    sim, done, wall = run(model, simulated)
    link_steps = done * model.n_links
    print(f"links={model.n_links} steps={done} dt={sim.dt:.4e} s ({sim.dt_reason})")
    print(f"simulated={done * sim.dt:.4f} s wall={wall:.3f} s")
    print(f"link_steps_per_second={link_steps / wall:.4e}")
    print(f"real_time_factor={done * sim.dt / wall:.3f}")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(float(args[0]) if args else 0.1, "--convergence" in sys.argv)
