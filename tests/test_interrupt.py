"""Killed runs leave the output folder absent, as before or complete, never partial;
the next run removes what a SIGKILL left; reruns write the same results."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from camchain.cli import main
from camchain.report.staging import MANIFEST, staged_folder

COMMANDS = {
    "simulate": ["simulate", "tw550", "--rpm", "3000", "--revs", "1"],
    "optimize": ["optimize", "sc400", "--design-rpm", "6000", "--limit-rpm", "8000"],
}
#: What each command prints on stderr once its computation has started.
STARTED = {"simulate": b"simulating", "optimize": b"optimising"}
TIMEOUT_S = 300  # a hang guard on a loaded machine, not a timing claim


def fake_previous_result(out):
    """An earlier complete result in `out` (what "as before" compares with)."""
    out.mkdir()
    (out / "old.txt").write_text("earlier run\n")
    digest = hashlib.sha256(b"earlier run\n").hexdigest()
    manifest = {"files": {"old.txt": {"bytes": 12, "sha256": digest}}}
    (out / MANIFEST).write_text(json.dumps(manifest))


def snapshot(folder):
    if not folder.exists():
        return None
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def is_complete(folder) -> bool:
    """Every file the manifest lists, with its digest, and nothing else."""
    manifest = json.loads((folder / MANIFEST).read_text())
    files = {str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file()} - {MANIFEST}
    if files != set(manifest["files"]):
        return False
    return all(
        hashlib.sha256((folder / name).read_bytes()).hexdigest() == entry["sha256"]
        for name, entry in manifest["files"].items()
    )


def strays(out):
    return sorted(p.name for p in out.parent.glob(f".{out.name}.partial-*"))


def writing(out) -> bool:
    """A scratch folder of the run exists (not the writability probe)."""
    return any("-probe-" not in name for name in strays(out))


class Run:
    """The command as a subprocess, its stderr collected by a thread."""

    def __init__(self, argv, out):
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "camchain.cli", *argv, "--out", str(out)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )
        self.err = b""
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for chunk in iter(lambda: self.proc.stderr.read1(4096), b""):
            self.err += chunk

    def finish(self):
        self.proc.wait(timeout=TIMEOUT_S)
        self.reader.join(timeout=10)
        return self.err.decode()


def kill_when(run, out, stage: str, started: bytes, sig: int) -> str:
    """Send `sig` during the computation (it said it started, nothing written yet)
    or during the write (as soon as its scratch folder appears); the stage hit."""
    deadline = time.monotonic() + TIMEOUT_S
    while time.monotonic() < deadline:
        if run.proc.poll() is not None:
            return "finished"
        if stage == "write" and writing(out):
            run.proc.send_signal(sig)
            return "write"
        if stage == "run" and started in run.err and not writing(out):
            time.sleep(0.2)  # into the computation
            run.proc.send_signal(sig)
            return "run"
        time.sleep(0.002)
    run.proc.kill()
    raise AssertionError(f"{stage}: no answer within {TIMEOUT_S} s")


CASES = [
    (command, stage, sig)
    for command in COMMANDS
    for stage in ("run", "write")
    for sig in (signal.SIGKILL, signal.SIGINT)
]


@pytest.mark.parametrize(
    ("command", "stage", "sig"), CASES, ids=[f"{c}-{s}-{g.name}" for c, s, g in CASES]
)
def test_killed_run_leaves_no_partial_result(command, stage, sig, tmp_path):
    out = tmp_path / "res"
    if stage == "write":  # an earlier result the interrupted one must not spoil
        fake_previous_result(out)
    before = snapshot(out)
    run = Run(COMMANDS[command], out)
    hit = kill_when(run, out, stage, STARTED[command], sig)
    err = run.finish()
    assert "Traceback" not in err, err
    after = snapshot(out)
    assert after is None or after == before or is_complete(out), (hit, sorted(after or ()))
    assert hit == stage  # the signal landed where the case says
    if sig == signal.SIGINT:  # the run cleaned up after itself
        assert run.proc.returncode in (130, 0), err
        assert strays(out) == []
    # The next run beside it removes what a killed run left.
    with staged_folder(out) as scratch:
        (scratch / "next.txt").write_text("next run\n")
    assert strays(out) == [] and is_complete(out)


def test_reused_folder_holds_one_run_and_stale_scratch_goes(tmp_path, capsys):
    out = tmp_path / "res"
    assert main(["torque", "sc400", "--rpm", "6000", "--points", "90", "--out", str(out)]) == 0
    assert any(name.startswith("camshaft_") for name in snapshot(out))
    # What a SIGKILLed run leaves: a scratch folder of a process that is gone.
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".res.partial-{dead.pid}-abc"
    stale.mkdir()
    (stale / "drive.nc.part").write_bytes(b"\0" * 100)
    assert main(["torque", "tw550", "--rpm", "6000", "--points", "90", "--out", str(out)]) == 0
    # Every file is of the second run (inlet_*, exhaust_*), none left from the first.
    assert is_complete(out)
    assert not any(name.startswith("camshaft_") for name in snapshot(out))
    assert strays(out) == []


#: Attributes that say when and how long a run ran: kept out of the compared data.
CLOCK_ATTRS = ("wall_time_s", "cpu_time_s", "history")


def same_run(a, b) -> None:
    """Two result folders of the same command hold the same data: every file
    byte-identical except netCDF, whose Datasets are identical apart from CLOCK_ATTRS."""
    import xarray as xr

    names = json.loads((a / MANIFEST).read_text())["files"]
    assert names.keys() == json.loads((b / MANIFEST).read_text())["files"].keys()
    for name in names:
        if not name.endswith(".nc"):
            assert (a / name).read_bytes() == (b / name).read_bytes(), name
            continue
        x, y = (xr.load_dataset(f / name, engine="h5netcdf") for f in (a, b))
        for ds in (x, y):
            for key in CLOCK_ATTRS:
                ds.attrs.pop(key, None)
        assert x.identical(y), name


def test_rerun_is_bit_identical_apart_from_the_clock(tmp_path, capsys):
    runs = {
        "simulate": ["simulate", "tw550", "--rpm", "3000", "--revs", "0.25"],
        "torque": ["torque", "tw550", "--rpm", "6000", "--points", "90"],
    }
    for command, argv in runs.items():
        for copy in ("a", "b"):
            assert main([*argv, "--out", str(tmp_path / command / copy)]) == 0
        same_run(tmp_path / command / "a", tmp_path / command / "b")
    import xarray as xr

    with xr.open_dataset(tmp_path / "simulate/a/drive.nc", engine="h5netcdf") as ds:
        assert ds.attrs["wall_time_s"] > 0  # the clocks are kept, in their own attributes
        assert ds.attrs["cpu_time_s"] > 0
