"""Drive results: xarray Dataset with units, netCDF, divergence, progress."""

import math

import numpy as np
import pytest

from camchain.drive import DriveDiverged, compile_drive, load, save, simulate
from camchain.drive.cases import two_sprocket_drive


@pytest.fixture(scope="module")
def model():
    return compile_drive(two_sprocket_drive(load_torque="2 N m", tensioned=True))


@pytest.fixture(scope="module")
def short_run(model):
    return simulate(model, t_end=0.02, settle_time=0.01, progress=False)


def test_dataset_has_time_and_joint_coordinates_with_units(short_run, model):
    ds = short_run
    assert ds["tension"].dims == ("time", "joint")
    assert ds.sizes["joint"] == model.n_links
    for name in ["time", "joint", *ds.data_vars]:
        assert "units" in ds[name].attrs, name
        assert "long_name" in ds[name].attrs, name
    assert ds["tension"].attrs["units"] == "N"
    assert ds["time"].attrs["units"] == "s"
    assert list(ds["sprocket"].values) == ["driver", "driven"]
    t = ds["time"].values
    assert t[0] >= 0.01 and t[-1] == pytest.approx(0.02, abs=1e-4)
    # Samples at the configured interval (20 us).
    assert np.diff(t) == pytest.approx(np.full(len(t) - 1, 2e-5), rel=0.05)
    assert "stability limit" in ds.attrs["dt_rule"]
    assert ds.attrs["status"] == "running"


def test_netcdf_round_trip_keeps_values_and_units(short_run, tmp_path):
    path = save(short_run, tmp_path / "drive.nc")
    back = load(path)
    np.testing.assert_array_equal(back["tension"].values, short_run["tension"].values)
    assert back["tension"].attrs["units"] == "N"
    assert not (tmp_path / "drive.nc.part").exists()


def test_crank_revs_sets_the_run_length(model):
    ds = simulate(model, crank_revs=0.2, rpm=1200.0, settle_time=0.005, progress=False)
    assert ds.attrs["t_end"] == pytest.approx(0.005 + 0.2 * 60 / 1200)
    assert ds["sprocket_speed"].sel(sprocket="driver").mean() == pytest.approx(
        1200 * 2 * math.pi / 60
    )


def test_a_diverging_run_stops_with_a_diagnostic_and_keeps_what_it_computed(model):
    from camchain.drive.run import build

    dt = 3.0 * build(model)[0].dt_limit
    with pytest.warns(DriveDiverged, match=r"diverged at t = .* in (bushing|link)"):
        ds = simulate(model, t_end=0.02, settle_time=0.0, dt=dt, relax=False, progress=False)
    assert ds.attrs["status"] == "diverged"
    assert "joint" in ds.attrs["diagnostic"] or "link" in ds.attrs["diagnostic"]
    assert ds.sizes["time"] < 0.02 / 2e-5


def test_long_runs_report_progress_on_stderr(model, capsys, monkeypatch):
    import camchain.drive.run as run

    monkeypatch.setattr(run, "PROGRESS_INTERVAL", 0.0)
    monkeypatch.setattr(run, "CHUNK_STEPS", 2000)
    simulate(model, t_end=0.012, settle_time=0.01, progress=True)
    err = capsys.readouterr().err
    assert "drive: t = " in err and "real-time factor" in err


def test_same_input_gives_identical_output(model):
    a = simulate(model, t_end=0.012, settle_time=0.01, progress=False)
    b = simulate(model, t_end=0.012, settle_time=0.01, progress=False)
    np.testing.assert_array_equal(a["tension"].values, b["tension"].values)


def test_every_recorded_field_of_the_core_is_a_variable_with_its_unit(short_run):
    from camchain._core import RECORDED_FIELDS

    for f in RECORDED_FIELDS:
        v = short_run[f["name"]]
        assert v.dims == ("time", f["dim"])
        assert v.attrs["units"] == f["unit"]
        assert v.attrs["long_name"] == f["long_name"]
        assert ("note" in v.attrs) == (f["sampling"] == "mean")


def test_sliding_sprocket_position_and_force_are_in_the_results(short_run, model):
    slider = model.config.sprockets[1].slider
    driven = short_run.sel(sprocket="driven")
    x = driven["slider_displacement"].values
    force = driven["slider_force"].values
    # The spring and damper force (mean over each interval) against the
    # spring and damper at the sampled positions and their rate of change.
    speed = np.gradient(x, short_run["time"].values)
    expect = slider.preload - slider.stiffness * x - slider.damping * speed
    assert np.abs(force - expect).max() < 0.005 * slider.preload
    assert np.all(x != 0.0)
    fixed = short_run.sel(sprocket="driver")
    assert np.all(fixed["slider_displacement"].values == 0.0)
    assert np.all(fixed["slider_force"].values == 0.0)
    # Tooth forces per sprocket: the teeth carry the chain on both sprockets.
    assert np.all(short_run["tooth_force"].values > 0.0)


def test_a_preload_that_did_not_converge_is_reported_on_stderr(monkeypatch, capsys):
    from camchain.drive import run

    # The geometric wrap, not at rest, and a few steps: far from converged.
    model = compile_drive(two_sprocket_drive(load_torque="2 N m", tensioned=True), at_rest=False)
    monkeypatch.setattr(run, "RELAX_TIME", 1e-4)
    ds = simulate(model, t_end=0.011, settle_time=0.01, progress=False)
    assert ds.attrs["preload_converged"] == 0
    err = capsys.readouterr().err
    assert "pre-load did not converge" in err and "m/s" in err
