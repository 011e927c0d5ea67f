"""Text and file formats shared by every layer: strict JSON values, TOML, documents.

* :mod:`~foldfin.formats.jsonable` -- plain, strict-JSON values from numpy and dataclasses;
* :mod:`~foldfin.formats.toml` -- the one TOML reader (one-line errors) and writer
  (``toml.dumps``; floats that read back bitwise).

Layer 0: imports nothing from foldfin.
"""

from foldfin.formats.jsonable import jsonable as jsonable
from foldfin.formats.toml import read_toml as read_toml

__all__ = ["jsonable", "read_toml"]
