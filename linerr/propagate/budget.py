"""The full linear error budget of a mission in one call, and its JSON-ready export."""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.errormodel.layout import OUTPUT_NAMES, OUTPUT_SI_UNITS
from linerr.errormodel.model import (
    DEFAULT_OUTPUT_RATE,
    ErrorModel,
    TrajectoryLike,
    build_error_model,
    used_samples,
)
from linerr.errors import LinerrError
from linerr.propagate.covariance import (
    Covariance,
    propagate_covariance_budget,
    quantization_contributions,
)
from linerr.propagate.responses import (
    Responses,
    build_source_table,
    named_combination,
    propagate,
)
from linerr.propagate.sensitivity import SensitivityTable, sensitivity_table
from linerr.propagate.validity import LinearityWarning, Validity, assess_validity
from linerr.vertical import VerticalChannel

__all__ = [
    "NAMED_CASES",
    "TABLE_OUTPUTS",
    "ErrorBudget",
    "error_budget",
    "group_rows",
    "to_units",
]

FloatArray = NDArray[np.float64]

NAMED_CASES: tuple[str, ...] = (
    "gyro",
    "accel",
    "all",
    "gyro_halved",
    "accel_halved",
    "all_halved",
)
"""The thesis's named combinations ("all gyro errors", "all accelerometer errors", "all", and
each of them with every term halved)."""


def to_units(output: str, values: Any, units: str) -> tuple[Any, str]:
    """Convert SI output values to ``"si"`` or ``"report"`` units (ft, ft/s, nmi, deg).

    In report units ``lat`` / ``lon`` must be given as ground distances (m), which is how the
    budget passes them; in SI they stay angles (rad) as in the simulator's results.

    Returns
    -------
    values, unit : converted values (float or ndarray) and the unit string.
    """
    if units == "si":
        return values, OUTPUT_SI_UNITS[output]
    if units != "report":
        raise LinerrError(f"units = {units!r} is not allowed; use 'si' or 'report'")
    from linerr.units import REPORT_UNITS, to_unit

    unit = REPORT_UNITS[output]
    return to_unit(values, unit), unit


def _json_safe(obj: Any) -> Any:
    """Replace non-finite floats (the NaN Euler errors near pitch 90 deg) by None, recursively."""
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


@dataclass(frozen=True)
class ErrorBudget:
    """Deterministic responses, covariance and budget of one mission.

    Attributes
    ----------
    model : ErrorModel
    responses : Responses
    covariance : Covariance
    alignment : linerr.alignment.Alignment or None
        How the navigator was initialised (None: at truth, as before alignment existed).
    alignment_map : linerr.propagate.alignment.AlignmentMap or None
        The per-source initial attitude errors of a stationary alignment (None otherwise).
    """

    model: ErrorModel
    responses: Responses
    covariance: Covariance
    alignment: Any = None
    alignment_map: Any = None

    @property
    def time(self) -> FloatArray:
        """Output instants, s."""
        return self.responses.time

    @property
    def validity(self) -> Validity:
        """A-priori linearity check (:func:`linerr.propagate.validity.assess_validity`)."""
        return assess_validity(self.responses, self.covariance)

    def to_xarray(self) -> Any:
        """The budget on ``time`` x ``output`` x ``source``, SI, CF-style attributes
        (:func:`linerr.propagate.export.budget_to_xarray`)."""
        from linerr.propagate.export import budget_to_xarray

        return budget_to_xarray(self)

    def to_pandas(self) -> Any:
        """One row per time, output and source
        (:func:`linerr.propagate.export.budget_to_pandas`)."""
        from linerr.propagate.export import budget_to_pandas

        return budget_to_pandas(self)

    def to_netcdf(self, path: str | Path) -> Path:
        """Save :meth:`to_xarray` as netCDF (:func:`linerr.propagate.export.budget_to_netcdf`)."""
        from linerr.propagate.export import budget_to_netcdf

        return budget_to_netcdf(self, path)

    def case(self, name: str) -> dict[str, FloatArray]:
        """A named combination (:data:`NAMED_CASES`, any prefix, ``"<prefix>_halved"``,
        ``"<prefix>@<factor>"``): output histories, SI."""
        return named_combination(self.responses, name)

    def sensitivity(self, **kwargs: Any) -> SensitivityTable:
        """:func:`linerr.propagate.sensitivity_table` on these responses (and covariance)."""
        kwargs.setdefault("covariance", self.covariance)
        return sensitivity_table(self.responses, **kwargs)

    def thesis_tables(self, time: float | None = None) -> dict[str, SensitivityTable]:
        """Tables IV (gyro terms halved) and V (accelerometer terms halved) at ``time``."""
        out: dict[str, SensitivityTable] = {}
        for key, base in (("table_iv_gyro", "gyro"), ("table_v_accel", "accel")):
            if any(n.startswith(base + ".") for n in self.responses.sources.names):
                out[key] = self.sensitivity(baseline=base, factor=0.5, time=time)
        return out

    def to_dict(
        self,
        units: str = "report",
        *,
        every: int = 1,
        histories: bool = False,
        sensitivity: SensitivityTable | Sequence[SensitivityTable] | None = None,
        time: float | None = None,
    ) -> dict[str, Any]:
        """JSON-ready export.

        Parameters
        ----------
        units : {"report", "si"}
            Report units (deg, ft/s, nmi, ft; lat / lon as ground distance) or SI.
        every : int
            Keep every ``every``-th output instant in the histories.
        histories : bool
            Also export the one-sigma and named-case histories.
        sensitivity : SensitivityTable or sequence, optional
            Tables to include; default the thesis's Tables IV and V at the reporting instant.
        time : float, optional
            Reporting instant, s: every ``*_final`` value and the default sensitivity tables are
            taken at the output instant nearest to it (``at_time_s``); default the last.

        Returns
        -------
        dict
            ``time_s``; ``outputs`` (name -> unit); ``sources`` (list of name, kind, sensor,
            tolerance (SI), sign); ``final`` (deterministic source -> output -> value at the
            last time at the deterministic value ``sign * tolerance``; white-noise and
            quantization sources have no deterministic response); ``budget_final`` (source ->
            output -> one-sigma contribution at the last time); ``sigma_final`` (output -> one
            sigma, all sources);
            ``cases_final`` (named case -> output -> value); ``cep_final``, ``cep_rate_final``
            (per hour), ``cep_circular_final``; ``sensitivity`` (list of tables); ``at_time_s``
            (the reporting instant of every ``*_final`` value); ``alignment`` (its mode and
            parameters, :meth:`linerr.alignment.Alignment.to_dict`); with ``histories``:
            ``sigma`` and ``cases`` (output -> list).
        """
        if not isinstance(every, int) or every < 1:
            raise LinerrError(f"every = {every!r} is not allowed; it must be an integer >= 1")
        r, cov = self.responses, self.covariance
        t = r.time[::every]
        k = len(r.time) - 1 if time is None else int(np.argmin(np.abs(r.time - time)))

        def conv(o: str, v: Any) -> Any:
            return to_units(o, v, units)[0]

        def ground(d: Mapping[str, Any]) -> dict[str, Any]:
            """lat / lon as ground distance in report units."""
            out = dict(d)
            if units == "report":
                out["lat"], out["lon"] = d["north"], d["east"]
            return out

        unit_map = {o: to_units(o, 0.0, units)[1] for o in OUTPUT_NAMES}
        final: dict[str, dict[str, float]] = {}
        last = r.linear[k]
        from linerr.errormodel.layout import LINEAR_OUTPUTS

        for c, name in enumerate(r.names):
            vals = {o: float(last[i, c] * r.value[c]) for i, o in enumerate(LINEAR_OUTPUTS)}
            vals["horizontal_position"] = float(np.hypot(vals["north"], vals["east"]))
            g = ground(vals)
            final[name] = {o: float(conv(o, g[o])) for o in OUTPUT_NAMES}
        bud_si = cov.variance_at(k)
        budget: dict[str, dict[str, float]] = {}
        for s, name in enumerate(cov.names):
            sd = {o: float(np.sqrt(max(bud_si[i, s], 0.0))) for i, o in enumerate(LINEAR_OUTPUTS)}
            sd["horizontal_position"] = float(
                np.sqrt(
                    max(bud_si[LINEAR_OUTPUTS.index("north"), s], 0.0)
                    + max(bud_si[LINEAR_OUTPUTS.index("east"), s], 0.0)
                )
            )
            g = ground(sd)
            budget[name] = {o: float(conv(o, g[o])) for o in OUTPUT_NAMES}
        sig = ground({o: v[k] for o, v in cov.sigma().items()})
        cases: dict[str, dict[str, float]] = {}
        for case in NAMED_CASES:
            base = case.removesuffix("_halved")
            if base != "all" and not any(n.startswith(base + ".") for n in r.names):
                continue
            h = ground({o: v[k] for o, v in self.case(case).items()})
            cases[case] = {o: float(conv(o, h[o])) for o in OUTPUT_NAMES}
        cep = cov.cep()
        cep_rate = cov.cep_rate()
        cepc = cov.cep_circular()
        len_unit = "nmi" if units == "report" else "m"
        from linerr.units import to_unit

        def length(v: Any) -> Any:
            return to_unit(v, len_unit) if units == "report" else v

        if sensitivity is None:
            tables: list[SensitivityTable] = list(self.thesis_tables(float(r.time[k])).values())
        elif isinstance(sensitivity, SensitivityTable):
            tables = [sensitivity]
        else:
            tables = list(sensitivity)
        out: dict[str, Any] = {
            "units": units,
            "time_s": t.tolist(),
            "outputs": unit_map,
            "sources": [
                {
                    "name": n,
                    "kind": r.sources.kinds[i],
                    "sensor": r.sources.sensors[i],
                    "tolerance_si": float(r.sources.tolerance[i]),
                    "sign": int(r.sources.sign[i]),
                }
                for i, n in enumerate(r.sources.names)
            ],
            "final": final,
            "budget_final": budget,
            "sigma_final": {o: float(conv(o, sig[o])) for o in OUTPUT_NAMES},
            "cases_final": cases,
            "cep_definition": "radius containing the zero-mean elliptical Gaussian horizontal "
            "error with probability 0.5 (exact), one-sigma budget covariance",
            "cep_unit": len_unit,
            "at_time_s": float(r.time[k]),
            "cep_final": float(length(cep[k])),
            "cep_circular_final": float(length(cepc[k])),
            "cep_rate_final": float(length(cep_rate[k] * 3600.0)),
            "cep_rate_unit": f"{len_unit}/hr",
            "sensitivity": [tb.to_dict() for tb in tables],
            "output_rate_hz": self.model.output_rate,
            "sensor_rate_hz": self.model.sensor_rate,
            "vertical": {
                "k1": self.model.vertical.k1,
                "k2": self.model.vertical.k2,
                "k3": self.model.vertical.k3,
            },
            "alignment": {"mode": "truth"} if self.alignment is None else self.alignment.to_dict(),
        }
        if histories:
            sg = ground(cov.sigma())
            out["sigma"] = {o: np.asarray(conv(o, sg[o][::every])).tolist() for o in OUTPUT_NAMES}
            out["cases"] = {}
            for case in cases:
                h = ground(self.case(case))
                out["cases"][case] = {
                    o: np.asarray(conv(o, h[o][::every])).tolist() for o in OUTPUT_NAMES
                }
            out["cep"] = np.asarray(length(cep[::every])).tolist()
        return _json_safe(out)


def error_budget(
    trajectory: TrajectoryLike,
    sensor_set: Any = "thesis-laser",
    *,
    output_rate: float = DEFAULT_OUTPUT_RATE,
    vertical: VerticalChannel | None = None,
    init_tolerances: Mapping[str, float] | None = None,
    inputs: Any | None = None,
    alignment: Any = None,
    gravity: Any | None = None,
    baro: Any | None = None,
) -> ErrorBudget:
    """Responses of every output to every source, covariance and budget along a trajectory.

    Parameters
    ----------
    trajectory : Trajectory
    sensor_set : SensorSet, str, dict or None
        Sensor errors (``linerr.sensors.load_sensor_set`` names / tables); None for none.
    output_rate : float
        Output / propagation rate, Hz (inputs are integrated at the sensor rate regardless).
    vertical : VerticalChannel, optional
        Vertical-channel gains; default tau = 100 s (the simulator's default).
    init_tolerances : mapping of str to float, optional
        Initial-condition one-sigma values (SI) by name or prefix (default 0: start at truth).
    inputs : ErrorInputs, optional
        Precomputed :func:`linerr.sensors.error_inputs` of the trajectory (skips that step).
    alignment : linerr.alignment.Alignment, optional
        ``stationary``: every sensor source's response includes the initial attitude error
        the alignment leaves (:mod:`linerr.propagate.alignment`) and every noise source its
        alignment residual; ``given``: its one-sigma values are the initial-condition
        tolerances (``init_tolerances`` entries take precedence). Default: start at truth.
    gravity : GravityDisturbance, optional
        Gravity anomaly and deflection of the vertical (:mod:`linerr.gravity`); default none.
    baro : linerr.baro.BaroErrors, optional
        Errors of the vertical channel's baro reference (bias, scale factor, lag): sources
        ``baro.bias.alt``, ``baro.scale_factor.alt``, ``baro.lag.alt`` (default none).

    Returns
    -------
    ErrorBudget
    """
    sset = None
    if sensor_set is not None:
        from linerr.sensors import load_sensor_set

        sset = load_sensor_set(sensor_set) if isinstance(sensor_set, str | dict) else sensor_set
    with ThreadPoolExecutor(1, "linerr-budget") as pool:
        # the sensors' per-source inputs on the other core while this thread discretizes the
        # model (the two need only the trajectory); then the quantizers' modes there, beside
        # the responses and the other noise sources (the kernels release the GIL)
        pending = None
        if inputs is None and sset is not None:
            from linerr.sensors import error_inputs

            sensor_rate = float(trajectory.sensor_rate)
            n = used_samples(int(np.shape(trajectory.delta_theta)[0]), sensor_rate, output_rate)
            pending = pool.submit(
                error_inputs,
                np.asarray(trajectory.delta_theta)[:n],
                np.asarray(trajectory.delta_v)[:n],
                1.0 / sensor_rate,
                sset,
            )
        model = build_error_model(trajectory, output_rate=output_rate, vertical=vertical)
        if pending is not None:
            inputs = pending.result()
        return _budget_of(
            trajectory, model, sset, inputs, pool,
            init_tolerances=init_tolerances, alignment=alignment, gravity=gravity, baro=baro,
        )  # fmt: skip


def _budget_of(
    trajectory: TrajectoryLike,
    model: ErrorModel,
    sset: Any,
    inputs: Any,
    pool: ThreadPoolExecutor,
    *,
    init_tolerances: Mapping[str, float] | None,
    alignment: Any,
    gravity: Any,
    baro: Any,
) -> ErrorBudget:
    """:func:`error_budget` once the model and the sensors' inputs are made."""
    amap = None
    if alignment is not None and alignment.mode == "given":
        init_tolerances = {**alignment.init_tolerances(), **dict(init_tolerances or {})}
    if alignment is not None and alignment.mode == "stationary" and sset is not None:
        from linerr.propagate.alignment import alignment_map

        amap = alignment_map(trajectory, sset, alignment)
    from linerr.propagate.alignment import (
        add_alignment_residuals,
        initial_states,
        markov_initial_states,
        quantization_initial_states,
    )

    grav = None
    if gravity is not None:
        from linerr.gravity import gravity_inputs

        grav = gravity_inputs(trajectory, gravity)
    from linerr.propagate.baro import baro_inputs

    baro_in = baro_inputs(trajectory, model, baro)
    table = build_source_table(inputs, init_tolerances, grav, baro_in)
    quant_initial = quantization_initial_states(model, amap) or None
    quantization = None
    if "quantization" in table.kinds:
        # the quantizers' modes (a third of the work) on the other core, while this thread
        # does the responses and the other noise sources: the kernel releases the GIL
        quantization = pool.submit(
            quantization_contributions, model, inputs, table, quant_initial
        ).result
    responses = propagate(
        model,
        inputs,
        sources=table,
        initial_state=initial_states(model, amap) or None,
        baro=baro_in,
    )
    covariance = propagate_covariance_budget(
        model,
        inputs,
        responses,
        grav,
        markov_initial=markov_initial_states(model, amap, inputs, grav) or None,
        quantization_initial=quant_initial,
        quantization=quantization,
    )
    if amap is not None:
        covariance = add_alignment_residuals(model, covariance, amap)
    result = ErrorBudget(model, responses, covariance, alignment, amap)
    validity = result.validity
    if not validity.valid:
        warnings.warn(validity.message(), LinearityWarning, stacklevel=3)  # error_budget's caller
    return result


TABLE_OUTPUTS: tuple[str, ...] = OUTPUT_NAMES[:10]
"""Default columns of :func:`group_rows`: the thesis's outputs (Euler errors, NED velocity,
position, horizontal position); the attitude-error vector ``att_n/e/d`` on request."""


def group_rows(
    budget: ErrorBudget,
    *,
    time: float | None = None,
    units: str = "report",
    outputs: Sequence[str] = TABLE_OUTPUTS,
) -> tuple[tuple[str, ...], list[tuple[str, dict[str, float]]]]:
    """Budget by term group at one time: deterministic values of each group, the thesis's
    combined cases, and the one-sigma of all sources.

    Parameters
    ----------
    budget : ErrorBudget
    time : float, optional
        Elapsed time, s; the nearest output instant is used (default the last).
    units : {"report", "si"}
        Report units (deg, ft/s, nmi, ft; lat / lon as ground distance) or SI.
    outputs : sequence of str, optional
        Columns, from :data:`OUTPUT_NAMES` (default :data:`TABLE_OUTPUTS`; add ``att_n``,
        ``att_e``, ``att_d`` for the attitude-error vector). Euler errors are NaN where the
        truth ``|pitch| > 89 deg``.

    Returns
    -------
    outputs : tuple of str
        Output names, in column order.
    rows : list of (label, {output: value})
        One row per term group with a nonzero tolerance (``gyro.bias``, ...) at its
        deterministic value (sign x tolerance), then ``gyro``, ``accel``, ``all``, then
        ``1-sigma (all)``.
    """
    t = budget.time
    k = len(t) - 1 if time is None else int(np.argmin(np.abs(t - time)))
    if time is not None and not (t[0] - 1e-9 <= time <= t[-1] + 1e-9):
        raise LinerrError(f"time = {time!r} s is outside the budget's span [{t[0]:g}, {t[-1]:g}] s")
    names = budget.responses.names
    groups: list[str] = []
    for name in names:
        group = ".".join(name.split(".")[:2])
        if group not in groups:
            groups.append(group)

    cols = tuple(outputs)
    for o in cols:
        if o not in OUTPUT_NAMES:
            raise LinerrError(f"output {o!r} is not known; allowed: {', '.join(OUTPUT_NAMES)}")

    def row(values: Mapping[str, Any]) -> dict[str, float]:
        out = {}
        for o in cols:
            key = {"lat": "north", "lon": "east"}.get(o, o) if units == "report" else o
            out[o] = float(to_units(o, np.asarray(values[key])[k], units)[0])
        return out

    tolerance = dict(zip(names, budget.responses.value, strict=True))
    active = [g for g in groups if any(tolerance[n] != 0.0 for n in names if n.startswith(g + "."))]
    rows = [(g, row(budget.case(g))) for g in active]
    for base in ("gyro", "accel", "all"):
        if base == "all" or any(g.startswith(base + ".") for g in groups):
            rows.append((f"{base} (combined)", row(budget.case(base))))
    rows.append(("1-sigma (all)", row(budget.covariance.sigma())))
    return cols, rows
