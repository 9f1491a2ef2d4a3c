"""Covariance of the first-order Gauss-Markov sources: one shaping state per source.

A Gauss-Markov source (a bias instability, :data:`linerr.sensors.KINDS` ``gauss_markov``, or a
gravity-disturbance component, :mod:`linerr.gravity`) is independent of every other source, so
its contribution to the total covariance is propagated as its own augmented system, the 11 error
states plus its one shaping state ``b``, and added to the others' (superposition, like the
white-noise sources):

    z = [x; b],   z_{k+1} = A_k z_k + u_k,   A_k = [[Phi_k, gamma_k], [0, beta_k]],

``P_0 = diag(0, sigma^2)`` (the process is stationary: ``b(0) ~ N(0, sigma^2)``, the navigation
errors start at zero). Over step k the process decorrelates by ``d_k``: ``dt / tau`` per sample
for a bias (``beta_k = exp(-T / tau)``), ground distance over correlation distance for gravity
(``d = Delta s / D``, zero when the vehicle stands still). ``gamma_k`` is the error state at the
step end per unit ``b_k`` at the step start, formed at the sensor rate like a constant source's
input (the per-sample weight is the conditional mean ``exp(-(c_j - c_k))`` of the process), so the
mean response of the shaping state is exact sample by sample.

Process noise. In continuous time ``b' = -b / tau + w`` with ``E[w w] = q = 2 sigma^2 / tau``
(per unit decorrelation coordinate ``c``: ``b' = -b + w``, ``q = 2 sigma^2``). The simulator holds
the exactly sampled process over each sensor interval (:mod:`linerr.sensors.markov`):
``b_{i+1} = beta_i b_i + nu_i``, ``var(nu_i) = sigma^2 (1 - beta_i^2)``, ``beta_i = exp(-d_i)``, so
the linear model uses the same discrete process within each step. With ``A_l`` and ``B_l`` the
effects of ``nu_l`` on ``b`` at the step end and on ``y = sum_i b_i`` (the step's integrated input
along its mean direction ``g_k = gamma_k / sum_i w_i``, ``w_i`` the per-sample weights above),

    A_{m-1} = 1, B_{m-1} = 0,   A_{l-1} = beta_l A_l,   B_{l-1} = 1 + beta_l B_l,
    Q_bb = sigma^2 (1 - prod_i beta_i^2),   Q_yb = sum_l var(nu_l) A_l B_l,
    Q_yy = sum_l var(nu_l) B_l^2,

and ``u_k`` has covariance ``[[Q_yy g g^T, Q_yb g], [Q_yb g^T, Q_bb]]`` (a Gram matrix: positive
semidefinite). ``Q_bb`` is the exact discretisation of ``q = 2 sigma^2 / tau`` over the step (the
shaping state's variance stays ``sigma^2``). The one approximation is the constant input direction
within a step for the noise entering during that step; its relative effect on the error
covariance is of order (step / elapsed time) x (the direction's change within one step): the
noise enters the error state almost entirely through ``b`` at later steps, which is exact.
A continuous-time reference (the Lyapunov equation of ``b' = -b / tau + w`` driving the errors)
differs from this held process by a relative ``O(dt / tau)``, ``dt`` the sensor interval.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel, readonly_contiguous
from linerr.errormodel.layout import LINEAR_OUTPUTS, N_STATES
from linerr.errormodel.model import ErrorModel
from linerr.errors import LinerrError
from linerr.health import HISTORY_PSD_STRIDE, check_covariance

__all__ = [
    "MarkovContribution",
    "MarkovStart",
    "markov_contributions",
    "markov_step_noise",
    "window_mean_moments",
]

FloatArray = NDArray[np.float64]

_ROW = {n: i for i, n in enumerate(LINEAR_OUTPUTS)}
_N, _E = _ROW["north"], _ROW["east"]


def markov_step_noise(
    decorrelation: FloatArray, sigma: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """One-step noise of the held Gauss-Markov process and its sum (module docstring).

    Parameters
    ----------
    decorrelation : ndarray, shape (K, m)
        ``d_i`` of every sample transition of each step (``dt / tau``, or distance over
        correlation distance); >= 0 (0: no decorrelation, no noise).
    sigma : float
        One sigma of the process (SI).

    Returns
    -------
    Q_bb, Q_yb, Q_yy : ndarray, shape (K,)
        Variance of the shaping state's noise (``sigma^2 (1 - exp(-2 sum d))``), its covariance
        with the summed held values ``y = sum_i b_i`` and the variance of that sum (units
        sigma^2, sigma^2 x samples, sigma^2 x samples^2).

    Raises
    ------
    LinerrError
        A negative or non-finite decorrelation.
    """
    d = np.atleast_2d(np.asarray(decorrelation, dtype=float))
    if np.any(d < 0.0) or not np.all(np.isfinite(d)):
        raise LinerrError("markov_step_noise: decorrelation steps must be finite and >= 0")
    s2 = sigma * sigma
    beta = np.exp(-d)
    var = s2 * -np.expm1(-2.0 * d)
    K, m = d.shape
    A = np.ones(K)
    B = np.zeros(K)
    Q_yb = np.zeros(K)
    Q_yy = np.zeros(K)
    for ell in range(m - 1, -1, -1):
        Q_yb += var[:, ell] * A * B
        Q_yy += var[:, ell] * B * B
        A = beta[:, ell] * A
        B = 1.0 + beta[:, ell] * B
    Q_bb = s2 * -np.expm1(-2.0 * d.sum(axis=1))
    return Q_bb, Q_yb, Q_yy


def window_mean_moments(decorrelation: float, samples: int) -> tuple[float, float]:
    """Moments of the mean of a held Gauss-Markov sequence over a window, per unit sigma^2.

    The window is the ``m`` samples ``g_{-m}, ..., g_{-1}`` just before ``b_0 = g_0`` (e.g. an
    alignment that ends where the flight starts), with the same decorrelation ``d`` per sample
    (``rho = exp(-d)``, ``E[g_i g_j] = sigma^2 rho^|i - j|``). The mean
    ``gbar = (1/m) sum_{j=1..m} g_{-j}`` and ``b_0`` are jointly Gaussian, zero mean, with
    ``var b_0 = sigma^2`` and, in closed form (geometric sums),

        var gbar / sigma^2   = [m (1 + rho) / (1 - rho) - 2 rho (1 - rho^m) / (1 - rho)^2] / m^2,
        cov(gbar, b_0) / sigma^2 = rho (1 - rho^m) / (m (1 - rho)).

    With ``T = m dt`` and ``d = dt / tau -> 0`` these tend to the continuous window average,
    ``2 (tau/T)^2 (T/tau - 1 + exp(-T/tau))`` and ``(tau/T)(1 - exp(-T/tau))``; ``d = 0`` (a
    constant: a process in distance at rest) gives 1 and 1.

    Parameters
    ----------
    decorrelation : float
        ``d`` per sample, >= 0 (``dt / tau``).
    samples : int
        ``m`` >= 1.

    Returns
    -------
    variance, covariance : float
        ``var gbar / sigma^2`` and ``cov(gbar, b_0) / sigma^2`` (dimensionless).

    Raises
    ------
    LinerrError
        A negative or non-finite decorrelation, or fewer than one sample.
    """
    d = float(decorrelation)
    m = int(samples)
    if not (math.isfinite(d) and d >= 0.0):
        raise LinerrError(f"window_mean_moments: decorrelation = {decorrelation!r}; allowed >= 0")
    if m < 1:
        raise LinerrError(f"window_mean_moments: samples = {samples!r}; allowed >= 1")
    if d == 0.0:
        return 1.0, 1.0
    rho = math.exp(-d)
    a = -math.expm1(-d)  # 1 - rho, without cancellation
    tail = -math.expm1(-m * d)  # 1 - rho^m
    variance = (m * (1.0 + rho) / a - 2.0 * rho * tail / (a * a)) / (m * m)
    covariance = rho * tail / (m * a)
    return variance, covariance


@dataclass(frozen=True)
class MarkovStart:
    """An initial error state correlated with, but not proportional to, the shaping state.

    ``x_0 = per_unit * u`` with ``u`` a zero-mean Gaussian scalar jointly Gaussian with
    ``b_0``: ``var u = variance``, ``cov(u, b_0) = covariance`` (e.g. ``u`` the bias averaged
    over an alignment window, :func:`window_mean_moments` times sigma^2). Then
    ``P_xx(0) = variance x0 x0^T`` and ``P_xb(0) = covariance x0``.

    Attributes
    ----------
    per_unit : ndarray, shape (11,)
        Error state per unit ``u`` (SI per SI).
    variance : float
        ``var u``, SI^2.
    covariance : float
        ``cov(u, b_0)``, SI^2; ``|covariance| <= sqrt(variance) sigma``.
    """

    per_unit: FloatArray
    variance: float
    covariance: float


@dataclass(frozen=True)
class MarkovContribution:
    """Covariance contribution of one Gauss-Markov source.

    Attributes
    ----------
    name : str
    state : ndarray, shape (K+1, 11, 11)
        Error-state covariance, SI^2.
    shaping : ndarray, shape (K+1,)
        Variance of the shaping state (stays sigma^2), SI^2.
    variance : ndarray, shape (K+1, 14)
        Output variances (:data:`LINEAR_OUTPUTS`), SI^2.
    cross : ndarray, shape (K+1,)
        North-east position covariance, m^2.
    """

    name: str
    state: FloatArray
    shaping: FloatArray
    variance: FloatArray
    cross: FloatArray


@dataclass(frozen=True)
class _Source:
    name: str
    sigma: float
    coord: FloatArray  # decorrelation coordinate c_j at the sample instants (N+1,)
    per_unit: FloatArray  # weight of the input per sample per unit b (before decay) (N,)
    axis: int
    is_gyro: bool
    frame: FloatArray | None  # per-sample rotation into c of the input axis (None: model's)


def _sources(model: ErrorModel, inputs: Any | None, gravity: Any | None) -> list[_Source]:
    n = model.n_samples
    dt = 1.0 / model.sensor_rate
    out: list[_Source] = []
    j = np.arange(n + 1, dtype=float)
    if inputs is not None:
        for i, name in enumerate(getattr(inputs, "markov_names", ())):
            tau = float(inputs.markov_time[i])
            out.append(
                _Source(
                    name,
                    float(inputs.markov_sigma[i]),
                    j * (dt / tau),
                    np.full(n, dt),
                    int(inputs.markov_axis[i]),
                    inputs.markov_sensor[i] == "gyro",
                    None,
                )
            )
    if gravity is not None and gravity.names:
        alpha = np.asarray(gravity.wander, dtype=float)[:n]
        ca, sa = np.cos(alpha), np.sin(alpha)
        C_c_n = np.zeros((n, 3, 3))
        C_c_n[:, 0, 0] = ca
        C_c_n[:, 0, 1] = sa
        C_c_n[:, 1, 0] = -sa
        C_c_n[:, 1, 1] = ca
        C_c_n[:, 2, 2] = 1.0
        dist = np.asarray(gravity.distance, dtype=float)[: n + 1]
        if len(dist) < n + 1:
            raise LinerrError(f"gravity inputs have {len(dist) - 1} samples; need {n}")
        for i, name in enumerate(gravity.names):
            # velocity-error input -dg^n dt in c: -C_c_n[:, comp] (dg per unit) dt
            out.append(
                _Source(
                    name,
                    float(gravity.sigma[i]),
                    dist / float(gravity.correlation_distance[i]),
                    np.full(n, -float(gravity.accel_per_unit[i]) * dt),
                    int(gravity.component[i]),
                    False,
                    C_c_n,
                )
            )
    return out


def _gammas(model: ErrorModel, sources: list[_Source]) -> tuple[FloatArray, FloatArray]:
    """Error state at each step end per unit shaping state at the step start (S, K, 11), and
    the sum of the per-sample weights ``w_i`` of each step (S, K): one pass over the samples per
    input frame (the sensors' own, and the navigation frame of gravity)."""
    K, m = model.n_steps, model.samples_per_step
    n = K * m
    S = len(sources)
    gam = np.zeros((S, K, model.G0.shape[1]))
    w_sum = np.zeros((S, K))
    frames = {id(src.frame): src.frame for src in sources}
    for key, frame in frames.items():
        rows = [i for i, src in enumerate(sources) if id(src.frame) == key]
        per_unit = np.empty((len(rows), n))
        for r, i in enumerate(rows):
            c = sources[i].coord[:n].reshape(K, m)
            w = np.exp(-(c - c[:, :1]))
            w_sum[i] = w.sum(axis=1)
            per_unit[r] = sources[i].per_unit[:n] * w.reshape(n)
        m0 = np.zeros((K, 6, len(rows)))
        m1 = np.zeros((K, 6, len(rows)))
        kernel("input_moments")(
            model.Mg,
            model.Ma if frame is None else np.ascontiguousarray(frame),
            model.dv_c,
            model.f_mean_c,
            readonly_contiguous(per_unit),
            readonly_contiguous([sources[i].axis for i in rows], np.intp),
            np.array([sources[i].is_gyro for i in rows], dtype=np.bool_),
            np.arange(len(rows), dtype=np.intp),
            m,
            1.0 / model.sensor_rate,
            m0,
            m1,
        )
        g = np.einsum("kij,kjs->ski", model.G0, m0) + np.einsum("kij,kjs->ski", model.G1, m1)
        gam[rows] = g
    return gam, w_sum


def _propagate(
    model: ErrorModel, src: _Source, gam: FloatArray, w_sum: FloatArray, start: MarkovStart
) -> MarkovContribution:
    K, m = model.n_steps, model.samples_per_step
    d = np.diff(src.coord[: K * m + 1]).reshape(K, m)
    beta = np.exp(-d.sum(axis=1))
    Q_bb, Q_yb, Q_yy = markov_step_noise(d, src.sigma)
    g = gam / w_sum[:, None]  # mean input direction per unit held value and sample
    Phi = np.ascontiguousarray(model.Phi)
    gam_c = np.ascontiguousarray(gam)
    # b_0 ~ N(0, sigma^2) and the initial variable u of x_0 = x0 u split exactly into
    # u = alpha b_0 + e (e independent of b_0): the response to b_0 (driven by its conditional
    # mean), the free response to e and the part the later noise drives, each a Gram matrix
    # (outer products are PSD to rounding; no cancellation between large terms).
    s2 = src.sigma**2
    x0 = np.ascontiguousarray(start.per_unit, dtype=float)
    alpha = start.covariance / s2 if s2 > 0.0 else 0.0
    var_e = max(start.variance - alpha * start.covariance, 0.0)
    P, Pb = kernel("markov_augmented")(Phi, gam_c, np.ascontiguousarray(g), beta, Q_bb, Q_yb, Q_yy)
    r = kernel("markov_free")(Phi, gam_c, beta, alpha * x0, True)
    P += s2 * r[:, :, None] * r[:, None, :]
    if var_e > 0.0:
        f = kernel("markov_free")(Phi, gam_c, beta, x0, False)
        P += var_e * f[:, :, None] * f[:, None, :]
    rho = np.concatenate(([1.0], np.cumprod(beta)))
    Pb = Pb + s2 * rho**2
    check_covariance(
        P,
        f"covariance of Gauss-Markov source {src.name!r}",
        model.time,
        psd_stride=HISTORY_PSD_STRIDE,
    )
    H = model.H
    HP = np.matmul(H, P)
    var = np.sum(HP * H, axis=-1)
    cross = np.sum(HP[:, _N, :] * H[:, _E, :], axis=-1)
    return MarkovContribution(src.name, P, Pb, var, cross)


def markov_contributions(
    model: ErrorModel,
    inputs: Any | None,
    gravity: Any | None = None,
    *,
    initial: Mapping[str, Any] | None = None,
) -> list[MarkovContribution]:
    """Covariance contribution of every Gauss-Markov source, each as its own augmented system.

    Parameters
    ----------
    model : ErrorModel
    inputs : ErrorInputs or None
        The sensors' error inputs (their ``markov_*`` sources: bias instability).
    gravity : GravityInputs, optional
        :func:`linerr.gravity.gravity_inputs` of the same trajectory (gravity anomaly and
        deflection of the vertical).
    initial : mapping of str to array_like (11,) or MarkovStart, optional
        Source name -> initial error state. An array ``x0``: per unit of the process's value at
        the start, ``x_0 = x0 b_0`` (SI per SI; e.g. the tilt a constant gravity disturbance
        leaves in a stationary levelling): ``P_xx(0) = sigma^2 x0 x0^T``,
        ``P_xb(0) = sigma^2 x0``. A :class:`MarkovStart`: per unit of a variable jointly
        Gaussian with ``b_0`` (e.g. the bias averaged over an alignment window). Default zero
        (the navigator starts at truth).

    Returns
    -------
    list of MarkovContribution
        Sensor sources first (in the inputs' order), then gravity.

    Raises
    ------
    LinerrError
        An ``initial`` key that is not a Gauss-Markov source, or a vector of the wrong shape.
    """
    sources = _sources(model, inputs, gravity)
    names = [src.name for src in sources]
    sigma2 = {src.name: src.sigma**2 for src in sources}
    starts = {n: MarkovStart(np.zeros(N_STATES), sigma2[n], sigma2[n]) for n in names}
    for key, value in (initial or {}).items():
        if key not in starts:
            raise LinerrError(
                f"initial[{key!r}]: not a Gauss-Markov source of this analysis; have "
                f"{', '.join(names) or '(none)'}"
            )
        start = value if isinstance(value, MarkovStart) else None
        v = np.asarray(value.per_unit if start is not None else value, dtype=float)
        if v.shape != (N_STATES,) or not np.all(np.isfinite(v)):
            raise LinerrError(
                f"initial[{key!r}]: must be a finite vector of {N_STATES} states, got shape "
                f"{v.shape}"
            )
        if start is None:
            start = MarkovStart(v, sigma2[key], sigma2[key])
        elif not (
            start.variance >= 0.0
            and start.covariance**2 <= start.variance * sigma2[key] * (1.0 + 1e-12)
        ):
            raise LinerrError(
                f"initial[{key!r}]: variance {start.variance!r} and covariance "
                f"{start.covariance!r} with the shaping state (sigma^2 {sigma2[key]!r}) are not "
                f"a covariance (need variance >= 0, covariance^2 <= variance sigma^2)"
            )
        starts[key] = MarkovStart(v, float(start.variance), float(start.covariance))
    if not sources:
        return []
    gam, w_sum = _gammas(model, sources)
    return [
        _propagate(model, src, gam[i], w_sum[i], starts[src.name]) for i, src in enumerate(sources)
    ]
