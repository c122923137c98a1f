"""Cost of the static pre-load, before and after the assembly at rest, in one run.

Before: the taut geometric wrap (``compile_drive(..., at_rest=False)``) and the
dynamic relaxation of every run. After: the static solve of the compile
(`camchain.drive.equilibrium`: a short relaxation, then Newton's method), and
the pre-load of each run, which finds the chain at rest. Per drive: relaxation
steps and thread CPU seconds, and the rest figures both ways (span tensions,
plunger, guide forces). Not a test: nothing is asserted. Pin it to a core
(``taskset -c 1``); the last line is ``preload_cpu_ratio=X``, the CPU of the
after pipeline over the before one, summed over every drive and speed.

    taskset -c 1 .venv/bin/python benchmarks/preload.py
"""

from __future__ import annotations

import time
import tomllib
from pathlib import Path

from camchain._core import Simulation
from camchain.config.drive import load_drive
from camchain.drive import compile_drive, static_preload
from camchain.drive.cases import tw550_drive, tw550_drive_data, two_sprocket_drive
from camchain.drive.equilibrium import rest_state
from camchain.drive.headline import static_figures
from camchain.drive.run import build, preload
from camchain.engine import compile_engine, parse_config, read_config_text
from camchain.valvetrain.analysis import cam_load_tables

ROLLER = Path(__file__).resolve().parents[1] / "examples" / "roller_chain_drive.toml"


def drives():
    """(name, config, cam loads, crank speeds [rpm])."""
    yield "tw550 drive (cam friction)", tw550_drive(), None, (1000.0, 6000.0)
    spring = tw550_drive_data()
    spring["tensioners"][0]["kind"] = "spring"
    yield "tw550 drive, spring tensioner", load_drive(spring, "spring"), None, (1000.0,)
    engine = compile_engine(parse_config(read_config_text("tw550")[0], "tw550"), None, "tw550")
    loads = cam_load_tables(engine)
    yield "tw550 engine (valve-train loads)", engine.config.drive, loads, (6000.0,)
    roller = load_drive(tomllib.loads(ROLLER.read_text())["drive"], str(ROLLER))
    yield "roller example", roller, None, (600.0,)
    yield (
        "two-sprocket 132 links, slider",
        two_sprocket_drive(links=132, tensioned=True, load_torque="5 N m"),
        None,
        (3000.0,),
    )


def runs(model, rpms) -> list[tuple[int, float]]:
    """(relaxation steps, thread CPU s) of each run's pre-load."""
    out = []
    for rpm in rpms:
        sim, _ = build(model, rpm=rpm)
        cpu = time.thread_time()
        steps, _, _ = preload(sim)
        out.append((steps, time.thread_time() - cpu))
    return out


def figures(model) -> dict[str, float]:
    f = static_figures(static_preload(model), model)
    out = {f"{k} N": v["mean_N"] for k, v in f["spans"].items()}
    for k, t in f["tensioners"].items():
        out[f"{k} plunger mm"] = t["plunger_mm"]
        out[f"{k} force N"] = t["force_N"]
    out.update({f"{k} N": v for k, v in f["guide_force_N"].items()})
    return out


def main() -> None:
    total = {"before": 0.0, "after": 0.0}
    for name, cfg, loads, rpms in drives():
        taut = compile_drive(cfg, loads, at_rest=False)
        sim = Simulation(taut.spec.to_json())
        cpu = time.thread_time()
        rest = rest_state(sim, cfg)
        solve = time.thread_time() - cpu
        settled = compile_drive(cfg, loads)
        before, after = runs(taut, rpms), runs(settled, rpms)
        total["before"] += sum(c for _, c in before)
        total["after"] += solve + sum(c for _, c in after)
        print(f"{name}:")
        print(
            f"  static solve at compile: {rest.relaxation_steps} relaxation steps, "
            f"{rest.newton_iterations} Newton iterations, cpu {solve:.3f} s, "
            f"converged {rest.converged}"
        )
        for rpm, (sb, cb), (sa, ca) in zip(rpms, before, after, strict=True):
            print(
                f"  pre-load at {rpm:g} rpm: before {sb} steps cpu {cb:.3f} s; "
                f"after {sa} steps cpu {ca:.3f} s"
            )
        if taut.config.tensioners:
            print(
                f"  assembled plunger: taut {taut.wrap.plunger_x[0] * 1e3:.3f} mm, "
                f"at rest {settled.wrap.plunger_x[0] * 1e3:.3f} mm"
            )
        fb, fa = figures(taut), figures(settled)
        for key in fb:
            change = (fa[key] - fb[key]) / abs(fb[key]) if fb[key] else float("nan")
            print(f"  rest {key}: before {fb[key]:.4f}, after {fa[key]:.4f} ({change:+.3%})")
    print(f"cpu before {total['before']:.3f} s, after {total['after']:.3f} s")
    print(f"preload_cpu_ratio={total['after'] / total['before']:.3f}")


if __name__ == "__main__":
    main()
