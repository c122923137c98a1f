"""The plot of a drive run laid out like thesis fig. 12: camshaft torque,
tensioner displacement and force versus crank angle, cam sprocket speeds on
their own axis, and the tension of one tracked link versus its position along
the path with the six regions marked."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from camchain.report.page.display import shown
from camchain.report.plots import _pyplot, save


def crank_angle_deg(ds: xr.Dataset, driver: int) -> np.ndarray:
    """Crank angle turned since the first sample [deg], in the running sense."""
    speed = ds["sprocket_speed"].isel(sprocket=driver).values
    t = ds["time"].values
    turned = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])
    return np.degrees(turned)


def link_position(ds: xr.Dataset, teeth: int, joint: int = 0) -> np.ndarray:
    """Where joint `joint` is along the loop, in link pitches from the crank
    exit (the thesis fig. 12 numbering), at every sample: pin j is assembled j
    pitches from the exit and moves one pitch per crank tooth."""
    turns = ds["time"].values * float(ds.attrs["crank_speed_rpm"]) / 60.0
    return (joint + turns * teeth) % ds.sizes["joint"]


def drive_cycle_plot(
    ds: xr.Dataset,
    where: np.ndarray,
    path: Path,
    driver: int,
    driver_teeth: int,
    title: str,
    joint: int = 0,
) -> Path:
    """Thesis fig. 12 layout. `where`: (time, joint) region names (see
    camchain.drive.headline.thesis_regions)."""
    plt = _pyplot()
    angle = crank_angle_deg(ds, driver)
    fig, axes = plt.subplots(4, 1, figsize=(9, 11))
    ax = axes[0]
    cams = [s for i, s in enumerate(ds["sprocket"].values) if i != driver]
    torque = ds["load_torque"]
    for s in cams:
        ax.plot(angle, torque.sel(sprocket=s), lw=0.8, label=f"{s} camshaft")
    ax.set(xlabel="crank angle [deg]", ylabel=f"camshaft torque [{torque.attrs['units']}]")
    ax.legend(fontsize=8, loc="upper right")

    ax = axes[1]
    if ds.sizes.get("tensioner", 0):
        force = ds["plunger_force"].isel(tensioner=0)
        ax.plot(angle, force, "C0", lw=0.8)
        ax.set_ylabel(f"tensioner force [{force.attrs['units']}]", color="C0")
        travel = ds["plunger_displacement"].isel(tensioner=0)
        x, x_unit = shown(travel.values, travel.attrs["units"])
        twin = ax.twinx()
        twin.plot(angle, x, "C1", lw=0.8)
        twin.set_ylabel(f"plunger displacement [{x_unit}]", color="C1")
    ax.set(xlabel="crank angle [deg]")

    ax = axes[2]
    speed = ds["sprocket_speed"]
    for s in cams:
        w, w_unit = shown(speed.sel(sprocket=s).values, speed.attrs["units"])
        ax.plot(angle, w, lw=0.8, label=str(s))
        ax.set(ylabel=f"cam sprocket speed [{w_unit}]")
    ax.set(xlabel="crank angle [deg]")
    ax.legend(fontsize=8, loc="upper right")

    ax = axes[3]
    pos = link_position(ds, driver_teeth, joint)
    tension = ds["tension"].sel(joint=joint).values
    tension_unit = ds["tension"].attrs["units"]
    region = where[:, joint]
    order = list(dict.fromkeys(region))
    for k, name in enumerate(order):
        sel = region == name
        ax.plot(pos[sel], tension[sel], ".", ms=1.5, color=f"C{k}", label=str(name))
        # Label each region at the middle of where the tracked link passed it.
        ax.annotate(
            str(name),
            (float(np.median(pos[sel])), 1.0),
            xycoords=("data", "axes fraction"),
            ha="center",
            va="top",
            fontsize=8,
            color=f"C{k}",
        )
    ax.set(
        xlim=(0, ds.sizes["joint"]),
        xlabel=f"position of joint {joint} along the path [link pitches from the crank exit]",
        ylabel=f"link tension [{tension_unit}]",
    )
    for a in axes:
        a.grid(alpha=0.3)
    fig.suptitle(title)
    return save(fig, path)
