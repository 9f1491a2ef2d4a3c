"""The plain-text tables of linerr.cli.table against rich's rendering of the same table."""

from __future__ import annotations

import contextlib
import io

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from linerr.cli.common import print_rich_table, print_table
from linerr.cli.table import is_plain, render_plain, wrap_title

# Letters, digits, spaces and the characters rich's markup and wrapping react to.
_ALPHABET = st.sampled_from([*"ab Z09.-+_[]/:()%=#@,", "  ", "[b]", "[/]", "x:y", "deg]"])
_TEXT = st.lists(_ALPHABET, max_size=12).map("".join)
_TITLE = st.lists(_ALPHABET, max_size=80).map("".join)


def _rich(title: str, columns: list[str], rows: list[list[str]]) -> str:
    """What rich prints into a pipe (a stream that is not a terminal)."""
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        print_rich_table(title, columns, rows)
    return buf.getvalue()


@st.composite
def _tables(draw: st.DrawFn) -> tuple[str, list[str], list[list[str]]]:
    n_cols = draw(st.integers(1, 5))
    columns = draw(st.lists(_TEXT, min_size=n_cols, max_size=n_cols))
    rows = draw(st.lists(st.lists(_TEXT, min_size=n_cols, max_size=n_cols), max_size=4))
    return draw(_TITLE), columns, rows


@settings(max_examples=400, deadline=None)
@given(_tables())
@example(("", ["a"], []))
@example(("t", ["", ""], [["", ""]]))
@example((" lead and trail  ", ["x  ", " y "], [[" 1 ", "2  "]]))
@example(("w" * 90 + " short", ["a", "b"], [["1", "2"]]))  # a word longer than the table
@example(("a " * 40, ["a"], [["1"]]))
def test_plain_tables_are_the_bytes_rich_prints(
    table: tuple[str, list[str], list[list[str]]],
) -> None:
    title, columns, rows = table
    text = render_plain(title, columns, rows)
    if text is None:  # something rich reads differently (an emoji code such as ":x:")
        assert not all(is_plain(t) for t in [title, *columns, *(c for r in rows for c in r)])
        return
    assert text == _rich(title, columns, rows)


def test_the_budget_tables_are_drawn_without_rich() -> None:
    """A sensitivity table of ``linerr budget``: its long title wraps at the table's width."""
    title = (
        "sensitivity at t = 1800 s: percent change of each error when each gyro group is "
        "scaled by 0.5 (thesis Tables IV/V report the reduction, i.e. the negative of these)"
    )
    columns = ["output", "gyro.bias", "gyro.misalignment", "gyro"]
    rows = [["roll", "+27.5", "-46.0", "-50.0"], ["horizontal_position", "-24.5", "-", "+0.0"]]
    text = render_plain(title, columns, rows)
    assert text is not None
    assert text == _rich(title, columns, rows)
    width = len(text.splitlines()[-1])
    lines = wrap_title(title, width)
    assert len(lines) == 3
    assert {len(line) for line in lines} == {width}
    assert text.startswith("\n".join(lines) + "\n")


@pytest.mark.parametrize(
    "text",
    ["caf\u00e9", "tab\there", "back\\slash", "an :emoji: code", "two\nlines", "\u5e73"],
)
def test_text_rich_must_draw_is_left_to_rich(text: str) -> None:
    assert not is_plain(text)
    assert render_plain(text, ["a"], [["1"]]) is None
    assert render_plain("t", ["a"], [[text]]) is None


def test_ragged_rows_are_left_to_rich() -> None:
    assert render_plain("t", ["a", "b"], [["1"]]) is None
    assert render_plain("t", [], []) is None


def test_print_table_into_a_pipe_equals_rich_and_rich_is_not_needed(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Into a stream that is not a terminal print_table draws the table itself; rich, when
    made to draw (a terminal, or FORCE_COLOR), gives the same bytes without styles."""
    title, columns, rows = "t [s]: a title", ["name", "value [deg]"], [["gyro.bias", "0.001"]]
    monkeypatch.delenv("FORCE_COLOR", raising=False)
    monkeypatch.delenv("TTY_COMPATIBLE", raising=False)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        print_table(title, columns, rows)
    assert buf.getvalue() == render_plain(title, columns, rows) == _rich(title, columns, rows)

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    term = Terminal()
    with contextlib.redirect_stdout(term):
        print_table(title, columns, rows)
    assert "\x1b[" in term.getvalue()  # rich's styles: the terminal path is rich's

    monkeypatch.setenv("FORCE_COLOR", "1")
    forced = io.StringIO()
    with contextlib.redirect_stdout(forced):
        print_table(title, columns, rows)
    assert "\x1b[" in forced.getvalue()
