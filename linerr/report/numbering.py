"""Numbering and cross-references of a report, resolved when the page is built.

Sections, tables and figures are numbered in the order the page shows them (the lead summary
first); a paragraph or caption refers to one by label, ``{ref:tab:limits}``, and the reference
becomes a link reading "Table 3" whatever the numbering turns out to be. A table without a label
answers to ``tab:NAME`` (its CSV name), a figure to ``fig:STEM`` (its file name), a section to
``sec:ANCHOR``.
"""

from __future__ import annotations

import html
import re
from dataclasses import replace

from linerr.errors import LinerrError
from linerr.report.document import Figure, Section, Table

__all__ = ["number_and_link", "ordered"]

_REF = re.compile(r"\{ref:([A-Za-z0-9_:.\-]+)\}")


def ordered(sections: list[Section]) -> list[Section]:
    """The sections in page order: lead sections first, then the rest, each group as given."""
    return [s for s in sections if s.lead] + [s for s in sections if not s.lead]


def _label(block: Table | Figure) -> str:
    if block.label:
        return block.label
    return f"tab:{block.name}" if isinstance(block, Table) else f"fig:{block.path.stem}"


def _numbers(sections: list[Section]) -> dict[str, tuple[str, str]]:
    """Number every section / table / figure in place; label -> (text, anchor)."""
    refs: dict[str, tuple[str, str]] = {}
    n_sec = n_tab = n_fig = 0
    for s in sections:
        if s.lead:
            refs[f"sec:{s.anchor}"] = ("the summary", s.anchor)
        else:
            n_sec += 1
            s.title = f"{n_sec}. {s.title}"
            refs[f"sec:{s.anchor}"] = (f"Section {n_sec}", s.anchor)
        for k, b in enumerate(s.blocks):
            if isinstance(b, Table):
                n_tab += 1
                word = f"Table {n_tab}"
            elif isinstance(b, Figure):
                n_fig += 1
                word = f"Figure {n_fig}"
            else:
                continue
            label = _label(b)
            if label in refs:
                raise LinerrError(f"report: the label {label!r} is used twice")
            refs[label] = (word, b.label or (b.name if isinstance(b, Table) else b.path.stem))
            s.blocks[k] = replace(b, caption=f"{word}. {b.caption}")
    return refs


def _link(text: str, refs: dict[str, tuple[str, str]]) -> str:
    def sub(m: re.Match[str]) -> str:
        label = m.group(1)
        if label not in refs:
            known = ", ".join(sorted(refs)[:8])
            raise LinerrError(
                f"report: reference {{ref:{label}}} names no section, table or figure "
                f"(labels include {known}, ...)"
            )
        word, anchor = refs[label]
        return f'<a href="#{anchor}">{word}</a>'

    return _REF.sub(sub, text)


def number_and_link(sections: list[Section]) -> list[Section]:
    """Put the sections in page order, number them and their tables and figures, and replace
    every ``{ref:LABEL}`` in paragraphs and captions by a link with the number (captions are
    plain text: they are HTML-escaped here, before the links go in).

    Parameters
    ----------
    sections : list of Section
        As built (titles without numbers); changed in place.

    Returns
    -------
    list of Section
        The sections in page order.

    Raises
    ------
    LinerrError
        A reference to a label no block carries, or a label used twice.
    """
    out = ordered(sections)
    refs = _numbers(out)
    for s in out:
        for k, b in enumerate(s.blocks):
            if isinstance(b, str):
                s.blocks[k] = _link(b, refs)
            elif isinstance(b, Table | Figure):
                s.blocks[k] = replace(b, caption=_link(html.escape(b.caption, quote=False), refs))
    return out
