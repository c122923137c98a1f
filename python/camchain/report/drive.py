"""Tables and plots of a timing-drive simulation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from camchain.report.page.display import shown
from camchain.report.plots import _pyplot, save

RPM = 60.0 / (2.0 * np.pi)


def summary_table(stats: dict, ds: xr.Dataset) -> str:
    """The drive summary in engineering units."""
    a = ds.attrs
    lines = [
        f"timing drive at {a['crank_speed_rpm']:.0f} crank rpm: {a['t_end'] - a['settle_time']:.4f}"
        f" s recorded after {a['settle_time']:.4f} s settling, step {a['dt'] * 1e6:.3f} us "
        f"({a['dt_rule']})",
        f"  chain tension: peak {stats['tension_peak']:.1f} N, RMS {stats['tension_rms']:.1f} N, "
        f"mean of each link's peak {stats['tension_peak_per_link']:.1f} N",
    ]
    regions = [
        k.removeprefix("tension_peak_")
        for k in stats
        if k.startswith("tension_peak_") and k != "tension_peak_per_link"
    ]
    for name in regions:
        lines.append(
            f"    {name:<18} peak {stats['tension_peak_' + name]:8.1f} N   "
            f"RMS {stats['tension_rms_' + name]:8.1f} N"
        )
    if "plunger_force_max" in stats:
        lines.append(
            f"  tensioner: max force {stats['plunger_force_max']:.1f} N, plunger travel "
            f"range {stats['plunger_travel_range'] * 1e3:.3f} mm"
        )
    for key in (k for k in stats if k.startswith("guide_force_max_")):
        lines.append(
            f"  guide {key.removeprefix('guide_force_max_')}: max force {stats[key]:.1f} N"
        )
    for s in ds["sprocket"].values:
        lines.append(
            f"  sprocket {s:<8} mean {stats[f'speed_mean_{s}'] * RPM:8.1f} rpm, fluctuation "
            f"{stats[f'speed_fluctuation_{s}'] * RPM:7.1f} rpm, timing error range "
            f"{np.rad2deg(stats[f'timing_error_range_{s}']):.3f} deg"
        )
    return "\n".join(lines)


def drive_plot(ds: xr.Dataset, path: Path, joint: int = 0) -> Path:
    """Tension of one tracked joint, tensioner force and travel, sprocket speeds."""
    plt = _pyplot()
    t, t_unit = shown(ds["time"].values, ds["time"].attrs.get("units", "s"))
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    axes[0].plot(t, ds["tension"].sel(joint=joint), lw=0.8)
    axes[0].set_ylabel(f"tension, joint {joint} [{ds['tension'].attrs['units']}]")
    if ds.sizes.get("tensioner", 0):
        force = ds["plunger_force"].isel(tensioner=0)
        axes[1].plot(t, force, lw=0.8, label="force")
        travel = ds["plunger_displacement"].isel(tensioner=0)
        x, x_unit = shown(travel.values, travel.attrs["units"])
        twin = axes[1].twinx()
        twin.plot(t, x, "C1", lw=0.8)
        twin.set_ylabel(f"plunger travel [{x_unit}]", color="C1")
        axes[1].set_ylabel(f"tensioner force [{force.attrs['units']}]")
    speed = ds["sprocket_speed"]
    for s in ds["sprocket"].values:
        w, w_unit = shown(speed.sel(sprocket=s).values, speed.attrs["units"])
        axes[2].plot(t, w, lw=0.8, label=str(s))
        axes[2].set_ylabel(f"sprocket speed [{w_unit}]")
    axes[2].set_xlabel(f"time [{t_unit}]")
    axes[2].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title(f"timing drive at {ds.attrs['crank_speed_rpm']:.0f} crank rpm")
    return save(fig, path)


def static_table(figures: dict, engine: str) -> str:
    """The chain at rest (``camchain simulate --static``) in engineering units."""
    lines = [f"{engine} timing drive at rest (static pre-load, thesis 5.3.1)"]
    if not figures["converged"]:
        lines.append("  WARNING: the pre-load relaxation did not converge")
    for name, s in figures["spans"].items():
        lines.append(
            f"  {name:<10} tension mean {s['mean_N']:7.1f} N   min {s['min_N']:7.1f} N   "
            f"max {s['max_N']:7.1f} N"
        )
    for name, t in figures["tensioners"].items():
        lines.append(
            f"  tensioner {name} ({t['kind']}, body at {t['installed_position_mm']:+.2f} mm): "
            f"plunger at {t['plunger_mm']:.2f} mm, free travel {t['free_travel_mm']:.2f} mm, "
            f"force {t['force_N']:.1f} N (springs {t['spring_force_N']:.1f} N, law at rest "
            f"{t['law_force_N']:.1f} N)"
        )
    for name, f in figures["guide_force_N"].items():
        lines.append(f"  guide {name}: chain force {f:.1f} N")
    return "\n".join(lines)
