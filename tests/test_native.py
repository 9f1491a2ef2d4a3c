"""The ahead-of-time kernels (linerr._aot) against their numba form, and the loader's guards."""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import json
import subprocess
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from linerr import _native
from linerr.scenario import load_scenario
from tests.environment import needs

PACKAGE = Path(_native.__file__).parent


@pytest.fixture
def native_mode(monkeypatch: pytest.MonkeyPatch) -> Iterator[Any]:
    """A function that switches the loader between the compiled module and numba."""

    def use(compiled: bool) -> None:
        monkeypatch.setenv("LINERR_NATIVE", "1" if compiled else "0")
        _native._reset()

    yield use
    monkeypatch.delenv("LINERR_NATIVE", raising=False)
    _native._reset()


def _needs_compiled() -> None:
    _native._reset()
    status = _native.status()
    needs(status["compiled"], f"the ahead-of-time kernels ({status['reason']})")


def _arrays(obj: Any, path: str, seen: set[int]) -> Iterator[tuple[str, np.ndarray]]:
    """Every numpy array reachable through dataclass fields, mappings, lists and tuples."""
    if id(obj) in seen:
        return
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        yield path, obj
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            yield from _arrays(getattr(obj, f.name), f"{path}.{f.name}", seen)
    elif isinstance(obj, Mapping):
        for k, v in obj.items():
            yield from _arrays(v, f"{path}[{k!r}]", seen)
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            yield from _arrays(v, f"{path}[{i}]", seen)


def _budget_arrays(scenario: str) -> dict[str, np.ndarray]:
    sc = load_scenario(scenario)
    traj = sc.trajectory()
    budget = sc.budget()
    out = dict(_arrays(budget, "budget", set()))
    out.update(_arrays(traj, "trajectory", set()))
    return out


@pytest.mark.parametrize("scenario", ["thesis", "thesis-aligned"])
def test_budget_is_the_same_bit_for_bit_compiled_and_just_in_time(
    scenario: str, native_mode: Any
) -> None:
    # every kernel on the budget path (error model, inputs, responses, covariance, the
    # quantizers' modes, the trajectory's truth, the health scans): the whole budget's arrays
    _needs_compiled()
    native_mode(True)
    compiled = _budget_arrays(scenario)
    native_mode(False)
    jit = _budget_arrays(scenario)
    assert compiled.keys() == jit.keys()
    assert len(compiled) > 20
    for key, a in compiled.items():
        b = jit[key]
        assert a.dtype == b.dtype, key
        assert a.shape == b.shape, key
        assert np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"), key


OUTPUT_ARGUMENTS = {
    "sample_frames": (4, 5, 6),
    "series_matrices": (4, 5, 6),
    "propagate_responses": (7, 8),
    "propagate_covariance": (9, 10, 11),
    "mode_covariances": (17, 18, 19),
}
"""The kernels that write into arrays their callers allocate with ``np.empty``, and which
arguments those are."""


def test_kernels_write_every_entry_of_their_output_arguments(
    monkeypatch: pytest.MonkeyPatch, thesis_scenario: Any
) -> None:
    """Each call of a budget is run twice, into outputs filled with NaN and with 7.0: an entry
    the kernel does not write keeps its fill, and the two results differ there."""
    from linerr.propagate import error_budget

    calls: dict[str, int] = {}
    real = _native.kernel

    def checked(name: str) -> Any:
        fn = real(name)
        if name not in OUTPUT_ARGUMENTS:
            return fn
        slots = OUTPUT_ARGUMENTS[name]

        def call(*args: Any) -> Any:
            runs = []
            for fill in (np.nan, 7.0):
                trial = list(args)
                for i in slots:
                    trial[i] = np.full_like(args[i], fill)
                fn(*trial)
                runs.append([trial[i] for i in slots])
            for i, a, b in zip(slots, *runs, strict=True):
                assert np.array_equal(a, b, equal_nan=True), f"{name}: argument {i} not all written"
                args[i][...] = a
            calls[name] = calls.get(name, 0) + 1

        return call

    for module in list(sys.modules.values()):
        if getattr(module, "kernel", None) is real and module is not _native:
            monkeypatch.setattr(module, "kernel", checked)
    error_budget(thesis_scenario.trajectory(duration=120.0), "thesis-laser")
    assert set(calls) == set(OUTPUT_ARGUMENTS)


def _simulator_arrays() -> dict[str, np.ndarray]:
    # sensor models with every term and random draws (random walk, Gauss-Markov biases), both
    # navigation algorithms, the comparison with the truth; the structural model's kernels
    from linerr.nav import simulate
    from linerr.sensors import load_sensor_set
    from linerr.structure import (
        modal_response,
        rectification_increments,
        sensor_increments,
        sensor_motion,
    )

    sc = load_scenario("thesis")
    traj = sc.trajectory()
    sensors = load_sensor_set("thesis-laser")
    out: dict[str, np.ndarray] = {}
    runs = {
        "thesis_random": simulate(traj, sensors, algorithm="thesis", rng=3, mode="random"),
        "exact_ideal": simulate(traj, None, algorithm="exact"),
    }
    for key, run in runs.items():
        out.update(_arrays(run, key, set()))
    response = modal_response(traj)
    out.update(_arrays(response, "modes", set()))
    out.update(_arrays(sensor_motion(response, 5.0), "motion", set()))
    increments = sensor_increments(response, 2.0)
    out.update(_arrays(increments, "increments", set()))
    out.update(_arrays(rectification_increments(response, 2.0), "rectification", set()))
    out.update(_arrays(simulate(traj, structure=increments), "with_modes", set()))
    return out


def test_simulator_and_structure_are_the_same_bit_for_bit_compiled_and_just_in_time(
    native_mode: Any,
) -> None:
    _needs_compiled()
    native_mode(True)
    compiled = _simulator_arrays()
    native_mode(False)
    jit = _simulator_arrays()
    assert compiled.keys() == jit.keys()
    assert len(compiled) > 40
    for key, a in compiled.items():
        assert a.dtype == jit[key].dtype, key
        assert a.shape == jit[key].shape, key
        assert np.array_equal(a, jit[key], equal_nan=a.dtype.kind in "fc"), key


def test_kernels_the_bundled_runs_skip_are_the_same_compiled_and_just_in_time(
    native_mode: Any,
) -> None:
    # the kernels the bundled budgets do not reach: on random inputs of their declared types
    _needs_compiled()
    rng = np.random.default_rng(7)
    K, n = 40, 11
    Phi = np.ascontiguousarray(np.eye(n) + 0.01 * rng.standard_normal((K, n, n)))
    gam = rng.standard_normal((K, n))
    g = rng.standard_normal((K, n))
    beta = rng.uniform(0.5, 1.0, K)
    Q = [rng.uniform(0.0, 1.0, K) for _ in range(3)]
    x = rng.standard_normal(300)
    calls = {
        "markov_augmented": (Phi, gam, g, beta, *Q),
        "markov_free": (Phi, gam, beta, rng.standard_normal(n), True),
        "first_order_hold_lag": (x, 0.2, 0.3, 0.5, float(x[0])),
        "markov_ar1": (
            rng.uniform(0.0, 1.0, 3),
            rng.uniform(0.5, 1.0, (50, 3)),
            rng.standard_normal((50, 3)),
        ),
    }
    results = {}
    for compiled in (True, False):
        native_mode(compiled)
        results[compiled] = {name: _native.kernel(name)(*args) for name, args in calls.items()}
    for name in calls:
        a, b = results[True][name], results[False][name]
        a, b = (a if isinstance(a, tuple) else (a,)), (b if isinstance(b, tuple) else (b,))
        assert len(a) == len(b), name
        assert all(np.array_equal(u, v) for u, v in zip(a, b, strict=True)), name


def test_normals_kernels_are_the_same_compiled_and_just_in_time(native_mode: Any) -> None:
    """Both bit generators' normals kernels, from copies of one state (they advance it)."""
    _needs_compiled()
    from linerr.sensors import normals

    for name, kind in (("sfc64_normals", np.random.SFC64), ("pcg64_normals", np.random.PCG64)):
        words = normals._words(kind(11))
        got = {}
        for compiled in (True, False):
            native_mode(compiled)
            w, out = words.copy(), np.empty(20_000)
            assert _native.kernel(name)(w, out)
            got[compiled] = (w, out)
        assert np.array_equal(got[True][0], got[False][0]), name
        assert np.array_equal(got[True][1], got[False][1]), name


def test_budget_and_simulation_run_without_numba() -> None:
    # the point of the compiled module: neither the budget nor a nonlinear run imports numba
    _needs_compiled()
    code = (
        "import sys, json\n"
        "from linerr.scenario import load_scenario\n"
        "sc = load_scenario('thesis')\n"
        "sc.budget()\n"
        "sc.simulate()\n"
        "print(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in "
        "('numba', 'llvmlite'))))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert json.loads(out.strip().splitlines()[-1]) == []


def test_compiled_kernels_reject_arguments_of_other_types(native_mode: Any) -> None:
    _needs_compiled()
    native_mode(True)
    scan = _native.kernel("scan_dcm")
    good = np.tile(np.eye(3), (4, 1, 1))
    assert scan(good, 1e-9)[0] == -1
    with pytest.raises(TypeError, match=r"scan_dcm: argument 0 must be a C-contiguous float64"):
        scan(good.astype(np.float32), 1e-9)
    with pytest.raises(TypeError, match=r"argument 0 .* 3 dimensions"):
        scan(good[0], 1e-9)
    with pytest.raises(TypeError, match=r"C-contiguous False"):
        scan(np.asfortranarray(np.ones((4, 3, 3))), 1e-9)
    with pytest.raises(TypeError, match=r"takes 2 arguments, got 1"):
        scan(good)


def test_a_build_from_other_sources_or_for_another_cpu_is_not_used(
    monkeypatch: pytest.MonkeyPatch, native_mode: Any
) -> None:
    _needs_compiled()
    native_mode(True)
    real = _native.source_digest()
    monkeypatch.setattr(_native, "source_digest", lambda: real + 1)
    mod, reason = _native._load_compiled()
    assert mod is None
    assert "other kernel sources" in reason
    monkeypatch.setattr(_native, "source_digest", lambda: real)
    cpu = _native.cpu_digest()
    monkeypatch.setattr(_native, "cpu_digest", lambda: cpu + 1)
    mod, reason = _native._load_compiled()
    assert mod is None
    assert "another CPU" in reason
    monkeypatch.setattr(_native, "cpu_digest", lambda: cpu)
    assert _native._load_compiled()[0] is not None


def test_numba_form_switches_for_the_block_only(native_mode: Any) -> None:
    _needs_compiled()
    native_mode(True)
    with _native.numba_form():
        assert _native.status()["compiled"] is False
        assert type(_native.kernel("scan_dcm")).__module__.startswith("numba")
    assert _native.status()["compiled"] is True
    assert "LINERR_NATIVE" in __import__("os").environ  # the fixture's value, restored


def test_disabled_or_missing_module_falls_back_to_numba(native_mode: Any) -> None:
    native_mode(False)
    assert _native.status() == {"compiled": False, "reason": "disabled by LINERR_NATIVE=0"}
    fn = _native.kernel("scan_dcm")
    assert type(fn).__module__.startswith("numba")
    assert fn is importlib.import_module("linerr._health_kernels").scan_dcm


def test_every_kernel_signature_and_flags_match_its_numba_form() -> None:
    from linerr._native_build import check_flags

    for name, spec in _native.KERNELS.items():
        dispatcher = getattr(importlib.import_module(spec.module), name)
        check_flags(name, dispatcher.targetoptions)  # the build compiles with these flags
        params = inspect.signature(dispatcher.py_func).parameters
        assert len(params) == len(spec.args), name
        for token in (*spec.args, *spec.returns):
            assert token in ("f8", "i8", "b1") or _native._ARRAY.match(token), (name, token)


def test_the_digest_covers_every_file_the_kernels_are_built_from() -> None:
    # the kernel modules, every linerr module they import, the registry and the build
    modules = {spec.module for spec in _native.KERNELS.values()}
    files = set()
    todo = list(modules)
    while todo:
        name = todo.pop()
        rel = Path(*name.split(".")[1:]).with_suffix(".py").as_posix()
        if rel in files:
            continue
        files.add(rel)
        tree = ast.parse((PACKAGE / rel).read_text())
        for node in ast.walk(tree):
            module = node.module if isinstance(node, ast.ImportFrom) else None
            if module and module.startswith("linerr"):
                todo.append(module)
    assert set(_native.SOURCES) == files | {"_native.py", "_native_build.py"}
    assert all((PACKAGE / rel).is_file() for rel in _native.SOURCES)
