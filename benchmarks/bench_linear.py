"""Linear error budget benchmarks: every source, deterministic responses and covariance.

The trajectory (thesis mission, 50 Hz increments, thesis earth) is generated once at import; each
call then builds the error model, the sensors' first-order inputs, the per-source responses and
the per-source covariance (the full :func:`linerr.propagate.error_budget`). Targets: 30 min in
<= 0.1 s, 84 min in <= 0.3 s on the 2-core benchmark machine.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

from linerr.earth import THESIS_EARTH
from linerr.profile import Trajectory, generate_trajectory, load_profile
from linerr.propagate import error_budget
from linerr.sensors import SensorSet, load_sensor_set


@cache
def _trajectory(duration: float | None) -> Trajectory:
    return generate_trajectory(load_profile("thesis"), THESIS_EARTH, duration=duration)


@cache
def _sensors() -> SensorSet:
    return load_sensor_set("thesis-laser")


@cache
def _quantization_case() -> tuple[object, tuple[object, ...]]:
    """The thesis budget's model and the arguments of its quantization covariances (6 sources,
    8 Fourier modes each: 96 response columns at 50 Hz)."""
    import numpy as np

    from linerr.errormodel.layout import LINEAR_OUTPUTS
    from linerr.sensors import error_inputs

    tr = _trajectory(None)
    model = error_budget(tr, _sensors()).model
    n = model.n_samples
    ins = error_inputs(
        np.asarray(tr.delta_theta)[:n], np.asarray(tr.delta_v)[:n], 1.0 / tr.sensor_rate, _sensors()
    )
    q = range(len(ins.quantization_names))
    args = (
        [ins.quantization_sensor[i] for i in q],
        [int(ins.quantization_axis[i]) for i in q],
        [float(ins.quantization_weight[i]) for i in q],
        LINEAR_OUTPUTS.index("north"),
        LINEAR_OUTPUTS.index("east"),
        [ins.quantization_pulses[i] for i in q],
    )
    return model, args


def quantization_covariances_30min() -> object:
    """The random-start quantizers' covariance alone (the budget's largest part)."""
    from linerr.propagate.quantization import quantization_covariances

    model, args = _quantization_case()
    return quantization_covariances(model, *args)  # type: ignore[arg-type]


@cache
def _phases() -> object:
    """540,000 phase fractions in [0, 1): the thesis budget's 6 quantizers at 50 Hz."""
    import numpy as np

    return np.random.default_rng(0).random(540_000)


@cache
def _trig_loops() -> tuple[Callable[[object], object], Callable[[object], object]]:
    """Compiled loops over the phases: the kernel's cos_sin_2pi, and libm's cos and sin of
    2 pi f (what the kernel would call otherwise)."""
    import math

    import numpy as np
    from numba import njit

    from linerr.propagate._quantization_kernel import cos_sin_2pi

    @njit(cache=False)
    def series(f):  # type: ignore[no-untyped-def]
        out = np.empty((2, f.size))
        for i in range(f.size):
            out[0, i], out[1, i] = cos_sin_2pi(f[i])
        return out

    @njit(cache=False)
    def libm(f):  # type: ignore[no-untyped-def]
        out = np.empty((2, f.size))
        for i in range(f.size):
            x = 2.0 * np.pi * f[i]
            out[0, i] = math.cos(x)
            out[1, i] = math.sin(x)
        return out

    return series, libm


def quantizer_phases_cos_sin_2pi() -> object:
    """cos and sin of 540,000 quantizer phases by the kernel's octant reduction and series."""
    return _trig_loops()[0](_phases())


def quantizer_phases_libm() -> object:
    """The same phases through libm's cos and sin in a compiled loop."""
    return _trig_loops()[1](_phases())


@cache
def _white_history() -> object:
    """A white-noise source's state covariance history from the 30-min thesis budget."""
    return error_budget(_trajectory(None), _sensors()).covariance.white_state[0]


def health_check_history_every_step() -> None:
    """check_covariance of one 1,801-step history, positive semidefiniteness at every step."""
    from linerr.health import check_covariance

    check_covariance(_white_history(), "P", psd_stride=1)


def health_check_history_budget_stride() -> None:
    """The same with the budget's HISTORY_PSD_STRIDE (every 10th step and the last)."""
    from linerr.health import HISTORY_PSD_STRIDE, check_covariance

    check_covariance(_white_history(), "P", psd_stride=HISTORY_PSD_STRIDE)


def _budget(duration: float | None) -> Callable[[], object]:
    def run() -> object:
        return error_budget(_trajectory(duration), _sensors())

    return run


def budget_30min_numba() -> object:
    """The 30-min budget on numba's just-in-time kernels (linerr._native.numba_form): the
    ahead-of-time module's speed against numba's, in one process."""
    from linerr._native import numba_form

    with numba_form():
        return error_budget(_trajectory(None), _sensors())


BENCHMARKS: dict[str, Callable[[], object]] = {
    "budget_30min": _budget(None),
    "budget_30min_numba": budget_30min_numba,
    "budget_84min": _budget(5040.0),
    "quantization_covariances_30min": quantization_covariances_30min,
    "quantizer_phases_cos_sin_2pi": quantizer_phases_cos_sin_2pi,
    "quantizer_phases_libm": quantizer_phases_libm,
    "health_check_history_every_step": health_check_history_every_step,
    "health_check_history_budget_stride": health_check_history_budget_stride,
}
