"""Convergence of the headline chain figures with the step, shown over
ensembles of perturbed runs (runs are chaotic: one pair proves nothing).

tw550 with its cam loads at one crank speed; each run records `revs` crank
turns after two turns of settling. Run k of an ensemble has its crank speed
raised by k x 0.01 % (no systematic effect, a different chaotic history; a
nudge of the step itself would be undone by fitting the step to the sample
interval). For each step safety: per-span RMS tension and the converging peak
figure (mean of per-revolution maxima) as ensemble mean and standard error;
then, for every pair of safeties whose steps halve (and against the finest
step; the pairs go by the step taken, as the rule's contact resolution caps
a safety's step: on tw550 every safety above 0.93 runs at 2.0 us), the
change with its 95 % confidence interval (paired by run: run k of every
ensemble has the same crank speed) and the equivalence verdict against
the tolerances of the replicate test (camchain.drive.statistics.equivalence;
1 % RMS, 2 % peak). The single largest tension of a run is shown for
contrast. The plunger's figures (time share on its pad, samples in full
contact, mean force, travel p-p) get the same table and verdicts, against
the replicate test's plunger tolerances. Not a test: nothing is asserted.
Process CPU time per run is printed; last line ``worst_peak_ci_percent=X``
(the largest |end| of a span peak's confidence interval over the halvings).

    .venv/bin/python benchmarks/peak_convergence.py [--rpm 6000] [--runs 6] [--revs 16]
        [--safety 0.5,0.25] [--tensioner hydraulic|spring]
        [--physics frictionless|no-contact-friction|no-pin-friction|undamped-bushings|
                   elastic|frictionless-elastic|soft-contacts]
        [--sample-interval 20e-6]
        [--save runs.json]

``--physics`` switches off friction (all, tooth and guide contacts only, or
pins only), bushing damping or Hunt-Crossley contact damping (restitution 1),
or makes the tooth and guide contacts 4x softer, to find which part of the
model moves with the step.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from camchain.drive import compile_engine_drive, simulate
from camchain.drive.headline import span_figures, tensioner_figures
from camchain.drive.statistics import equivalence, mean_and_se
from camchain.engine import compile_engine, parse_config, read_config_text

#: Tolerances of the replicate test (tests/test_drive_step_convergence.py).
TOLERANCE = {"rms_N": 0.01, "peak_N": 0.02}
PLUNGER_TOLERANCE = {
    "contact_fraction": 0.01,
    "samples_in_full_contact": 0.01,
    "force_mean_N": 0.01,
    "travel_pp_mm": 0.10,
}

#: Text edits of tw550.toml per --physics variant: (old, new, expected count).
PHYSICS = {
    "frictionless": [("friction = 0.1", "friction = 0.0", 3)],
    "no-contact-friction": [("\nfriction = 0.1", "\nfriction = 0.0", 2)],
    "no-pin-friction": [("pin_friction = 0.1", "pin_friction = 0.0", 1)],
    "undamped-bushings": [('damping = "50 N s/m"', 'damping = "0 N s/m"', 1)],
    "elastic": [("restitution = 0.8", "restitution = 1.0", 2)],
    # Tooth and guide contacts 4x softer: the impacts last twice as long.
    "soft-contacts": [('stiffness = "1e8 N/m"', 'stiffness = "2.5e7 N/m"', 2)],
}
PHYSICS["frictionless-elastic"] = PHYSICS["frictionless"] + PHYSICS["elastic"]


def engine(tensioner: str, physics: str | None):
    """tw550 with its tensioner of this kind (the [oil] table unused for
    'spring') and the physics variant."""
    text = read_config_text("tw550")[0].replace('kind = "hydraulic"', f'kind = "{tensioner}"')
    for old, new, count in PHYSICS.get(physics, []):
        # "pin_friction = 0.1" matches the friction edit too: three in all.
        if text.count(old) != count:
            raise SystemExit(f"tw550.toml has {text.count(old)} x '{old}', expected {count}")
        text = text.replace(old, new)
    return compile_engine(parse_config(text, "tw550"), None, "tw550")


def ensemble(model, rpm, runs, revs, safety, interval) -> tuple[list[dict], float]:
    """Per run the span and plunger figures; and the step of the runs [s]."""
    out = []
    for k in range(runs):
        start = time.process_time()
        ds = simulate(
            model,
            rpm=rpm * (1 + 1e-4 * k),
            crank_revs=revs,
            settle_time=120 / rpm,
            safety=safety,
            sample_interval=interval,
            progress=False,
        )
        figures = span_figures(ds, model)
        figures["largest"] = {"peak_N": float(ds["tension"].max()), "rms_N": np.nan}
        figures["plunger"] = tensioner_figures(ds)
        out.append(figures)
        print(
            f"  run {k} safety {safety:g} (dt {ds.attrs['dt'] * 1e6:.4g} us): "
            f"{time.process_time() - start:.1f} s CPU, status {ds.attrs['status']}",
            flush=True,
        )
    return out, ds.attrs["dt"]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rpm", type=float, default=6000.0)
    p.add_argument("--runs", type=int, default=6)
    p.add_argument("--revs", type=float, default=16.0)
    p.add_argument("--safety", default=None, help="comma list (default: the default and half)")
    p.add_argument("--tensioner", choices=("hydraulic", "spring"), default="hydraulic")
    p.add_argument("--physics", choices=sorted(PHYSICS), default=None)
    p.add_argument("--sample-interval", type=float, default=None, help="[s]")
    p.add_argument("--save", default=None, help="write the per-run figures to this JSON file")
    args = p.parse_args()
    model = compile_engine_drive(engine(args.tensioner, args.physics))
    default = model.config.run.step_safety
    safeties = [float(s) for s in args.safety.split(",")] if args.safety else [default, default / 2]
    results, steps = {}, {}
    for s in safeties:
        results[s], steps[s] = ensemble(
            model, args.rpm, args.runs, args.revs, s, args.sample_interval
        )
    if args.save:
        with open(args.save, "w") as f:
            json.dump({str(s): r for s, r in results.items()}, f)
    print(
        f"tw550 ({args.tensioner} tensioner, {args.physics or 'full'} physics) at "
        f"{args.rpm:.0f} rpm, {args.runs} runs of {args.revs:g} crank turns; "
        "ensemble mean +- SE [N]:"
    )
    spans = [s for s in results[safeties[0]][0] if s != "plunger"]
    header = "".join(f"{'safety ' + format(s, 'g'):>20}" for s in safeties)
    print(f"{'span':<10}{'figure':<8}{header}")
    print(f"{'step [us]':<18}" + "".join(f"{steps[s] * 1e6:>20.4g}" for s in safeties))
    for span in spans:
        for key, label in (("rms_N", "RMS"), ("peak_N", "peak")):
            est = [mean_and_se([r[span][key] for r in results[s]]) for s in safeties]
            if np.isfinite(est[0].mean):
                cells = "".join(f"{e.mean:12.1f} +-{e.se:5.1f}" for e in est)
                print(f"{span:<10}{label:<8}{cells}")
    for key in PLUNGER_TOLERANCE:
        est = [mean_and_se([r["plunger"][key] for r in results[s]]) for s in safeties]
        print(f"plunger {key:<24}" + "".join(f"{e.mean:10.4f} +-{e.se:7.4f}" for e in est))
    worst = 0.0
    finest = min(safeties, key=steps.get)
    halving = [
        (s, h) for s in safeties for h in safeties if abs(2 * steps[h] / steps[s] - 1) < 1e-9
    ]
    pairs = halving + [
        (s, finest) for s in safeties if steps[s] != steps[finest] and (s, finest) not in halving
    ]
    for s, half in pairs:
        print(
            f"safety {s:g} -> {half:g} (step {steps[s] * 1e6:.4g} -> {steps[half] * 1e6:.4g} us): "
            "change (b - a) / a, 95 % CI, equivalence"
        )
        for span in spans:
            for key, label in (("rms_N", "RMS"), ("peak_N", "peak")):
                a = [r[span][key] for r in results[s]]
                if not np.isfinite(a).all():
                    continue
                tolerance = TOLERANCE[key] if span != "largest" else 0.05
                # Run k of both ensembles has the same crank speed: paired.
                e = equivalence(a, [r[span][key] for r in results[half]], tolerance, paired=True)
                if key == "peak_N" and span != "largest":
                    worst = max(worst, abs(e.low), abs(e.high))
                print(f"  {span:<10}{label:<6}{e}")
        for key, tolerance in PLUNGER_TOLERANCE.items():
            a, b = ([r["plunger"][key] for r in results[x]] for x in (s, half))
            print(f"  plunger {key:<24}{equivalence(a, b, tolerance, paired=True)}")
    print(f"worst_peak_ci_percent={100 * worst:.2f}")


if __name__ == "__main__":
    main()
