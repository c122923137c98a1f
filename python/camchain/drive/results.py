"""Results of a drive run as an xarray Dataset (coordinates with units), netCDF I/O."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from camchain._core import RECORDED_FIELDS


def _var(dims, data, units: str, long_name: str) -> xr.Variable:
    return xr.Variable(dims, np.asarray(data), attrs={"units": units, "long_name": long_name})


def field_variables(values: dict, leading: tuple[str, ...] = ()) -> dict[str, xr.Variable]:
    """One variable per recorded field of the core (its table RECORDED_FIELDS:
    name, unit, long name, dimension, sampling), from `values` keyed by name."""
    out = {}
    for f in RECORDED_FIELDS:
        v = _var((*leading, f["dim"]), values[f["name"]], f["unit"], f["long_name"])
        if f["sampling"] == "mean" and leading:
            v.attrs["note"] = "averaged over each sample interval (anti-alias)"
        out[f["name"]] = v
    return out


def coordinates(model) -> dict:
    n = model.n_links
    return {
        "joint": xr.Variable(("joint",), np.arange(n), attrs={"units": "1", "long_name": "joint"}),
        "link": xr.Variable(("link",), np.arange(n), attrs={"units": "1", "long_name": "link"}),
        "sprocket": ("sprocket", model.sprocket_names),
        "guide": ("guide", model.guide_names),
        "tensioner": ("tensioner", model.tensioner_names),
    }


def to_dataset(records: dict, model, attrs: dict, reference_angle=None) -> xr.Dataset:
    """Dataset from the core's records (see camchain._core.Simulation.records).
    The timing error is referenced to the sprocket angles `reference_angle`
    (the chain at rest after the pre-load: cam timing is set on the tensioned
    chain at rest), default those of the assembled wrap."""
    sense = model.config.sense
    t = records["time"]
    data = field_variables(records, ("time",))
    teeth = [sp.teeth for sp in model.config.sprockets]
    phi0 = np.asarray(model.wrap.sprocket_angle if reference_angle is None else reference_angle)
    k0 = model.driver_index
    turned = sense * (records["sprocket_angle"] - phi0)
    ideal = turned[:, [k0]] * teeth[k0] / np.asarray(teeth)
    data["timing_error"] = _var(
        ("time", "sprocket"),
        turned - ideal,
        "rad",
        "sprocket angle lead over the ideal tooth ratio to the driver (cam timing error)",
    )
    coords = {
        "time": xr.Variable(("time",), t, attrs={"units": "s", "long_name": "time"}),
        **coordinates(model),
    }
    ds = xr.Dataset({**data, **layout_variables(model)}, coords=coords, attrs=attrs)
    ds.attrs.update(describe(model))
    codes, labels = region_codes(ds)
    used = first_seen(codes)
    # The file numbers only the regions the run visits, in order of appearance.
    renumber = np.zeros(len(labels), dtype=np.int8)
    renumber[used] = np.arange(len(used))
    ds["joint_region"] = xr.Variable(
        ("time", "joint"),
        renumber[codes],
        {
            "units": "1",
            "long_name": "where the joint is: on a sprocket or in the span between two",
            "flag_values": np.arange(len(used), dtype=np.int8),
            "flag_meanings": " ".join(labels[c] for c in used),
        },
    )
    return ds


def first_seen(codes: np.ndarray) -> np.ndarray:
    """The distinct values of `codes` in the order they first appear (row-major)."""
    values, first = np.unique(codes, return_index=True)
    return values[np.argsort(first)]


def layout_variables(model) -> dict[str, xr.Variable]:
    """The drive geometry a results file needs to be read alone: sprocket
    centres, pitch radii and teeth, the chain pitch."""
    sprockets = model.config.sprockets
    return {
        "sprocket_centre_x": _var(
            ("sprocket",), [s.centre[0] for s in sprockets], "m", "sprocket centre x"
        ),
        "sprocket_centre_y": _var(
            ("sprocket",), [s.centre[1] for s in sprockets], "m", "sprocket centre y"
        ),
        "sprocket_pitch_radius": _var(
            ("sprocket",), model.pitch_radius, "m", "sprocket pitch radius"
        ),
        "sprocket_teeth": _var(("sprocket",), [s.teeth for s in sprockets], "1", "teeth"),
        "chain_pitch": _var((), model.config.chain.pitch, "m", "chain pitch"),
    }


def describe(model) -> dict[str, str]:
    """Provenance (camchain version; ``config``: the engine config it came from
    as TOML, or for a drive alone its ``[drive]``-only TOML) and the driver."""
    import tomli_w

    from camchain.provenance import provenance

    text = model.engine_config_text
    if text is None:
        text = tomli_w.dumps({"drive": model.config.model_dump(mode="json", exclude_none=True)})
    attrs = provenance("camchain timing-drive run", config_text=text)
    attrs["driver"] = model.sprocket_names[model.driver_index]
    return attrs


def region_codes(ds: xr.Dataset, model=None) -> tuple[np.ndarray, list[str]]:
    """Where each joint is at each sample, as (time, joint) integer codes into
    the labels: a sprocket's name, or the span between two sprockets
    ('crank->inlet': the span the chain enters after leaving the crank,
    whatever guides it runs on), or 'span' in a sample with no joint seated.
    The geometry comes from the Dataset (`layout_variables`) unless a model
    is given. Labels are every possible region, used or not (`codes_of_seated`)."""
    jx, jy = joint_positions(ds)
    if model is None:
        names = [str(s) for s in ds["sprocket"].values]
        centres = np.column_stack([ds["sprocket_centre_x"], ds["sprocket_centre_y"]])
        radii = ds["sprocket_pitch_radius"].values
        half_pitch = 0.5 * float(ds["chain_pitch"])
    else:
        names = list(model.sprocket_names)
        centres = np.array([s.centre for s in model.config.sprockets])
        radii = model.pitch_radius
        half_pitch = 0.5 * model.config.chain.pitch
    labels = names + [f"{a}->{b}" for a in names for b in names] + ["span"]
    on = np.full(jx.shape, -1)
    for k, ((cx, cy), r) in enumerate(zip(centres, radii, strict=True)):
        near = np.abs(np.hypot(jx - cx, jy - cy) - r) < half_pitch
        on[near] = k
    return codes_of_seated(on, len(names)), labels


def codes_of_seated(on: np.ndarray, sprockets: int) -> np.ndarray:
    """Region codes from the sprocket each joint is seated on (`on`: time x
    joint, -1 where free): sprocket k is k; a free joint is in the span from a
    to b, code s + a s + b (s sprockets), where a is the sprocket of the last
    seated joint below it and b that of the first above, round the loop (joints
    grow along the travel); a sample with no joint seated is all s + s^2."""
    s = sprockets
    rows, n = on.shape
    j = np.arange(n)
    seated = on >= 0
    below = np.maximum.accumulate(np.where(seated, j, -1), axis=1)
    below = np.where(below < 0, below[:, -1:], below)
    above = np.minimum.accumulate(np.where(seated, j, n)[:, ::-1], axis=1)[:, ::-1]
    above = np.where(above >= n, above[:, :1], above)
    any_seated = seated.any(axis=1, keepdims=True)
    i = np.arange(rows)[:, None]
    behind = on[i, np.where(any_seated, below, 0)]
    ahead = on[i, np.where(any_seated, above, 0)]
    codes = np.where(seated, on, s + s * behind + ahead)
    return np.where(any_seated, codes, s + s * s)


def regions(ds: xr.Dataset, model=None) -> np.ndarray:
    """(time, joint) array of region labels, see `region_codes`."""
    codes, labels = region_codes(ds, model)
    return np.array(labels, dtype=object)[codes]


def tracked_link(ds: xr.Dataset, model, joint: int = 0) -> xr.Dataset:
    """One joint followed round the loop (thesis fig. 12): its tension and
    where it is (a sprocket name or 'span') at every sample."""
    where = regions(ds, model)[:, joint]
    return xr.Dataset(
        {
            "tension": ds["tension"].sel(joint=joint, drop=True),
            "region": xr.Variable(
                ("time",), where.astype(str), {"long_name": "where the joint is"}
            ),
        },
        coords={"time": ds["time"]},
        attrs={"joint": joint},
    )


def summary(ds: xr.Dataset, model=None) -> dict:
    """Peak and RMS tension overall and on each sprocket / in the spans, largest
    tensioner and guide forces, speed fluctuation and timing error (SI). The
    Dataset describes itself: `model` is not needed."""
    t = ds["tension"].values
    codes, labels = region_codes(ds, model)
    out = {
        "tension_peak": float(t.max()),
        "tension_rms": float(np.sqrt(np.mean(t**2))),
        # Each joint's peak over the run, averaged over the joints: the peak a
        # tracked link sees, robust against single impacts.
        "tension_peak_per_link": float(t.max(axis=0).mean()),
    }
    for code in first_seen(codes):
        sel, name = t[codes == code], labels[code]
        out[f"tension_peak_{name}"] = float(sel.max())
        out[f"tension_rms_{name}"] = float(np.sqrt(np.mean(sel**2)))
    if ds.sizes["tensioner"]:
        out["plunger_force_max"] = float(ds["plunger_force"].max())
        out["plunger_travel_range"] = float(
            ds["plunger_displacement"].max() - ds["plunger_displacement"].min()
        )
    if ds.sizes["guide"]:
        for g in ds["guide"].values:
            out[f"guide_force_max_{g}"] = float(ds["guide_force"].sel(guide=g).max())
    names = [str(s) for s in ds["sprocket"].values]
    for k, s in enumerate(names):
        # A sprocket on a slider: the model says so, else its recorded slider force.
        on_slider = (
            model.config.sprockets[k].slider is not None
            if model is not None
            else bool(np.any(ds["slider_force"].sel(sprocket=s).values != 0))
        )
        if on_slider:
            slide = ds["slider_displacement"].sel(sprocket=s)
            out[f"slider_force_max_{s}"] = float(ds["slider_force"].sel(sprocket=s).max())
            out[f"slider_travel_range_{s}"] = float(slide.max() - slide.min())
    for s in names:
        w = ds["sprocket_speed"].sel(sprocket=s)
        out[f"speed_mean_{s}"] = float(w.mean())
        out[f"speed_fluctuation_{s}"] = float(w.max() - w.min())
        err = ds["timing_error"].sel(sprocket=s)
        out[f"timing_error_range_{s}"] = float(err.max() - err.min())
    return out


def joint_positions(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """Approximate joint positions (time, joint): midpoints of neighbouring link centres."""
    x = ds["link_x"].values
    y = ds["link_y"].values
    return 0.5 * (x + np.roll(x, 1, axis=1)), 0.5 * (y + np.roll(y, 1, axis=1))


def tension_at(ds: xr.Dataset, point: tuple[float, float]) -> xr.DataArray:
    """Tension seen at a fixed point of the path (a strain gauge): at every
    sample, the tension of the joint nearest to `point`."""
    jx, jy = joint_positions(ds)
    j = np.argmin((jx - point[0]) ** 2 + (jy - point[1]) ** 2, axis=1)
    values = ds["tension"].values[np.arange(len(j)), j]
    return xr.DataArray(
        values,
        coords={"time": ds["time"]},
        dims=("time",),
        attrs={"units": "N", "long_name": f"tension at ({point[0]:.4g}, {point[1]:.4g}) m"},
    )


def save(ds: xr.Dataset, path: str | Path) -> Path:
    """Write netCDF (h5netcdf) atomically: a half-written file never looks complete."""
    path = Path(path)
    tmp = path.with_suffix(path.suffix + ".part")
    ds.to_netcdf(tmp, engine="h5netcdf")
    tmp.replace(path)
    return path


def load(path: str | Path) -> xr.Dataset:
    return xr.load_dataset(path, engine="h5netcdf")
