"""Regressions found by the outside review of the landed work: each test is named
after the bug it pins (bad input that gave a traceback or a stray folder)."""

from __future__ import annotations

import pytest

from camchain.cli import main
from camchain.config.base import ConfigError
from camchain.report.staging import staged_folder
from report_results import results_dir  # noqa: F401


def _contents(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.mark.parametrize("out", [".", "x/..", "{tmp}"])
def test_out_naming_the_current_folder_is_refused_not_a_traceback(
    out, tmp_path, capsys, monkeypatch
):
    """`--out .` in an empty folder passed the check, then renaming '.' raised OSError
    (exit 1) and left a '..partial-*-old-*' folder behind."""
    monkeypatch.chdir(tmp_path)
    code = main(["torque", "sc400", "--rpm", "6000", "--out", out.replace("{tmp}", str(tmp_path))])
    err = capsys.readouterr().err
    assert code == 2 and "current folder" in err and "Traceback" not in err
    assert _contents(tmp_path) == []


def test_out_above_the_current_folder_is_refused(tmp_path, capsys, monkeypatch):
    (tmp_path / "a" / "b").mkdir(parents=True)
    monkeypatch.chdir(tmp_path / "a" / "b")
    assert main(["torque", "sc400", "--rpm", "6000", "--out", "../../a"]) == 2
    assert "current folder" in capsys.readouterr().err
    assert _contents(tmp_path) == ["a", "a/b"]


def test_staged_folder_refuses_the_current_folder_and_takes_dotted_paths(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError, match="current folder"), staged_folder(tmp_path / "."):
        pass
    with staged_folder(tmp_path / "x" / ".." / "y") as scratch:
        (scratch / "f.txt").write_text("1\n")
    assert (tmp_path / "y" / "f.txt").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["y"]  # no scratch left


def test_simulate_too_short_to_record_a_sample_is_bad_input(tmp_path, capsys, monkeypatch):
    """`simulate --revs 1e-9` ran, recorded no sample and died in the summary with
    'zero-size array to reduction operation maximum' (exit 1)."""
    monkeypatch.chdir(tmp_path)
    code = main(["simulate", "tw550", "--revs", "1e-9", "--out", "drive"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "sample interval" in err and "--revs" in err
    assert _contents(tmp_path) == []


def test_report_of_a_folder_with_a_foreign_nc_file_names_it(tmp_path, capsys):
    """A '*.nc' that is not netCDF made `camchain report` end in an h5py OSError."""
    (tmp_path / "foo.nc").write_text("not netCDF\n")
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "foo.nc" in err and "not a readable camchain result" in err
    assert not (tmp_path / "report.html").exists()


def test_report_of_a_non_utf8_config_toml_names_it(tmp_path, capsys):
    """A config.toml in another encoding raised UnicodeDecodeError in `report`."""
    (tmp_path / "config.toml").write_bytes('name = "moteur à came"\n'.encode("latin-1"))
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "config.toml" in err and "UTF-8" in err


def test_report_of_a_broken_optimize_json_names_it(tmp_path, capsys):
    (tmp_path / "opt").mkdir()
    (tmp_path / "opt" / "optimize.json").write_text("{\n")
    assert main(["report", str(tmp_path)]) == 2
    assert "optimize.json" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["report", "animate"])
@pytest.mark.parametrize("where", ["folder", "unwritable"])
def test_output_file_in_a_folder_or_an_unwritable_place_is_refused_before_the_work(
    command, where, tmp_path, capsys
):
    """`animate -o x.gif` onto a folder named x.gif, or `-o /proc/x.gif`, ended in
    IsADirectoryError / FileNotFoundError after all frames were drawn (report too)."""
    results = tmp_path / "results"
    results.mkdir()
    (results / "x.nc").write_text("never read: the output is checked first\n")
    if where == "folder":
        out = tmp_path / ("out.gif" if command == "animate" else "out.html")
        out.mkdir()
    else:
        out = "/proc/out.gif" if command == "animate" else "/proc/out.html"
    argv = ["report", str(results), "-o", str(out)]
    if command == "animate":
        argv = ["animate", str(results / "x.nc"), "-o", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert ("is a folder" if where == "folder" else "cannot write there") in err
    assert "Traceback" not in err


def _engine_with_table(tmp_path, header: str, angle_scale: float, lift_scale: float):
    """sc400 with its inlet lift as a table written under `header`, the numbers in
    the header's units (deg and mm times the scales)."""
    import numpy as np
    from scipy.interpolate import BPoly

    import camchain
    from camchain.engine import read_config_text

    lobe = camchain.load("sc400").camshafts[0].lobes[0]
    u = np.linspace(0, 1, 271)
    s_mm = BPoly(lobe.lift.control_points[:, None], [0.0, 1.0])(u) * 1e3
    crank_deg = 400.0 + u * 270.0
    rows = "".join(
        f"{a * angle_scale:.9g},{x * lift_scale:.12g}\n"
        for a, x in zip(crank_deg, s_mm, strict=True)
    )
    (tmp_path / "inlet_lift.csv").write_text(header + "\n" + rows)
    text, _, _ = read_config_text("sc400")
    text = text.replace(
        'lift = { law = "bezier", duration_crank = "270 deg", max_lift = "8.5 mm", '
        "shape = [0, 0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0, 0] }",
        'lift = { law = "table", file = "inlet_lift.csv", angle = "crank", degree = 12 }',
        1,
    )
    (tmp_path / "engine.toml").write_text(text)
    return tmp_path / "engine.toml", lobe


def test_lift_table_in_other_units_is_converted_by_its_header(tmp_path):
    """The header of a lift CSV was passed over: a table of `angle_rad, lift_m` was
    read as degrees and millimetres (a 8.5 mm lift became 8.5 um), silently."""
    import numpy as np

    import camchain
    from camchain.valvetrain.analysis import cam_grid

    config, lobe = _engine_with_table(tmp_path, "crank_angle_rad,lift_m", np.pi / 180, 1e-3)
    theta = cam_grid(720)
    imported = camchain.load(config).camshafts[0].lobes[0].lift.sample(theta).s
    np.testing.assert_allclose(imported, lobe.lift.sample(theta).s, atol=1e-9)


@pytest.mark.parametrize("header", ["angle,lift", "x_deg,lift_mm", "angle_deg,lift_kg"])
def test_lift_table_header_without_units_is_refused_naming_the_column(
    header, tmp_path, capsys, monkeypatch
):
    _engine_with_table(tmp_path, header, 1.0, 1.0)
    monkeypatch.chdir(tmp_path)
    assert main(["torque", "engine.toml"]) == 2
    err = capsys.readouterr().err
    assert "inlet_lift.csv" in err and "angle_deg, lift_mm" in err and header in err


def test_a_speed_given_twice_is_refused_not_a_duplicate_coordinate(tmp_path, capsys):
    """`torque --rpm 4000,4000` wrote two `torque_4000rpm_Nm` columns and a speed
    coordinate with 4000 twice (so `sel(speed=4000)` gave two rows)."""
    with pytest.raises(SystemExit) as exc:
        main(["torque", "sc400", "--rpm", "4000,4000 rpm"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--rpm" in err and "4000 rpm is given twice" in err
    from camchain.cli.arguments import parse_rpm_list

    with pytest.raises(ConfigError, match="--limit-rpm.*given twice"):
        parse_rpm_list("8000,9000,8000", "--limit-rpm")


def test_config_report_speeds_given_twice_are_refused(tmp_path, capsys):
    from camchain.engine import read_config_text

    text, _, _ = read_config_text("sc400")
    assert 'report = ["4000 rpm", "6000 rpm", "8000 rpm"]' in text
    (tmp_path / "e.toml").write_text(
        text.replace(
            'report = ["4000 rpm", "6000 rpm", "8000 rpm"]', 'report = ["6000 rpm", "6000 rpm"]'
        )
    )
    assert main(["torque", str(tmp_path / "e.toml")]) == 2
    assert "given twice" in capsys.readouterr().err


@pytest.mark.parametrize(
    "speeds", [[float("nan")], [], [-6000.0], [0.0], [1e9], [6000.0, 6000.0], "fast"]
)
def test_analyse_api_refuses_nonsense_speeds(speeds):
    """`camchain.analyse(engine, speeds_rpm=[nan])` returned a table of NaN (and
    [] a reshape error): the API is an edge too."""
    import camchain

    with pytest.raises(ConfigError, match="speeds_rpm"):
        camchain.analyse(camchain.load("sc400"), speeds_rpm=speeds)


def test_animate_config_without_a_drive_or_of_another_chain_is_refused(
    results_dir,  # noqa: F811
    tmp_path,
    capsys,
):
    """`animate drive.nc --config sc400` (no [drive]) was passed over and the geometry
    fitted instead, saying "no config found"; a config of another chain was taken."""
    drive_nc = results_dir / "tw550" / "drive_6000rpm" / "drive.nc"
    out = str(tmp_path / "a.gif")
    assert main(["animate", str(drive_nc), "-o", out, "--config", "sc400"]) == 2
    assert "has no [drive]" in capsys.readouterr().err
    from camchain.engine import read_config_text

    text, _, _ = read_config_text("tw550")
    assert "links = 132" in text
    (tmp_path / "other.toml").write_text(text.replace("links = 132", "links = 134", 1))
    assert (
        main(["animate", str(drive_nc), "-o", out, "--config", str(tmp_path / "other.toml")]) == 2
    )
    assert "134 links, the drive.nc 132" in capsys.readouterr().err
    assert not (tmp_path / "a.gif").exists()


def test_static_preload_that_diverges_is_an_error_not_a_rest_state(tmp_path, capsys):
    """The tensioner body moved 11.9 mm towards the chain (inside the +-12 mm the
    config allows) presses the plunger 0.4 mm into its stop, past a detection depth
    of 0.3 mm: the static relaxation diverges. `--static` printed that state as the
    chain at rest (1440 N spans, the plunger through its stop) with 'did not
    converge' and exit 0."""
    from camchain.engine import read_config_text

    text = read_config_text("tw550")[0]
    for old, new in [
        ('installed_position = "0 mm"', 'installed_position = "11.9 mm"'),
        ('stiffness = "3e6 N/m"', 'stiffness = "3e6 N/m"\nmax_depth = "0.3 mm"'),
    ]:
        assert text.count(old) == 1
        text = text.replace(old, new)
    engine = tmp_path / "tw550_body_in.toml"
    engine.write_text(text)
    for json_flag in ([], ["--json"]):
        code = main(["simulate", str(engine), "--static", *json_flag])
        out, err = capsys.readouterr()
        assert code == 2, out
        assert "diverged" in err and "Traceback" not in err
        assert out == ""
