"""The chain-drive example is importable; its key numbers are pinned here."""

import importlib.util
import math
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_tw550_chain_drive_example():
    spec = importlib.util.spec_from_file_location("ex", EXAMPLES / "chain_drive_tw550.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = module.main(crank_revs=1.0)
    # Pinned from this build (deterministic); 3 % leaves room for small
    # changes of the valve-train tables that load the cams, not for a
    # change of the drive physics. Re-pinned (271.6 -> 260.5 N) when bushing
    # damping was stopped from pushing pins apart: one crank turn at 6000 rpm
    # is a 10 ms window of impacts, so such a change moves it by a few %.
    assert out[1000.0]["tension_rms"] == pytest.approx(154.5, rel=0.03)
    assert out[6000.0]["tension_rms"] == pytest.approx(260.5, rel=0.03)
    # One crank turn is half a cam turn, over which the cam speed swings with
    # its load; that it keeps time (2:1 within 1.5 deg) is the check.
    for s in out.values():
        assert s["timing_error_range_inlet"] < math.radians(1.5)
        assert s["timing_error_range_exhaust"] < math.radians(1.5)
