"""A silent chain climbing the teeth: link corners ride over the tooth tips.

Regression (issue 10): the two-sprocket drive of 1056 links at 3000 rpm with
a 5 N m load (no tensioner, 3.3 m free spans) stopped at t = 1.23 ms at the
default step, "contact penetration 4.98e-4 m reaches the detection depth" on
link 518. Not the step: the front flank corner of link 518 rode over the tip
of a tooth of the driven sprocket and sank under its top land, which no
contact tested (a link end met only the facing flank, within its range), until
the flank found it 0.37 mm deep: 36 kN in one step, a 2.5-3.3 kN tension spike,
and a second such corner found 0.50 mm deep stopped the run (at safety 0.5 it
was found 0.2 mm deep, the run went on with the spikes). Now a link end meets
the whole tooth (flanks and top land) from zero depth; pins riding as high as
a flank reaches over the tips are tested.

Regression (review4 G1): the other way round, a tooth's tip corners met only
the facing link flank, within its range and max_depth, and the far tip corner
never. In the same window tooth 13's tip corners entered link 518's plate
through the open inner end of its front flank and sat there unseen, up to
0.33 mm past the flank's end (0.69 mm behind the flank line); at 6000 rpm one
was found 0.48 mm deep and the run stopped at any step. Now the flank's inner
end is closed by its end cap and both tip corners are tested against the
plate, from zero depth.
"""

import json
import warnings

import numpy as np
import pytest

from camchain._core import linearisation
from camchain.drive import compile_drive
from camchain.drive.cases import two_sprocket_drive
from camchain.drive.run import build, preload


def deepest_tooth_corner_in_a_plate(spec: dict, sim) -> float:
    """How deep [m] the deepest tip corner of any tooth lies in any link's
    plate, over every tooth and link (not only those detection pairs). A
    plate near each flank: behind the flank line and the other flank's,
    within the flank's range from t_min, closed at t_max by the end cap; the
    depth is the distance to the nearest of those lines. Silent chains on
    fixed sprockets."""
    chain, shape = spec["chain"], spec["chain"]["shape"]
    p, n, sense = chain["pitch"], chain["n_links"], spec["travel_sense"]
    alpha, t_min, t_max = shape["flank_angle"], shape["flank_t_min"], shape["flank_t_max"]
    state = linearisation(sim)
    q, names = np.asarray(state["q"]), list(state["names"])
    first = {name: names.index(f"{name}[0]") for name in ("link_x", "link_y", "link_angle")}
    x, y, a = (q[first[k] : first[k] + n] for k in ("link_x", "link_y", "link_angle"))
    corners = []
    for k, sp in enumerate(spec["sprockets"]):
        assert sp["slider"] is None
        z = sp["teeth"]
        radius = p / (2 * np.sin(np.pi / z))
        sb, cb = np.sin(alpha - np.pi / z), np.cos(alpha - np.pi / z)
        # The tooth frame's behind tip corner (u radial, w along the travel):
        # t0 along the flank, where it meets the land or the other flank.
        t0 = max(sp["tip_depth"] / cb, sp["backlash"] * cb / sb)
        u = radius - sp["backlash"] * sb - t0 * cb
        w = sp["backlash"] * cb - t0 * sb
        angle = q[names.index(f"sprocket_angle[{k}]")] + np.arange(z) * 2 * np.pi / z
        eu = np.stack([np.cos(angle), np.sin(angle)], 1)
        ew = sense * np.stack([-eu[:, 1], eu[:, 0]], 1)
        for side in (1.0, -1.0):
            corners.append(np.asarray(sp["centre"]) + u * eu + side * w * ew)
    corner = np.concatenate(corners)
    ex = np.stack([np.cos(a), np.sin(a)], 1)
    en = sense * np.stack([-ex[:, 1], ex[:, 0]], 1)
    s, c = np.sin(alpha), np.cos(alpha)
    along, behind = {}, {}
    for flank, sign in (("front", 1.0), ("rear", -1.0)):
        pin = np.stack([x, y], 1) + sign * 0.5 * p * ex
        r = corner[None, :, :] - pin[:, None, :]
        along[flank] = np.einsum("nkj,nj->nk", r, -sign * s * ex + c * en)
        behind[flank] = -np.einsum("nkj,nj->nk", r, sign * c * ex + s * en)
    deepest = 0.0
    for flank, other in (("front", "rear"), ("rear", "front")):
        t, d = along[flank], behind[flank]
        depth = np.minimum(np.minimum(d, t_max - t), behind[other])
        inside = (d > 0) & (t >= t_min) & (t <= t_max) & (depth > 0)
        deepest = max(deepest, float(depth[inside].max(initial=0.0)))
    return deepest


def climbing_run(rpm: float, t_end: float = 1.5e-3):
    """The 1056-link drive from belt speed at the default step: status,
    largest tension and deepest tooth corner in a plate, every 10 steps."""
    model = compile_drive(two_sprocket_drive(links=1056, load_torque="5 N m"))
    sim, _ = build(model, rpm=rpm)
    with warnings.catch_warnings():
        # Its static pre-load does not converge (slack spans); the run
        # starts from the relaxed state, as the warning says.
        warnings.simplefilter("ignore")
        preload(sim)
    sim.set_belt_velocity()
    spec = json.loads(model.spec_json())
    tension = corner = 0.0
    while sim.time < t_end and sim.status == "running":
        sim.run(10)
        tension = max(tension, float(np.max(sim.state()["tension"])))
        corner = max(corner, deepest_tooth_corner_in_a_plate(spec, sim))
    return sim.status, sim.diagnostic, tension, corner


@pytest.fixture(scope="module")
def at_3000_rpm():
    return climbing_run(3000.0)


def test_regression_a_chain_riding_over_the_tooth_tips_runs_at_the_default_step(at_3000_rpm):
    status, diagnostic, tension, _ = at_3000_rpm
    assert status == "running", diagnostic
    # The load alone needs 5 N m / 18.3 mm = 273 N; the corner found deep
    # gave 2.5-3.3 kN. With the land the largest tension stays near the load.
    assert tension < 1000.0


def test_regression_no_tooth_tip_corner_sits_in_a_link_plate(at_3000_rpm):
    # Before: 0.33 mm past link 518's flank end, unseen. Now the corners are
    # contacts: a few um, as deep as a seated flank (1-2 um at these loads).
    assert at_3000_rpm[3] < 20e-6


def test_regression_the_climbing_drive_runs_at_6000_rpm():
    # Before: stopped at 0.822 ms at any step, a tip corner found 0.48 mm deep.
    status, diagnostic, tension, corner = climbing_run(6000.0)
    assert status == "running", diagnostic
    assert corner < 20e-6
    # Its impacts reach 650-770 N; 45940f7's unseen corners gave 3.9 kN here.
    assert tension < 1500.0
