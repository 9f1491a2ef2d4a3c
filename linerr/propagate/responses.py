"""Deterministic per-source responses of the linear error model and their combinations.

Because every sensor coefficient is a constant, the error state's response to all sources at
once is one matrix ``X(t)`` (11 x S): ``X_{k+1} = Phi_k X_k + G0_k m0_k + G1_k m1_k`` where
``m0_k``, ``m1_k`` are the zeroth and first time moments over step k of the per-unit inputs
integrated at the sensor rate (gyro increments rotated into c with the truth attitude at every
sample, accelerometer increments likewise, plus the within-step coupling of the fast attitude
input into velocity). Any combination of sources is a weighted sum of the columns.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel, readonly_contiguous
from linerr.errormodel.layout import (
    INIT_SOURCES,
    LINEAR_OUTPUTS,
    N_STATES,
    OUTPUT_NAMES,
)
from linerr.errormodel.model import ErrorModel
from linerr.errors import LinerrError
from linerr.health import check_finite
from linerr.propagate.sources import SourceTable, init_tolerances_array, resolve_weights

__all__ = [
    "HALVED_SUFFIX",
    "Responses",
    "build_source_table",
    "named_combination",
    "propagate",
    "state_responses",
]

FloatArray = NDArray[np.float64]

HALVED_SUFFIX = "_halved"
"""Suffix of the named "at 50 %" combinations (``all_halved``, ``gyro_halved``, ...)."""

_ROW = {n: i for i, n in enumerate(LINEAR_OUTPUTS)}


def _readonly(a: Any) -> FloatArray:
    arr = np.asarray(a, dtype=float)
    arr.flags.writeable = False
    return arr


def build_source_table(
    inputs: Any | None,
    init_tolerances: Mapping[str, float] | None = None,
    gravity: Any | None = None,
    baro: Any | None = None,
) -> SourceTable:
    """All sources of an analysis from the sensors' :class:`~linerr.sensors.ErrorInputs`.

    Parameters
    ----------
    inputs : ErrorInputs or None
        From :func:`linerr.sensors.error_inputs`; None for no sensor errors.
    init_tolerances : mapping of str to float, optional
        Initial-condition one-sigma values (SI) by name or prefix; default 0 (the navigator
        starts at truth, as the thesis's and the simulator's).
    gravity : GravityInputs, optional
        :func:`linerr.gravity.gravity_inputs`: the gravity-disturbance sources (Gauss-Markov,
        sensor ``"gravity"``, axis = NED component).
    baro : BaroInputs, optional
        The baro reference's sources (:func:`linerr.propagate.baro.baro_inputs`).

    Returns
    -------
    SourceTable
        Constant and lag terms, then the nine ``init.*`` sources, then the ``baro.*`` terms,
        then white-noise, Gauss-Markov (bias instability, then gravity) and quantization terms.
    """
    names: list[str] = []
    kinds: list[str] = []
    sensors: list[str] = []
    axes: list[int] = []
    tol: list[float] = []
    sign: list[float] = []
    if inputs is not None:
        for i, n in enumerate(inputs.names):
            names.append(n)
            kinds.append("lag" if n.split(".")[1] == "lag" else "constant")
            sensors.append(inputs.sensor[i])
            axes.append(int(inputs.axis[i]))
            tol.append(float(inputs.tolerance[i]))
            sign.append(float(inputs.sign[i]))
    init_tol = init_tolerances_array(init_tolerances)
    for i, n in enumerate(INIT_SOURCES):
        names.append(n)
        kinds.append("init")
        sensors.append("init")
        axes.append(-1)
        tol.append(float(init_tol[i]))
        sign.append(1.0)
    if baro is not None:
        for i, n in enumerate(baro.names):
            names.append(n)
            kinds.append(baro.kinds[i])
            sensors.append("baro")
            axes.append(-1)
            tol.append(float(baro.tolerance[i]))
            sign.append(float(baro.sign[i]))
    if inputs is not None:
        dt = float(inputs.dt)
        for i, n in enumerate(inputs.noise_names):
            names.append(n)
            kinds.append("white_noise")
            sensors.append(inputs.noise_sensor[i])
            axes.append(int(inputs.noise_axis[i]))
            tol.append(float(np.sqrt(inputs.noise_variance[i] / dt)))
            sign.append(1.0)
        for i, n in enumerate(getattr(inputs, "markov_names", ())):
            names.append(n)
            kinds.append("gauss_markov")
            sensors.append(inputs.markov_sensor[i])
            axes.append(int(inputs.markov_axis[i]))
            tol.append(float(inputs.markov_sigma[i]))
            sign.append(1.0)
    if gravity is not None:
        for i, n in enumerate(gravity.names):
            names.append(n)
            kinds.append("gauss_markov")
            sensors.append("gravity")
            axes.append(int(gravity.component[i]))
            tol.append(float(gravity.sigma[i]))
            sign.append(1.0)
    if inputs is not None:
        for i, n in enumerate(inputs.quantization_names):
            names.append(n)
            kinds.append("quantization")
            sensors.append(inputs.quantization_sensor[i])
            axes.append(int(inputs.quantization_axis[i]))
            tol.append(float(inputs.quantization_weight[i]))
            sign.append(1.0)
    return SourceTable(
        tuple(names), tuple(kinds), tuple(sensors), tuple(axes), np.array(tol), np.array(sign)
    )


@dataclass(frozen=True)
class Responses:
    """Deterministic response of every output to every source.

    Attributes
    ----------
    time : ndarray, shape (K+1,)
        Output instants, s.
    sources : SourceTable
        All sources of the analysis (white-noise, Gauss-Markov and quantization sources have no
        response column: their deterministic response is zero).
    names : tuple of str
        Sources with a response column, in column order.
    state : ndarray, shape (K+1, 11, S)
        Error state per unit (SI) of each source.
    linear : ndarray, shape (K+1, 11, S)
        :data:`LINEAR_OUTPUTS` per unit of each source.
    value : ndarray, shape (S,)
        Deterministic value of each source, ``sign * tolerance`` (SI).
    """

    time: FloatArray
    sources: SourceTable
    names: tuple[str, ...]
    state: FloatArray
    linear: FloatArray
    value: FloatArray

    def __post_init__(self) -> None:
        for a in ("time", "state", "linear", "value"):
            object.__setattr__(self, a, _readonly(getattr(self, a)))

    def column(self, name: str) -> int:
        """Response column of a source."""
        try:
            return self.names.index(name)
        except ValueError:
            if name in self.sources.names:
                raise LinerrError(
                    f"source {name!r} is a {self.sources.kinds[self.sources.index(name)]} term "
                    "without a deterministic response (see the covariance)"
                ) from None
            self.sources.index(name)
            raise

    def per_unit(self, output: str, source: str) -> FloatArray:
        """Response history of one output to a unit (SI) value of one source, shape (K+1,)."""
        return self.linear[:, _row(output), self.column(source)]

    def at_tolerance(self, output: str, source: str) -> FloatArray:
        """Response of one output to one source at its deterministic value, shape (K+1,)."""
        c = self.column(source)
        out: FloatArray = self.linear[:, _row(output), c] * self.value[c]
        return out

    def weights(
        self,
        only: str | Sequence[str] | None = None,
        scale: float | Mapping[str, float] | None = None,
    ) -> FloatArray:
        """Coefficient (SI) of every response column for a selection, shape (S,).

        Selected sources get ``factor * sign * tolerance``; others 0 (``only``/``scale`` as in
        :func:`linerr.nav.simulate`).
        """
        w = np.zeros(len(self.names))
        for name, f in resolve_weights(self.sources, only, scale).items():
            if name in self.names:
                c = self.names.index(name)
                w[c] = f * self.value[c]
        return w

    def combine(
        self,
        only: str | Sequence[str] | None = None,
        scale: float | Mapping[str, float] | None = None,
        *,
        values: Mapping[str, float] | None = None,
    ) -> dict[str, FloatArray]:
        """Output histories of a combination of sources.

        Parameters
        ----------
        only, scale
            Selection and factors on the deterministic values (see :meth:`weights`).
        values : mapping of str to float, optional
            Explicit source values in SI instead (for example a random draw); overrides
            ``only``/``scale``.

        Returns
        -------
        dict of str to ndarray
            :data:`OUTPUT_NAMES` (plus ``north``, ``east``) -> history (K+1,), SI.
        """
        if values is not None:
            w = np.zeros(len(self.names))
            for k, v in values.items():
                if k in self.names:
                    w[self.names.index(k)] = float(v)
                else:
                    self.sources.index(k)
        else:
            w = self.weights(only, scale)
        return self.outputs_for(w)

    def outputs_for(self, weights: FloatArray) -> dict[str, FloatArray]:
        """Outputs for an explicit coefficient vector (S,) over the response columns."""
        lin = self.linear @ np.asarray(weights, dtype=float)
        out = {n: lin[:, i] for i, n in enumerate(LINEAR_OUTPUTS)}
        out["horizontal_position"] = np.hypot(out["north"], out["east"])
        return {k: out[k] for k in (*OUTPUT_NAMES, "north", "east")}

    def final(self, *, per_unit: bool = False) -> dict[str, dict[str, float]]:
        """Source -> output -> value at the last time (at the deterministic value, SI)."""
        out: dict[str, dict[str, float]] = {}
        last = self.linear[-1]
        for c, name in enumerate(self.names):
            f = 1.0 if per_unit else float(self.value[c])
            vals = {o: float(last[_ROW[o], c] * f) for o in LINEAR_OUTPUTS}
            vals["horizontal_position"] = float(np.hypot(vals["north"], vals["east"]))
            out[name] = {k: vals[k] for k in OUTPUT_NAMES}
        return out


def _row(output: str) -> int:
    if output not in _ROW:
        raise LinerrError(
            f"output {output!r} is not a linear output; allowed: {', '.join(LINEAR_OUTPUTS)} "
            "(horizontal_position follows from north and east, see Responses.combine)"
        )
    return _ROW[output]


def named_combination(responses: Responses, name: str) -> dict[str, FloatArray]:
    """The thesis's named cases as weighted sums of the responses.

    Parameters
    ----------
    responses : Responses
    name : str
        ``"all"``, a group or source prefix (``"gyro"``, ``"accel"``, ``"gyro.bias"``, ...),
        each optionally with the suffix ``"_halved"`` (every selected source at 50 %), or
        ``"<prefix>@<factor>"`` (``"gyro@0.25"``).

    Returns
    -------
    dict of str to ndarray
        Output histories, SI.
    """
    factor = 1.0
    base = name
    if name.endswith(HALVED_SUFFIX):
        base, factor = name[: -len(HALVED_SUFFIX)], 0.5
    elif "@" in name:
        base, _, f = name.partition("@")
        try:
            factor = float(f)
        except ValueError:
            raise LinerrError(
                f"combination {name!r}: the factor after '@' must be a number, got {f!r}"
            ) from None
    return responses.combine(base, factor)


def state_responses(
    model: ErrorModel, m0: FloatArray, m1: FloatArray, X0: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """State and output responses of columns of step input moments.

    Parameters
    ----------
    model : ErrorModel
    m0, m1 : ndarray, shape (K, 6, S)
        Zeroth and first time moments of each column's inputs on every step (psi rows, rad;
        dv rows, m/s; ``m1`` times s).
    X0 : ndarray, shape (11, S)
        Initial error state of each column.

    Returns
    -------
    X : ndarray, shape (K+1, 11, S)
    Y : ndarray, shape (K+1, 14, S)
        :data:`linerr.errormodel.LINEAR_OUTPUTS` of each column, SI.
    """
    K1, S = model.n_steps + 1, X0.shape[1]
    # allocated here, not in the kernel: numpy asks for huge pages on large arrays
    X = np.empty((K1, model.Phi.shape[1], S))
    Y = np.empty((K1, model.H.shape[1], S))
    kernel("propagate_responses")(model.Phi, model.G0, model.G1, model.H, m0, m1, X0, X, Y)
    return X, Y


def propagate(
    model: ErrorModel,
    inputs: Any | None,
    *,
    init_tolerances: Mapping[str, float] | None = None,
    sources: SourceTable | None = None,
    initial_state: Mapping[str, FloatArray] | None = None,
    gravity: Any | None = None,
    baro: Any | None = None,
) -> Responses:
    """Propagate the response of every output to every deterministic source.

    Parameters
    ----------
    model : ErrorModel
        From :func:`linerr.errormodel.build_error_model`.
    inputs : ErrorInputs or None
        :func:`linerr.sensors.error_inputs` of the same trajectory's increments (at least
        ``model.n_samples`` samples); None for initial-condition errors only.
    init_tolerances : mapping of str to float, optional
        Initial-condition one-sigma values (SI) by name or prefix (default 0).
    sources : SourceTable, optional
        A prebuilt table (:func:`build_source_table`); built from ``inputs`` when omitted.
    initial_state : mapping of str to ndarray, optional
        Initial error state (11,) per unit of a constant source (its stationary-alignment part,
        :func:`linerr.propagate.alignment.initial_states`); default zero.
    gravity : GravityInputs, optional
        Gravity-disturbance sources for the table (no deterministic response: they are
        Gauss-Markov, see :mod:`linerr.propagate.markov`).
    baro : BaroInputs, optional
        The baro reference's sources (:func:`linerr.propagate.baro.baro_inputs`); their
        responses enter through the vertical loop (:func:`linerr.propagate.baro.baro_responses`).

    Returns
    -------
    Responses

    Raises
    ------
    LinerrError
        When the inputs are shorter than the model or at another sensor rate.
    """
    table = (
        build_source_table(inputs, init_tolerances, gravity, baro) if sources is None else sources
    )
    det = table.deterministic
    names = tuple(table.names[i] for i in det)
    S = len(names)
    K = model.n_steps
    m0 = np.zeros((K, 6, S))
    m1 = np.zeros((K, 6, S))
    X0 = np.zeros((N_STATES, S))
    if inputs is not None and len(inputs.names) > 0:
        if abs(float(inputs.dt) * model.sensor_rate - 1.0) > 1e-9:
            raise LinerrError(
                f"error inputs at dt = {inputs.dt!r} s do not match the model's sensor rate "
                f"{model.sensor_rate!r} Hz"
            )
        if inputs.n_samples < model.n_samples:
            raise LinerrError(
                f"error inputs have {inputs.n_samples} samples; the model needs {model.n_samples}"
            )
        n_c = len(inputs.names)
        col = np.array([names.index(n) for n in inputs.names], dtype=np.intp)
        kernel("input_moments")(
            model.Mg,
            model.Ma,
            model.dv_c,
            model.f_mean_c,
            readonly_contiguous(inputs.per_unit[:, : model.n_samples]),
            readonly_contiguous(inputs.axis, np.intp),
            np.array([s == "gyro" for s in inputs.sensor[:n_c]], dtype=np.bool_),
            col,
            model.samples_per_step,
            1.0 / model.sensor_rate,
            m0,
            m1,
        )
    for i, n in enumerate(INIT_SOURCES):
        X0[:, names.index(n)] = model.init_map[:, i]
    for n, x0 in (initial_state or {}).items():
        if n not in names:
            raise LinerrError(f"initial_state: {n!r} is not a deterministic source")
        X0[:, names.index(n)] += np.asarray(x0, dtype=float)
    X, Y = state_responses(model, m0, m1, X0)
    if baro is not None and baro.names:
        from linerr.propagate.baro import baro_responses

        cols = [names.index(n) for n in baro.names]
        Xb = baro_responses(model, baro)
        X[:, :, cols] += Xb
        Y[:, :, cols] += np.einsum("koi,kis->kos", model.H, Xb)
    check_finite(X, "state responses X", model.time)
    value = np.array([table.sign[i] * table.tolerance[i] for i in det])
    return Responses(model.time, table, names, X, Y, value)
