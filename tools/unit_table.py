"""Record pint's answers for the unit strings of linerr's bundled data (``linerr/_unit_table.py``).

Loading a bundled scenario parses about 200 quantities; with pint that costs about 1 s in a
fresh process (importing pint and building its registry). :func:`linerr.units._unit_info` looks
a unit string up in the recorded table first and goes to pint only for strings not in it, so
``linerr scenario check`` on a bundled scenario never imports pint, with the same results (the
table holds pint's own answers, and is used only with the pint version it was recorded with).

Usage::

    python tools/unit_table.py           # rewrite linerr/_unit_table.py
    python tools/unit_table.py --check   # exit 1 if the table is stale or incomplete

``tests/test_unit_table.py`` checks that every entry is what pint says and that every unit the
bundled data uses is in the table.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from importlib.metadata import version
from pathlib import Path

TABLE = Path(__file__).resolve().parent.parent / "linerr" / "_unit_table.py"

# Units linerr converts to or from in its outputs (budget tables, reports, messages), and the
# common data-sheet and duration units a user's scenario is likely to type, beyond the ones the
# data files and the module constants name (any other unit still works, through pint).
OUTPUT_UNITS = (
    *("ft", "ft/s", "ft/s^2", "nmi", "nmi/hr", "deg", "deg/s", "deg/hr", "m", "m/s", "s"),
    *("ms", "us", "min", "h", "hr", "hour", "hours", "day", "days", "km", "kn", "knot", "mi"),
    *("kHz", "rad/s", "mrad", "urad", "arcmin", "ppb", "dph", "meru", "eru", "km/h"),
    *("ug", "mg", "g", "m/s^2", "ug/g^2", "ug/g", "deg/hr/g", "deg/hr/g^2", "arcsec/pulse"),
    *("deg/sqrt(hr)", "deg/hr/sqrt(Hz)", "m/s/sqrt(hr)", "ug/sqrt(Hz)", "ft/s/sqrt(hr)"),
)


@contextmanager
def _recording() -> Iterator[set[str]]:
    """Every unit string :func:`linerr.units._unit_info` is asked for inside the block."""
    import linerr.units as units

    seen: set[str] = set()
    original: Callable[[str], object] = units._unit_info

    def record(unit: str) -> object:
        seen.add(unit)
        return original(unit)

    units._unit_info = record  # type: ignore[assignment]
    try:
        yield seen
    finally:
        units._unit_info = original  # type: ignore[assignment]


def _data_units() -> Iterator[str]:
    """The unit part of every quantity string in the bundled TOML files (catalogue included)."""
    import tomllib
    from importlib import resources

    from linerr.units import _NUMBER_RE

    def strings(value: object) -> Iterator[str]:
        if isinstance(value, str):
            yield value
        elif isinstance(value, dict):
            for item in value.values():
                yield from strings(item)
        elif isinstance(value, list):
            for item in value:
                yield from strings(item)

    root = resources.files("linerr.data")
    for folder in ("scenarios", "sensors", "profiles", "catalogue"):
        for path in root.joinpath(folder).iterdir():
            if path.name.endswith(".toml"):
                for text in strings(tomllib.loads(path.read_text(encoding="utf-8"))):
                    match = _NUMBER_RE.match(text)
                    if match is not None and match.group("unit"):
                        yield match.group("unit")


def collect() -> set[str]:
    """The unit strings that loading and showing every bundled scenario, sensor set, profile
    and catalogue grade asks for, plus the SI units, examples and report units."""
    from linerr.errors import UnitError
    from linerr.profile import BUNDLED_PROFILES, load_profile
    from linerr.scenario import bundled_scenario_names, load_scenario
    from linerr.sensors import SENSOR_SET_NAMES, TERMS, load_sensor_set, sensor_set_toml
    from linerr.units import KIND_EXAMPLES, REPORT_UNITS, SI_UNIT, to_unit

    with _recording() as seen:  # failed lookups are recorded too; render() drops them
        for name in bundled_scenario_names():
            sc = load_scenario(name)
            sensor_set_toml(sc.sensors())
            sc.structure()
            if sc.allocation_raw:
                from linerr.allocate import scenario_options

                scenario_options(sc).bounds(sc.sensors())
        for name in SENSOR_SET_NAMES:
            sset = load_sensor_set(name)
            sensor_set_toml(sset)
            for source in sset.sources:
                source.display()
        for name in BUNDLED_PROFILES:
            load_profile(name)
        for unit in _data_units():
            with contextlib.suppress(UnitError):  # a description such as "84-min ..."
                to_unit(1.0, unit)
        for unit in (
            *SI_UNIT.values(),
            *REPORT_UNITS.values(),
            *(spec.display_unit for spec in TERMS.values()),
            *(example.split(" ", 1)[1] for example in KIND_EXAMPLES.values()),
            *OUTPUT_UNITS,
        ):
            to_unit(1.0, unit)
    return seen


def _q(text: str) -> str:
    """A double-quoted Python string literal (the style ruff format keeps)."""
    return json.dumps(text)


def render(units: set[str]) -> str:
    """The text of ``linerr/_unit_table.py`` for these unit strings (pint's answers now)."""
    from linerr.units import _EXTRA_DEFINITIONS, _pint_unit_info

    lines = [
        '"""pint\'s answers for the unit strings of the bundled data (generated: do not edit).',
        "",
        "Written by ``python tools/unit_table.py``; :func:`linerr.units._unit_info` uses it only",
        "with the pint version and the extra definitions below. Unit string -> (SI value of one",
        "unit, SI signature: sorted (base unit, power) pairs).",
        '"""',
        "",
        f"PINT_VERSION = {_q(version('pint'))}",
        "DEFINITIONS = (",
        *(f"    {_q(d)}," for d in _EXTRA_DEFINITIONS),
        ")",
        "",
        "UNITS: dict[str, tuple[float, tuple[tuple[str, float], ...]]] = {",
    ]
    for unit in sorted(units):
        try:
            info = _pint_unit_info(unit)
        except Exception:  # not a unit: left to pint at run time (and its message)
            continue
        signature = ", ".join(f"({_q(name)}, {power!r})" for name, power in info.signature)
        comma = "," if len(info.signature) == 1 else ""
        lines.append(f"    {_q(unit)}: ({info.factor!r}, ({signature}{comma})),")
    lines.append("}")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="compare, do not write")
    args = parser.parse_args(argv)
    text = render(collect())
    if args.check:
        if TABLE.read_text(encoding="utf-8") != text:
            print(f"{TABLE} is stale: run python tools/unit_table.py", file=sys.stderr)
            return 1
        return 0
    TABLE.write_text(text, encoding="utf-8")
    print(f"wrote {TABLE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
