"""Headline figures of a drive run, by the spans of thesis fig. 12.

The loop is split into the six regions of the thesis: the slack span (leaving
the crank), each cam sprocket, the span between them, the tight span
(entering the crank) and the crank. Per span: RMS tension and the converging
peak figure (mean of per-revolution maxima, camchain.drive.statistics); the
tensioner's force, travel and time in contact with its pad; guide forces;
cam timing error.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from camchain.drive.results import first_seen, region_codes, regions
from camchain.drive.statistics import masked, mean_of_revolution_maxima, rms


def span_names(sprockets: list[str], driver: str) -> dict[str, str]:
    """Region label (a sprocket name or 'a->b') -> thesis name: the span
    leaving the driver is 'slack', the one entering it 'tight', a span between
    two driven sprockets 'between' (if there is one), the driver itself by
    its sprocket name (tw550: 'crank')."""
    out = {n: n for n in sprockets}
    spans = [f"{a}->{b}" for a in sprockets for b in sprockets if a != b]
    between = [s for s in spans if driver not in s.split("->")]
    for s in spans:
        a, b = s.split("->")
        if a == driver:
            out[s] = "slack"
        elif b == driver:
            out[s] = "tight"
        elif len(between) <= 2:
            out[s] = "between"
    return out


def _names(ds: xr.Dataset) -> dict[str, str]:
    return span_names([str(s) for s in ds["sprocket"].values], str(ds.attrs["driver"]))


def thesis_region_codes(ds: xr.Dataset, model=None) -> tuple[np.ndarray, list[str]]:
    """(time, joint) integer codes into the thesis region names (see `span_names`)."""
    codes, labels = region_codes(ds, model)
    names = _names(ds)
    thesis = [names.get(r, r) for r in labels]
    distinct = list(dict.fromkeys(thesis))
    to_thesis = np.array([distinct.index(name) for name in thesis])
    return to_thesis[codes], distinct


def thesis_regions(ds: xr.Dataset, model=None) -> np.ndarray:
    """(time, joint) array of thesis region names (see `span_names`)."""
    codes, names = thesis_region_codes(ds, model)
    return np.array(names, dtype=object)[codes]


def span_figures(ds: xr.Dataset, model=None) -> dict[str, dict]:
    """Per region: RMS tension and the mean (and SE) of its per-revolution maxima [N]."""
    tension = ds["tension"].values
    codes, names = thesis_region_codes(ds, model)
    rpm = float(ds.attrs["crank_speed_rpm"])
    period = 60.0 / abs(rpm) if rpm else math.inf
    t = ds["time"].values
    out = {}
    for code in first_seen(codes):
        name = names[code]
        sel = masked(tension, codes == code)
        peak = mean_of_revolution_maxima(sel, t, period) if math.isfinite(period) else None
        out[name] = {
            "rms_N": rms(sel),
            "peak_N": peak.mean if peak else math.nan,
            "peak_se_N": peak.se if peak else math.nan,
            "peak_revolutions": peak.n if peak else 0,
        }
    return out


def tensioner_figures(ds: xr.Dataset, index: int = 0) -> dict:
    """Force (mean, min, max), travel peak to peak and time share in contact."""
    force = ds["plunger_force"].isel(tensioner=index).values
    x = ds["plunger_displacement"].isel(tensioner=index).values
    contact = (
        ds["plunger_contact"].isel(tensioner=index).values
        if "plunger_contact" in ds
        else (force > 0).astype(float)
    )
    out = {
        "force_mean_N": float(force.mean()),
        "force_min_N": float(force.min()),
        "force_max_N": float(force.max()),
        "travel_pp_mm": float((x.max() - x.min()) * 1e3),
        "contact_fraction": float(contact.mean()),
        "samples_in_full_contact": float(np.mean(contact >= 1.0)),
    }
    if "hpc_pressure" in ds:
        p = ds["hpc_pressure"].isel(tensioner=index).values
        out["hpc_pressure_mean_MPa"] = float(p.mean() * 1e-6)
        out["hpc_pressure_max_MPa"] = float(p.max() * 1e-6)
    return out


def case(ds: xr.Dataset, model=None) -> dict:
    """One `cases` entry of ``camchain simulate --json``."""
    a = ds.attrs
    out = {
        "rpm": float(a["crank_speed_rpm"]),
        "spans": span_figures(ds, model),
    }
    if ds.sizes.get("tensioner", 0):
        out["tensioner"] = tensioner_figures(ds)
    out["guide_force_max_N"] = {
        str(g): float(ds["guide_force"].sel(guide=g).max()) for g in ds["guide"].values
    }
    driver = str(a["driver"])
    out["timing_error_pp_deg"] = {
        str(s): float(np.degrees(np.ptp(ds["timing_error"].sel(sprocket=s).values)))
        for s in ds["sprocket"].values
        if s != driver
    }
    wall = float(a["wall_time_s"])
    out["dt_s"] = float(a["dt"])
    out["sample_interval_s"] = float(a.get("sample_interval", a["dt"] * a["sample_every_steps"]))
    out["simulated_s"] = float(a["t_end"])
    out["wall_s"] = wall
    out["real_time_factor"] = float(a["t_end"]) / wall if wall > 0 else math.nan
    out["status"] = str(a["status"])
    return out


def static_figures(st: xr.Dataset, model) -> dict:
    """The chain at rest (camchain.drive.static_preload) by thesis span:
    tension per span, plunger position, free travel and force, guide forces."""
    rest = xr.Dataset(
        {
            "link_x": (("time", "link"), st["link_x"].values[None]),
            "link_y": (("time", "link"), st["link_y"].values[None]),
        }
    )
    names = span_names(model.sprocket_names, model.sprocket_names[model.driver_index])
    where = np.vectorize(lambda r: names.get(r, r), otypes=[object])(regions(rest, model))[0]
    tension = st["tension"].values
    spans = {}
    for name in dict.fromkeys(where):
        sel = tension[where == name]
        spans[str(name)] = {
            "mean_N": float(sel.mean()),
            "min_N": float(sel.min()),
            "max_N": float(sel.max()),
        }
    from camchain.drive.tensioner import static_force

    tensioners = {}
    for k, t in enumerate(model.config.tensioners):
        x = float(st["plunger_displacement"].values[k])
        tensioners[t.name] = {
            "kind": t.kind,
            "installed_position_mm": t.installed_position * 1e3,
            "plunger_mm": x * 1e3,
            "free_travel_mm": (t.stroke - x) * 1e3,
            "force_N": float(st["plunger_force"].values[k]),
            "spring_force_N": t.spring_force(x),
            "law_force_N": static_force(t, x),
        }
    return {
        "spans": spans,
        "tensioners": tensioners,
        "guide_force_N": {
            str(g): float(v)
            for g, v in zip(st["guide"].values, st["guide_force"].values, strict=True)
        },
        "converged": bool(st.attrs["converged"]),
    }
