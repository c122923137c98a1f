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

Open (review4 G1): in the same window a tooth's tip corner enters link 518's
plate through the open inner end of its front flank, reaching the flank's
range already 0.58 mm deep (past the 0.5 mm max_depth), and the far tip
corner is never tested: the tooth sits in the plate unseen, so the tension
bound below holds partly because that contact is missing. At 6000 rpm the
drive still stops at any step (3 of 3 runs at 0.8 and at 0.5). The fix is
geometric (tip corners against the link flank, the flank closed at its
inner end), not the step's.
"""

import warnings

import pytest

from camchain.drive import compile_drive, simulate
from camchain.drive.cases import two_sprocket_drive


@pytest.fixture(scope="module")
def long_loaded_drive():
    model = compile_drive(two_sprocket_drive(links=1056, load_torque="5 N m"))
    with warnings.catch_warnings():
        # Its static pre-load does not converge (slack spans); the run
        # starts from the relaxed state, as the warning says.
        warnings.simplefilter("ignore")
        return simulate(
            model,
            rpm=3000.0,
            t_end=1.5e-3,
            settle_time=0.0,
            sample_interval=2e-5,
            progress=False,
        )


def test_regression_a_chain_riding_over_the_tooth_tips_runs_at_the_default_step(
    long_loaded_drive,
):
    ds = long_loaded_drive
    assert ds.attrs["status"] == "running", ds.attrs.get("diagnostic")
    # The load alone needs 5 N m / 18.3 mm = 273 N; the corner found deep
    # gave 2.5-3.3 kN. With the land the largest tension stays near the load.
    assert float(ds["tension"].max()) < 1000.0
