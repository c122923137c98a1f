"""The static solve (`camchain.drive.equilibrium`): Newton converges for the
spring tensioner (review2 R2), judges every free state, bodies included
(review2 R3), and the relaxation's ending speed gives the rest state it
claims (RELAX_SPEED_TOL)."""

from __future__ import annotations

import numpy as np
import pytest

from camchain._core import Simulation
from camchain.config.drive import load_drive
from camchain.drive import compile_drive, static_preload
from camchain.drive.cases import tw550_drive_data
from camchain.drive.equilibrium import RELAX_RATE, RELAX_SPEED_TOL, StaticProblem
from camchain.drive.headline import static_figures
from camchain.drive.run import build, preload

TOL = RELAX_RATE * RELAX_SPEED_TOL


@pytest.fixture(scope="module")
def spring():
    data = tw550_drive_data()
    data["tensioners"][0]["kind"] = "spring"
    return compile_drive(load_drive(data, "tw550 spring"))


def test_regression_newton_converges_for_the_spring_tensioner(spring):
    # Bug: 4 attempts x 16 iterations, never converged, and every run then
    # relaxed about 4096 steps. A link grazing the slack guide's end carries
    # about 1e-3 N, less than the contact's k times the old difference step
    # (1e-9 m: 0.1 N), so its Jacobian column held the open side's slope.
    assert spring.rest.converged
    assert spring.rest.newton_iterations <= 8
    assert spring.rest.residual < TOL
    for rpm in (1000.0, 6000.0):
        assert preload(build(spring, rpm=rpm)[0]) == (0, 0.0, True)


def test_regression_a_body_out_of_balance_is_not_at_rest(spring):
    # Bug: convergence was judged on link x/y only. The plunger pushed 1 um
    # into its pad (3 N more) leaves every link's rows as they were (the pad
    # acts on the guide) but the plunger and the guide out of balance: the
    # old test called that state converged at iteration 0.
    sim = Simulation(spring.spec_json())
    problem = StaticProblem(sim, spring.config)
    names = [problem.names[i] for i in problem.free]
    plunger = names.index("plunger_x[0]")
    rest = problem.x()
    x = rest.copy()
    x[plunger] += 1e-6
    r = problem.residual(x)
    links = np.array([n.startswith(("link_x", "link_y")) for n in names])
    assert np.abs(r[links]).max() < TOL
    assert abs(r[plunger]) > 100.0 and problem.largest_residual(r) > 100.0
    x, iterations, converged = problem.newton(x, TOL)
    assert converged and iterations >= 1
    assert abs(x[plunger] - rest[plunger]) < 1e-9
    assert problem.largest_residual(problem.residual(x)) < TOL


def test_the_relaxation_to_its_ending_speed_gives_the_static_equilibrium(spring):
    # Frictionless (assembly::relax), the relaxation ends when the fastest
    # link is slower than RELAX_SPEED_TOL: its state is the static solve's
    # to 1e-4 of every span tension, plunger and guide force (measured 1e-6
    # here; 1e-4 m/s leaves 2.2e-3), or to the damping the ending speed
    # leaves on the contacts of the links a guide carries (two): the
    # relaxation's m rate speed and the contact's own damping at rest, its
    # ceiling (forces::contact: 100.5 N s/m for tw550's guide law on a pin),
    # times the speed, 2.0e-3 N. The tight guide's 0.15 N (a grazing link)
    # is 1.9e-5..4.7e-5 N off since contacts at rest are damped at their
    # ceiling, not at m_pin / dt_limit (354 N s/m: 1e-5 relative before).
    rest_damping = 100.5
    grazing = 2 * (spring.config.chain.link_mass * RELAX_RATE + rest_damping) * RELAX_SPEED_TOL
    taut = compile_drive(spring.config, at_rest=False)
    relaxed = static_figures(static_preload(taut), taut)
    solved = static_figures(static_preload(spring), spring)
    for span, figures in solved["spans"].items():
        assert relaxed["spans"][span]["mean_N"] == pytest.approx(figures["mean_N"], rel=1e-4)
    for name, t in solved["tensioners"].items():
        assert relaxed["tensioners"][name]["force_N"] == pytest.approx(t["force_N"], rel=1e-4)
    for name, force in solved["guide_force_N"].items():
        assert relaxed["guide_force_N"][name] == pytest.approx(force, rel=1e-4, abs=grazing)
