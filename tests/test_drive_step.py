"""Step rule, sampling and pre-load regressions of issue 8."""

import numpy as np
import pytest

from camchain._core import Simulation
from camchain.config.drive import RunConfig, load_drive
from camchain.drive import compile_drive, simulate, static_preload
from camchain.drive.cases import tw550_drive_data
from camchain.drive.run import build


def test_regression_step_rule_includes_damping_so_a_stiff_plunger_damper_runs():
    # Bug: the step rule ignored damping; a 20000 N s/m plunger damper (c dt / m
    # past 2 at the undamped step) diverged at t = 0.
    data = tw550_drive_data()
    data["tensioners"][0].update(kind="spring", damping="20000 N s/m")
    model = compile_drive(load_drive(data))
    sim, _ = build(model)
    assert "tensioner" in sim.dt_reason
    # Within the explicit damper limit 2 m / c.
    assert sim.dt < 2 * 15e-3 / 20000.0
    ds = simulate(model, rpm=6000, t_end=4e-3, settle_time=1e-3, progress=False)
    assert ds.attrs["status"] == "running", ds.attrs["diagnostic"]


def test_the_core_default_step_is_the_config_default():
    # The default stands twice: integrate.rs DEFAULT_SAFETY (a Simulation
    # made without a safety: the static solve's) and run.step_safety (the
    # runs'). Moved together (0.5 -> 0.8 -> 1.0); this keeps them together.
    # Bushings of 2e8 N/m: the stability limit sets the step, not the contact
    # resolution (which sets tw550's).
    data = tw550_drive_data()
    data["chain"]["bushing"]["stiffness"] = "2e8 N/m"
    spec = compile_drive(load_drive(data), at_rest=False).spec_json()
    given = Simulation(spec, None, RunConfig().step_safety)
    assert Simulation(spec).dt == given.dt
    assert given.dt == pytest.approx(RunConfig().step_safety * given.dt_limit, rel=1e-12)


def test_regression_sample_interval_is_the_one_asked_for():
    # Bug: the interval was rounded to whole steps (49.52 us for 50 us) without a word.
    model = compile_drive(load_drive(tw550_drive_data()))
    ds = simulate(
        model, rpm=6000, t_end=3e-3, settle_time=1e-3, sample_interval=50e-6, progress=False
    )
    assert ds.attrs["sample_interval"] == pytest.approx(50e-6, rel=1e-12)
    np.testing.assert_allclose(np.diff(ds["time"].values), 50e-6, rtol=1e-6)
    assert ds.attrs["sample_every_steps"] * ds.attrs["dt"] == pytest.approx(50e-6, rel=1e-12)


def test_regression_the_run_names_the_rule_that_set_its_step():
    # Bug: the step fitted to the sample interval was made as a user step, so
    # attrs["dt_rule"] (the summary, the sweep's table) said "user step" of
    # every run that took the rule, and never which bound of the rule it was.
    for stiffness, rule in (
        ("2e8 N/m", "1 x stability limit"),
        ("5e7 N/m", "contact resolution"),
    ):
        data = tw550_drive_data()
        data["chain"]["bushing"]["stiffness"] = stiffness
        model = compile_drive(load_drive(data), at_rest=False)
        ds = simulate(model, rpm=6000, t_end=0.2e-3, settle_time=0.0, progress=False, relax=False)
        assert ds.attrs["dt_rule"].startswith(rule), ds.attrs["dt_rule"]
        assert "interval" in ds.attrs["dt_rule"], ds.attrs["dt_rule"]
    given = simulate(
        model, rpm=6000, t_end=0.2e-3, settle_time=0.0, dt=1e-6, progress=False, relax=False
    )
    assert given.attrs["dt_rule"].startswith("user step"), given.attrs["dt_rule"]


def test_regression_preload_ends_below_the_slip_speed_so_the_rest_is_path_independent():
    # Bug: the pre-load stopped at 1 mm/s, the friction slip speed, where
    # regularised friction still carries most of its Coulomb value: the static
    # state depended on how it was reached (here: how hard it was damped).
    model = compile_drive(load_drive(tw550_drive_data()))
    a = static_preload(model, rate=500.0)
    b = static_preload(model, rate=2000.0)
    assert a.attrs["converged"] and b.attrs["converged"]
    np.testing.assert_allclose(a["tension"], b["tension"], atol=0.5)
