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
    # Re-pinned (154.5 -> 269.2 N, 260.5 -> 367.2 N) for the hydraulic
    # tensioner: it pushes with its springs and p_s A (68 N at rest against
    # 40 N) and its oil holds the plunger, so the chain runs tighter.
    # Re-pinned (367.2 -> 347.7 N at 6000 rpm; 269.2 -> 269.7 N) when contact
    # damping was referenced to each contact's impact speed and friction stuck:
    # slowly closed, then loaded contacts (seated links) are damped harder, so
    # the mesh-frequency ringing is less (4-run ensembles of 16 turns: span
    # RMS -9 to -11 % at 6000 rpm, SE < 0.5 N; within 0.3 % at 1000 rpm).
    # Re-pinned (347.7 -> 360.8 N at 6000 rpm; 269.7 -> 269.4 N) when a contact
    # at rest was damped at the peak of its own law's impact, not at the step
    # rule's cap m / dt_limit (the plunger's pad 5900 -> 389 N s/m): paired
    # ensembles of 12 x 8 turns at 6000 rpm, span RMS +3.1..+4.2 %.
    assert out[1000.0]["tension_rms"] == pytest.approx(269.4, rel=0.03)
    assert out[6000.0]["tension_rms"] == pytest.approx(360.8, rel=0.03)
    # One crank turn is half a cam turn, over which the cam speed swings with
    # its load; that it keeps time (2:1 within 1.5 deg) is the check.
    for s in out.values():
        assert s["timing_error_range_inlet"] < math.radians(1.5)
        assert s["timing_error_range_exhaust"] < math.radians(1.5)


def _example(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_roller_chain_example_spans_carry_the_torque_over_the_pitch_radius():
    # [drive]-only TOML: two sprockets, constant torque, sliding-sprocket
    # tensioner, gravity. Steady state: tight - slack = M / r (M including
    # the viscous bearing torque), and the two spans together carry the slider.
    out = _example("roller_chain_drive").main(crank_revs=1.0)
    assert out["tight_minus_slack"] == pytest.approx(out["torque_over_radius"], rel=0.02)
    # Spans at +-r from the slider axis, both parallel to it: their sum is the
    # slider force less the weight of the slider (1 kg) it lifts.
    assert out["tight"] + out["slack"] == pytest.approx(out["slider_force"] - 9.81, rel=0.02)
    assert out["slack"] > 0.2 * out["tight"]
    assert out["slider_displacement"] != 0.0
