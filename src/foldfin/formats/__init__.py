"""Text and file formats shared by every layer: strict JSON values, TOML, documents.

* :mod:`~foldfin.formats.jsonable` -- plain, strict-JSON values from numpy and dataclasses;
* :mod:`~foldfin.formats.toml` -- the one TOML reader (one-line errors) and writer
  (``toml.dumps``; floats that read back bitwise);
* :mod:`~foldfin.formats.document` -- the block model of a report and its two renderers,
  Markdown and one self-contained HTML file;
* :mod:`~foldfin.formats.text` -- ``shown``: how every validation message echoes a value
  (plain numbers, long values cut), see ``docs/errors.md``.

Layer 0: imports nothing from foldfin.
"""

from foldfin.formats.document import Block as Block
from foldfin.formats.document import Document as Document
from foldfin.formats.document import to_html as to_html
from foldfin.formats.document import to_markdown as to_markdown
from foldfin.formats.jsonable import jsonable as jsonable
from foldfin.formats.text import shown as shown
from foldfin.formats.toml import read_toml as read_toml

__all__ = ["Block", "Document", "jsonable", "read_toml", "shown", "to_html", "to_markdown"]
