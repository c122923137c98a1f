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

The hydraulic tensioner is held too, at 6000 rpm (the same runs) and at 1000
rpm, where a too-large step once lifted the plunger off its pad (2.5 us with
contact damping capped at m / dt_limit: in contact 0.94 of the time, 0.80 of
the samples in full contact, against 1.00 at 1.27 us): the time share in
contact and the share of samples in full contact within 1 %
(test_hydraulic_tensioner requires >= 99 %, so a 1 % loss is the whole
margin), the mean plunger force within 1 % (a mean load, like
the RMS), the plunger travel peak to peak within 10 % (the extreme of a run,
scattering by a few % from run to run; 10 % of the 0.1 mm at 1000 rpm is
0.01 mm, against a 12 mm stroke and the 0.5 mm test_hydraulic_tensioner
allows at 6000 rpm).

tw550 steps at the contact resolution (below the stability limit), so the
default safety itself is held on tw550's drive on stiff bushings, where the
limit sets the step.
"""

import math

import pytest

from camchain.config.drive import load_drive
from camchain.drive import compile_drive, compile_engine_drive, simulate
from camchain.drive.cases import tw550_drive_data
from camchain.drive.headline import span_figures, tensioner_figures
from camchain.drive.run import build
from camchain.drive.statistics import equivalence
from camchain.engine import compile_engine, parse_config, read_config_text

TOLERANCE = {"rms_N": 0.01, "peak_N": 0.02}
PLUNGER_TOLERANCE = {
    "contact_fraction": 0.01,
    "samples_in_full_contact": 0.01,
    "force_mean_N": 0.01,
    "travel_pp_mm": 0.10,
}
RPM = 6000.0
#: 12 short runs, not 6 long ones: the RMS of a run at the finer step wanders by
#: ~0.5 % from run to run (a slow state), so more runs narrow its interval more
#: than longer ones, for the same CPU (about 40 s in all).
RUNS = 12
REVS = 8
#: 1000 rpm, for the plunger only: the runs agree closely (not chaotic there),
#: so 6 runs of 3 turns (after 2 turns to settle, as test_hydraulic_tensioner).
SLOW_RPM, SLOW_RUNS, SLOW_REVS = 1000.0, 6, 3


def _ensemble(model, safety: float | None, rpm=RPM, runs=RUNS, revs=REVS, dt=None):
    """Per run: the span figures and, under "plunger", the tensioner figures."""
    out = []
    for k in range(runs):
        ds = simulate(
            model,
            rpm=rpm * (1 + 1e-4 * k),
            crank_revs=revs,
            settle_time=2 * 60 / rpm,
            dt=dt,
            safety=safety,
            progress=False,
        )
        assert ds.attrs["status"] == "running", ds.attrs["diagnostic"]
        out.append({**span_figures(ds, model), "plunger": tensioner_figures(ds)})
    return out, ds.attrs["dt"]


def _values(runs: list[dict]) -> dict[tuple[str, str], list[float]]:
    """(span or "plunger", figure) -> the per-run values."""
    spans = [s for s in runs[0] if s != "plunger"]
    out = {(span, key): [r[span][key] for r in runs] for span in spans for key in TOLERANCE}
    out |= {("plunger", key): [r["plunger"][key] for r in runs] for key in PLUNGER_TOLERANCE}
    return out


def _tolerance(key: tuple[str, str]) -> float:
    return (PLUNGER_TOLERANCE if key[0] == "plunger" else TOLERANCE)[key[1]]


def _verdicts(coarse, fine):
    return {k: equivalence(coarse[k], fine[k], _tolerance(k), paired=True) for k in coarse}


@pytest.fixture(scope="module")
def tw550_model():
    text = read_config_text("tw550")[0]
    return compile_engine_drive(compile_engine(parse_config(text, "tw550"), None, "tw550"))


def _default_and_half(model, **ensemble):
    """The ensemble at the rule's default step and at half of that step (the
    rule's half safety would be fitted to the sample interval differently)."""
    coarse = _ensemble(model, None, **ensemble)
    return coarse, _ensemble(model, None, dt=coarse[1] / 2, **ensemble)


@pytest.fixture(scope="module")
def tw550_ensembles(tw550_model):
    return _default_and_half(tw550_model)


@pytest.fixture(scope="module")
def slow_ensembles(tw550_model):
    return _default_and_half(tw550_model, rpm=SLOW_RPM, runs=SLOW_RUNS, revs=SLOW_REVS)


def test_default_step_gives_the_span_rms_and_peak_figures_of_half_the_step(tw550_ensembles):
    (coarse, dt), (fine, dt_fine) = tw550_ensembles
    assert dt_fine == pytest.approx(dt / 2)
    verdicts = _verdicts(_values(coarse), _values(fine))
    assert len(verdicts) == 16  # six spans, two figures; four of the plunger
    failed = {f"{span} {key}": str(e) for (span, key), e in verdicts.items() if not e.holds}
    assert not failed, failed


def test_default_step_gives_the_plunger_figures_of_half_the_step_at_1000_rpm(slow_ensembles):
    (coarse, dt), (fine, dt_fine) = slow_ensembles
    assert dt_fine == pytest.approx(dt / 2)
    verdicts = {
        k: e for k, e in _verdicts(_values(coarse), _values(fine)).items() if k[0] == "plunger"
    }
    assert len(verdicts) == 4
    failed = {key: str(e) for (_, key), e in verdicts.items() if not e.holds}
    assert not failed, failed


#: Soft bushings: 24 runs of 4 turns at 2.0 us (about 18 s CPU). Fewer leave
#: the peaks undecided, not refused: 6 runs put the inlet peak at +1.69 % (CI
#: +0.32..+3.07 %), 12 at +0.71 % (CI -0.58..+2.00 %); 24 decide every figure.
SOFT_RUNS, SOFT_REVS = 24, 4


@pytest.fixture(scope="module")
def soft_bushing_ensembles():
    """tw550's drive on bushings of 1e7 N/m (a fifth of its own): the stability
    limit grows while the contacts' period does not, so the rule's step is
    the contact resolution there (review3 F1: at 0.8 of the limit, 2.5 us, 3 %
    of the samples lost the pad against none at half of it)."""
    data = tw550_drive_data()
    data["chain"]["bushing"]["stiffness"] = "1e7 N/m"
    model = compile_drive(load_drive(data, "tw550 drive on soft bushings"))
    sim, _ = build(model, rpm=RPM)
    assert sim.dt_reason.startswith("contact resolution"), sim.dt_reason
    return _default_and_half(model, rpm=RPM, runs=SOFT_RUNS, revs=SOFT_REVS)


def test_the_rule_step_is_converged_on_soft_bushings(soft_bushing_ensembles):
    # Measured (24 x 4 turns, 2.0 us against 1.0 us): RMS within -0.15..+0.10 %,
    # peaks -0.89 % (tight, CI -1.16..-0.62 %) to +0.46 % (inlet, CI
    # -0.41..+1.33 %), pad 1.0000, force +0.19 %, travel +0.22 % (CI -5.97..+6.40 %).
    # With contact damping capped at m / dt_limit the tight-span peak was
    # 2.2 % (CI 1.8..2.7 %) below half the step and the pad chattered.
    (coarse, dt), (fine, dt_fine) = soft_bushing_ensembles
    assert dt_fine == pytest.approx(dt / 2)
    verdicts = _verdicts(_values(coarse), _values(fine))
    assert len(verdicts) == 16
    failed = {f"{span} {key}": str(e) for (span, key), e in verdicts.items() if not e.holds}
    assert not failed, failed


#: Stiff bushings: 24 runs of 4 turns (about 35 s CPU). 12 left the travel's
#: interval across its bound (-5.6 %, CI -10.06..-1.16 %, at the step fitted
#: to 20 us samples): undecided, not refused; 24 decide it (review5; lead's runs).
STIFF_RUNS, STIFF_REVS = 24, 4


@pytest.fixture(scope="module")
def stiff_bushing_ensembles():
    """tw550's drive on bushings of 5e8 N/m (ten times its own): the pins'
    mode is the bushings', above the contacts' period, so the rule's step is
    DEFAULT_SAFETY x the stability limit itself (tw550 and the soft bushings
    step at the contact resolution and never test the safety)."""
    data = tw550_drive_data()
    data["chain"]["bushing"]["stiffness"] = "5e8 N/m"
    model = compile_drive(load_drive(data, "tw550 drive on stiff bushings"))
    sim, _ = build(model, rpm=RPM)
    assert sim.dt_reason.startswith("1 x stability limit"), sim.dt_reason
    # Samples 19 of the rule's steps apart (21.1 us): at the default 20 us the
    # step is shortened to fit the interval, 20 us / 19 = 1.05 us, 0.95 of it.
    data["run"]["sample_interval"] = f"{19 * sim.dt!r} s"
    model = compile_drive(load_drive(data, "tw550 drive on stiff bushings"))
    return sim.dt, _default_and_half(model, rpm=RPM, runs=STIFF_RUNS, revs=STIFF_REVS)


def test_the_default_safety_itself_is_converged_on_stiff_bushings(stiff_bushing_ensembles):
    # Measured (24 x 4 turns at 1.0 x 1.11 us, the limit itself): RMS within
    # +0.11 %, peaks +0.60..+1.58 % (crank CI +1.37..+1.79 %), pad 1.0000,
    # force +0.04 %, travel -0.41 % (CI -6.74..+5.92 %). At the fitted
    # 1.05 us (0.95 of the limit): peaks +0.41..+1.27 %, travel -5.75 %
    # (CI -9.39..-2.11 %).
    limit, ((coarse, dt), (fine, dt_fine)) = stiff_bushing_ensembles
    assert dt == pytest.approx(limit, rel=1e-9), "the run takes the rule's step itself"
    assert dt_fine == pytest.approx(dt / 2)
    verdicts = _verdicts(_values(coarse), _values(fine))
    assert len(verdicts) == 16
    failed = {f"{span} {key}": str(e) for (span, key), e in verdicts.items() if not e.holds}
    assert not failed, failed


def test_the_replicate_test_rejects_a_bias_of_its_tolerance(tw550_ensembles, slow_ensembles):
    # The fine runs moved by the tolerance (a hair past it, so that a figure
    # without scatter is not decided by rounding), away from the coarse ones:
    # a test of 'no difference detected' would pass this wherever the runs
    # scatter, the equivalence test must fail every figure.
    for (coarse, _), (fine, _) in (tw550_ensembles, slow_ensembles):
        a, b = _values(coarse), _values(fine)
        for key, e in _verdicts(a, b).items():
            tol = _tolerance(key)
            shift = 1 + math.copysign(tol * (1 + 1e-9), e.change)
            shifted = [v * shift for v in b[key]]
            assert not equivalence(a[key], shifted, tol, paired=True).holds, key
