"""Tests of foldfin.formats.document: one block model, Markdown and self-contained HTML."""

from __future__ import annotations

import base64
import re

import pytest

from foldfin.formats.document import Block, Document, to_html, to_markdown

PNG = b"\x89PNG\r\n\x1a\n fake image bytes"


def _doc() -> Document:
    doc = Document()
    doc.h(1, "Title <with> & `code`")
    doc.p("A `x < y` span, **bold** text and <script>alert('x')</script> & \"quotes\".")
    doc.ul(["plain", "parameter C_d is not identifiable"], flag=lambda i: "not" in i)
    doc.ul([])
    doc.table(["name", "agrees"], [["a|b", "yes"], ["**c**", "no"], ["d", "—"]],
              verdicts="agrees")
    doc.figure("figures/one.png", "alt <1>", png=PNG, caption="The **first** figure")
    side = Document()
    side.p("beside")
    doc.figure("figures/two.png", "alt 2", side=side.blocks)
    doc.code('[drive]\nmode = "<straight>"\n', "toml")
    return doc


def test_markdown():
    text = to_markdown(_doc().blocks)
    assert text == (
        "# Title <with> & `code`\n\n"
        "A `x < y` span, **bold** text and <script>alert('x')</script> & \"quotes\".\n\n"
        "* plain\n* parameter C_d is not identifiable\n\n"
        "| name | agrees |\n|---|---|\n| a\\|b | yes |\n| **c** | no |\n| d | — |\n\n"
        "![alt <1>](figures/one.png)\n\n*The **first** figure*\n\n"
        "![alt 2](figures/two.png)\n\nbeside\n\n"
        '```toml\n[drive]\nmode = "<straight>"\n```\n')


def test_html_escapes_special_characters_and_renders_inline_markup(tmp_path):
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "two.png").write_bytes(PNG)
    page = to_html(_doc().blocks, "A <title> & more", root=tmp_path)
    assert "<title>A &lt;title&gt; &amp; more</title>" in page
    assert "<h1>Title &lt;with&gt; &amp; <code>code</code></h1>" in page
    assert ("<p>A <code>x &lt; y</code> span, <strong>bold</strong> text and "
            "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt; &amp; &quot;quotes&quot;.</p>"
            in page)
    assert "<script" not in page
    assert '<li>plain</li><li class="warn">parameter C_d is not identifiable</li>' in page
    assert page.count("<ul>") == 1  # an empty list is no block
    assert 'alt="alt &lt;1&gt;"' in page
    assert "<figcaption>The <strong>first</strong> figure</figcaption>" in page
    assert '<pre>[drive]\nmode = &quot;&lt;straight&gt;&quot;\n</pre>' in page


def test_html_tables():
    doc = Document()
    doc.table(["q", "agrees", "note"], [["a|b", "yes", "yes"], ["`k`", "**no**", "x < y"]],
              verdicts="agrees")
    doc.table(["q"], [["yes"]])
    page = to_html(doc.blocks, "t")
    assert ("<table><thead><tr><th>q</th><th>agrees</th><th>note</th></tr></thead><tbody>"
            '<tr><td>a|b</td><td class="yes">yes</td><td>yes</td></tr>'
            '<tr><td><code>k</code></td><td class="no"><strong>no</strong></td>'
            "<td>x &lt; y</td></tr></tbody></table>") in page
    assert "<tr><td>yes</td></tr>" in page  # no verdict column: no colour


def test_html_is_self_contained(tmp_path):
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "two.png").write_bytes(PNG)
    page = to_html(_doc().blocks, "t", root=tmp_path)
    sources = re.findall(r"""\bsrc\s*=\s*["']([^"']*)""", page, flags=re.I)
    assert sources == [f"data:image/png;base64,{base64.b64encode(PNG).decode()}"] * 2
    assert not re.search(r"<link\b|<script\b|@import|url\(", page, flags=re.I)
    assert not re.search(r"""href\s*=""", page, flags=re.I)
    assert page.startswith("<!DOCTYPE html>") and page.count("<style>") == 1


def test_figure_without_bytes_needs_a_root():
    doc = Document()
    doc.figure("figures/missing.png", "alt")
    with pytest.raises(ValueError, match="missing.png"):
        to_html(doc.blocks, "t")


def test_images_lists_the_figures_carrying_bytes():
    assert _doc().images() == {"figures/one.png": PNG}


def test_block_validation():
    with pytest.raises(ValueError, match="kind"):
        Block("h7")
    with pytest.raises(ValueError, match="level"):
        Block("h", "x", level=7)
