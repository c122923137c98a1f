"""Bad input gives one clear message and exit status 2; good input round-trips."""

import math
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


@pytest.mark.parametrize(
    ("text", "dimension", "si"),
    [
        ("8.5 mm", "length", 8.5e-3),
        ("-50 mm", "length", -0.05),
        (".5 mm", "length", 0.5e-3),
        ("3.0e-5 kg m^2", "inertia", 3.0e-5),
        ("3e-5 kg*m**2", "inertia", 3.0e-5),
        ("45 N/mm", "stiffness", 45e3),
        ("50 N s/m", "damping", 50.0),
        ("1e-4 N m s", "rotational_damping", 1e-4),
        ("2000 mm^3", "volume", 2e-6),
        ("7850 kg/m^3", "density", 7850.0),
        ("1 kg m^-3", "density", 1.0),
        ("6000 rpm", "speed", 200 * 3.141592653589793),
        ("100 turn/s", "speed", 200 * 3.141592653589793),
        ("110 deg", "angle", 1.9198621771937625),
        ("1e+08 N/m", "stiffness", 1e8),
    ],
)
def test_quantity_grammar_reads_quantities(text, dimension, si):
    from camchain.config.units import to_si

    assert to_si(text, dimension) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "dimension", "words"),
    [
        ("9**9**9 mm", "length", ["cannot read", "a length"]),
        ("2*3 mm", "length", ["cannot read"]),
        ("(1+1) mm", "length", ["cannot read"]),
        ("8 mm^99", "length", ["cannot read"]),
        ("45,5 g", "mass", ["decimal comma", "'45.5 g'"]),
        ("0,5 mm", "length", ["decimal comma", "'0.5 mm'"]),
        ("nan deg", "angle", ["finite"]),
        ("inf mm", "length", ["finite"]),
        ("1e400 mm", "length", ["too large"]),
        ("1e300 kg", "mass", ["beyond any plausible mass", "10000 kg"]),
        ("1e9 rpm", "speed", ["beyond any plausible speed", "100000 rpm"]),
        ("5 blorps", "length", ["unknown unit", "blorps"]),
        ("5", "length", ["missing unit"]),
        ("8000 1/min", "speed", ["ambiguous speed"]),
        ("45 N", "stiffness", ["wrong unit", "[mass] / [time] ** 2", "45 N/mm"]),
        ("110 mm", "angle", ["not an angle"]),
        ("1 deg deg", "angle", ["not an angle", "one angle unit"]),
        ("6000 rpm deg", "speed", ["ambiguous speed"]),
        ("1" * 300 + " mm", "length", ["at most 100 characters"]),
        ("__import__('os') mm", "length", ["cannot read"]),
    ],
)
def test_quantity_grammar_refuses_expressions_and_nonsense(text, dimension, words):
    from camchain.config.units import UnitError, to_si

    with pytest.raises(UnitError) as exc:
        to_si(text, dimension)
    message = str(exc.value)
    assert len(message) < 200 and "\n" not in message
    assert text not in message or len(text) < 12  # the caller shows the value, shortened
    for w in words:
        assert w in message, (w, message)


def test_rpm_is_read_in_capitals_as_engineers_write_it():
    from camchain.config.units import to_si

    assert to_si("6000 RPM", "speed") == to_si("6000 rpm", "speed") == 200 * math.pi


def test_power_tower_is_refused_at_once():
    import time

    from camchain.config.units import UnitError, to_si

    start = time.process_time()
    with pytest.raises(UnitError):
        to_si("9**9**9 mm", "length")
    assert time.process_time() - start < 1.0  # parsed, never evaluated


def test_every_built_in_quantity_round_trips_the_grammar():
    # from_si writes what to_si reads (e.g. '1e+08 N/m', 'kg*m^2').
    from camchain.config.units import DIMENSIONS, from_si, to_si

    for dimension, (si_unit, example, _) in DIMENSIONS.items():
        value = to_si(example, dimension)
        assert to_si(from_si(value, si_unit), dimension) == pytest.approx(value, rel=1e-11)


def test_plain_float_fields_refuse_nan_and_inf(tmp_path, capsys):
    for bad in ("nan", "inf", "-inf"):
        text = SC400.replace("crank_to_cam_ratio = 2.0", f"crank_to_cam_ratio = {bad}", 1)
        code, err = run_cli(tmp_path, text, capsys)
        assert code == 2 and "crank_to_cam_ratio" in err and "finite" in err, err


def test_rule_limits_are_shown_in_the_unit_written(tmp_path, capsys):
    text = SC400.replace('duration_crank = "270 deg"', 'duration_crank = "1000 deg"', 1)
    code, err = run_cli(tmp_path, text, capsys)
    assert code == 2 and "must be < 720 deg" in err, err


def test_long_values_are_echoed_shortened(tmp_path, capsys):
    text = SC400.replace('mass = "46 g"', f'mass = "{"4" * 300} g"', 1)
    code, err = run_cli(tmp_path, text, capsys)
    assert code == 2 and "valve.mass" in err and "chars)" in err and len(err) < 300, err


def test_several_problems_are_one_message(tmp_path, capsys):
    text = SC400.replace('mass = "46 g"', 'mass = "-46 g"', 1).replace(
        'roller_width = "11 mm"', 'roller_width = "-11 mm"', 1
    )
    code, err = run_cli(tmp_path, text, capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "more problem" in err, err
