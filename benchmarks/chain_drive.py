"""Chain-drive speed: the tw550 timing drive (DESIGN.md 7.2), 132-link silent
chain on a 24-tooth crank at 6000 rpm and two 48-tooth cam sprockets.

Prints the step and its rule, link-steps per second, and as the last line
``real_time_factor=X`` (simulated seconds per wall second, one core, at the
default step, which DESIGN.md 8 / tests/test_drive_physics.py check for
convergence). Not a test: nothing is asserted.

    .venv/bin/python benchmarks/chain_drive.py [simulated_seconds]
"""

from __future__ import annotations

import sys
import time

from camchain.drive import compile_drive
from camchain.drive.cases import tw550_drive
from camchain.drive.run import build, preload


def main(simulated: float = 0.1) -> None:
    model = compile_drive(tw550_drive())
    sim, _ = build(model, rpm=6000.0)
    preload(sim)
    sim.set_belt_velocity()
    sim.set_recording(max(1, round(2e-5 / sim.dt)), 0.0)
    steps = round(simulated / sim.dt)
    start = time.perf_counter()
    done = sim.run(steps)
    wall = time.perf_counter() - start
    if sim.status != "running":
        print(sim.diagnostic, file=sys.stderr)
    link_steps = done * model.n_links
    print(f"links={model.n_links} steps={done} dt={sim.dt:.4e} s ({sim.dt_reason})")
    print(f"simulated={done * sim.dt:.4f} s wall={wall:.3f} s")
    print(f"link_steps_per_second={link_steps / wall:.4e}")
    print(f"real_time_factor={done * sim.dt / wall:.3f}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 0.1)
