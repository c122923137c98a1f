"""Bad input gives one clear message and exit status 2; good input round-trips."""

import subprocess
import sys

import pytest

import camchain
from camchain.cli import main
from camchain.engine import config_to_toml, load, parse_config, read_config_text

SC400, _, _ = read_config_text("sc400")


def run_cli(tmp_path, text, capsys):
    path = tmp_path / "engine.toml"
    path.write_text(text)
    code = main(["torque", str(path)])
    err = capsys.readouterr().err
    return code, err


CASES = [
    # (replace this, with that, words the message must contain)
    (
        'roller_width = "11 mm"',
        'roller_width = "11 mm"\nroller_widht = "11 mm"',
        ["unknown key", "roller_widht"],
    ),
    ('spring_rate = "45 N/mm"', "spring_rate = 45", ["spring_rate", "missing unit", "N/mm"]),
    (
        'base_circle_radius = "15 mm"',
        'base_circle_radius = "15 kg"',
        ["base_circle_radius", "wrong unit", "[length]"],
    ),
    ('mass = "46 g"', 'mass = "-46 g"', ["valve.mass", "-46 g", "must be > 0"]),
    ('spring_rate = "45 N/mm"', 'spring_rate = "-45 N/mm"', ["spring_rate", "must be > 0"]),
    (
        'pivot = ["-24.6 mm", "26.3 mm"]',
        'pivot = ["-60 mm", "26.3 mm"]',
        ["cannot touch the base circle", "inlet", "mm"],
    ),
    ('limit = "8000 rpm"', 'limit = "8000 1/min"', ["speeds.limit", "ambiguous speed", "rpm"]),
    ('idle = "1000 rpm"', 'idle = "9000 rpm"', ["idle must be below the speed limit"]),
    (
        'max_lift = "8.5 mm", shape',
        'max_lift = "8.5 mm", control_points = ["0 mm"], shape',
        ["either control_points", "not both"],
    ),
    (
        'max_lift_timing_crank = "110 deg"   # ATDC',
        'max_lift_timing_crank = "110 mm"',
        ["max_lift_timing_crank", "not an angle"],
    ),
]


@pytest.mark.parametrize(("old", "new", "words"), CASES)
def test_bad_input_one_message_exit_2(tmp_path, capsys, old, new, words):
    assert old in SC400
    code, err = run_cli(tmp_path, SC400.replace(old, new, 1), capsys)
    assert code == 2
    assert err.count("camchain: error:") == 1
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


INLET_LIFT = (
    'lift = { law = "bezier", duration_crank = "270 deg", max_lift = "8.5 mm", '
    "shape = [0, 0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0, 0] }"
)


def with_table_lift(csv_name: str) -> str:
    """sc400 with its inlet lift read from a CSV table."""
    assert INLET_LIFT in SC400
    return SC400.replace(INLET_LIFT, f'lift = {{ law = "table", file = "{csv_name}" }}', 1)


def test_missing_lift_table_file(tmp_path, capsys):
    code, err = run_cli(tmp_path, with_table_lift("measured_inlet.csv"), capsys)
    assert code == 2
    assert "measured_inlet.csv" in err and "no such file" in err


def test_lift_table_must_hold_the_whole_event(tmp_path, capsys):
    (tmp_path / "cut.csv").write_text(
        "angle_deg,lift_mm\n"
        + "".join(f"{a},{max(0.0, 8.0 - 0.1 * a):.4f}\n" for a in range(0, 120))
    )
    code, err = run_cli(tmp_path, with_table_lift("cut.csv"), capsys)
    assert code == 2
    assert "cut.csv" in err and "start and end with the valve closed" in err


def test_missing_config_file(capsys):
    assert main(["torque", "no_such_engine.toml"]) == 2
    err = capsys.readouterr().err
    assert "no_such_engine.toml" in err and "sc400" in err


def test_exit_status_of_the_installed_command(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(SC400.replace('mass = "46 g"', 'mass = "-46 g"'))
    proc = subprocess.run(
        [sys.executable, "-m", "camchain.cli", "torque", str(path)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1


def test_show_prints_a_loadable_engine(capsys):
    assert main(["show", "sc400"]) == 0
    out = capsys.readouterr().out
    assert parse_config(out) == load("sc400").config


def test_config_round_trips_through_toml():
    for name in ("sc400", "tw550"):
        cfg = load(name).config
        again = parse_config(config_to_toml(cfg))
        assert again == cfg


def test_public_api_loads_engines():
    engine = camchain.load("tw550")
    assert [c.name for c in engine.camshafts] == ["inlet", "exhaust"]
    assert len(engine.camshafts[0].lobes) == 2


def test_cusp_is_a_failed_check_not_an_error(tmp_path, capsys):
    # 8.5 mm of lift in 120 crank deg is too sharp a nose for an 8 mm roller.
    text = SC400.replace(
        'duration_crank = "270 deg", max_lift = "8.5 mm"',
        'duration_crank = "120 deg", max_lift = "8.5 mm"',
        1,
    )
    path = tmp_path / "sharp.toml"
    path.write_text(text)
    assert main(["torque", str(path), "--json"]) == 0
    import json

    checks = json.loads(capsys.readouterr().out)["camshafts"][0]["checks"]
    cusp = next(c for c in checks if c["name"] == "profile_cusp" and c["lobe"] == "inlet")
    assert cusp["holds"] is False and cusp["value"] < 0 and cusp["angle_deg"] is not None
    exhaust = next(c for c in checks if c["name"] == "profile_cusp" and c["lobe"] == "exhaust")
    assert exhaust["holds"] is True
