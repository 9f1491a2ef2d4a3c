"""A sensor set written back as a ``[sensors]`` TOML table, in data-sheet units, ready to edit.

:func:`sensor_set_toml` is the inverse of :func:`linerr.sensors.parse_sensor_set`: every source
of the set, per axis (or axis pair), in its display unit, with its reference and the
deterministic signs; parsing the text gives the same set (names, tolerances to 1e-14, signs).
"""

from __future__ import annotations

import json
from collections import defaultdict

from linerr.sensors.spec import TERMS, SensorSet, SourceSpec
from linerr.units import format_quantity, parse_quantity

__all__ = ["sensor_set_toml"]


def _string(text: str) -> str:
    """A TOML basic string (JSON string syntax is a subset)."""
    return json.dumps(text, ensure_ascii=False)


def _shortest(source: SourceSpec) -> str:
    """The tolerance in its display unit with the fewest digits that parse back within 1e-14."""
    for digits in (6, 9, 12, 15, 17):
        text = format_quantity(source.tolerance, source.display_unit, precision=digits)
        back = parse_quantity(text, source.quantity)
        if abs(back - source.tolerance) <= 1e-14 * abs(source.tolerance):
            return text
    return text


def sensor_set_toml(sensor_set: SensorSet, *, table: str = "sensors") -> str:
    """The full ``[sensors]`` table of a set, every term and axis spelled out.

    Parameters
    ----------
    sensor_set : SensorSet
        The set (a bundled one, a file, or a scenario's).
    table : str
        Name of the TOML table (``"sensors"`` inside a scenario; ``""`` for a sensor-set file,
        whose keys are at the top level).

    Returns
    -------
    str
        TOML text; values in each source's display unit with the fewest significant digits
        that parse back to the same tolerance (within 1e-14), the ``ref`` of each term, and a
        ``[signs]``
        table with the sources whose deterministic sign is -1.
    """
    prefix = f"{table}." if table else ""
    lines = [f"[{table}]"] if table else []
    lines.append(f"name = {_string(sensor_set.name)}")
    if sensor_set.description:
        lines.append(f"description = {_string(sensor_set.description)}")
    by_term: dict[str, list[SourceSpec]] = defaultdict(list)
    for source in sensor_set.sources:
        by_term[source.prefix].append(source)
    models = {"gyro": sensor_set.gyro_model, "accel": sensor_set.accel_model}
    for sensor in ("gyro", "accel"):
        if models[sensor]:
            lines += ["", f"[{prefix}{sensor}]", f"model = {_string(models[sensor])}"]
        for term_prefix, spec in TERMS.items():
            if spec.sensor != sensor or term_prefix not in by_term:
                continue
            sources = by_term[term_prefix]
            lines += ["", f"[{prefix}{term_prefix}]"]
            for source in sources:
                value = _shortest(source)
                lines.append(f"{source.axes} = {_string(value)}")
            taus = {s.axes: s.correlation_time for s in sources if s.correlation_time > 0.0}
            if len(set(taus.values())) == 1:
                tau_text = format_quantity(next(iter(taus.values())), "s", precision=17)
                lines.append(f"correlation_time = {_string(tau_text)}")
            elif taus:
                items = ", ".join(
                    f"{axis} = {_string(format_quantity(tau, 's', precision=17))}"
                    for axis, tau in taus.items()
                )
                lines.append(f"correlation_time = {{ {items} }}")
            refs = sorted({s.ref for s in sources if s.ref})
            if refs:
                lines.append(f"ref = {_string('; '.join(refs))}")
    negative = [s.name for s in sensor_set.sources if s.sign < 0]
    if negative:
        lines += ["", f"[{prefix}signs]"]
        lines += [f"{_string(name)} = -1" for name in negative]
    return "\n".join(lines) + "\n"
