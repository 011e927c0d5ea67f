"""Documents: one block model, rendered as Markdown and as one self-contained HTML file.

A report is a list of :class:`Block` (headings, paragraphs, lists, tables, figures, code),
most easily built with a :class:`Document`; :func:`to_markdown` and :func:`to_html` render the
same blocks, so the two files say the same thing. The HTML embeds every figure as a base64
PNG and carries its one style sheet inline: it loads nothing from anywhere else and can be
mailed or archived as one file.

Inline markup, in paragraphs, list items, headings, captions and table cells: a code span
between backticks and ``**bold**``; everything else is text (HTML special characters are
escaped).

A figure names its PNG by ``src``, a path relative to the document, which the Markdown links.
For the HTML the bytes are the block's ``png`` when it carries them, else the file
``root / src``.

Layer 0: imports nothing from foldfin.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["CSS", "KINDS", "Block", "Document", "to_html", "to_markdown"]

KINDS = ("h", "p", "ul", "table", "figure", "code")
"""The kinds of :class:`Block`."""


@dataclass(frozen=True)
class Block:
    """One block of a document; which fields matter depends on ``kind`` (one of
    :data:`KINDS`)."""

    kind: str
    text: str = ""
    """h, p: the text; code: the code; figure: the image's alternative text."""
    level: int = 1
    """h: the heading level, 1-6."""
    items: tuple[str, ...] = ()
    """ul: the list items."""
    flagged: frozenset[int] = frozenset()
    """ul: the indices of the items shown as warnings."""
    header: tuple[str, ...] = ()
    """table: the column headings."""
    rows: tuple[tuple[str, ...], ...] = ()
    """table: the cells, row by row."""
    verdicts: str | None = None
    """table: the heading of a column whose ``yes`` / ``no`` cells (bold or not) are coloured."""
    src: str = ""
    """figure: the PNG's path relative to the document."""
    png: bytes | None = None
    """figure: the PNG's bytes, when the document carries them (else read from ``src``)."""
    caption: str = ""
    """figure: a caption under the image ("" for none)."""
    side: tuple[Block, ...] = ()
    """figure: blocks shown beside the image (its numbers and notes)."""
    language: str = ""
    """code: the language named on the Markdown fence."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"Block.kind: must be one of {', '.join(KINDS)}; got {self.kind!r}")
        if self.kind == "h" and not 1 <= self.level <= 6:
            raise ValueError(f"Block.level: must be 1..6, got {self.level!r}")


@dataclass
class Document:
    """A list of blocks built in reading order (``doc.h(1, "Title"); doc.p("...")``)."""

    blocks: list[Block] = field(default_factory=list)

    def h(self, level: int, text: str) -> None:
        """A heading of ``level`` 1-6."""
        self.blocks.append(Block("h", text, level=level))

    def p(self, text: str) -> None:
        """A paragraph."""
        self.blocks.append(Block("p", text))

    def ul(self, items: Sequence[str], *, flag: Callable[[str], bool] | None = None) -> None:
        """A bulleted list (nothing when ``items`` is empty); items for which ``flag`` is true
        are shown as warnings."""
        if items:
            flagged = frozenset(i for i, item in enumerate(items) if flag and flag(item))
            self.blocks.append(Block("ul", items=tuple(items), flagged=flagged))

    def table(self, header: Sequence[str], rows: Iterable[Sequence[str]], *,
              verdicts: str | None = None) -> None:
        """A table; cells of the column headed ``verdicts`` saying yes / no are coloured."""
        self.blocks.append(Block("table", header=tuple(header),
                                 rows=tuple(tuple(r) for r in rows), verdicts=verdicts))

    def figure(self, src: str, alt: str, *, png: bytes | None = None, caption: str = "",
               side: Sequence[Block] = ()) -> None:
        """A PNG figure at ``src`` (relative to the document), optionally with its bytes, a
        caption and blocks beside it."""
        self.blocks.append(Block("figure", alt, src=src, png=png, caption=caption,
                                 side=tuple(side)))

    def code(self, text: str, language: str = "") -> None:
        """A block of code, verbatim."""
        self.blocks.append(Block("code", text, language=language))

    def images(self) -> dict[str, bytes]:
        """``{src: png}`` of every figure that carries its bytes (to write beside the
        Markdown)."""
        return {b.src: b.png for b in self.blocks if b.kind == "figure" and b.png is not None}


# --------------------------------------------------------------------------- Markdown

def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _md_block(block: Block) -> str:
    if block.kind == "h":
        return f"{'#' * block.level} {block.text}"
    if block.kind == "p":
        return block.text
    if block.kind == "ul":
        return "\n".join(f"* {item}" for item in block.items)
    if block.kind == "table":
        lines = ["| " + " | ".join(_md_cell(h) for h in block.header) + " |",
                 "|" + "|".join("---" for _ in block.header) + "|"]
        lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in block.rows]
        return "\n".join(lines)
    if block.kind == "code":
        return f"```{block.language}\n{block.text.rstrip()}\n```"
    parts = [f"![{block.text}]({block.src})"]  # figure
    if block.caption:
        parts.append(f"*{block.caption}*")
    parts += [_md_block(b) for b in block.side]
    return "\n\n".join(parts)


def to_markdown(blocks: Sequence[Block]) -> str:
    """Markdown of ``blocks``: one blank line between blocks; figures link their ``src``."""
    return "\n\n".join(_md_block(b) for b in blocks) + "\n"


# --------------------------------------------------------------------------- HTML

CSS = """
body { font-family: system-ui, -apple-system, 'Segoe UI', sans-serif; margin: 2em auto;
       max-width: 1500px; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; } h2 { font-size: 1.2em; margin-top: 2em;
     border-bottom: 1px solid #ccc; padding-bottom: .2em; }
table { border-collapse: collapse; font-size: .85em; margin: .5em 0 1.2em; }
th, td { border: 1px solid #ccc; padding: .25em .5em; text-align: left; vertical-align: top; }
th { background: #f3f3f3; }
td.yes { background: #e3f5e1; } td.no { background: #fbe3e3; }
figure { margin: 1em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-style: italic; color: #555; }
figure.beside { display: flex; gap: 1.5em; align-items: flex-start; flex-wrap: wrap; }
figure.beside img { max-width: 58%; min-width: 420px; }
figure.beside .side { flex: 1; min-width: 380px; }
pre { background: #f7f7f7; padding: .8em; overflow-x: auto; font-size: .8em; }
code { background: #f3f3f3; padding: 0 .2em; }
li.warn { color: #9a4b00; }
"""
"""The one style sheet of every HTML document (embedded; it references nothing)."""

_BOLD = re.compile(r"\*\*(.+?)\*\*")


def _inline(text: str) -> str:
    """``text`` as HTML: escaped, with code spans (between backticks) and ``**bold**``."""
    pieces = str(text).split("`")
    return "".join(f"<code>{html.escape(p)}</code>" if i % 2
                   else _BOLD.sub(r"<strong>\1</strong>", html.escape(p))
                   for i, p in enumerate(pieces))


def _verdict(cell: str) -> str:
    word = str(cell).strip("*")
    return f' class="{word}"' if word in ("yes", "no") else ""


def _html_block(block: Block, root: Path | None) -> str:
    if block.kind == "h":
        return f"<h{block.level}>{_inline(block.text)}</h{block.level}>"
    if block.kind == "p":
        return f"<p>{_inline(block.text)}</p>"
    if block.kind == "ul":
        warn = ' class="warn"'
        return "<ul>" + "".join(f"<li{warn if i in block.flagged else ''}>{_inline(item)}</li>"
                                for i, item in enumerate(block.items)) + "</ul>"
    if block.kind == "table":
        marked = block.header.index(block.verdicts) if block.verdicts in block.header else -1
        head = "".join(f"<th>{_inline(h)}</th>" for h in block.header)
        body = "".join("<tr>" + "".join(
            f"<td{_verdict(c) if j == marked else ''}>{_inline(c)}</td>"
            for j, c in enumerate(row)) + "</tr>" for row in block.rows)
        return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
    if block.kind == "code":
        return f"<pre>{html.escape(block.text)}</pre>"
    png = block.png  # figure
    if png is None:
        if root is None:
            raise ValueError(f"figure {block.src!r}: no PNG bytes and no root to read it from")
        png = (root / block.src).read_bytes()
    data = base64.b64encode(png).decode("ascii")
    parts = [f'<img alt="{html.escape(block.text)}" src="data:image/png;base64,{data}">']
    if block.caption:
        parts.append(f"<figcaption>{_inline(block.caption)}</figcaption>")
    if block.side:
        side = "".join(_html_block(b, root) for b in block.side)
        parts.append(f'<div class="side">{side}</div>')
    opening = '<figure class="beside">' if block.side else "<figure>"
    return opening + "".join(parts) + "</figure>"


def to_html(blocks: Sequence[Block], title: str, *, root: str | Path | None = None) -> str:
    """A self-contained HTML page of ``blocks`` titled ``title``.

    Figures are embedded as base64 PNG data URIs: a figure's own bytes, else the file
    ``root / src`` (ValueError when neither is there). The style sheet (:data:`CSS`) is
    inline; the page references nothing outside itself.
    """
    where = Path(root) if root is not None else None
    body = "\n".join(_html_block(b, where) for b in blocks)
    return ('<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{html.escape(title)}</title><style>{CSS}</style></head><body>\n"
            f"{body}\n</body></html>\n")
