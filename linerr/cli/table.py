"""Plain-text tables drawn without rich, the same bytes rich prints when no style can show.

:func:`linerr.cli.common.print_table` prints every table of the command line with rich's
``Table`` (heavy-head box, a left-justified title wrapped to the table's width, the first column
left-justified and the others right-justified, cells never wrapped). When the output is not a
terminal rich draws no style, and such a table is plain text that takes rich about 0.1 s to
import and lay out (``linerr budget`` prints four). :func:`render_plain` draws the same text
directly; it answers only for text whose layout it reproduces exactly (printable ASCII, where
one character is one cell, and nothing rich would read as markup or an emoji code) and returns
``None`` otherwise, so the caller falls back to rich. ``tests/cli/test_table.py`` compares the
two on generated tables.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Sequence

__all__ = ["is_plain", "render_plain", "wrap_title"]

# rich's box.HEAVY_HEAD: top, header row, header separator, body rows, bottom.
_TOP = ("┏", "━", "┳", "┓")
_HEAD_ROW = ("┡", "━", "╇", "┩")
_BOTTOM = ("└", "─", "┴", "┘")
_HEAD_BAR = "┃"
_BODY_BAR = "│"

_PRINTABLE_ASCII = re.compile(r"[ -~]*\Z")
# Two colons with no whitespace between them: what rich's emoji codes (":smile:") need.
_EMOJI_LIKE = re.compile(r":[^\s:]*:")
# rich's word: optional leading whitespace, the word, the whitespace after it (rich._wrap).
_WORD = re.compile(r"\s*\S+\s*")


def is_plain(text: str) -> bool:
    """Whether rich shows ``text`` as it is, one character per cell.

    Parameters
    ----------
    text : str
        A title, header or cell.

    Returns
    -------
    bool
        True for printable ASCII without a backslash (which takes part in rich's markup escapes)
        and without two colons that could enclose an emoji code.
    """
    return (
        _PRINTABLE_ASCII.match(text) is not None
        and "\\" not in text
        and _EMOJI_LIKE.search(text) is None
    )


def _break_offsets(text: str, width: int) -> list[int]:
    """Where rich breaks ``text`` into lines of ``width`` characters (``rich._wrap.divide_line``
    with folding, for text of one cell per character)."""
    breaks: list[int] = []
    offset = 0
    for match in _WORD.finditer(text):
        start, word = match.start(), match.group(0)
        word_length = len(word.rstrip())
        if width - offset >= word_length:
            offset += len(word)
        elif word_length > width:  # longer than a line: folded over several
            chunks = [word[i : i + width] for i in range(0, len(word), width)]
            for i, chunk in enumerate(chunks):
                if start:
                    breaks.append(start)
                if i == len(chunks) - 1:
                    offset = len(chunk)
                else:
                    start += len(chunk)
        elif offset and start:
            breaks.append(start)
            offset = len(word)
    return breaks


def wrap_title(text: str, width: int) -> list[str]:
    """The lines of a left-justified title as rich prints it above a table.

    Parameters
    ----------
    text : str
        Plain text (:func:`is_plain`) without a newline.
    width : int
        Width of the table, characters.

    Returns
    -------
    list of str
        Each line exactly ``width`` characters: words wrapped, a word longer than a line folded,
        whitespace beyond the width dropped, the rest padded with spaces.
    """
    bounds = [0, *_break_offsets(text, width), len(text)]
    lines = []
    for start, end in itertools.pairwise(bounds):
        line = text[start:end]
        if len(line) > width:  # rich's rstrip_end: trailing whitespace beyond the width goes
            trailing = len(line) - len(line.rstrip())
            line = line[: len(line) - min(trailing, len(line) - width)]
        lines.append(line[:width].ljust(width))
    return lines


def render_plain(title: str, columns: Sequence[str], rows: Sequence[Sequence[str]]) -> str | None:
    """The text rich prints for :func:`linerr.cli.common.print_table`'s table without styles.

    Parameters
    ----------
    title : str
        Title above the table (none when empty).
    columns : sequence of str
        Column headers; the first column is left-justified, the others right-justified.
    rows : sequence of sequence of str
        Cells, one per column.

    Returns
    -------
    str or None
        The lines, each ending in a newline, for a console at least as wide as the table; None
        when a text is not plain (:func:`is_plain`), a row does not have one cell per column, or
        there is no column: rich must draw that table.
    """
    if not columns or any(len(row) != len(columns) for row in rows):
        return None
    texts = [title, *columns, *(cell for row in rows for cell in row)]
    if not all(is_plain(text) for text in texts) or "\n" in title:
        return None
    widths = [
        max(len(cell) for cell in (col, *(row[i] for row in rows))) for i, col in enumerate(columns)
    ]

    def rule(left: str, bar: str, cross: str, right: str) -> str:
        return left + cross.join(bar * (w + 2) for w in widths) + right

    def line(cells: Sequence[str], edge: str) -> str:
        padded = [
            cell.ljust(w) if i == 0 else cell.rstrip().rjust(w)
            for i, (cell, w) in enumerate(zip(cells, widths, strict=True))
        ]
        return edge + edge.join(f" {cell} " for cell in padded) + edge

    out = wrap_title(title, sum(widths) + 3 * len(widths) + 1) if title else []
    out.append(rule(*_TOP))
    out.append(line(columns, _HEAD_BAR))
    out.append(rule(*_HEAD_ROW))
    out.extend(line(row, _BODY_BAR) for row in rows)
    out.append(rule(*_BOTTOM))
    return "\n".join(out) + "\n"
