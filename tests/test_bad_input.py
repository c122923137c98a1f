"""The bad-input corpus: every case exits with status 2, prints at most two lines on
stderr without a traceback, names the field, finishes within 10 s and leaves nothing
behind. Cases run in-process through ``camchain.cli.main``; a few run as a
subprocess to see what a user sees (encodings, tracebacks)."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
from collections import Counter
from dataclasses import dataclass, field

import pytest

from camchain.cli import main
from config_mutation import DELETE, dumps, engine_data, mutated

TIME_LIMIT_S = 10


@dataclass(frozen=True)
class Case:
    section: str  # command or config section, for the counts in the note
    argv: tuple[str, ...]  # "{config}" is the changed engine, "{tmp}" the test folder
    words: tuple[str, ...]  # the message names these (the field, the flag)
    engine: str = "sc400"
    changes: tuple = ()  # (path, value) applied to the engine's parsed TOML
    files: dict = field(default_factory=dict)  # name -> bytes written beside it

    @property
    def id(self) -> str:
        return f"{self.section}:{' '.join(self.argv)}:{self.changes}"[:90]


def flag(section, *argv, words):
    return Case(section, argv, tuple(words))


def config(section, path, value, words, engine="sc400", command="torque", extra=()):
    return Case(section, (command, "{config}", *extra), tuple(words), engine, ((path, value),))


OPTIMIZE = ("optimize", "sc400", "--design-rpm", "6000", "--limit-rpm", "9000")
LOBE = "camshafts[0].lobes[0]"
FOLLOWER = f"{LOBE}.follower"
BUCKET = "camshafts[0].lobes[0].follower"  # tw550 has bucket tappets
DRIVE = "drive"


def sim(section, path, value, words):
    return config(section, f"{DRIVE}.{path}", value, words, engine="tw550", command="simulate")


def lift_csv(rows) -> bytes:
    return ("angle_deg,lift_mm\n" + "".join(f"{a},{s}\n" for a, s in rows)).encode()


def good_lift_rows():
    """A closed-open-closed lift over 0..300 cam deg: 8 mm peak, 120 deg event."""
    rows = []
    for a in range(0, 301, 2):
        u = (a - 90) / 120
        rows.append((a, f"{8 * math.sin(math.pi * u) ** 4:.5f}" if 0 < u < 1 else "0"))
    return rows


def table_case(name, rows_or_bytes, words):
    data = rows_or_bytes if isinstance(rows_or_bytes, bytes) else lift_csv(rows_or_bytes)
    return Case(
        "lift",
        ("torque", "{config}"),
        tuple(words),
        "sc400",
        ((f"{LOBE}.lift", {"law": "table", "file": name}),),
        {name: data},
    )


ROWS = good_lift_rows()
NAN_ROW = [*ROWS[:60], (ROWS[60][0], "nan"), *ROWS[61:]]
UNSORTED = [*ROWS[:50], ROWS[51], ROWS[50], *ROWS[52:]]
TWO_TURNS = [(a, s) for a, s in ROWS] + [(a + 302, s) for a, s in ROWS]

CASES = [
    # --- torque: flags
    *[
        flag("torque", "torque", "sc400", "--rpm", v, words=["--rpm"])
        for v in ["nan", "inf", "-inf", "1e9", "0", "-6000", "", ",", "6000 mm", "6000;8000"]
    ],
    *[
        flag("torque", "torque", "sc400", "--rpm", v, words=["--rpm"])
        for v in ["9**9**9 rpm", "1" * 300, "6000 1/min", "fast", "6e5 rpm", "nan rpm"]
    ],
    flag("torque", "torque", "sc400", "--points", "10", words=["--points", "90"]),
    flag("torque", "torque", "sc400", "--points", "50000000", words=["--points", "--max-points"]),
    flag("torque", "torque", "sc400", "--points", "nan", words=["--points"]),
    flag("torque", "torque", "sc400", "--points", "-5", words=["--points"]),
    flag("torque", "torque", "sc400", "--max-points", "0", words=["--max-points"]),
    flag("torque", "torque", "sc400", "--out", "{tmp}/file.txt", words=["--out", "not a folder"]),
    flag("torque", "torque", "sc400", "--out", "/proc/camchain-out", words=["--out", "cannot"]),
    flag("torque", "torque", "sc400", "--out", "{tmp}/other", words=["--out", "not a camchain"]),
    flag("torque", "torque", "sc400", "--out", "{tmp}/" + "d" * 300, words=["--out", "too long"]),
    flag("torque", "torque", "no_such.toml", words=["no_such.toml", "sc400"]),
    flag("torque", "torque", "{tmp}/binary.toml", words=["binary.toml", "binary"]),
    flag("torque", "torque", "{tmp}/utf16.toml", words=["utf16.toml", "UTF-16"]),
    flag("torque", "torque", "{tmp}/latin1.toml", words=["latin1.toml", "UTF-8"]),
    flag("torque", "torque", "{tmp}/broken.toml", words=["broken.toml", "TOML"]),
    flag("torque", "torque", "{tmp}/" + "x" * 5000 + ".toml", words=["config", "too long"]),
    flag("torque", "torque", "{tmp}", words=["a folder"]),
    flag("torque", "torque", "sc400", "--bogus", words=["--bogus"]),
    # --- optimize: flags
    *[
        flag("optimize", *OPTIMIZE[:3], v, *OPTIMIZE[4:], words=["--design-rpm"])
        for v in ["nan", "inf", "0", "-1", "1e9", "abc", "6000 mm"]
    ],
    *[
        flag("optimize", *OPTIMIZE[:4], "--limit-rpm", v, words=["--limit-rpm"])
        for v in ["nan", "inf", "0", "8000,nan", "1e9"]
    ],
    *[
        flag("optimize", *OPTIMIZE, *extra, words=words)
        for extra, words in [
            (("--degree", "1000"), ["--degree", "--max-degree"]),
            (("--degree", "3"), ["--degree"]),
            (("--degree", "nan"), ["--degree"]),
            (("--check-timing-tol", "nan"), ["--check-timing-tol"]),
            (("--check-timing-tol", "-1"), ["--check-timing-tol"]),
            (("--range", "1000:inf"), ["--range"]),
            (("--range", "nan:8000"), ["--range"]),
            (("--lift-at", "inlet:nan:2"), ["--lift-at", "finite"]),
            (("--out", "{tmp}/file.txt"), ["--out", "not a folder"]),
            (("--out", "/proc/camchain-out"), ["--out", "cannot"]),
        ]
    ],
    # --- simulate: flags
    *[
        flag("simulate", "simulate", "tw550", "--rpm", v, words=["--rpm"])
        for v in ["nan", "inf", "1e9", "0", "-1000"]
    ],
    *[
        flag("simulate", "simulate", "tw550", "--revs", v, words=["--revs"])
        for v in ["0", "-2", "inf", "nan"]
    ],
    flag("simulate", "simulate", "tw550", "--revs", "1e9", words=["steps", "--max-steps"]),
    *[
        flag("simulate", "simulate", "tw550", "--time", v, words=["--time"])
        for v in ["-1", "0", "nan", "1e9 s", "5 mm"]
    ],
    *[
        flag("simulate", "simulate", "tw550", "--dt", v, words=["--dt"])
        for v in ["0", "-1e-6", "nan", "inf"]
    ],
    flag("simulate", "simulate", "tw550", "--dt", "-2e-5", words=["--dt", "> 0"]),
    flag("torque", "torque", "sc400", "--rpm", "-inf", words=["--rpm", "finite"]),
    flag("simulate", "simulate", "tw550", "--dt", "1e-12", words=["steps", "--max-steps"]),
    flag("simulate", "simulate", "tw550", "--max-steps", "0", words=["--max-steps"]),
    flag("sweep", "sweep", "tw550", "--max-steps", "0", words=["--max-steps"]),
    flag(
        "runup", "runup", "tw550", "--rpm", "1000:2000", "--max-steps", "-1", words=["--max-steps"]
    ),
    flag("simulate", "simulate", "tw550", "--out", "{tmp}/file.txt", words=["--out"]),
    flag("simulate", "simulate", "tw550", "--cams", "{tmp}/binary.toml", words=["binary"]),
    flag("simulate", "simulate", "sc400", words=["[drive]"]),
    # --- show
    flag("show", "show", "{tmp}/binary.toml", words=["binary.toml", "binary"]),
    flag("show", "show", "{tmp}/utf16.toml", words=["UTF-16"]),
    flag("show", "show", "{tmp}/" + "x" * 5000 + ".toml", words=["too long"]),
    flag("show", "show", "no_such.toml", words=["no_such.toml"]),
    config("show", "camshafts[0].lobes[0].valve.mass", "-46 g", ["valve.mass"], command="show"),
    flag("show", "show", words=["config"]),
    # --- engine
    config("engine", "name", DELETE, ["name"]),
    config("engine", "cylinders", 0, ["cylinders"]),
    config("engine", "cylinders", 1000, ["cylinders"]),
    config("engine", "crank_to_cam_ratio", math.nan, ["crank_to_cam_ratio", "finite"]),
    config("engine", "crank_to_cam_ratio", math.inf, ["crank_to_cam_ratio", "finite"]),
    config("engine", "crank_to_cam_ratio", 0.0, ["crank_to_cam_ratio"]),
    config("engine", "crank_to_cam_ratio", 1e300, ["crank_to_cam_ratio"]),
    config("engine", "firing_offsets_crank", ["0 deg", "360 deg"], ["firing_offsets_crank"]),
    config("engine", "firing_offsets_crank", ["nan deg"], ["firing_offsets_crank", "finite"]),
    config("engine", "colour", "red", ["colour", "unknown key"]),
    config("engine", "speeds.idle", "nan rpm", ["speeds.idle"]),
    config("engine", "speeds.idle", "1e9 rpm", ["speeds.idle", "plausible"]),
    config("engine", "speeds.limit", "45,5 rpm", ["speeds.limit", "decimal comma"]),
    config("engine", "speeds.range", ["8000 rpm", "4000 rpm"], ["range"]),
    config("engine", "speeds.report", [], ["speeds.report"]),
    config("engine", "speeds.report", ["6000 rpm"] * 2000, ["speeds.report"]),
    config("engine", "speeds.limit", "8000 1/min", ["speeds.limit", "ambiguous"]),
    # --- camshaft
    config("camshaft", "camshafts[0].base_circle_radius", "15 kg", ["base_circle_radius"]),
    config("camshaft", "camshafts[0].base_circle_radius", "nan mm", ["base_circle_radius"]),
    config("camshaft", "camshafts[0].base_circle_radius", "-15 mm", ["base_circle_radius"]),
    config("camshaft", "camshafts[0].base_circle_radius", "1e300 mm", ["base_circle_radius"]),
    config("camshaft", "camshafts[0].base_circle_radius", "9**9**9 mm", ["base_circle_radius"]),
    config("camshaft", "camshafts[0].allowable_hertz", "0 MPa", ["allowable_hertz"]),
    config("camshaft", "camshafts[0].inertia", "-1 kg m^2", ["inertia"]),
    config("camshaft", "camshafts[0].rotation", "up", ["rotation"]),
    config("camshaft", "camshafts[0].lobes", [], ["lobes"]),
    config("camshaft", "camshafts[0].bearing_friction", "0,1 N m", ["bearing_friction", "comma"]),
    config("camshaft", "camshafts[0].material.poisson_ratio", 0.5, ["poisson_ratio"]),
    config("camshaft", "camshafts[0].material.young_modulus", "nan GPa", ["young_modulus"]),
    # --- lobe
    config("lobe", f"{LOBE}.kind", "intake", ["kind"]),
    config("lobe", f"{LOBE}.cylinder", 5, ["cylinder"]),
    config("lobe", f"{LOBE}.copies", 0, ["copies"]),
    config("lobe", f"{LOBE}.max_lift_timing_crank", "nan deg", ["max_lift_timing_crank"]),
    config("lobe", f"{LOBE}.max_lift_timing_crank", "110 mm", ["max_lift_timing_crank"]),
    config("lobe", f"{LOBE}.name", DELETE, ["name"]),
    config("lobe", f"{LOBE}.valve.mass", "1e300 kg", ["valve.mass", "plausible"]),
    config("lobe", f"{LOBE}.valve.mass", "45,5 g", ["valve.mass", "decimal comma"]),
    config("lobe", f"{LOBE}.valve.spring_rate", "45 N", ["spring_rate"]),
    config("lobe", f"{LOBE}.valve.spring_preload", "-1 N", ["spring_preload"]),
    config("lobe", f"{LOBE}.valve.count", 0, ["count"]),
    # --- lift
    config("lift", f"{LOBE}.lift.duration_crank", "1000 deg", ["duration_crank"]),
    config(
        "lift",
        f"{LOBE}.lift.shape",
        [0, 0, 0, 0, math.nan, 1, 1, 1, 1, 0, 0, 0, 0],
        ["shape", "finite"],
    ),
    config("lift", f"{LOBE}.lift.shape", [0, 0, 0, 1, 0, 0, 0], ["lift", "9 control points"]),
    config("lift", f"{LOBE}.lift.shape", [0.0] * 5000, ["shape"]),
    config("lift", f"{LOBE}.lift.max_lift", "0 mm", ["max_lift"]),
    config("lift", f"{LOBE}.lift.max_lift", "8,5 mm", ["max_lift", "decimal comma"]),
    config("lift", f"{LOBE}.lift.max_lift", "9**9**9 mm", ["max_lift"]),
    config("lift", f"{LOBE}.lift.law", "spline", ["law"]),
    config(
        "lift",
        f"{LOBE}.lift",
        {
            "law": "bezier",
            "duration_crank": "270 deg",
            "control_points": ["0 mm"] * 4 + ["nan mm"] + ["1 mm"] * 4 + ["0 mm"] * 4,
        },
        ["control_points", "finite"],
    ),
    table_case("nan_row.csv", NAN_ROW, ["nan_row.csv", "finite"]),
    table_case("unsorted.csv", UNSORTED, ["unsorted.csv", "increasing"]),
    table_case("two_turns.csv", TWO_TURNS, ["two_turns.csv", "one turn"]),
    table_case("binary.csv", b"\x00\x01\x02" * 50, ["binary.csv", "binary"]),
    table_case("short.csv", ROWS[:5], ["short.csv", "8 rows"]),
    table_case("words.csv", lift_csv([*ROWS[:20], ("ten", "1")]), ["words.csv", "numbers"]),
    # --- follower
    config("follower", f"{FOLLOWER}.type", "flat", ["type"]),
    config("follower", f"{FOLLOWER}.roller_radius", "-8 mm", ["roller_radius"]),
    config("follower", f"{FOLLOWER}.tip_arm", "0 mm", ["tip_arm"]),
    config("follower", f"{FOLLOWER}.rolling_friction", 0.9, ["rolling_friction"]),
    config("follower", f"{FOLLOWER}.pivot", ["-60 mm", "26.3 mm"], ["base circle"]),
    config("follower", f"{FOLLOWER}.pivot", ["nan mm", "26.3 mm"], ["pivot"]),
    config("follower", f"{FOLLOWER}.inertia", "1e9 kg m^2", ["inertia", "plausible"]),
    config("follower", f"{FOLLOWER}.roller_widht", "11 mm", ["roller_widht"]),
    config("follower", f"{BUCKET}.diameter", "-28 mm", ["diameter"], engine="tw550"),
    config(
        "follower", f"{BUCKET}.sliding_friction", math.inf, ["sliding_friction"], engine="tw550"
    ),
    # --- drive
    sim("drive", "chain.links", 10_000_000, ["links", "max_links"]),
    sim("drive", "chain.links", 3, ["links"]),
    sim("drive", "chain.pitch", "0 mm", ["pitch"]),
    sim("drive", "chain.link_mass", "-2 g", ["link_mass"]),
    sim("drive", "chain.bushing.stiffness", "1e20 N/m", ["stiffness", "plausible"]),
    sim("drive", "chain.bushing.stiffness", "nan N/m", ["stiffness"]),
    sim("drive", "chain.bushing.stiffness", "1e13 N/m", ["stiffness", "1e+11 N/m"]),
    sim("drive", "chain.link_mass", "1e-9 g", ["steps", "--max-steps"]),
    sim("drive", "chain.bushing.clearance", "-0.02 mm", ["clearance"]),
    sim("drive", "chain.kind", "belt", ["kind"]),
    sim("drive", "chain.flank_angle", "90 deg", ["flank_angle"]),
    sim("drive", "chain.flank_end", "0.1 mm", ["flank_end", "flank_start", "0.3 mm"]),
    sim("drive", "chain.flank_start", "-0.1 mm", ["flank_start", "-0.1 mm"]),
    sim("drive", "sprockets[0].teeth", 3, ["teeth"]),
    sim("drive", "sprockets[0].teeth", 1000, ["teeth"]),
    sim("drive", "sprockets[1].backlash", "-0.01 mm", ["backlash"]),
    sim("drive", "sprockets[1].backlash", "2 mm", ["backlash", "root_depth"]),
    sim("drive", "sprockets[1].inertia", DELETE, ["inertia"]),
    sim("drive", "sprockets[1].driver", True, ["driver"]),
    sim("drive", "sprockets[1].centre", ["nan mm", "244 mm"], ["centre"]),
    sim("drive", "sprockets[1].centre", ["0 mm", "0 mm"], ["inlet"]),
    sim("drive", "sprockets[1].load", {"kind": "valve_train", "camshaft": "nope"}, ["nope"]),
    sim("drive", "sprockets[1].load", {"kind": "constant", "torque": "inf N m"}, ["torque"]),
    sim("drive", "sprockets[0].harmonics", [{"order": 0, "amplitude": "10 rpm"}], ["order"]),
    sim("drive", "guides[0].shoe.radius", "1 mm", ["radius"]),
    sim("drive", "guides[0].inertia", DELETE, ["inertia"]),
    sim("drive", "gravity", [math.nan, 0.0], ["gravity"]),
    sim("drive", "tooth_contact.restitution", 2.0, ["restitution"]),
    sim("drive", "tooth_contact.restitution", 0.0, ["restitution"]),
    sim("drive", "tooth_contact.tangential_stiffness", "0 N/m", ["tangential_stiffness"]),
    sim("drive", "guide_contact.tangential_stiffness", "5 N", ["tangential_stiffness", "N/m"]),
    sim("drive", "tooth_contact.impact_speed", "1 m/s", ["impact_speed", "no longer used"]),
    sim("drive", "guide_contact.slip_velocity", "1 mm/s", ["slip_velocity", "no longer used"]),
    sim("drive", "tooth_contact.friction", -1.0, ["friction"]),
    sim("drive", "guide_contact.stiffness", math.nan, ["stiffness"]),
    sim("drive", "run.crank_speed", "0 rpm", ["crank_speed"]),
    sim("drive", "run.crank_revs", 0, ["crank_revs"]),
    sim("drive", "run.crank_revs", 1e300, ["crank_revs"]),
    sim("drive", "run.dt", "0 s", ["dt"]),
    sim("drive", "run.sample_interval", "0 s", ["sample_interval"]),
    sim("drive", "run.step_safety", 2.0, ["step_safety"]),
    # --- tensioner
    sim("tensioner", "tensioners[0].guide", "nowhere", ["nowhere"]),
    sim("tensioner", "tensioners[0].guide", "tight_guide", ["tight_guide", "fixed"]),
    sim("tensioner", "tensioners[0].stroke", "0 mm", ["stroke"]),
    sim("tensioner", "tensioners[0].installed_extension", "20 mm", ["installed_extension"]),
    sim("tensioner", "tensioners[0].mass", "0 g", ["mass"]),
    sim("tensioner", "tensioners[0].damping", "-20 N s/m", ["damping"]),
    sim(
        "tensioner", "tensioners[0].springs", [{"preload": "-30 N", "rate": "2 N/mm"}], ["preload"]
    ),
    sim("tensioner", "tensioners[0].axis_angle", "inf deg", ["axis_angle"]),
    sim("tensioner", "tensioners[0].pad", ["1e30 mm", "0 mm"], ["pad", "plausible"]),
]


def _files(tmp_path):
    (tmp_path / "file.txt").write_text("not a folder\n")
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "mine.txt").write_text("keep me\n")
    (tmp_path / "binary.toml").write_bytes(bytes(range(256)) * 4)
    (tmp_path / "utf16.toml").write_bytes('name = "x"\n'.encode("utf-16"))
    (tmp_path / "latin1.toml").write_bytes('name = "moteur à came"\n'.encode("latin-1"))
    (tmp_path / "broken.toml").write_text("name = [unclosed\n")


def snapshot(folder):
    return sorted(
        (str(p.relative_to(folder)), p.stat().st_size if p.is_file() else -1)
        for p in folder.rglob("*")
    )


class Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise Timeout(f"no answer within {TIME_LIMIT_S} s")


def run_in_process(argv, capsys) -> tuple[int, str]:
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(TIME_LIMIT_S)
    try:
        code = main(list(argv))
    except SystemExit as exc:  # argparse errors
        code = exc.code
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    return code, capsys.readouterr().err


def prepare(case: Case, tmp_path) -> list[str]:
    _files(tmp_path)
    for name, data in case.files.items():
        (tmp_path / name).write_bytes(data)
    argv = [a.replace("{tmp}", str(tmp_path)) for a in case.argv]
    if case.changes:
        data = engine_data(case.engine)
        for path, value in case.changes:
            data = mutated(data, path, value)
        config_path = tmp_path / "engine.toml"
        config_path.write_text(dumps(data))
        argv = [str(config_path) if a == "{config}" else a for a in argv]
    return argv


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_is_one_clear_message(case, tmp_path, capsys, monkeypatch):
    argv = prepare(case, tmp_path)
    monkeypatch.chdir(tmp_path)  # a stray file would land here
    before = snapshot(tmp_path)
    code, err = run_in_process(argv, capsys)
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert 1 <= len(lines) <= 2, err
    assert len(err) < 600, err  # nothing long echoed back
    for word in case.words:
        assert word in err, (word, err)
    assert snapshot(tmp_path) == before  # nothing written, no scratch folder left


def test_corpus_covers_every_command_and_section():
    counts = Counter(c.section for c in CASES)
    for section in (
        "torque",
        "optimize",
        "simulate",
        "show",
        "engine",
        "camshaft",
        "lobe",
        "lift",
        "follower",
        "drive",
        "tensioner",
    ):
        assert counts[section] >= 5, (section, counts)
    assert len(CASES) >= 100


SUBPROCESS_CASES = [
    ("torque", "{tmp}/binary.toml"),
    ("torque", "{tmp}/utf16.toml"),
    ("show", "{tmp}/" + "x" * 5000 + ".toml"),
    ("simulate", "tw550", "--revs", "inf"),
    ("torque", "sc400", "--rpm", "9**9**9 rpm"),
]


@pytest.mark.parametrize("argv", SUBPROCESS_CASES, ids=[" ".join(a)[:40] for a in SUBPROCESS_CASES])
def test_bad_input_as_the_user_sees_it(argv, tmp_path):
    _files(tmp_path)
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    proc = subprocess.run(
        [sys.executable, "-m", "camchain.cli", *argv],
        capture_output=True,
        timeout=60,
        cwd=tmp_path,
    )
    err = proc.stderr.decode("utf-8")
    assert proc.returncode == 2, err
    assert "Traceback" not in err and proc.stdout == b""
    assert len(err.strip().splitlines()) == 1
