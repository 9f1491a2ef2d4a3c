"""Report section: structural bending at the instruments and the sensor-location study."""

from __future__ import annotations

from typing import Any

import numpy as np

from linerr.report.context import Context, num_table
from linerr.report.document import Figure, Section
from linerr.units import to_unit

__all__ = ["structure_section"]

#: The thesis's structural-mode errors with ideal sensors after 30 min (Reynolds 1979, p. 60).
THESIS_V_NORTH_FT_S = -18.0
THESIS_LAT_NMI = 3.6

_DEFAULT_STATIONS = (1.0, 3.0, 5.0, 7.0, 9.0, 10.6, 12.0, 14.0, 16.0, 18.0)  # m aft of the nose
#: rms north-velocity error below which an "explained fraction" is not scored: one accelerometer
#: pulse of the thesis set (g0 / 32000 = 3.06e-4 m/s), the validation suite's noise floor
_FLOOR_V = 3.06e-4  # m/s


def structure_section(ctx: Context) -> Section:
    """Structural modes: the error they cause, how much the linear model explains, and the
    navigation error against instrument station.

    Parameters
    ----------
    ctx : Context
        The report's shared state (scenario, trajectory, budget, caches, output folders).

    Returns
    -------
    Section
    """
    from linerr.structure import (
        explained_fraction,
        modal_response,
        plot_station_sweep,
        sensor_increments,
        station_sweep,
        structural_error,
        structural_linear_response,
    )

    sec = Section("Structural modes and sensor location", "structure")
    cfg = ctx.scenario.structure()
    spec = cfg["spec"]
    if not cfg["enabled"]:
        sec.add(
            "The scenario switches structural modes off (<code>[structure] enabled = false</code>)."
        )
        return sec
    traj = ctx.trajectory
    ctx.say("structure: modal response to the maneuver loads")
    resp = modal_response(traj, spec)
    t_end = float(traj.time[-1])
    station = spec.reference_station if cfg["station"] is None else float(cfg["station"])
    modes = ", ".join(f"{m.name} {m.frequency:g} Hz" for m in spec.modes)
    sec.add(
        f"Fuselage bending modes ({modes}; damping {spec.modes[0].damping:g}; free-free beam "
        f"shapes on a {spec.length:g} m fuselage, reference station {spec.reference_station:g} m "
        "aft of the nose; basis of each number in docs/structure.md) are driven by the maneuver "
        "loads of the trajectory. Truth stays the rigid body; the instruments sense rigid motion "
        "plus bending. Two sensing models: <b>kinematic</b>, instrument axes that turn with the "
        "local bending slope (the physical default), and <b>additive</b>, the thesis's signals "
        "'including bending effects': gyros sense the slope rate while the accelerometer axes do "
        "not turn with it. Errors below are the bent run minus the rigid run, ideal sensors."
    )
    rows: list[tuple[Any, ...]] = []
    explained: dict[str, float | None] = {}
    for coupling in ("kinematic", "additive"):
        inc = sensor_increments(resp, station, coupling=coupling, lever_arm=cfg["lever_arm"])
        nl = structural_error(traj, inc, vertical=ctx.vertical)
        lin = structural_linear_response(traj, inc, response=resp)
        vn = float(to_unit(nl["v_north"][-1], "ft/s"))
        lat = float(to_unit(nl["lat"][-1], "nmi"))  # ground distance, m
        if float(np.sqrt(np.mean(np.square(nl["v_north"])))) < _FLOOR_V:
            first = second = None  # below one accelerometer pulse: nothing to explain
        else:
            first = explained_fraction(nl["v_north"], lin["first"]["v_north"])
            second = (
                explained_fraction(nl["v_north"], lin["second"]["v_north"])
                if "second" in lin
                else None
            )
        explained[coupling] = first
        rows.append((coupling, station, vn, lat, first, second))
    rows.append(
        ("thesis (Draper F-4 model, by eye)", None, THESIS_V_NORTH_FT_S, THESIS_LAT_NMI, None, None)
    )
    sec.add(
        num_table(
            "structure_error",
            f"Structural-mode error at {t_end / 60:.0f} min, instruments at {station:g} m: north "
            "velocity and latitude error, and the fraction of the nonlinear north-velocity "
            "history the linear model explains (1 - rms(difference)/rms(nonlinear)), first order "
            "and with the algorithm's coning/sculling rectification",
            (
                "sensing model",
                "station [m]",
                "v_north [ft/s]",
                "lat [nmi]",
                "explained, first",
                "explained, + rectification",
            ),
            rows,
        )
    )
    stations = tuple(cfg["stations"] or _DEFAULT_STATIONS)
    times = [t for t in (600.0, 1200.0, 1800.0, 3600.0, 5040.0) if t <= t_end] or [t_end]
    ctx.say(f"structure: sensor-location sweep over {len(stations)} stations (additive)")
    sweep = station_sweep(
        traj, stations, times, spec=spec, response=resp, coupling="additive", vertical=ctx.vertical
    )
    png = ctx.fig_dir / "station_sweep.png"
    plot_station_sweep(sweep, png)  # the structure module's own figure
    sec.add(
        Figure(
            png,
            "Sensor-location study (additive sensing): north velocity and latitude "
            "error against instrument station at each report time; nonlinear solid, "
            "linear first order dashed.",
        )
    )
    srows = [
        (
            r["station_m"],
            r["time_s"] / 60.0,
            r["v_north"],
            r["v_north_linear"],
            r["lat"],
            r["lat_linear"],
        )
        for r in sweep.rows()
    ]
    sec.add(
        num_table(
            "station_sweep",
            "Navigation error against instrument station (additive sensing, ideal sensors)",
            (
                "station [m]",
                "time [min]",
                "v_north [ft/s]",
                "v_north linear [ft/s]",
                "lat [nmi]",
                "lat linear [nmi]",
            ),
            srows,
        )
    )
    final = [r for r in sweep.rows() if r["time_s"] == times[-1]]
    best = min(final, key=lambda r: abs(r["v_north"]))
    worst = max(final, key=lambda r: abs(r["v_north"]))
    kin_vn = rows[0][2]
    sec.add(
        f"With physically coupled instruments (kinematic) the navigator follows the instrument "
        f"frame and bending leaves {kin_vn:+.3g} ft/s of north velocity error after "
        f"{t_end / 60:.0f} min at {station:g} m: the thesis's large structural-mode error does "
        "not come from bending as such. With the thesis-style additive signals, sustained loads "
        "(the loiter at 1.15 g) tilt gravity into the velocity through the unsensed "
        "accelerometer-axis rotation, and the error depends on the modal slope at the station: "
        f"smallest at {best['station_m']:g} m ({best['v_north']:+.3g} ft/s), largest at "
        f"{worst['station_m']:g} m ({worst['v_north']:+.3g} ft/s), against the thesis's "
        f"{THESIS_V_NORTH_FT_S:g} ft/s and {THESIS_LAT_NMI:g} nmi. The thesis gives no F-4 modal "
        "data, so linerr's modes are plausible fighter values, not the Draper model's; the "
        "magnitude follows the slope at the instruments, which is why sensor location is the "
        "thesis's main recommendation and this study's answer: place the instruments where the "
        "first modes' slopes vanish."
        + (
            ""
            if explained["additive"] is None
            else " The linear first-order treatment explains "
            f"{100 * explained['additive']:.2f} % of the additive north-velocity history."
        )
    )
    ctx.data["structure"] = {
        "station_m": station,
        "errors": [
            dict(
                zip(
                    (
                        "coupling",
                        "station_m",
                        "v_north_ft_s",
                        "lat_nmi",
                        "explained_first",
                        "explained_rectified",
                    ),
                    r,
                    strict=True,
                )
            )
            for r in rows[:2]
        ],
        "sweep": sweep.rows(),
    }
    return sec
