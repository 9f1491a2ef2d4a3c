"""A small document model for reports: sections of paragraphs, tables and figures, rendered to an
HTML page that shows the figures from its folder (``figures/NAME.png``, loaded lazily: the page
stays small and opens on its first screen at once; no network needed) and to CSV/JSON data.

Separating the content (what a section says, computed from the numbers) from the rendering (HTML,
with a jinja2 template) keeps the report builders free of markup.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import jinja2

from linerr.fileio import atomic_open

__all__ = ["Document", "Figure", "Section", "Table", "render_html", "write_table_csv"]


@dataclass(frozen=True)
class Table:
    """A table: column headers, rows of cells (already formatted strings), caption, CSV name.

    ``data`` keeps the unformatted values (numbers in the table's units) written to the CSV file,
    so every number printed in the report is reproducible from the data files.
    """

    name: str
    caption: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    data: tuple[tuple[Any, ...], ...] = ()
    label: str = ""
    """Cross-reference label (``tab:limits``): ``{ref:tab:limits}`` in any paragraph becomes a
    link reading "Table N", numbered when the page is built."""


@dataclass(frozen=True)
class Figure:
    """A figure written as a PNG file beside the report, and embedded in the HTML."""

    path: Path
    caption: str
    label: str = ""
    """Cross-reference label (``fig:cep``), as :attr:`Table.label`."""


@dataclass
class Section:
    """A report section: a title and an ordered list of blocks (str paragraphs, tables, figures)."""

    title: str
    anchor: str
    blocks: list[str | Table | Figure] = field(default_factory=list)
    lead: bool = False
    """A lead section (the decision summary) is placed before the contents, unnumbered."""

    def add(self, block: str | Table | Figure) -> None:
        """Append a paragraph, a table or a figure.

        Parameters
        ----------
        block : str, Table or Figure
            A paragraph (HTML), a table or a figure.
        """
        self.blocks.append(block)


@dataclass
class Document:
    """A whole report."""

    title: str
    subtitle: str
    sections: list[Section] = field(default_factory=list)
    footer: str = ""


_TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{{ doc.title }}</title>
<style>
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 0 auto;
       max-width: 1180px; padding: 1em 2em; color: #1b1b1b; line-height: 1.4; }
h1 { margin: 0.2em 0 0.1em; font-size: 1.6em; } .subtitle { color: #555; margin-top: 0; }
h2 { border-bottom: 2px solid #3a6ea5; padding-bottom: 0.2em; margin-top: 2em; }
section.lead h2 { margin-top: 0.6em; }
nav ul { columns: 3; list-style: none; padding-left: 1em; font-size: 0.92em; }
a { color: #3a6ea5; text-decoration: none; } a:hover { text-decoration: underline; }
table { border-collapse: collapse; margin: 0.5em 0 1.2em; font-size: 0.84em; }
th, td { border: 1px solid #c8c8c8; padding: 0.2em 0.5em; vertical-align: top; }
th { background: #eef3f9; text-align: left; font-weight: 600; }
td.num { text-align: right; white-space: nowrap; } td.txt { text-align: left; }
caption { caption-side: top; text-align: left; font-weight: 600; padding-bottom: 0.3em; }
.tablewrap { max-width: 100%; overflow-x: auto; }
figure { margin: 1em 0 2em; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #333; } footer { margin-top: 3em; color: #666;
font-size: 0.85em; } ul.verdicts { padding-left: 1.2em; margin: 0.3em 0; }
.pass { color: #1a7f37; font-weight: 600; } .fail { color: #b42318; font-weight: 600; }
.note { color: #555; font-size: 0.9em; }
</style></head><body>
<h1>{{ doc.title }}</h1><p class="subtitle">{{ doc.subtitle | safe }}</p>
{% macro block(b) %}{% if b is string %}<p>{{ b | safe }}</p>
{% elif b.columns is defined %}<div class="tablewrap"><table id="{{ b.label or b.name }}">
<caption>{{ b.caption | safe }} <small>(data: {{ b.name }}.csv)</small></caption>
<tr>{% for c in b.columns %}<th>{{ c }}</th>{% endfor %}</tr>
{% for r in b.rows %}<tr>{% for c in r %}<td class="{{ kind(c) }}">{{ c | safe }}</td>
{% endfor %}</tr>
{% endfor %}</table></div>
{% else %}<figure id="{{ b.label or b.path.stem }}"><img alt="{{ b.caption | striptags }}"
 loading="lazy" src="figures/{{ b.path.name }}">
<figcaption>{{ b.caption | safe }} <small>({{ b.path.name }})</small></figcaption></figure>
{% endif %}{% endmacro %}
{% for s in doc.sections if s.lead %}<section id="{{ s.anchor }}" class="lead">
<h2>{{ s.title }}</h2>
{% for b in s.blocks %}{{ block(b) }}{% endfor %}</section>
{% endfor %}<nav><h2>Contents: the evidence</h2><ul>{% for s in doc.sections if not s.lead %}
<li><a href="#{{ s.anchor }}">{{ s.title }}</a></li>{% endfor %}</ul></nav>
{% for s in doc.sections if not s.lead %}<section id="{{ s.anchor }}"><h2>{{ s.title }}</h2>
{% for b in s.blocks %}{{ block(b) }}{% endfor %}</section>
{% endfor %}<footer>{{ doc.footer }}</footer></body></html>
"""

_NUMERIC = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


_GOOD = ("pass", "within", "inside the band", "meets")
_BAD = ("fail", "exceeds", "outside the band", "FLAG")


def _kind(cell: str) -> str:
    """CSS class of a cell: ``num`` (right-aligned) for numbers and ``n/a``, else ``txt``; a
    verdict cell also gets ``pass`` or ``fail`` (green / red)."""
    if cell == "n/a" or _NUMERIC.match(cell.strip()):
        return "num"
    if cell.startswith(_BAD):
        return "txt fail"
    if cell.startswith(_GOOD):
        return "txt pass"
    return "txt"


def render_html(doc: Document) -> str:
    """Render ``doc`` as one HTML page (figures shown from ``figures/`` beside it).

    Parameters
    ----------
    doc : Document

    Returns
    -------
    str
        The HTML.
    """
    env = jinja2.Environment(autoescape=jinja2.select_autoescape(default=True))
    template = env.from_string(_TEMPLATE)
    return template.render(doc=doc, kind=_kind)


def write_table_csv(table: Table, folder: Path) -> Path:
    """Write ``table.data`` (or its formatted rows when it has no data) to ``folder/NAME.csv``.

    Parameters
    ----------
    table : Table
    folder : Path

    Returns
    -------
    Path
        The CSV written.
    """
    path = Path(folder) / f"{table.name}.csv"
    rows: Sequence[Sequence[Any]] = table.data or table.rows
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(table.columns)
    writer.writerows(rows)
    with atomic_open(path) as handle:
        handle.write(buffer.getvalue())
    return path
