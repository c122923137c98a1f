"""The assembly at rest (camchain.drive.equilibrium): the compiled wrap is the
static equilibrium the pre-load relaxation used to find, so each run's
pre-load has nothing left to do (issues 8 and 10)."""

import math
from pathlib import Path

import numpy as np
import pytest

from camchain.config.base import ConfigError
from camchain.config.drive import load_drive
from camchain.drive import compile_drive, load_drive_model, static_preload
from camchain.drive.cases import tw550_drive, tw550_drive_data
from camchain.drive.run import build, preload

ROLLER = Path(__file__).resolve().parents[1] / "examples" / "roller_chain_drive.toml"


@pytest.fixture(scope="module")
def tw550():
    cfg = tw550_drive()
    return compile_drive(cfg), compile_drive(cfg, at_rest=False)


def test_regression_assembly_seats_pins_where_they_settle(tw550):
    # Bug: the assembly seated the pins on R(p + c) with every joint opened by
    # the clearance and no stretch: the plunger was assembled at 0.65 mm and
    # rested at 6.02 mm, and the relaxation of every run did the real work.
    model, taut = tw550
    relaxed = static_preload(taut)  # the old way: relaxed from the taut wrap
    x_rest = relaxed["plunger_displacement"].item()
    assert abs(taut.wrap.plunger_x[0] - x_rest) > 5e-3
    assert model.wrap.plunger_x[0] == pytest.approx(x_rest, abs=0.05e-3)
    # Every link within a few micrometres of where the relaxation leaves it
    # (1.6 um: the relaxation's regularised friction holds the chain off the
    # frictionless equilibrium the static solve finds; the joints stretch 4.5 um).
    moved = np.hypot(model.wrap.link_x - relaxed["link_x"], model.wrap.link_y - relaxed["link_y"])
    assert float(moved.max()) < 3e-6
    # So timing is referenced to the rest state by the assembly itself.
    at_rest = static_preload(model)
    assert at_rest.attrs["relaxation_steps"] == 0
    np.testing.assert_allclose(model.wrap.sprocket_angle, at_rest["sprocket_angle"], atol=1e-9)
    assert model.rest.converged
    # The compile's note gives the rest position, and it lies within the stroke.
    assert "assembled with the plunger at 6.02 mm" in "; ".join(model.notes)


def test_regression_preload_relaxation_takes_a_fraction_of_the_steps(tw550):
    # Bug: 35,840 relaxation steps before every run (about as much CPU as a
    # 0.05 s run). Now a shorter relaxation, once, at compile, then Newton's
    # method; the runs take none.
    model, taut = tw550
    sim = build(taut, rpm=6000.0)[0]
    before, _, _ = preload(sim)
    # About 45 ms of relaxation (35,840 steps at safety 0.5, 21,760 at 0.8).
    assert before * sim.dt > 0.038
    assert model.rest.relaxation_steps < 0.5 * before
    assert model.rest.newton_iterations <= 16
    for rpm in (1000.0, 6000.0):
        steps, speed, converged = preload(build(model, rpm=rpm)[0])
        assert (steps, speed, converged) == (0, 0.0, True)


def test_slider_drive_is_assembled_at_rest_with_its_slider_moved():
    # The roller example: gravity, a constant load torque, and the driven
    # sprocket on a spring slider, whose slide is part of the rest state.
    model, _ = load_drive_model(ROLLER)
    assert model.rest.converged
    slide = model.wrap.sprocket_slide
    assert slide[0] == 0.0 and slide[1] > 1e-4
    st = static_preload(model)
    assert st.attrs["relaxation_steps"] == 0
    taut = compile_drive(model.config, at_rest=False)
    relaxed = static_preload(taut)
    np.testing.assert_allclose(st["tension"], relaxed["tension"], rtol=1e-3)


def test_core_refuses_an_initial_slide_per_sprocket_of_the_wrong_count(tw550):
    import dataclasses

    from camchain._core import Simulation

    model, _ = tw550
    initial = dataclasses.replace(model.spec.initial, sprocket_slide=(0.0,))
    spec = dataclasses.replace(model.spec, initial=initial)
    with pytest.raises(ValueError, match=r"initial\.sprocket_slide has 1 values for 3 sprockets"):
        Simulation(spec.to_json())
    initial = dataclasses.replace(model.spec.initial, sprocket_slide=(0.0, math.nan, 0.0))
    with pytest.raises(ValueError, match=r"initial\.sprocket_slide"):
        Simulation(dataclasses.replace(model.spec, initial=initial).to_json())


def test_a_layout_whose_static_solve_diverges_is_refused_naming_it():
    # Bug (review): a static solve that diverged left the taut wrap in place,
    # checked only loosely, so the run started from a state with no rest.
    data = tw550_drive_data()
    data["tensioners"][0]["springs"][0]["preload"] = "3000 N"  # pushes the plunger through the pad
    with pytest.raises(ConfigError) as err:
        compile_drive(load_drive(data, "tw550 drive"))
    message = str(err.value)
    assert "static solve diverged" in message and "'tensioner'" in message
    assert "preload" in message and len(message) < 500
