"""Drive features: start without a shock, crank speed harmonics, load tables,
roller chain, timing error and summary."""

import math

import numpy as np
import pytest

from camchain.config.base import ConfigError
from camchain.config.drive import load_drive
from camchain.drive import compile_drive, simulate, summary, tension_at, tracked_link
from camchain.drive.cases import tw550_drive, two_sprocket_drive
from camchain.drive.statistics import equivalence

START_RUNS = 6


@pytest.fixture(scope="module")
def tw550_starts():
    """Starts of tw550 at 6000 rpm, run k at crank speed x (1 + k 1e-4): an
    ensemble, as the runs are chaotic."""
    model = compile_drive(tw550_drive())
    runs = []
    for k in range(START_RUNS):
        ds = simulate(model, rpm=6000 * (1 + 1e-4 * k), t_end=0.03, settle_time=0.0, progress=False)
        assert ds.attrs["status"] == "running", ds.attrs["diagnostic"]
        runs.append(ds)
    return model, runs


@pytest.fixture(scope="module")
def tw550_start(tw550_starts):
    model, runs = tw550_starts
    return model, runs[0]


def test_preloaded_start_at_running_speed_has_no_shock(tw550_starts):
    # Per run: the 99th percentile of joint tension over the first 5 ms and
    # from 10 ms on; over the ensemble the start must not lie above the
    # running level (upper end of the paired 95 % interval). The single
    # largest start tension is no shock test: in every run it is 7 % above
    # the running 5 ms maxima (the plunger leaves its rest, chamber at supply
    # pressure, by 0.26 mm in the first 2.5 ms).
    start, running = [], []
    for ds in tw550_starts[1]:
        t = ds.time.values
        tension = ds["tension"].values
        start.append(np.percentile(tension[t < 0.005], 99))
        running.append(np.percentile(tension[t >= 0.01], 99))
        speed = ds["sprocket_speed"].sel(sprocket="inlet").values[t < 0.005]
        assert np.abs(speed / (6000 * math.pi / 60) - 1).max() < 0.05
    # One-sided: only the upper end of the interval counts (tolerance unused).
    e = equivalence(running, start, 0.01, paired=True)
    assert e.high <= 0, f"start 99th percentile {e} of the running one"


def test_tw550_runs_at_half_crank_speed_with_small_timing_error(tw550_start):
    model, ds = tw550_start
    s = summary(ds, model)
    crank = 6000 * 2 * math.pi / 60
    assert s["speed_mean_crank"] == pytest.approx(crank)
    for cam in ("inlet", "exhaust"):
        assert s[f"speed_mean_{cam}"] == pytest.approx(crank / 2, rel=2e-3)
        # Chain stretch and chordal action only: well under a degree.
        assert s[f"timing_error_range_{cam}"] < math.radians(1.0)
    assert s["tension_peak"] >= s["tension_peak_per_link"] >= s["tension_rms"] > 0
    # Per span and sprocket, in the thesis' terms: slack span crank -> inlet,
    # tight span exhaust -> crank.
    for where in ["crank->inlet", "inlet", "inlet->exhaust", "exhaust", "exhaust->crank", "crank"]:
        assert s[f"tension_rms_{where}"] > 0, where
    assert s["plunger_force_max"] > 0
    assert np.abs(ds["timing_error"].sel(sprocket="crank")).max() < 1e-12


def test_crank_speed_follows_the_given_harmonic():
    cfg = two_sprocket_drive(tensioned=True)
    data = cfg.model_dump(mode="json")
    data["sprockets"][0]["harmonics"] = [{"order": 2, "amplitude": "50 rpm", "phase": "30 deg"}]
    model = compile_drive(load_drive(data))
    ds = simulate(model, t_end=0.02, settle_time=0.0, progress=False)
    w0 = 1000 * 2 * math.pi / 60
    a = 50 * 2 * math.pi / 60
    t = ds.time.values
    expect = w0 + a * np.cos(2 * w0 * t + math.radians(30))
    speed = ds["sprocket_speed"].sel(sprocket="driver").values
    np.testing.assert_allclose(speed, expect, rtol=1e-9)


def test_load_table_over_cam_angle():
    cfg = two_sprocket_drive(tensioned=True)
    data = cfg.model_dump(mode="json")
    angles = [0.0, 90.0, 180.0, 270.0]
    torques = [1.0, 3.0, 1.0, -1.0]
    data["sprockets"][1]["load"] = {"kind": "table", "angle_deg": angles, "torque_nm": torques}
    cfg = load_drive(data)
    model = compile_drive(cfg)
    ds = simulate(model, t_end=0.04, settle_time=0.0, progress=False)
    driven = ds.sel(sprocket="driven")
    theta = cfg.sense * (driven.sprocket_angle.values - model.wrap.sprocket_angle[1])
    expect = np.interp(theta % (2 * np.pi), np.radians(angles), torques, period=2 * np.pi)
    # Sample means over 20 us at ~100 rad/s: 2e-3 rad of a 2 N m / (pi/2) slope.
    np.testing.assert_allclose(driven.load_torque.values, expect, atol=5e-3)


def assert_spans_carry_the_load(model, cfg):
    """Tight minus slack tension = load torque (5 N m + 1e-4 N m s x speed) over
    the pitch radius, within 2 %."""
    ds = simulate(model, t_end=0.15, settle_time=0.05, progress=False)
    assert ds.attrs["status"] == "running", ds.attrs["diagnostic"]
    r = model.pitch_radius[0]
    half = cfg.sprockets[1].centre[1] / 2
    difference = tension_at(ds, (-r, half)).mean() - tension_at(ds, (r, half)).mean()
    omega = ds["sprocket_speed"].sel(sprocket="driven").mean().item()
    assert difference.item() == pytest.approx((5.0 + 1e-4 * omega) / r, rel=0.02)


def test_roller_chain_drive_carries_load_torque_over_pitch_radius():
    cfg = two_sprocket_drive(load_torque="5 N m", tensioned=True)
    data = cfg.model_dump(mode="json")
    data["chain"]["kind"] = "roller"
    data["chain"]["roller_diameter"] = "4.0 mm"
    cfg = load_drive(data)
    model = compile_drive(cfg)
    assert_spans_carry_the_load(model, cfg)


def test_a_tracked_link_passes_every_sprocket(tw550_start):
    model, ds = tw550_start
    track = tracked_link(ds, model, joint=0)
    # 30 ms at 15.3 m/s is more than half the 838 mm loop: from the slack
    # span (joint 0 starts where the chain leaves the crank) over both cams.
    regions = [str(r) for r in track["region"].values]
    runs = [r for i, r in enumerate(regions) if i == 0 or r != regions[i - 1]]
    start = runs.index("inlet")
    assert runs[start - 1 : start + 3] == ["crank->inlet", "inlet", "inlet->exhaust", "exhaust"]
    assert track["tension"].attrs["units"] == "N"


def test_start_up_ramp_brings_the_crank_from_rest_to_speed():
    cfg = two_sprocket_drive(tensioned=True, ramp_time="0.04 s")
    model = compile_drive(cfg)
    ds = simulate(model, t_end=0.06, settle_time=0.0, progress=False)
    assert ds.attrs["status"] == "running", ds.attrs["diagnostic"]
    t = ds.time.values
    w0 = 1000 * 2 * math.pi / 60
    expect = w0 * np.minimum(t / 0.04, 1.0)
    speed = ds["sprocket_speed"].sel(sprocket="driver").values
    np.testing.assert_allclose(speed, expect, rtol=1e-9, atol=1e-9)
    # The chain starts at rest (no belt velocity) and the driven sprocket follows.
    driven = ds["sprocket_speed"].sel(sprocket="driven").values
    assert abs(driven[0]) < 0.05 * w0
    assert driven[t > 0.05].mean() == pytest.approx(w0, rel=0.02)


def _iso_like_outline(roller_diameter: float, teeth: int, points: int = 11):
    """The ISO 606 seat arc and its tangent flanks as a polyline [m], in the
    frame of the outline (radial offset from the seated roller, along travel)."""
    d1 = roller_diameter * 1e3
    ri = (0.505 * d1 + 0.069 * d1 ** (1 / 3)) * 1e-3
    half = math.radians(140 - 90 / teeth) / 2
    a = np.linspace(-half, half, points)
    arc = [(-ri * math.cos(x), ri * math.sin(x)) for x in a]
    flank = 4e-3
    start = (arc[0][0] + flank * math.sin(half), arc[0][1] - flank * math.cos(half))
    end = (arc[-1][0] + flank * math.sin(half), arc[-1][1] + flank * math.cos(half))
    return [start, *arc, end]


def test_roller_chain_on_polyline_teeth_carries_load_torque_over_pitch_radius():
    cfg = two_sprocket_drive(load_torque="5 N m", tensioned=True)
    data = cfg.model_dump(mode="json")
    data["chain"]["kind"] = "roller"
    data["chain"]["roller_diameter"] = "4.0 mm"
    outline = [[f"{u * 1e3!r} mm", f"{w * 1e3!r} mm"] for u, w in _iso_like_outline(4e-3, 18)]
    for s in data["sprockets"]:
        s["tooth_outline"] = outline
    cfg = load_drive(data)
    model = compile_drive(cfg)
    assert len(model.spec.sprockets[0].tooth_outline) == 13
    assert_spans_carry_the_load(model, cfg)


def test_tooth_outline_and_ramp_bad_input_names_the_field():
    data = two_sprocket_drive().model_dump(mode="json")
    data["sprockets"][0]["tooth_outline"] = [["0 mm", "1 mm"], ["0 mm", "2 mm"]]
    with pytest.raises(ConfigError, match="tooth_outline.*roller"):
        load_drive(data)
    data["chain"]["kind"] = "roller"
    data["chain"]["roller_diameter"] = "4 mm"
    data["sprockets"][0]["tooth_outline"] = [["0 mm", "1 mm"], ["0 mm", "0.5 mm"]]
    with pytest.raises(ConfigError, match="tooth_outline.*increasing"):
        load_drive(data)
    data["sprockets"][0]["tooth_outline"] = [[0.001, 0.001], [0.0, 0.002]]
    with pytest.raises(ConfigError, match="tooth_outline"):
        load_drive(data)
    data["sprockets"][0].pop("tooth_outline")
    data["run"]["ramp_time"] = "0 s"
    with pytest.raises(ConfigError, match="ramp_time"):
        load_drive(data)
