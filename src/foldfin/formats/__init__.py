"""Text and file formats shared by every layer: strict JSON values, TOML, documents.

* :mod:`~foldfin.formats.jsonable` -- plain, strict-JSON values from numpy and dataclasses.

Layer 0: imports nothing from foldfin.
"""

from foldfin.formats.jsonable import jsonable as jsonable

__all__ = ["jsonable"]
