"""Chain-drive speed: the tw550 timing drive (DESIGN.md 7.2), 132-link silent
chain on a 24-tooth crank at 6000 rpm and two 48-tooth cam sprockets, at the
default step; then the cost per step against the link count on two-sprocket
drives.

Times are the run's own thread CPU time (the core runs on the calling
thread, the GIL released), not wall time, which swings with the load of a
shared machine; the wall figure is printed beside it. Pin it to a core for
steady figures (``taskset -c 1``). The run is timed in chunks of 1000
steps and the figures per step are the median chunk's: on a shared machine
a busy neighbour on the sibling hyperthread slows some chunks by up to 2x
in CPU time too, and the median leaves them out (the whole run's CPU
figure is printed beside it). The last line is ``real_time_factor=X``:
simulated seconds per CPU second. Not a test: nothing is asserted.

    taskset -c 1 .venv/bin/python benchmarks/chain_drive.py [simulated_seconds] [--links]
"""

from __future__ import annotations

import statistics
import sys
import time

from camchain.drive import compile_drive
from camchain.drive.cases import tw550_drive, two_sprocket_drive
from camchain.drive.run import build, preload

CHUNK = 1000  # steps per timed chunk


def timed_run(model, simulated: float, rpm: float):
    """(sim, steps, thread CPU seconds, wall seconds, median chunk's thread
    CPU seconds per step) of `simulated` seconds from the pre-loaded state
    at belt speed."""
    sim, _ = build(model, rpm=rpm)
    preload(sim)
    sim.set_belt_velocity()
    sim.set_recording(max(1, round(2e-5 / sim.dt)), 0.0)
    steps = round(simulated / sim.dt)
    per_step = []
    done = 0
    cpu, wall = time.thread_time(), time.perf_counter()
    while done < steps:
        want = min(CHUNK, steps - done)
        start = time.thread_time()
        got = sim.run(want)
        if got:
            per_step.append((time.thread_time() - start) / got)
        done += got
        if got < want:
            break
    cpu, wall = time.thread_time() - cpu, time.perf_counter() - wall
    if sim.status != "running":
        print(sim.diagnostic, file=sys.stderr)
    return sim, done, cpu, wall, statistics.median(per_step)


def cost_per_link(simulated: float = 0.01) -> None:
    """ns per step against link count: a fixed cost plus one per link."""
    for links in (60, 132, 264, 528, 1056):
        model = compile_drive(two_sprocket_drive(links=links, load_torque="5 N m"))
        _, _, _, _, step = timed_run(model, simulated, 3000.0)
        print(
            f"two-sprocket links={links}: {step * 1e9:.0f} ns per step, "
            f"{step * 1e9 / links:.1f} ns per link-step"
        )


def main(simulated: float = 0.05, links: bool = False) -> None:
    if links:
        cost_per_link()
    model = compile_drive(tw550_drive())
    sim, done, cpu, wall, step = timed_run(model, simulated, 6000.0)
    print(f"links={model.n_links} steps={done} dt={sim.dt:.4e} s ({sim.dt_reason})")
    print(f"simulated={done * sim.dt:.4f} s cpu={cpu:.3f} s wall={wall:.3f} s")
    print(f"wall_real_time_factor={done * sim.dt / wall:.3f}")
    print(f"whole_run_cpu_real_time_factor={done * sim.dt / cpu:.3f}")
    print(f"ns_per_link_step={step * 1e9 / model.n_links:.2f}")
    print(f"real_time_factor={sim.dt / step:.3f}")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(float(args[0]) if args else 0.05, "--links" in sys.argv)
