"""Every plotted history of a report, and the linear budget's totals, in one compressed,
self-describing file: ``data/histories.nc.gz``.

A netCDF-3 file (xarray's scipy writer: no extra dependency) compressed with gzip; xarray reads
it as it is (``xarray.open_dataset("histories.nc.gz")``, scipy engine). Each distinct plotted
series is stored once (the ideal-sensor run drawn in twenty figures is one variable), on its own
time dimension, packed the CF way: 16-bit integers with ``scale_factor`` and ``add_offset``
attributes (xarray unpacks them on reading; NaN as ``_FillValue``), so a value is within 1/65532
of its series' range of the computed one, about 1e-5 of its peak, far finer than any figure;
the attributes name the series, its figure(s), its output and unit. The tables keep full
precision in their CSVs. The budget's one-sigma history of every output
and its CEP are stored in float64 (the per-source budget itself is ``linerr budget``'s netCDF
export, :func:`linerr.propagate.budget_to_netcdf`).
"""

from __future__ import annotations

import gzip
import hashlib
from pathlib import Path
from typing import Any

import numpy as np

from linerr.report.context import Context, report_unit

__all__ = ["histories_dataset", "packing", "write_histories"]


def _budget_variables(ctx: Context) -> tuple[dict[str, Any], dict[str, Any]]:
    """The budget's one-sigma history of every linear output (all sources) and its CEP."""
    from linerr.outputs import OUTPUT_SI_UNITS

    b = ctx.budget
    cov = b.covariance
    var = cov.variances()  # outputs, plus north / east ground distance (m)
    names = list(var)
    sigma = np.column_stack([np.sqrt(np.maximum(var[o], 0.0)) for o in names])
    units = [OUTPUT_SI_UNITS.get(o, "m") for o in names]
    coords = {
        "budget_time": (
            "budget_time",
            np.asarray(b.time, dtype=float),
            {"units": "s", "long_name": "elapsed time"},
        ),
        "output": ("output", names, {"long_name": "navigation error output"}),
        "output_unit": ("output", units, {"long_name": "SI unit of each output"}),
    }
    data = {
        "sigma": (
            ("budget_time", "output"),
            sigma,
            {
                "long_name": "one-sigma error, all sources (linear covariance)",
                "units": "output_unit",
            },
        ),
        "cep": (
            ("budget_time",),
            np.asarray(cov.cep(), dtype=float),
            {"long_name": "circular error probable (exact, elliptical Gaussian)", "units": "m"},
        ),
    }
    return coords, data


def packing(values: Any) -> dict[str, Any]:
    """CF packing of one series into int16: ``scale_factor``, ``add_offset``, ``_FillValue``.

    Parameters
    ----------
    values : array_like
        The series (NaN allowed).

    Returns
    -------
    dict
        An xarray encoding.
    """
    a = np.asarray(values, dtype=float)
    fin = a[np.isfinite(a)]
    lo, hi = (float(fin.min()), float(fin.max())) if fin.size else (0.0, 0.0)
    scale = (hi - lo) / 65532.0 if hi > lo else 1.0
    return {
        "dtype": "int16",
        "scale_factor": scale,
        "add_offset": 0.5 * (hi + lo),
        "_FillValue": np.int16(-32768),
    }


def _series_variables(ctx: Context) -> tuple[dict[str, Any], dict[str, Any]]:
    coords: dict[str, Any] = {}
    data: dict[str, Any] = {}
    seen: dict[str, str] = {}
    n = 0
    for fig, series in ctx.histories.items():
        for s in series:
            t = np.asarray(s.time_s, dtype=float)
            for out, v in s.values.items():
                arr = np.asarray(v, dtype=float)
                key = hashlib.sha1(t.tobytes() + arr.tobytes()).hexdigest()
                if key in seen:
                    name = seen[key]
                    data[name][2]["figures"] += f" {fig}"
                    continue
                tdim = f"time_{len(t)}"
                if tdim not in coords:
                    coords[tdim] = (tdim, t, {"units": "s", "long_name": "elapsed time"})
                n += 1
                name = f"series_{n:03d}"
                seen[key] = name
                data[name] = (
                    (tdim,),
                    arr,
                    {
                        "long_name": s.label + (" (+- band half-width)" if s.band else ""),
                        "output": out,
                        "units": report_unit(out) if out != "cep" else "nmi",
                        "figures": fig,
                    },
                )
    return coords, data


def histories_dataset(ctx: Context) -> Any:
    """The report's histories as one :class:`xarray.Dataset`.

    Parameters
    ----------
    ctx : Context
        After the sections have kept their series (:meth:`Context.keep`).

    Returns
    -------
    xarray.Dataset
    """
    import xarray as xr

    c1, d1 = _series_variables(ctx)
    c2, d2 = _budget_variables(ctx)
    # time dimensions may coincide in length with the budget's: they stay separate dimensions
    return xr.Dataset(
        {**d1, **d2},
        coords={**c1, **c2},
        attrs={
            "title": f"linerr report histories: {ctx.scenario.name}",
            "Conventions": "CF-1.8",
            "error_definition": "navigation output minus truth",
            "series_units": "report units (deg, ft/s, nmi, ft); lat / lon as ground distance",
            "scenario_sha256": ctx.scenario.sha256,
        },
    )


def write_histories(ctx: Context, path: Path) -> Path:
    """Write :func:`histories_dataset` as gzipped netCDF-3 through :mod:`linerr.fileio`.

    Parameters
    ----------
    ctx : Context
    path : Path
        Ends in ``.nc.gz``.

    Returns
    -------
    Path
    """
    from linerr.fileio import atomic_open

    ds = histories_dataset(ctx)
    encoding = {v: packing(ds[v].values) for v in ds.data_vars if str(v).startswith("series_")}
    payload = bytes(ds.to_netcdf(engine="scipy", encoding=encoding))
    with atomic_open(path, "wb") as handle:
        handle.write(gzip.compress(payload, compresslevel=6, mtime=0))
    return Path(path)
