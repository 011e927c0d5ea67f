"""How a message shows a value the user gave: :func:`shown`.

Every validation message that echoes a value goes through :func:`shown`, so that a value
reads the same everywhere: a plain Python repr (numpy scalars as the Python numbers they
hold, ``1.333`` and not ``np.float64(1.333)``), and a long string, list or table cut to
about ``limit`` characters with an ellipsis and its full length, its type still visible
from its quotes or brackets. A 200,000-character value then gives a message of one short
line, not a screenful.
"""

from __future__ import annotations

import difflib
import math
from typing import Any

__all__ = ["known", "shown"]

ELLIPSIS = "…"

_BRACKETS: dict[type, tuple[str, str]] = {list: ("[", "]"), tuple: ("(", ")"),
                                          dict: ("{", "}"), set: ("{", "}"),
                                          frozenset: ("frozenset({", "})")}


def _plain(value: Any) -> Any:
    """A numpy scalar (or 0-d array) as the Python scalar it holds; anything else as is."""
    item = getattr(value, "item", None)
    if callable(item) and getattr(value, "shape", None) == () and \
            type(value).__module__.split(".")[0] == "numpy":
        try:
            return item()
        except (TypeError, ValueError):  # pragma: no cover - an exotic numpy type
            return value
    return value


def _cut_string(value: str, limit: int, quoted: bool) -> str:
    if not quoted:  # a name: its printable characters, unquoted
        value = "".join(c if c.isprintable() else "?" for c in value[: limit + 1]) \
            + value[limit + 1:]
        if len(value) <= limit:
            return value
        return f"{value[:limit]}{ELLIPSIS} ({len(value)} characters)"
    if len(value) <= limit:
        return repr(value)
    head = value[:limit]
    text = repr(head)
    while len(text) > limit + 2 and len(head) > 1:  # escapes (\x00, \n) lengthen the repr
        head = head[: max(1, len(head) * (limit + 2) // len(text) - 1)]
        text = repr(head)
    return f"{text[:-1]}{ELLIPSIS}{text[-1]} ({len(value)} characters)"


def _container(value: Any, kind: type, limit: int) -> str:
    opening, closing = _BRACKETS[kind]
    items = list(value.items()) if kind is dict else list(value)
    parts: list[str] = []
    used = len(opening) + len(closing)
    for item in items:
        if kind is dict:
            piece = f"{shown(item[0], limit)}: {shown(item[1], limit)}"
        else:
            piece = shown(item, limit)
        if parts and used + len(piece) > limit:
            break
        parts.append(piece)
        used += len(piece) + 2
    if len(parts) < len(items):
        return f"{opening}{', '.join(parts)}, {ELLIPSIS}{closing} ({len(items)} items)"
    if kind is tuple and len(parts) == 1:
        return f"({parts[0]},)"
    if kind is set and not parts:
        return "set()"
    return f"{opening}{', '.join(parts)}{closing}"


def _long_int(value: int, limit: int) -> str:
    """An integer too long to show whole: its first digits and how many there are. Python
    refuses to write an int of more than a few thousand digits as text, so the count of a
    longer one is estimated from its bits."""
    digits = math.floor(abs(value).bit_length() * math.log10(2)) + 1
    if digits <= 4000:
        text = repr(value)
        if len(text) <= limit:
            return text
        return f"{text[:limit]}{ELLIPSIS} (an integer of {len(text.lstrip('-'))} digits)"
    return f"{'a negative' if value < 0 else 'an'} integer of about {digits} digits"


def shown(value: Any, limit: int = 80, *, quoted: bool = True) -> str:
    """``value`` as a message shows it: a plain repr of about ``limit`` characters at most.

    ``quoted=False`` shows a string bare, as a key or a name in a dotted path reads
    (``unknown key body.mas``), still cut to ``limit``.

    >>> import numpy as np
    >>> shown(np.float64(4) / 3)
    '1.3333333333333333'
    >>> shown("x" * 1000, limit=5)
    "'xxxxx…' (1000 characters)"
    >>> shown(list(range(100)), limit=12)
    '[0, 1, 2, 3, …] (100 items)'
    """
    value = _plain(value)
    if isinstance(value, str):
        return _cut_string(value, limit, quoted)
    for kind in _BRACKETS:
        if isinstance(value, kind):
            return _container(value, kind, limit)
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > limit * 3:
        return _long_int(value, limit)
    text = repr(value)
    if len(text) > limit:
        return f"{text[:limit]}{ELLIPSIS} ({len(text)} characters)"
    return text


KNOWN_LISTED = 12
"""The most names :func:`known` lists whole; past it, the closest few and the count."""


def known(name: str, names) -> str:
    """The names a message offers for an unknown ``name``: all of ``names`` when there are at
    most :data:`KNOWN_LISTED`, else the closest ones (difflib) and how many there are, so that
    the message stays one short line however many fields a section grows."""
    names = list(names)
    if len(names) <= KNOWN_LISTED:
        return ", ".join(names)
    close = difflib.get_close_matches(str(name).split(".")[0], names, n=4, cutoff=0.5)
    head = f"closest {', '.join(close)}; " if close else ""
    return f"{head}{len(names)} fields in all, from {names[0]} to {names[-1]}"
