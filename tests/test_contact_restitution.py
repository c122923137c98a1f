"""A restitution the contact law cannot deliver at the drive's step rule is
refused at compile (the core's damping cap would engage during the impact
and the contact would rebound faster than asked: review2 C1)."""

from __future__ import annotations

import math

import pytest

from camchain._core import Simulation
from camchain.config.base import ConfigError
from camchain.config.drive import load_drive
from camchain.drive.cases import tw550_drive_data
from camchain.drive.compile import compile_drive
from camchain.drive.restitution import damping_factor, smallest_restitution

# The Rust harness (crates/camchain-core/tests/impact_and_friction.rs): a link
# of 2.2 g dropped flat on two contacts of 1e8 N/m, mass at a pin 0.9016 g,
# stability limit 2.544e-6 s. Its rebound is r to 3e-6 above 0.4916 and
# exceeds r by (r* - r)^2.5 below (measured there).
HARNESS_CAP = 9.016063522265726e-4 / 2.5440209464236152e-6


def test_the_bound_is_the_one_the_rust_harness_measures():
    bound = smallest_restitution(1e8, 1.0, 2.2e-3 / 2, HARNESS_CAP)
    assert bound == pytest.approx(0.4916, abs=2e-4)
    # alpha(r): ln((1 + a) / (1 - a r)) = a (1 + r), and its series at r = 1.
    for r in (0.1, 0.3, 0.8, 0.99):
        a = damping_factor(r)
        assert math.log((1 + a) / (1 - a * r)) == pytest.approx(a * (1 + r), rel=1e-9)
    assert damping_factor(1 - 1e-5) == pytest.approx(1.5e-5, rel=1e-4)


def drive(**contacts):
    data = tw550_drive_data()
    for key, fields in contacts.items():
        data.setdefault(key, {}).update(fields)
    return load_drive(data, "tw550 drive")


@pytest.mark.parametrize("key", ["tooth_contact", "guide_contact"])
def test_a_link_contact_below_the_deliverable_restitution_is_refused(key):
    # tw550 links: 1e8 N/m, 2.2 g, limit 2.543e-6 s: r >= 0.605.
    with pytest.raises(ConfigError) as error:
        compile_drive(drive(**{key: {"restitution": 0.3}}), at_rest=False)
    message = str(error.value)
    assert f"{key}.restitution = 0.3" in message and ">= 0.605" in message
    assert "stiffness 1e+08 N/m," in message  # the unit as the config writes it
    compile_drive(drive(**{key: {"restitution": 0.61}}), at_rest=False)


def test_the_plunger_law_is_checked_against_the_plunger_mass():
    # The pad (3e6 N/m, 15 g) delivers r = 0.3 (bound 0.0026); a pad of
    # 1e9 N/m, ten times the links, on the 15 g plunger: bound 0.365.
    compile_drive(drive(), at_rest=False)
    with pytest.raises(ConfigError, match=r"plunger_contact.restitution = 0.3: .*>= 0.366"):
        compile_drive(drive(plunger_contact={"stiffness": "1e9 N/m"}), at_rest=False)


def test_the_bound_follows_the_stability_limit_not_the_step_taken():
    cfg = drive()
    model = compile_drive(cfg, at_rest=False)
    limits = {Simulation(model.spec_json(), None, s).dt_limit for s in (0.5, 1.0)}
    assert len(limits) == 1
