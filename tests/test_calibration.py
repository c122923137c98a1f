"""`camchain calibrate`: the fits recover the parameters the solver made
synthetic bench data with, their intervals cover them, and bad CSVs exit 2
naming the row and column."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from camchain.cli import main
from camchain.report.staging import MANIFEST
from camchain.studies.calibration.strand import Bushing, pendulum_swing, tensile_elongation
from camchain.studies.calibration.tensile import calibrate_tensile

LINKS = 10
FORCES = np.r_[np.linspace(10.0, 250.0, 9), np.linspace(300.0, 1500.0, 13)]  # N
NOISE = 1e-6  # m: a 1 um extensometer


@pytest.fixture(scope="module")
def chain(tw550):
    return tw550.config.drive.chain


@pytest.fixture(scope="module")
def clean_tensile(chain):
    """Elongation of a 10-link strand with the tw550 bushing (5e7 N/m,
    0.02 mm, band 0.005 mm), simulated by the core."""
    return tensile_elongation(chain, LINKS, Bushing.of(chain), FORCES)


def test_strand_elongation_is_n_times_clearance_plus_stretch(chain, clean_tensile):
    b = Bushing.of(chain)
    # Linear from the band's end on (at k h the smoothed law meets k x; the
    # strand assembled there is at rest and stays exactly on it).
    above = FORCES >= b.stiffness * b.smoothing * (1 - 1e-12)
    expect = LINKS * (b.clearance + FORCES[above] / b.stiffness)
    assert clean_tensile[above] == pytest.approx(expect, rel=1e-6)
    assert np.all(clean_tensile[~above] < LINKS * (b.clearance + FORCES[~above] / b.stiffness))


def test_tensile_fit_recovers_stiffness_and_clearance_and_its_intervals_cover_them(
    chain, clean_tensile
):
    true = Bushing.of(chain)
    covered = {"stiffness": 0, "clearance": 0, "smoothing": 0}
    runs = 20
    for seed in range(runs):
        data = clean_tensile + np.random.default_rng(seed).normal(0.0, NOISE, len(FORCES))
        cal = calibrate_tensile(chain, LINKS, FORCES, data)
        assert cal.smoothing_fitted
        for name in covered:
            p = cal.fit[name]
            covered[name] += p.low <= getattr(true, name) <= p.high
        assert cal.bushing.stiffness == pytest.approx(true.stiffness, rel=0.02)
        assert cal.bushing.clearance == pytest.approx(true.clearance, rel=0.02)
        assert cal.fit.residual_rms == pytest.approx(NOISE, rel=0.5)
    # 95 % intervals: a correct one covers the truth fewer than 15 times in 20
    # with probability 3e-4 (binomial); measured 17, 18, 17.
    assert all(n >= 15 for n in covered.values()), covered


def test_tensile_without_the_toe_keeps_the_default_band(chain, clean_tensile):
    upper = FORCES >= 300.0
    data = clean_tensile[upper] + np.random.default_rng(3).normal(0.0, NOISE, upper.sum())
    cal = calibrate_tensile(chain, LINKS, FORCES[upper], data)
    assert not cal.smoothing_fitted
    assert cal.bushing.smoothing == pytest.approx(cal.bushing.clearance / 4)
    assert [p.name for p in cal.fit.parameters] == ["stiffness", "clearance"]
    assert cal.bushing.clearance == pytest.approx(Bushing.of(chain).clearance, rel=0.02)


PENDULUM_LINKS = 6
ROT_DAMPING = 3e-5  # N m s/rad
RELEASE = math.radians(20.0)
TIMES = np.arange(0.0, 1.2, 0.004)


@pytest.fixture(scope="module")
def swing(chain):
    b = replace(Bushing.of(chain), rot_damping=ROT_DAMPING)
    return pendulum_swing(chain, PENDULUM_LINKS, b, RELEASE, TIMES)


def _csv(path, header, rows):
    path.write_text(header + "\n" + "\n".join(",".join(f"{v}" for v in r) for r in rows) + "\n")
    return str(path)


def test_cli_tensile(chain, clean_tensile, tmp_path, capsys):
    data = clean_tensile + np.random.default_rng(0).normal(0.0, NOISE, len(FORCES))
    rows = zip(FORCES / 1e3, data * 1e6, strict=True)
    path = _csv(tmp_path / "t.csv", "force_kN, elongation_um", rows)
    out = tmp_path / "cal"
    assert main(["calibrate", "tensile", path, "--chain", "tw550", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "[drive.chain.bushing]" in text and "RMS residual" in text
    assert {p.name for p in out.iterdir()} == {
        "tensile_fit.png",
        "tensile_fit.json",
        "bushing.toml",
        MANIFEST,
    }
    block = (out / "bushing.toml").read_text()
    import tomllib

    from camchain.config.drive import BushingConfig

    pasted = BushingConfig.model_validate(tomllib.loads(block)["drive"]["chain"]["bushing"])
    assert pasted.stiffness == pytest.approx(5e7, rel=0.02)
    assert pasted.clearance == pytest.approx(2e-5, rel=0.02)


def test_pendulum_fit_recovers_the_joint_damping(chain, swing, tmp_path, capsys):
    # The free end's horizontal displacement, 0.2 deg of noise; the first row
    # is the release.
    noisy = swing + np.random.default_rng(0).normal(0.0, math.radians(0.2), len(TIMES))
    noisy[0] = RELEASE
    tip_x = PENDULUM_LINKS * (chain.pitch + chain.bushing.clearance) * np.sin(noisy)
    path = _csv(tmp_path / "p.csv", "time_ms,tip_x_mm", zip(TIMES * 1e3, tip_x * 1e3, strict=True))
    argv = ["calibrate", "pendulum", path, "--chain", "tw550", "--links", "6", "--json"]
    assert main(argv) == 0
    s = json.loads(capsys.readouterr().out)
    p = s["parameters"]["rot_damping"]
    assert p["value"] == pytest.approx(ROT_DAMPING, rel=0.05)
    assert p["low"] <= ROT_DAMPING <= p["high"]
    assert list(s["parameters"]) == ["rot_damping"]  # radial damping: not identifiable
    assert 'damping = "50 N s/m"' in s["bushing_block"]


GOOD = "force_N,elongation_mm\n" + "".join(f"{100 * i},{0.2 + 0.0002 * i}\n" for i in range(1, 9))


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("elongation_mm\n" + "0.2\n" * 8, ("missing column 'force'",)),
        ("force_N,elongation_mm,temp_C\n" + "1,2,3\n" * 8, ("column 3 'temp_C'", "unknown")),
        ("force,elongation_mm\n" + "1,2\n" * 8, ("column 1 'force'", "missing unit")),
        ("force_parsec,elongation_mm\n" + "1,2\n" * 8, ("column 1 'force_parsec'",)),
        ("force_N,elongation_mm\n100,0.2\n200,0.3\n", ("2 data rows", "at least 5")),
        (GOOD.replace("300,", "150,"), ("row 4", "'force_N'", "increase")),
        (GOOD.replace("0.2008", "nan"), ("row 5", "'elongation_mm'", "not finite")),
        (GOOD.replace("0.2008", ""), ("row 5", "'elongation_mm'", "empty")),
        (GOOD.replace("0.2008", "0,2"), ("row 5", "values")),
        (GOOD.replace("0.2008", "abc"), ("row 5", "'elongation_mm'", "'abc'")),
        (GOOD.replace("100,", "-100,"), ("row 2", "'force_N'", "> 0")),
        ("force_N,force_kN,elongation_mm\n" + "1,2,3\n" * 8, ("'force' appears 2 times",)),
        ("", ("empty file",)),
    ],
)
def test_bad_tensile_csv_exits_2_naming_row_and_column(text, words, tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    out = tmp_path / "cal"
    assert main(["calibrate", "tensile", str(path), "--chain", "tw550", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("time_s\n" + "".join(f"{i}\n" for i in range(30)), ("exactly one of", "angle_deg")),
        (
            "time_s,angle_deg,tip_x_mm\n" + "".join(f"{i},1,1\n" for i in range(30)),
            ("exactly one of",),
        ),
        ("time_s,angle_deg\n" + "".join(f"{i},1\n" for i in range(5)), ("at least 20",)),
        (
            "time_s,angle_deg\n" + "".join(f"{i},20\n" for i in range(0, 3000, 100)),
            ("at most 20 s",),
        ),
        ("time_s,tip_x_mm\n" + "".join(f"{i / 100},500\n" for i in range(30)), ("row 2", "beyond")),
        ("time_s,angle_deg\n" + "".join(f"{i / 100},0\n" for i in range(30)), ("release angle",)),
    ],
)
def test_bad_pendulum_csv_exits_2(text, words, tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    assert main(["calibrate", "pendulum", str(path), "--chain", "tw550"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


def test_bad_flags_and_chains_exit_2(tmp_path, capsys):
    path = tmp_path / "t.csv"
    path.write_text(GOOD)
    assert main(["calibrate", "tensile", str(path), "--chain", "sc400"]) == 2
    assert "no [drive] section" in capsys.readouterr().err
    assert main(["calibrate", "tensile", str(tmp_path / "none.csv"), "--chain", "tw550"]) == 2
    assert "no such file" in capsys.readouterr().err
    for links in ("1", "100000", "ten"):
        with pytest.raises(SystemExit) as exc:
            main(["calibrate", "tensile", str(path), "--chain", "tw550", "--links", links])
        assert exc.value.code == 2
        assert "--links" in capsys.readouterr().err


def test_calibrate_tensile_example():
    from test_examples import load_example

    out = load_example("calibrate_tensile_tw550").main()
    assert out["stiffness_N_per_m"] == pytest.approx(4.9846e7, rel=1e-4)
    assert out["clearance_mm"] == pytest.approx(0.019932, rel=1e-4)
    assert out["residual_um"] == pytest.approx(0.825, abs=0.001)
