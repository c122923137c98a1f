"""The result folder of a sweep, written case by case so that it can resume.

    OUT/sweep.json          what the sweep is (a resumed sweep must match it)
    OUT/cases/case0003.nc   a finished case's reduced run (netCDF), written first
    OUT/cases/case0003.json its table row (status, error, figures): the case is
                            finished once this file exists
    OUT/table.csv           all finished rows, rewritten after each case
    OUT/result/             when all cases are finished: every case over the swept
                            dimensions and speed (netCDF), the table and the plots,
                            swapped in whole with its manifest (report.staging)

Every file is written to a temporary name and renamed, so a killed sweep
leaves only whole files; a case whose row is missing is run again.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

from camchain.config.base import ConfigError
from camchain.studies.sweep_case import CaseOutcome, step_variable
from camchain.studies.sweep_grid import Grid


def write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.part")
    tmp.write_text(text)
    os.replace(tmp, path)


class SweepStore:
    def __init__(self, folder: Path, grid: Grid, identity: dict):
        self.folder = Path(folder)
        self.grid = grid
        self.cases = self.folder / "cases"
        self.manifest = {"grid": grid.describe(), **identity}
        manifest = self.folder / "sweep.json"
        if not manifest.exists() and self.folder.is_dir() and any(self.folder.iterdir()):
            raise ConfigError(
                f"--out {self.folder}: holds files that are not a camchain sweep (no "
                "sweep.json); give a new or empty folder, or the folder of the sweep to resume"
            )
        if manifest.exists() and json.loads(manifest.read_text()) != self.manifest:
            raise ConfigError(
                f"--out {self.folder}: holds a different sweep ({manifest} differs: "
                "other config, values, speeds or revs); give a new --out to start one"
            )

    def create(self) -> None:
        """Write the folder and its manifest (before the first case runs)."""
        self.cases.mkdir(parents=True, exist_ok=True)
        manifest = self.folder / "sweep.json"
        if not manifest.exists():
            write_atomic(manifest, json.dumps(self.manifest, indent=1))

    def _row_path(self, index: int) -> Path:
        return self.cases / f"{self.grid.cases[index].key}.json"

    def finished(self) -> dict[int, dict]:
        """Rows of the finished cases by index."""
        rows = {}
        for case in self.grid.cases if self.cases.is_dir() else ():
            path = self._row_path(case.index)
            if path.exists():
                rows[case.index] = json.loads(path.read_text())
        return rows

    def record(self, outcome: CaseOutcome) -> dict:
        """Write a finished case: its netCDF, then its row, then the table."""
        from camchain.drive.results import save

        case = self.grid.cases[outcome.index]
        if outcome.result is not None:
            save(outcome.result, self.cases / f"{case.key}.nc")
        row = {
            "case": case.key,
            **{p: label for (p, _), label in zip(case.settings, case.labels, strict=True)},
            "rpm": case.rpm,
            "status": outcome.status,
            "error": outcome.error,
            "wall_time_s": round(outcome.wall_time, 3),
            "cpu_time_s": round(outcome.cpu_time, 3),
            "worker": outcome.worker,
            **(figures(outcome.result) if outcome.result is not None else {}),
        }
        if outcome.result is not None:
            row["time_step_rule"] = outcome.result.attrs["dt_rule"]
        write_atomic(self._row_path(case.index), json.dumps(row))
        self.write_table()
        return row

    def write_table(self) -> Path:
        rows = [r for _, r in sorted(self.finished().items())]
        columns = list(dict.fromkeys(k for r in rows for k in r))
        out = io.StringIO()
        writer = csv.DictWriter(out, columns, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        path = self.folder / "table.csv"
        write_atomic(path, out.getvalue())
        return path

    def case_result(self, index: int) -> xr.Dataset:
        from camchain.drive.results import load

        return load(self.cases / f"{self.grid.cases[index].key}.nc")

    def combined(self) -> xr.Dataset:
        """Every case over the swept dimensions and speed (failed cases NaN)."""
        return combine(self.grid, self.finished(), self.case_result)


def figures(result: xr.Dataset) -> dict[str, float]:
    """The table columns of a case: its scalar figures and per-region figures."""
    out = {}
    for name, var in result.data_vars.items():
        if "time" in var.dims or "order" in var.dims or var.ndim > 1:
            continue
        units = var.attrs.get("units", "")
        if var.ndim == 0:
            out[f"{name} [{units}]"] = float(var)
            continue
        dim = var.dims[0]
        for label, value in zip(result[dim].values, var.values, strict=True):
            out[f"{name} {label} [{units}]"] = float(value)
    return out


def combine(grid: Grid, rows: dict[int, dict], load_case) -> xr.Dataset:
    """One Dataset over the swept axes and crank speed. Variables over time
    stay in the case files; a case without a result (failed, diverged) is NaN
    and says why in ``status`` and ``error``."""
    ok = [i for i in sorted(rows) if rows[i]["status"] == "ok"]
    dims = [a.name for a in grid.axes] + ["rpm"]
    shape = grid.shape
    n = len(grid.cases)
    coords = {
        a.name: xr.Variable(
            (a.name,),
            np.asarray(a.coord),
            {"long_name": a.path, "units": a.units, "given_unit": a.given_unit},
        )
        for a in grid.axes
    }
    coords["rpm"] = xr.Variable(
        ("rpm",), np.asarray(grid.rpms, dtype=float), {"long_name": "crank speed", "units": "rpm"}
    )

    def column(key: str, missing: str) -> xr.Variable:
        text = np.array([rows.get(i, {}).get(key, missing) for i in range(n)], dtype=object)
        return xr.Variable(dims, text.reshape(shape).astype(str))

    data = {
        "status": column("status", "missing"),
        "error": column("error", ""),
    }
    # Why each case took its step (`time_step`): the rule's bound or the user's.
    rule = np.full(n, "", dtype=object)
    if ok:
        parts = []
        for i in ok:
            ds = load_case(i)
            rule[i] = ds.attrs.get("dt_rule", "")
            if "time_step" not in ds:  # a case written before the step was kept per case
                ds["time_step"] = step_variable(ds.attrs.get("dt", np.nan))
            parts.append(ds.drop_vars([v for v in ds.variables if "time" in ds[v].dims]))
        stacked = xr.concat(parts, dim="case", join="outer", combine_attrs="override")
        # The outer join sorts labels; keep them in the order the chain meets them.
        for dim in stacked.dims:
            if dim != "case" and stacked[dim].dtype.kind in "OUS":
                order = list(dict.fromkeys(v for p in parts for v in p[dim].values))
                stacked = stacked.reindex({dim: order})
        for name, var in stacked.data_vars.items():
            rest = var.shape[1:]
            full = np.full((n, *rest), np.nan)
            full[ok] = var.values
            data[name] = xr.Variable((*dims, *var.dims[1:]), full.reshape(*shape, *rest), var.attrs)
        for name, coord in stacked.coords.items():
            if "case" not in coord.dims:
                coords[name] = coord.variable
    data["time_step_rule"] = xr.Variable(dims, rule.reshape(shape).astype(str))
    return xr.Dataset(data, coords=coords)
