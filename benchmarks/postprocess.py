"""What a run costs besides the solver: the tw550 engine drive at 6000 rpm,
the core's stepping against the Python that turns its records into results
(the Dataset, the joint regions, the summary and the thesis span figures),
all on this thread's CPU clock. Not a test: nothing is asserted. Pin it to a
core (``taskset -c 1``); the last line is ``postprocess_to_solver_cpu=X``,
the post-processing CPU over the stepping CPU of the same run.

    taskset -c 1 .venv/bin/python benchmarks/postprocess.py [crank_revs]
"""

from __future__ import annotations

import sys
import time

import camchain
from camchain.drive import compile_engine_drive, simulate
from camchain.drive.headline import span_figures
from camchain.drive.results import summary


def main(revs: float = 10.0) -> None:
    model = compile_engine_drive(camchain.load("tw550"))
    simulate(model, rpm=6000.0, crank_revs=0.5, progress=False)  # lazy imports, caches
    start = time.thread_time()
    ds = simulate(model, rpm=6000.0, crank_revs=revs, progress=False)
    run = time.thread_time() - start
    stepping = ds.attrs["cpu_time_s"]
    phases = {"simulate, besides stepping": run - stepping}
    for name, figures in (("summary", summary), ("span_figures", span_figures)):
        start = time.thread_time()
        figures(ds, model)
        phases[name] = time.thread_time() - start
    samples = ds.sizes["time"]
    print(f"samples={samples} joints={ds.sizes['joint']} stepping={stepping:.3f} s")
    for name, cpu in phases.items():
        print(f"{name}: {cpu:.3f} s, {cpu / samples * 1e6:.1f} us per sample")
    print(f"postprocess_to_solver_cpu={sum(phases.values()) / stepping:.3f}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 10.0)
