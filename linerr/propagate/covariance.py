"""Covariance propagation and the per-source error budget.

Each constant (and lag, and initial-condition) source is a zero-mean random constant with its
tolerance as one sigma, independent of the others, so its covariance contribution is
``x_s(t) x_s(t)^T sigma_s^2`` with ``x_s`` its deterministic per-unit response: the whole
constant part ``X diag(sigma^2) X^T`` needs no extra propagation. White-noise sources (random
walks) are propagated as ``P_{k+1} = Phi_k P_k Phi_k^T + Q_k`` with the discrete noise input
``Q_k = Q0_k + F_k Q1_k + Q1_k F_k^T + F_k Q2_k F_k^T`` from the zeroth / first / second time
moments of the per-sample increment variances rotated into c at the sensor rate (the second-moment
term makes ``Q_k`` a sum of positive semidefinite terms, so ``P`` stays PSD; the result is checked
by :func:`linerr.health.check_covariance`). Quantization with remainder carry
(:mod:`linerr.propagate.quantization`) is a bounded, non-accumulating attitude (gyro) or velocity
(accelerometer) error of the accumulated output from a random start, propagated exactly through
the Fourier modes of its sawtooth. First-order Gauss-Markov sources (bias instability, gravity
disturbance) each carry one shaping state in their own augmented system
(:mod:`linerr.propagate.markov`). The budget is the per-source split of the output variances;
sources are independent, so the variances add.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel
from linerr.errormodel.layout import LINEAR_OUTPUTS, N_STATES, OUTPUT_NAMES
from linerr.errormodel.model import ErrorModel
from linerr.errors import LinerrError
from linerr.health import HISTORY_PSD_STRIDE, check_covariance
from linerr.propagate.cep import cep_circular_approx, cep_from_covariance
from linerr.propagate.markov import markov_contributions
from linerr.propagate.quantization import quantization_covariance_arrays
from linerr.propagate.responses import Responses, SourceTable

__all__ = ["Covariance", "propagate_covariance_budget", "quantization_contributions"]

FloatArray = NDArray[np.float64]

_ROW = {n: i for i, n in enumerate(LINEAR_OUTPUTS)}
_N, _E = _ROW["north"], _ROW["east"]


def _readonly(a: Any) -> FloatArray:
    arr = np.asarray(a, dtype=float)
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class Covariance:
    """Output covariance split by source (the error budget).

    The constant sources' part is held as the responses and the one-sigma values (their
    variance is ``(y_s sigma_s)^2``), so the per-source split costs no storage; the white-noise
    and quantization sources carry their own output variances.

    Attributes
    ----------
    time : ndarray, shape (K+1,)
        s.
    names : tuple of str
        Every source of the analysis (:attr:`Responses.sources` order).
    sigma2 : ndarray, shape (S,)
        Variance (SI^2) of each source's coefficient: tolerance^2 for constant / init sources, 1
        for white-noise, Gauss-Markov and quantization sources (their variances are below, at
        tolerance).
    noise_index : tuple of int
        Positions in :attr:`names` of the white-noise, Gauss-Markov, then quantization sources.
    noise_variance : ndarray, shape (n_noise, K+1, 11)
        Output variances of each of those sources (SI^2).
    noise_cross : ndarray, shape (n_noise, K+1)
        Their north-east position covariance, m^2.
    white_state : ndarray, shape (n_white, K+1, 11, 11)
        Propagated state covariance of each white-noise source, then of each Gauss-Markov
        source.
    white_names : tuple of str
    quant_state : ndarray, shape (n_quant, K+1, 3)
        Zero: kept for compatibility (the instantaneous part is in :attr:`quant_propagated`).
    quant_names : tuple of str
    responses : Responses
        The deterministic responses.
    align_state : ndarray, shape (n_align, K+1, 11)
        Free response of each noise source's stationary-alignment residual at one sigma
        (:func:`linerr.propagate.alignment.add_alignment_residuals`; its state covariance is
        ``x x^T``, already included in :attr:`noise_variance`); empty without an alignment.
    align_names : tuple of str
    quant_propagated : ndarray, shape (n_quant, K+1, 11, 11)
        State covariance of each quantization source
        (:func:`linerr.propagate.quantization.quantization_covariance`).
    """

    time: FloatArray
    names: tuple[str, ...]
    sigma2: FloatArray
    noise_index: tuple[int, ...]
    noise_variance: FloatArray
    noise_cross: FloatArray
    white_state: FloatArray
    white_names: tuple[str, ...]
    quant_state: FloatArray
    quant_names: tuple[str, ...]
    responses: Responses
    align_state: FloatArray = field(default_factory=lambda: np.zeros((0, 0, N_STATES)))
    align_names: tuple[str, ...] = ()
    quant_propagated: FloatArray = field(
        default_factory=lambda: np.zeros((0, 0, N_STATES, N_STATES))
    )

    def __post_init__(self) -> None:
        fields = ("time", "sigma2", "noise_variance", "noise_cross", "white_state", "quant_state")
        for a in (*fields, "align_state", "quant_propagated"):
            object.__setattr__(self, a, _readonly(getattr(self, a)))

    def _mask(self, only: Any) -> FloatArray:
        if only is None:
            return np.ones(len(self.names))
        chosen = set(self.responses.sources.select(only))
        return np.array([1.0 if n in chosen else 0.0 for n in self.names])

    def _det(self, w: FloatArray) -> FloatArray:
        """Weights (sigma^2 x selection) on the response columns."""
        r = self.responses
        idx = [r.sources.index(n) for n in r.names]
        return np.asarray(w[idx] * self.sigma2[idx])

    def _totals(self, only: Any) -> tuple[FloatArray, FloatArray]:
        """(K+1, 11) variances and (K+1,) north-east covariance of a selection."""
        w = self._mask(only)
        wd = self._det(w)
        Y = self.responses.linear
        tot = (Y * Y) @ wd
        cross = (Y[:, _N, :] * Y[:, _E, :]) @ wd
        if self.noise_index:
            wn = w[list(self.noise_index)]
            tot = tot + np.einsum("s,sko->ko", wn, self.noise_variance)
            cross = cross + wn @ self.noise_cross
        return tot, cross

    def variance_at(self, time_index: int = -1) -> FloatArray:
        """Per-source variance (SI^2) of every :data:`LINEAR_OUTPUTS` entry at one instant,
        shape (11, S) in :attr:`names` order."""
        r = self.responses
        v = np.zeros((len(LINEAR_OUTPUTS), len(self.names)))
        idx = [r.sources.index(n) for n in r.names]
        v[:, idx] = r.linear[time_index] ** 2 * self.sigma2[idx]
        for i, s in enumerate(self.noise_index):
            v[:, s] = self.noise_variance[i, time_index]
        return v

    def variances(self, only: Any = None) -> dict[str, FloatArray]:
        """Total output variances (SI^2) of the selected sources, histories (K+1,).

        ``horizontal_position`` is the mean-square radial error ``var_N + var_E`` (m^2).
        """
        tot, _ = self._totals(only)
        out = {n: tot[:, i] for i, n in enumerate(LINEAR_OUTPUTS)}
        out["horizontal_position"] = out["north"] + out["east"]
        return {k: out[k] for k in (*OUTPUT_NAMES, "north", "east")}

    def sigma(self, only: Any = None) -> dict[str, FloatArray]:
        """One-sigma histories (SI) of every output for the selected sources (default all).

        ``horizontal_position`` is the RMS radial error ``sqrt(var_N + var_E)``.
        """
        return {k: np.sqrt(np.maximum(v, 0.0)) for k, v in self.variances(only).items()}

    def horizontal(self, only: Any = None) -> FloatArray:
        """North-east position covariance (K+1, 2, 2), m^2."""
        tot, cross = self._totals(only)
        P = np.empty((len(self.time), 2, 2))
        P[:, 0, 0] = tot[:, _N]
        P[:, 1, 1] = tot[:, _E]
        P[:, 0, 1] = P[:, 1, 0] = cross
        return P

    def cep(self, only: Any = None) -> FloatArray:
        """Exact CEP history (m) of the zero-mean elliptical horizontal error."""
        return np.asarray(cep_from_covariance(self.horizontal(only)), dtype=float)

    def cep_circular(self, only: Any = None) -> FloatArray:
        """The approximation ``0.5887 (sigma_1 + sigma_2)`` (m), for comparison."""
        P = self.horizontal(only)
        lam = np.linalg.eigvalsh(P)
        return np.asarray(cep_circular_approx(np.maximum(lam[:, 1], 0), np.maximum(lam[:, 0], 0)))

    def cep_rate(self, only: Any = None) -> FloatArray:
        """CEP growth rate ``CEP(t) / t`` (m/s; 0 at t = 0), the INS "CEP rate"."""
        c = self.cep(only)
        t = self.time - self.time[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(t > 0, c / np.where(t > 0, t, 1.0), 0.0)

    def budget(self, time_index: int = -1) -> dict[str, dict[str, float]]:
        """Source -> output -> one-sigma contribution (SI) at one instant (default the last).

        The total variance is the sum of the squares over sources.
        """
        v = self.variance_at(time_index)
        out: dict[str, dict[str, float]] = {}
        for s, name in enumerate(self.names):
            row = {o: float(np.sqrt(max(v[_ROW[o], s], 0.0))) for o in LINEAR_OUTPUTS}
            row["horizontal_position"] = float(np.sqrt(max(v[_N, s] + v[_E, s], 0.0)))
            out[name] = {k: row[k] for k in OUTPUT_NAMES}
        return out

    def state(self, time_index: int, only: Any = None) -> FloatArray:
        """Full error-state covariance (11, 11) at one instant for the selected sources."""
        r = self.responses
        chosen = set(r.sources.select("all" if only is None else only))
        sig = np.array(
            [r.sources.tolerance[r.sources.index(n)] if n in chosen else 0.0 for n in r.names]
        )
        X = r.state[time_index]
        P = (X * sig**2) @ X.T
        for i, n in enumerate(self.white_names):
            if n in chosen:
                P = P + self.white_state[i, time_index]
        for i, n in enumerate(self.quant_names):
            if n in chosen:
                s = r.sources.index(n)
                r0 = 0 if r.sources.sensors[s] == "gyro" else 3
                u = self.quant_state[i, time_index]
                P[r0 : r0 + 3, r0 : r0 + 3] += np.outer(u, u)
                if len(self.quant_propagated):
                    P = P + self.quant_propagated[i, time_index]
        for i, n in enumerate(self.align_names):
            if n in chosen:
                x = self.align_state[i, time_index]
                P = P + np.outer(x, x)
        return np.asarray(0.5 * (P + P.T))


QuantizationArrays = tuple[FloatArray, FloatArray, FloatArray]
"""State covariances (n_q, K+1, 11, 11), output variances (n_q, K+1, 14) and north-east
covariances (n_q, K+1) of the quantization sources."""


def quantization_contributions(
    model: ErrorModel,
    inputs: Any | None,
    table: SourceTable,
    initial: Mapping[str, FloatArray] | None = None,
) -> QuantizationArrays:
    """Covariance of every quantization source of a source table, in the table's order.

    Parameters
    ----------
    model : ErrorModel
    inputs : ErrorInputs or None
        The sensors' error inputs: their accumulated pulses give the exact modes
        (:func:`linerr.propagate.quantization.quantization_covariance_arrays`); without them
        the approximate split is used.
    table : SourceTable
        The sources (:func:`linerr.propagate.build_source_table`); their pulse weights are the
        tolerances.
    initial : mapping, optional
        Quantization source -> initial state per unit mode coefficient, (11, 2 n_modes): the
        alignment's share (:func:`linerr.propagate.alignment.quantization_initial_states`).

    Returns
    -------
    P, var, cross : ndarray
        See :data:`QuantizationArrays`; SI^2 and m^2.
    """
    quant_names = [n for n, k in zip(table.names, table.kinds, strict=True) if k == "quantization"]
    qidx = [table.index(n) for n in quant_names]
    pulses = getattr(inputs, "quantization_pulses", None)
    rows = None
    if inputs is not None and pulses is not None and len(pulses):
        rows = [pulses[inputs.quantization_names.index(n)] for n in quant_names]
    return quantization_covariance_arrays(
        model,
        [table.sensors[s] for s in qidx],
        [table.axes[s] for s in qidx],
        [float(table.tolerance[s]) for s in qidx],
        _N,
        _E,
        rows,
        initial=None if not initial else [initial.get(n) for n in quant_names],
    )


def propagate_covariance_budget(
    model: ErrorModel,
    inputs: Any | None,
    responses: Responses,
    gravity: Any | None = None,
    *,
    markov_initial: Mapping[str, Any] | None = None,
    quantization_initial: Mapping[str, FloatArray] | None = None,
    quantization: Callable[[], QuantizationArrays] | None = None,
) -> Covariance:
    """Covariance of every output, split by source.

    Parameters
    ----------
    model : ErrorModel
    inputs : ErrorInputs or None
        The sensors' error inputs (unused beyond a check: the white-noise densities and
        quantization weights come from the source table of ``responses``).
    responses : Responses
        From :func:`linerr.propagate.propagate` on the same model and inputs.
    gravity : GravityInputs, optional
        The gravity-disturbance sources (:func:`linerr.gravity.gravity_inputs`), as given to
        :func:`linerr.propagate.propagate`.
    markov_initial : mapping, optional
        The Gauss-Markov sources' initial states (``initial`` of
        :func:`linerr.propagate.markov.markov_contributions`; the alignment part,
        :func:`linerr.propagate.alignment.markov_initial_states`). Default: start at truth.
    quantization_initial : mapping, optional
        Quantization source -> initial state per unit mode coefficient, (11, 2 n_modes): the
        alignment's share of the quantizer
        (:func:`linerr.propagate.alignment.quantization_initial_states`). Default: none.
    quantization : callable, optional
        Returns :func:`quantization_contributions` of this model, inputs, source table and
        ``quantization_initial``: for a caller that computes them concurrently (the
        ``result`` method of a future); called once, after the other sources. Default:
        computed here.

    Returns
    -------
    Covariance
    """
    table = responses.sources
    K1 = len(model.time)
    sigma2 = np.where(
        np.isin(np.array(table.kinds), ["white_noise", "gauss_markov", "quantization"]),
        1.0,
        table.tolerance**2,
    )
    white_names = tuple(
        n for n, k in zip(table.names, table.kinds, strict=True) if k == "white_noise"
    )
    quant_names = tuple(
        n for n, k in zip(table.names, table.kinds, strict=True) if k == "quantization"
    )
    markov = [
        c
        for c in markov_contributions(model, inputs, gravity, initial=markov_initial)
        if c.name in table.names
    ]
    markov_names = tuple(c.name for c in markov)
    noise_index = tuple(table.index(n) for n in (*white_names, *markov_names, *quant_names))
    n_noise = len(noise_index)
    noise_var = np.zeros((n_noise, K1, len(LINEAR_OUTPUTS)))
    noise_cross = np.zeros((n_noise, K1))
    white = np.empty((len(white_names) + len(markov), K1, N_STATES, N_STATES))
    quant = np.zeros((len(quant_names), K1, 3))
    dt = 1.0 / model.sensor_rate
    K = model.n_steps
    m = model.samples_per_step
    for i, name in enumerate(white_names):
        s = table.index(name)
        if inputs is None:
            raise LinerrError(f"white-noise source {name!r} needs the sensors' error inputs")
        var = np.zeros(3)
        var[table.axes[s]] = table.tolerance[s] ** 2 * dt
        gyro = table.sensors[s] == "gyro"
        Q0 = np.zeros((K, 3, 3))
        Q1 = np.zeros((K, 3, 3))
        Q2 = np.zeros((K, 3, 3))
        kernel("covariance_moments")(model.Mg if gyro else model.Ma, var, m, dt, Q0, Q1, Q2)
        kernel("propagate_covariance")(
            model.Phi, model.F, model.H, Q0, Q1, Q2, 0 if gyro else 3, _N, _E,
            white[i], noise_var[i], noise_cross[i],
        )  # fmt: skip
        check_covariance(
            white[i],
            f"covariance of white-noise source {name!r}",
            model.time,
            psd_stride=HISTORY_PSD_STRIDE,
        )
    nw = len(white_names)
    for i, contribution in enumerate(markov):
        white[nw + i] = contribution.state
        noise_var[nw + i] = contribution.variance
        noise_cross[nw + i] = contribution.cross
    nw += len(markov)
    if quantization is None:
        propagated, q_var, q_cross = quantization_contributions(
            model, inputs, table, quantization_initial
        )
    else:
        propagated, q_var, q_cross = quantization()
    for i, name in enumerate(quant_names):
        check_covariance(
            propagated[i],
            f"covariance of quantization source {name!r}",
            model.time,
            psd_stride=HISTORY_PSD_STRIDE,
        )
    noise_var[nw:] = q_var
    noise_cross[nw:] = q_cross
    return Covariance(
        time=model.time,
        names=table.names,
        sigma2=sigma2,
        noise_index=noise_index,
        noise_variance=noise_var,
        noise_cross=noise_cross,
        white_state=white,
        white_names=(*white_names, *markov_names),
        quant_state=quant,
        quant_names=quant_names,
        responses=responses,
        quant_propagated=propagated,
    )
