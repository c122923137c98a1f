"""`camchain sweep`: the case grid, config-path overrides and bad input
(DESIGN.md 5). The tiny engine here is the tw550 valve train with a small
two-sprocket drive on a tensioning slider, so a case runs in a fraction of a
second; the cluster and resume tests are in test_sweep_cluster.py."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

import pytest
import tomli_w

from camchain.cli import main
from camchain.config.base import ConfigError
from camchain.drive.cases import two_sprocket_drive
from camchain.studies.sweep_grid import (
    OFF,
    ON,
    apply_settings,
    build_grid,
    parse_path,
    parse_values,
    read_source,
)

TEETH = 18
LINKS = 40


def tiny_engine_data(rpm: float = 1000.0, revs: float = 1.0) -> dict:
    """A tw550 camshaft with the 40-link two-sprocket drive of the physics
    tests: the driven sprocket on a slider pushed away from the crank by a
    preloaded spring, loaded by a constant torque."""
    text = (resources.files("camchain.config.engines") / "tw550.toml").read_text()
    data = tomllib.loads(text)
    # One lobe is enough: the drive's load is a constant torque.
    data["camshafts"] = data["camshafts"][:1]
    data["camshafts"][0]["lobes"] = data["camshafts"][0]["lobes"][:1]
    drive = two_sprocket_drive(teeth=TEETH, links=LINKS, load_torque="2 N m", tensioned=True)
    data["drive"] = drive.model_dump(mode="json", exclude_none=True)
    data["drive"]["crank_rotation"] = "cw"  # as the tw550 camshaft turns
    data["drive"]["run"] = {
        "crank_speed": f"{rpm} rpm",
        "crank_revs": revs,
        "settle_time": "0.005 s",
    }
    return data


def write_tiny_engine(folder: Path, **kw) -> Path:
    path = folder / "tiny.toml"
    path.write_text(tomli_w.dumps(tiny_engine_data(**kw)))
    return path


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> Path:
    return write_tiny_engine(tmp_path_factory.mktemp("tiny"))


def test_config_paths_parse_into_keys_and_indices():
    assert parse_path("drive.tensioners[0].springs[1]") == ("drive", "tensioners", 0, "springs", 1)
    assert parse_path("drive.run.crank_revs") == ("drive", "run", "crank_revs")
    for bad in ("drive..run", "drive.tensioners[x]", "[0].drive", "drive.run.", "drive run"):
        with pytest.raises(ConfigError, match="not a config path"):
            parse_path(bad)


def test_values_with_units_ranges_and_on_off():
    values, labels, coord, units, given = parse_values("p", "-2,-1,0,1,2 mm")
    assert values == ("-2 mm", "-1 mm", "0 mm", "1 mm", "2 mm")
    assert labels == ("-2 mm", "-1 mm", "0 mm", "1 mm", "2 mm")
    assert coord == pytest.approx((-2e-3, -1e-3, 0.0, 1e-3, 2e-3)) and units == "m"
    assert given == "mm"
    values, labels, coord, _, _ = parse_values("p", "-4:4:9 mm")
    assert len(values) == 9 and labels[0] == "-4 mm" and labels[-1] == "4 mm"
    assert coord[1] == pytest.approx(-3e-3)
    values, labels, _, _, _ = parse_values("p", "on,off")
    assert values == (ON, OFF) and labels == ("on", "off")
    assert parse_values("p", "4,8")[0] == (4, 8)
    assert parse_values("p", "silent,roller")[0] == ("silent", "roller")


@pytest.mark.parametrize(
    "text, message",
    [
        ("1,2 furlongz", "unknown unit"),
        ("1:2 mm", "start:stop:count"),
        ("1:2:0 mm", "count of a range"),
        ("1:2:99999 mm", "at most"),
        ("1,1 mm", "given twice"),
        ("1,,2", "expected numbers"),
    ],
)
def test_bad_values_are_refused_naming_them(text, message):
    with pytest.raises(ConfigError, match=message) as err:
        parse_values("drive.run.crank_revs", text)
    assert "drive.run.crank_revs" in str(err.value)


def test_grid_is_the_full_factorial_times_the_speeds(tiny):
    _, cfg = read_source(str(tiny))
    grid = build_grid(
        cfg,
        ["drive.sprockets[1].slider.preload=300,350,400 N", "drive.sprockets[1].load=on,off"],
        [1000.0, 3000.0],
    )
    assert grid.shape == (3, 2, 2) and len(grid.cases) == 12
    assert [a.name for a in grid.axes] == ["preload", "load"]
    # C order, speed fastest.
    assert grid.cases[3].labels == ("300 N", "off") and grid.cases[3].rpm == 3000.0
    assert grid.cases[4].labels == ("350 N", "on") and grid.cases[4].rpm == 1000.0


def test_off_removes_a_list_entry_or_an_optional_table_and_on_keeps_it():
    source, cfg = read_source("tw550")
    grid = build_grid(
        cfg,
        [
            "drive.tensioners[0].springs[0]=off,on",
            "drive.tensioners[0].springs[1]=off",
            "drive.sprockets[1].load=off",
        ],
        [6000.0],
    )
    # Dimension names start at a key and tell the axes apart.
    assert [a.name for a in grid.axes] == ["springs_0", "springs_1", "load"]
    data = apply_settings(source.data, grid.axes, grid.cases[0].settings)
    assert data["drive"]["tensioners"][0]["springs"] == []
    assert data["drive"]["sprockets"][1]["load"] is None
    data = apply_settings(source.data, grid.axes, grid.cases[1].settings)
    assert data["drive"]["tensioners"][0]["springs"] == [
        source.data["drive"]["tensioners"][0]["springs"][0]
    ]
    # The source itself is untouched.
    assert len(source.data["drive"]["tensioners"][0]["springs"]) == 2


@pytest.mark.parametrize(
    "vary, names",
    [
        ("drive.chain.bushing.stifness=1,2 N/m", ["stifness", "keys: stiffness"]),
        ("drive.tensioners[0].stroke=1,2 mm", ["tensioners", "has 0 entries, no [0]"]),
        ("drive.chain.pitch.x=1,2 mm", ["pitch", "is a value"]),
        ("drive.sprockets[0].slider=on,off", ["slider", "absent"]),
        ("drive.chain.links=40,3", ["sweep case 1", "drive.chain.links", "must be >= 4"]),
        ("drive.chain.pitch=6,7", ["sweep case 0", "drive.chain.pitch", "missing unit"]),
        ("drive.chain.pitch=6,7 N", ["sweep case 0", "drive.chain.pitch", "wrong unit"]),
        ("drive.run.crank_revs", ["PATH=VALUES"]),
    ],
)
def test_bad_vary_exits_2_naming_it_before_any_case_runs(tmp_path, capsys, vary, names):
    out = tmp_path / "out"
    engine = write_tiny_engine(tmp_path)
    status = main(["sweep", str(engine), "--vary", vary, "--workers", "1", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2
    for name in names:
        assert name in err
    assert "Traceback" not in err
    assert not out.exists()  # nothing ran, nothing written


@pytest.mark.parametrize(
    "config_revs, flag, names",
    [
        (1.0, ["--revs", "0.5"], ["--revs = 0.5", "at least 1 crank revolution"]),
        (0.5, [], ["drive.run.crank_revs = 0.5", "at least 1 crank revolution"]),
    ],
)
def test_less_than_one_turn_per_case_is_refused_before_any_case_runs(
    tmp_path, capsys, config_revs, flag, names
):
    out = tmp_path / "out"
    engine = write_tiny_engine(tmp_path, revs=config_revs)
    status = main(["sweep", str(engine), *flag, "--workers", "1", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2 and "Traceback" not in err
    for name in names:
        assert name in err
    assert not out.exists()


def test_bad_workers_and_a_resume_into_another_sweep_are_refused(tmp_path, capsys):
    from camchain.studies.sweep_grid import build_grid
    from camchain.studies.sweep_store import SweepStore

    with pytest.raises(SystemExit) as exc:
        main(["sweep", "tw550", "--workers", "0"])
    assert exc.value.code == 2
    assert "--workers" in capsys.readouterr().err
    _, cfg = read_source("tw550")
    SweepStore(tmp_path, build_grid(cfg, ["drive.chain.links=130,132"], [6000.0]), {}).create()
    with pytest.raises(ConfigError, match="holds a different sweep"):
        SweepStore(tmp_path, build_grid(cfg, ["drive.chain.links=128,132"], [6000.0]), {})
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    status = main(["sweep", "tw550", "--vary", "drive.chain.links=130,132", "--out", str(other)])
    assert status == 2
    assert "not a camchain sweep" in capsys.readouterr().err
    assert (other / "notes.txt").read_text() == "mine"


def test_each_case_keeps_the_step_its_own_rule_took(tmp_path, capsys):
    # A stiffer bushing shortens the step rule's step: the sweep's result
    # and table give each case its own step and the bound that set it (they
    # once gave case 0's for all).
    import csv
    import json

    import numpy as np
    import xarray as xr

    out = tmp_path / "out"
    engine = write_tiny_engine(tmp_path)
    vary = "drive.chain.bushing.stiffness=5e7,4e8 N/m"
    status = main(
        ["sweep", str(engine), "--vary", vary, "--workers", "1", "--out", str(out), "--json"]
    )
    assert status == 0
    json.loads(capsys.readouterr().out)
    ds = xr.load_dataset(out / "result" / "sweep.nc")
    steps = ds["time_step"].values.ravel()
    assert ds["time_step"].attrs["units"] == "s"
    for k in range(2):
        case = xr.load_dataset(out / "cases" / f"case{k:04d}.nc")
        assert steps[k] == case.attrs["dt"]
        assert ds["time_step_rule"].values.ravel()[k] == case.attrs["dt_rule"]
    # The rule's limit goes as 1/sqrt(4 k_b + 2 k_c) (fitted to the sample interval).
    assert steps[1] < 0.8 * steps[0]
    assert "dt" not in ds.attrs
    with open(out / "result" / "table.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["time_step [s]"]) for r in rows] == list(steps)
    assert all(r["time_step_rule"] for r in rows) and np.all(np.isfinite(steps))


def test_regression_a_sweep_written_before_the_per_case_step_resumes_with_each_step(
    tmp_path, capsys
):
    # Bug: a sweep whose cases were written before `time_step` and
    # `time_step_rule` existed resumed into a result with NaN steps and blank
    # rules, though every case file holds its step and rule (attrs dt and
    # dt_rule).
    import json

    import xarray as xr

    from camchain.drive.results import load, save

    out = tmp_path / "out"
    engine = write_tiny_engine(tmp_path)
    args = ["sweep", str(engine), "--vary", "drive.chain.bushing.stiffness=5e7,4e8 N/m"]
    args += ["--workers", "1", "--out", str(out)]
    assert main(args) == 0
    case = load(out / "cases" / "case0000.nc")
    save(case.drop_vars("time_step"), out / "cases" / "case0000.nc")
    row_path = out / "cases" / "case0000.json"
    row = json.loads(row_path.read_text())
    del row["time_step_rule"]
    row_path.write_text(json.dumps(row))
    assert main(args) == 0
    capsys.readouterr()
    ds = xr.load_dataset(out / "result" / "sweep.nc")
    assert ds["time_step"].values.ravel()[0] == case.attrs["dt"]
    assert ds["time_step_rule"].values.ravel()[0] == case.attrs["dt_rule"]
    assert ds["time_step"].attrs["units"] == "s"


@pytest.mark.parametrize(
    "command",
    [["sweep", "--vary", "drive.chain.links=40,42"], ["runup", "--rpm", "1000:2000"]],
)
def test_a_case_of_more_steps_than_max_steps_is_refused_before_any_case_runs(
    tmp_path, capsys, command
):
    # review6: a sweep or run-up case of 5.5e12 steps (a plunger of 1e-9 g)
    # ran without a word; `simulate` refuses such a run (--max-steps).
    out = tmp_path / "out"
    engine = write_tiny_engine(tmp_path)
    args = [command[0], str(engine), *command[1:], "--max-steps", "1000"]
    status = main([*args, "--workers", "1", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2 and "Traceback" not in err
    for words in ("sweep case 0", "time steps of the run", "exceeds the limit 1000", "--max-steps"):
        assert words in err
    assert not out.exists()
