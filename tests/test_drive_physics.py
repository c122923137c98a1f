"""Chain-drive physics against closed forms (DESIGN.md 8): the two-sprocket
drive. The free-chain checks (straight strand N (c + T/k), energy of an
undamped spinning loop, centrifugal tension m' v^2) are Rust tests in
crates/camchain-core/tests/chain_physics.rs. Convergence under step halving
is shown over ensembles (the runs are chaotic): tests/test_drive_step_convergence.py."""

import math

import numpy as np
import pytest

from camchain.drive import compile_drive, simulate, tension_at
from camchain.drive.cases import two_sprocket_drive

RPM = 1000.0
TEETH = 18
LOAD = 5.0  # N m
VISCOUS = 1e-4  # N m s, the driven bearing of two_sprocket_drive
T_END = 0.25
SETTLE = 0.05


def _run(safety: float):
    cfg = two_sprocket_drive(teeth=TEETH, load_torque=f"{LOAD} N m", rpm=RPM, tensioned=True)
    model = compile_drive(cfg)
    ds = simulate(model, t_end=T_END, settle_time=SETTLE, safety=safety, progress=False)
    assert ds.attrs["status"] == "running", ds.attrs["diagnostic"]
    centre_distance = cfg.sprockets[1].centre[1]
    r = model.pitch_radius[0]
    # Counter-clockwise travel: the left span runs into the driver (tight).
    tight = tension_at(ds, (-r, centre_distance / 2))
    slack = tension_at(ds, (r, centre_distance / 2))
    return ds, tight, slack, r


@pytest.fixture(scope="module")
def run_coarse():
    return _run(0.5)


def test_tight_minus_slack_tension_is_load_torque_over_pitch_radius(run_coarse):
    ds, tight, slack, r = run_coarse
    omega = ds["sprocket_speed"].sel(sprocket="driven").mean().item()
    assert omega == pytest.approx(RPM * 2 * math.pi / 60, rel=1e-3)
    torque = LOAD + VISCOUS * omega
    difference = tight.mean().item() - slack.mean().item()
    # Chordal action and the wedge of the teeth share the load a little
    # differently from a belt; 2 % is the closed form's reach here.
    assert difference == pytest.approx(torque / r, rel=0.02)
    # The driven sprocket sees the same torque from the chain, and the slider
    # spring (400 N) carries both spans.
    chain_torque = ds["sprocket_chain_torque"].sel(sprocket="driven").mean().item()
    assert chain_torque == pytest.approx(torque, rel=0.01)
    assert tight.mean().item() + slack.mean().item() == pytest.approx(400.0, rel=0.03)


def _spectrum(series):
    x = series.values - series.values.mean()
    dt = float(series.time[1] - series.time[0])
    f = np.fft.rfftfreq(len(x), dt)
    a = np.abs(np.fft.rfft(x * np.hanning(len(x))))
    return f, a


def test_tension_spectrum_peaks_at_the_tooth_meshing_frequency(run_coarse):
    _, tight, slack, _ = run_coarse
    f_mesh = TEETH * RPM / 60
    f, a = _spectrum(slack)
    # The Hann window spreads a line over its main lobe, two bins either side;
    # the slack span's mesh line sits on a hump of 290-300 Hz (its 295 and 300
    # Hz bins within 4 % of each other since contacts at rest are damped at
    # their ceiling, 100 N s/m, not at m_pin / dt_limit, 354).
    lobe = 2 * (f[1] - f[0])
    band = f > 20.0  # leave out the mean drift
    peak = f[band][np.argmax(a[band])]
    assert abs(peak - f_mesh) <= lobe, f"slack span peaks at {peak} Hz, mesh {f_mesh} Hz"
    resolution = 1.0 / (T_END - SETTLE)
    # The tight span carries the meshing line and its harmonics well above the rest.
    f, a = _spectrum(tight)
    at_mesh = a[np.abs(f - f_mesh) <= resolution].max()
    assert at_mesh > 10 * np.median(a[band])
