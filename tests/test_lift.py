"""Lift laws: exact Bezier derivatives, degree elevation, table import, timing."""

import numpy as np
import pytest
from scipy.interpolate import BPoly

import camchain
from camchain.engine import read_config_text
from camchain.valvetrain.analysis import analyse_camshaft, cam_grid
from camchain.valvetrain.lift import BezierLift, elevate, fit_bezier, peak_parameter


def test_derivatives_match_scipy_bernstein_polynomial():
    rng = np.random.default_rng(1)
    c = np.concatenate([np.zeros(4), rng.uniform(0, 9e-3, 9), np.zeros(4)])
    lift = BezierLift(c, start=1.0, duration=2.4)
    theta = cam_grid(2000)
    samples = lift.sample(theta)
    bp = BPoly(c[:, None], [0.0, lift.duration])
    x = np.mod(theta - lift.start, 2 * np.pi)
    inside = x <= lift.duration
    for k, ours in enumerate([samples.s, samples.ds, samples.d2s, samples.d3s]):
        ref = np.where(inside, bp.derivative(k)(np.minimum(x, lift.duration)), 0.0)
        np.testing.assert_allclose(ours, ref, atol=1e-12 * np.abs(ref).max())


def test_degree_elevation_changes_nothing():
    c = np.array([0, 0, 0, 0, 28.0, -24.55, 51.98, -24.55, 28.0, 0, 0, 0, 0]) * 1e-3
    a = BezierLift(c, 0.3, 2.7)
    b = BezierLift(elevate(c, 16), 0.3, 2.7)
    assert b.degree == 16
    assert np.all(b.control_points[:4] == 0) and np.all(b.control_points[-4:] == 0)
    theta = cam_grid(720)
    for x, y in zip(vars(a.sample(theta)).values(), vars(b.sample(theta)).values(), strict=True):
        np.testing.assert_allclose(x, y, atol=1e-15)


def test_fit_recovers_a_bezier_of_the_same_degree():
    c = np.array([0, 0, 0, 0, 1.0, 1.3, 0.8, 1.1, 1.0, 0, 0, 0, 0]) * 8e-3
    u = np.linspace(0, 1, 300)
    s = BPoly(c[:, None], [0.0, 1.0])(u)
    np.testing.assert_allclose(fit_bezier(u, s, 12), c, atol=1e-12)


def test_peak_of_symmetric_lift_is_mid_event():
    u, s = peak_parameter(np.array([0, 0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0, 0.0]))
    assert u == pytest.approx(0.5, abs=1e-12)


def test_max_lift_at_configured_timing(sc400, tw550):
    # sc400 inlet max lift 110 ATDC = 470 crank deg = 235 cam deg; exhaust 110 BTDC =
    # 250 crank = 125 cam. tw550 cylinder 2 fires 270 crank deg later.
    expected = {
        ("sc400", "inlet"): 235.0,
        ("sc400", "exhaust"): 125.0,
        ("tw550", "inlet-1"): 232.5,
        ("tw550", "inlet-2"): 232.5 + 135 - 360,
        ("tw550", "exhaust-1"): 127.5,
        ("tw550", "exhaust-2"): 127.5 + 135,
    }
    for engine in (sc400, tw550):
        for cam in engine.camshafts:
            for lobe in cam.lobes:
                angle, lift = lobe.lift.peak()
                want = np.mod(expected[(engine.name, lobe.name)], 360)
                assert np.rad2deg(angle) == pytest.approx(want, abs=1e-9)
    assert sc400.camshafts[0].lobes[0].lift.peak()[1] == pytest.approx(8.5e-3, rel=1e-12)


def test_table_lift_import_reproduces_the_cam(tmp_path, sc400):
    """A measured lift table (crank angle) of the sc400 inlet, imported and fitted,
    gives the same lift and torque as the Bezier it was sampled from."""
    lobe = sc400.camshafts[0].lobes[0]
    u = np.linspace(0, 1, 271)
    s = BPoly(lobe.lift.control_points[:, None], [0.0, 1.0])(u)
    crank_deg = 400.0 + u * 270.0  # absolute angles in the file do not matter
    table = tmp_path / "inlet_lift.csv"
    table.write_text(
        "crank_angle_deg,lift_mm\n"
        + "".join(f"{a:.4f},{x * 1e3:.9f}\n" for a, x in zip(crank_deg, s, strict=True))
    )
    text, _, _ = read_config_text("sc400")
    text = text.replace(
        'lift = { law = "bezier", duration_crank = "270 deg", max_lift = "8.5 mm", '
        "shape = [0, 0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0, 0] }",
        'lift = { law = "table", file = "inlet_lift.csv", angle = "crank", degree = 12 }',
        1,
    )
    cfg = tmp_path / "engine.toml"
    cfg.write_text(text)
    imported = camchain.load(cfg)
    theta = cam_grid(720)
    a = lobe.lift.sample(theta).s
    b = imported.camshafts[0].lobes[0].lift.sample(theta).s
    np.testing.assert_allclose(b, a, atol=1e-9)
    ta = analyse_camshaft(sc400.camshafts[0], [6000.0]).torque
    tb = analyse_camshaft(imported.camshafts[0], [6000.0]).torque
    np.testing.assert_allclose(tb, ta, atol=1e-4)


def test_check_lift_timing_in_makers_terms(sc400, tw550):
    """1 mm timing found on a fine crank-angle grid, independently: sc400 inlet opens
    where the lift first passes 1 mm, quoted from the gas-exchange TDC (360 crank deg);
    tw550 cylinder 2 (firing 270 deg later) is quoted exactly like cylinder 1."""
    from camchain.valvetrain.timing import valve_timing

    crank = np.arange(0.0, 720.0, 0.001)
    inlet = sc400.camshafts[0].lobes[0]
    s = inlet.lift.sample(np.deg2rad(crank / 2.0)).s
    above = crank[s >= 1e-3]
    t = valve_timing(inlet, 2.0)
    assert t.opens_ref == "BTDC" and t.closes_ref == "ABDC"
    assert 360.0 - t.opens_deg == pytest.approx(above[0], abs=2e-3)
    assert 540.0 + t.closes_deg == pytest.approx(above[-1], abs=2e-3)
    c1, c2 = tw550.camshafts[1].lobes
    t1, t2 = valve_timing(c1, 2.0), valve_timing(c2, 2.0)
    assert (t1.opens_ref, t1.closes_ref) == ("BBDC", "ATDC")
    assert t2.opens_deg == pytest.approx(t1.opens_deg, abs=1e-9)
    assert t2.closes_deg == pytest.approx(t1.closes_deg, abs=1e-9)
