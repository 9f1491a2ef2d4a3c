"""The report's HTML rendering (linerr/report/document.py): alignment and verdict classes."""

from __future__ import annotations

from linerr.report.document import Document, Section, Table, render_html


def test_numbers_right_text_left_and_verdicts_coloured() -> None:
    sec = Section("Only", "only")
    sec.add(
        Table(
            "t",
            "caption",
            ("a", "b", "c"),
            (("1.5e-05", "long prose here", "exceeds by 3 %"), ("n/a", "x", "pass")),
        )
    )
    lead = Section("Summary", "summary", lead=True)
    lead.add("first")
    page = render_html(Document("title", "sub <a href='x'>link</a>", [lead, sec]))
    assert '<td class="num">1.5e-05</td>' in page
    assert '<td class="txt">long prose here</td>' in page
    assert '<td class="txt fail">exceeds by 3 %</td>' in page
    assert '<td class="txt pass">pass</td>' in page
    assert '<td class="num">n/a</td>' in page
    assert page.index('id="summary"') < page.index("<nav>") < page.index('id="only"')  # lead first
    assert "<a href='x'>link</a>" in page  # the subtitle is markup made by the report
