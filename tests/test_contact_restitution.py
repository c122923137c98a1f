"""Any restitution in (0, 1] is delivered, so none is refused at compile.

The core holds a Hunt-Crossley contact's damping coefficient to the peak of
an impact of the mass it acts on (`forces::contact`, the damping ceiling; a
link at a pin, a plunger): no such impact reaches it, at any speed or
exponent, so it rebounds at r; a heavier effective mass (a whole link through
one contact) rebounds a little faster, +0.014 at r = 0.8 (Rust:
`impact_and_friction.rs`, `forces::contact` tests). Review2 C1's refusal of a
low restitution was for the cap m_pin / dt_limit that this replaced, which
took damping out of every impact below r = 0.605 on tw550's links (0.3
rebounded at 0.33)."""

from __future__ import annotations

from camchain.config.drive import load_drive
from camchain.drive import compile_drive, simulate
from camchain.drive.cases import tw550_drive_data


def drive(**contacts):
    data = tw550_drive_data()
    for key, fields in contacts.items():
        data.setdefault(key, {}).update(fields)
    return load_drive(data, "tw550 drive")


def test_a_restitution_below_the_old_cap_bound_compiles_and_runs():
    # Each was refused before: links r >= 0.605, a 1e9 N/m pad r >= 0.366.
    for contacts in (
        {"tooth_contact": {"restitution": 0.3}},
        {"guide_contact": {"restitution": 0.5}},
        {"plunger_contact": {"stiffness": "1e9 N/m"}},
    ):
        model = compile_drive(drive(**contacts), at_rest=False)
        ds = simulate(model, rpm=3000.0, crank_revs=0.1, progress=False)
        assert ds.attrs["status"] == "running", (contacts, ds.attrs["diagnostic"])
