"""The default step is converged: the replicate test of issue 10.

Chain runs with impacts are chaotic, so one pair of runs (default step and
half of it) proves nothing: any change of a bit moves their extremes. Each
step is run as an ensemble, run k at crank speed x (1 + k 1e-4) (no
systematic effect, a different chaotic history; nudging the step itself would
be undone by fitting it to the sample interval), and the figures are held to
an equivalence test (camchain.drive.statistics.equivalence): the 95 %
confidence interval of the relative change of the ensemble means lies within
a tolerance, 1 % for span RMS and 2 % for the converging peak figure (mean of
per-turn maxima). Run k at both steps starts alike and shares its crank
speed, so the runs are compared in pairs. "Difference within 2 SE" would
pass any small, noisy ensemble; this interval must be narrow to pass.

Tolerances: the RMS is the fatigue and wear load, a 1 % error is a tenth of
the spread between the designs the tool compares; the per-turn peak of one
design scatters by ~3 % from turn to turn and the optimised tw550 cams move
the tight-span peak by 8 %, so a 2 % step error does not change a decision.
The study behind the default: benchmarks/peak_convergence.py (integrate.rs
DEFAULT_SAFETY says what it found).
"""

import math

import pytest

from camchain.drive import compile_engine_drive, simulate
from camchain.drive.headline import span_figures
from camchain.drive.statistics import equivalence
from camchain.engine import compile_engine, parse_config, read_config_text

TOLERANCE = {"rms_N": 0.01, "peak_N": 0.02}
RPM = 6000.0
#: 12 short runs, not 6 long ones: the RMS of a run at the finer step wanders by
#: ~0.5 % from run to run (a slow state), so more runs narrow its interval more
#: than longer ones, for the same CPU (about 40 s in all).
RUNS = 12
REVS = 8


def _ensemble(model, safety: float) -> tuple[list[dict], float]:
    runs = []
    for k in range(RUNS):
        ds = simulate(
            model,
            rpm=RPM * (1 + 1e-4 * k),
            crank_revs=REVS,
            settle_time=2 * 60 / RPM,
            safety=safety,
            progress=False,
        )
        assert ds.attrs["status"] == "running", ds.attrs["diagnostic"]
        runs.append(span_figures(ds, model))
    return runs, ds.attrs["dt"]


def _values(runs: list[dict], scale: float = 1.0) -> dict[tuple[str, str], list[float]]:
    return {
        (span, key): [scale * r[span][key] for r in runs] for span in runs[0] for key in TOLERANCE
    }


def _verdicts(coarse, fine):
    return {k: equivalence(coarse[k], fine[k], TOLERANCE[k[1]], paired=True) for k in coarse}


@pytest.fixture(scope="module")
def tw550_ensembles():
    text = read_config_text("tw550")[0]
    model = compile_engine_drive(compile_engine(parse_config(text, "tw550"), None, "tw550"))
    default = model.config.run.step_safety
    return _ensemble(model, default), _ensemble(model, default / 2)


def test_default_step_gives_the_span_rms_and_peak_figures_of_half_the_step(tw550_ensembles):
    (coarse, dt), (fine, dt_fine) = tw550_ensembles
    assert dt_fine == pytest.approx(dt / 2)
    verdicts = _verdicts(_values(coarse), _values(fine))
    assert len(verdicts) == 12  # six spans, two figures
    failed = {f"{span} {key}": str(e) for (span, key), e in verdicts.items() if not e.holds}
    assert not failed, failed


def test_the_replicate_test_rejects_a_bias_of_its_tolerance(tw550_ensembles):
    # The fine runs moved by the tolerance, away from the coarse ones: a
    # test of 'no difference detected' would pass this wherever the runs
    # scatter, the equivalence test must fail every figure.
    (coarse, _), (fine, _) = tw550_ensembles
    a = _values(coarse)
    for key, e in _verdicts(a, _values(fine)).items():
        tol = TOLERANCE[key[1]]
        shifted = [v * (1 + math.copysign(tol, e.change)) for v in _values(fine)[key]]
        assert not equivalence(a[key], shifted, tol, paired=True).holds, key
