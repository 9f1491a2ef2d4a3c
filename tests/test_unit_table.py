"""linerr._unit_table: pint's own answers for the bundled data's unit strings, complete.

The table lets a bundled scenario load without importing pint; these tests make sure it changes
nothing: every entry is exactly what pint says now, every unit the bundled data (and the
outputs) use is in it, and it is ignored with another pint version.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from linerr import _unit_table, units

TOOL = Path(__file__).resolve().parent.parent / "tools" / "unit_table.py"


def _tool():
    spec = importlib.util.spec_from_file_location("unit_table_tool", TOOL)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_entry_is_what_pint_says() -> None:
    assert _unit_table.UNITS  # recorded with the installed pint (else the table is unused)
    for unit, (factor, signature) in _unit_table.UNITS.items():
        info = units._pint_unit_info(unit)
        assert (info.factor, info.signature) == (factor, signature), unit


def test_table_is_current_and_complete() -> None:
    """``python tools/unit_table.py --check``: the file is what the tool writes now (every unit
    the bundled scenarios, sensor sets, profiles, catalogue and outputs ask for)."""
    assert _tool().main(["--check"]) == 0


def test_table_is_in_use_with_the_installed_pint() -> None:
    units._precomputed.cache_clear()
    assert set(units._precomputed()) == set(_unit_table.UNITS)


def test_table_is_ignored_with_another_pint_or_other_definitions(monkeypatch) -> None:
    monkeypatch.setattr(_unit_table, "PINT_VERSION", "0.0")
    units._precomputed.cache_clear()
    assert units._precomputed() == {}
    monkeypatch.undo()
    monkeypatch.setattr(_unit_table, "DEFINITIONS", ("ppb = 1e-6",))
    units._precomputed.cache_clear()
    assert units._precomputed() == {}
    monkeypatch.undo()
    units._precomputed.cache_clear()


@pytest.mark.parametrize("text", ["0.01 deg/hr", "50 ug", "5 min", "1 nmi/hr", "100 ppm"])
def test_parsed_values_equal_with_and_without_the_table(monkeypatch, text: str) -> None:
    kind = {"deg/hr": "angular_rate", "ug": "acceleration", "min": "time"}.get(
        text.split(" ", 1)[1], "position_rate" if "nmi" in text else "ratio"
    )
    with_table = units.parse_quantity(text, kind)
    monkeypatch.setattr(units, "_precomputed", dict)  # an empty table: pint answers
    units._unit_info.cache_clear()
    assert units.parse_quantity(text, kind) == with_table
    monkeypatch.undo()
    units._unit_info.cache_clear()
