"""Cross-references by label, numbered when the page is built (linerr/report/numbering.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from linerr.errors import LinerrError
from linerr.report.document import Figure, Section, Table
from linerr.report.numbering import number_and_link


def _table(name: str, label: str = "") -> Table:
    return Table(name, f"caption of {name}", ("a",), (("1",),), label=label)


def test_numbers_follow_the_page_and_references_follow_the_numbers() -> None:
    first = Section("First", "first")
    first.add("see {ref:tab:b} and {ref:fig:plot} and {ref:sec:second}")
    first.add(_table("a"))
    second = Section("Second", "second")
    second.add(_table("b", label="tab:b"))
    second.add(Figure(Path("plot.png"), "a <plot> & {ref:tab:a}"))
    lead = Section("Summary", "summary", lead=True)
    lead.add(_table("s"))
    lead.add("evidence in {ref:sec:first}")
    out = number_and_link([first, second, lead])
    assert [s.anchor for s in out] == ["summary", "first", "second"]  # the lead goes first
    assert [s.title for s in out] == ["Summary", "1. First", "2. Second"]
    assert out[0].blocks[0].caption.startswith("Table 1. ")  # the lead's table is Table 1
    assert out[0].blocks[1] == 'evidence in <a href="#first">Section 1</a>'
    assert out[1].blocks[0] == (
        'see <a href="#tab:b">Table 3</a> and <a href="#plot">Figure 1</a> and '
        '<a href="#second">Section 2</a>'
    )
    # captions are plain text: escaped before the links go in
    assert out[2].blocks[1].caption == 'Figure 1. a &lt;plot&gt; &amp; <a href="#a">Table 2</a>'


def test_an_unknown_label_is_refused() -> None:
    s = Section("Only", "only")
    s.add("see {ref:tab:missing}")
    with pytest.raises(LinerrError, match=r"\{ref:tab:missing\} names no section, table or figure"):
        number_and_link([s])


def test_a_label_used_twice_is_refused() -> None:
    s = Section("Only", "only")
    s.add(_table("x", label="tab:same"))
    s.add(_table("y", label="tab:same"))
    with pytest.raises(LinerrError, match="label 'tab:same' is used twice"):
        number_and_link([s])
