"""Inertial sensor error models: specs, bundled sets, nonlinear corruption, first-order inputs.

One declarative :class:`SourceSpec` per (term, axis) drives both branches of the analysis:

* :func:`corrupt_increments` applies Reynolds (1979) eqs. 14-24 (plus the two-degree-of-freedom
  gyro terms) to exact increments, term by term, for the nonlinear reference simulator;
* :func:`error_inputs` returns, for the same sources, the exact first derivative of that corruption
  with respect to each coefficient (what the linear error model integrates).

Sets: :func:`load_sensor_set` (``"thesis-laser"`` default, ``"thesis-2dof"``, ``"ideal"``,
``"tactical"``, ``"navigation"``, a ``.toml`` path or an inline ``[sensors]`` table). Draws:
:func:`make_draw` (deterministic: each term at its tolerance with its sign; random: N(0, tol^2)).
Source names and groups: :func:`source_names`, :func:`match_sources`, :func:`matches`.
Format, definitions, values and their sources: ``docs/sensors.md``.
"""

from __future__ import annotations

from linerr.sensors.corrupt import corrupt_increments, markov_sequences
from linerr.sensors.draw import DRAW_MODES, Draw, make_draw
from linerr.sensors.inputs import ErrorInputs, error_inputs
from linerr.sensors.sets import (
    DEFAULT_SENSOR_SET,
    SENSOR_SET_NAMES,
    load_sensor_set,
    parse_sensor_set,
    thesis_axis_sign,
)
from linerr.sensors.spec import (
    AXES,
    KINDS,
    SENSORS,
    TERMS,
    SensorSet,
    SourceSpec,
    TermSpec,
    match_sources,
    matches,
    source_names,
    term_spec,
)
from linerr.sensors.totoml import sensor_set_toml

__all__ = [
    "AXES",
    "DEFAULT_SENSOR_SET",
    "DRAW_MODES",
    "KINDS",
    "SENSORS",
    "SENSOR_SET_NAMES",
    "TERMS",
    "Draw",
    "ErrorInputs",
    "SensorSet",
    "SourceSpec",
    "TermSpec",
    "corrupt_increments",
    "error_inputs",
    "load_sensor_set",
    "make_draw",
    "markov_sequences",
    "match_sources",
    "matches",
    "parse_sensor_set",
    "sensor_set_toml",
    "source_names",
    "term_spec",
    "thesis_axis_sign",
]
