"""The command-line contract of DESIGN.md 6.1 for the valve-train commands."""

import json

import numpy as np
import pytest

from camchain.cli import build_parser, main


def test_torque_json_contract(capsys):
    assert main(["torque", "sc400", "--rpm", "4000,6000,8000", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    (cam,) = payload["camshafts"]
    assert cam["name"] == "camshaft"
    n = len(cam["cam_angle_deg"])
    assert n == 720 and cam["speeds_rpm"] == [4000.0, 6000.0, 8000.0]
    assert len(cam["torque_Nm"]) == 3 and all(len(t) == n for t in cam["torque_Nm"])
    for key in ("rms_Nm", "peak1_Nm", "peak2_Nm", "hertz_max_MPa"):
        assert len(cam[key]) == 3
    assert cam["float_speed_rpm"] == pytest.approx(10106, rel=1e-3)
    assert cam["friction_torque_Nm"] == pytest.approx([0.1] * 3)
    names = [lobe["name"] for lobe in cam["lobes"]]
    assert names == ["inlet", "exhaust"]
    assert max(cam["lobes"][0]["lift_mm"]) == pytest.approx(8.5, rel=1e-6)
    # The rocker is placed with its roller on the base circle: |C0| = Rb + r = 23 mm.
    rocker = cam["lobes"][0]["rocker"]
    assert np.hypot(*rocker["roller_centre_mm"]) == pytest.approx(15.0 + 8.0, rel=1e-12)
    assert rocker["rocker_ratio"] == pytest.approx(1.32, abs=0.01)
    # The printed torque is the analysis torque: RMS from it agrees.
    t = np.array(cam["torque_Nm"][1])
    assert np.sqrt(np.mean((t - t.mean()) ** 2)) == pytest.approx(cam["rms_Nm"][1], rel=1e-12)


def test_torque_table_and_outputs(tmp_path, capsys):
    out = tmp_path / "res"
    assert main(["torque", "tw550", "--rpm", "1000,6000", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "camshaft 'inlet'" in text and "camshaft 'exhaust'" in text and "FAIL" not in text
    names = {p.name for p in out.iterdir()}
    for cam in ("inlet", "exhaust"):
        for suffix in (
            "_torque.csv",
            "_lift.csv",
            "_torque.png",
            "_kinematics.png",
            "_profile.png",
            "_valvetrain.nc",
        ):
            assert cam + suffix in names
    assert not [p for p in tmp_path.iterdir() if "partial" in p.name]
    import xarray as xr

    ds = xr.open_dataset(out / "inlet_valvetrain.nc", engine="h5netcdf")
    assert ds["torque"].attrs["units"] == "N m"
    assert ds["cam_angle"].attrs["units"] == "deg"
    assert list(ds["speed"].values) == [1000.0, 6000.0]


def test_failed_run_leaves_no_output(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n")
    out = tmp_path / "res"
    assert main(["torque", str(bad), "--out", str(out)]) == 2
    assert not out.exists()


@pytest.mark.parametrize(
    "command", [[], ["torque"], ["show"], ["demo"], ["optimize"], ["simulate"]]
)
def test_help_on_every_command(command, capsys):
    with pytest.raises(SystemExit) as exc:
        main([*command, "--help"])
    assert exc.value.code == 0
    assert "usage: camchain" in capsys.readouterr().out


def test_every_subcommand_has_help():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        assert p.format_help(), name


def test_bad_rpm_list_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["torque", "sc400", "--rpm", "4000,fast"])
    assert exc.value.code == 2
    assert "--rpm" in capsys.readouterr().err


def test_simulate_summary_and_outputs(tmp_path, capsys):
    out = tmp_path / "sim"
    assert (
        main(["simulate", "tw550", "--rpm", "3000", "--revs", "0.5", "--out", str(out), "--json"])
        == 0
    )
    payload = json.loads(capsys.readouterr().out)
    stats = payload["summary"]
    assert stats["tension_peak"] >= stats["tension_rms"] > 0
    # The cam sprockets turn at half the crank speed on average.
    assert stats["speed_mean_inlet"] == pytest.approx(0.5 * 3000 * np.pi / 30, rel=0.02)
    assert {p.name for p in out.iterdir()} == {"drive.nc", "drive.png", "summary.txt"}


def test_simulate_divergence_keeps_partial_result_and_exits_2(tmp_path, capsys):
    out = tmp_path / "sim"
    code = main(
        ["simulate", "tw550", "--rpm", "1000", "--revs", "0.2", "--dt", "2e-5", "--out", str(out)]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert "diverged" in err and "step 2e-05 s" in err
    assert [p.name for p in out.iterdir()] == ["drive_diverged_partial.nc"]


def test_simulate_needs_a_drive(capsys):
    assert main(["simulate", "sc400"]) == 2
    assert "no [drive] section" in capsys.readouterr().err


def test_demo_writes_every_part(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "what the cam design does to the chain" in text
    for part in (
        "sc400/torque",
        "sc400/optimize",
        "tw550/torque",
        "tw550/optimize",
        "tw550/drive_1000rpm",
        "tw550/drive_6000rpm",
        "tw550/drive_6000rpm_optimized",
    ):
        assert any((tmp_path / part).iterdir()), part
    assert (tmp_path / "sc400/optimize/optimized.toml").is_file()


def test_bad_grid_points_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["torque", "sc400", "--points", "10"])
    assert exc.value.code == 2
    assert "--points" in capsys.readouterr().err
