"""TOML: the one reader and the one writer of every TOML file foldfin reads or writes.

:func:`read_toml` parses a file with one-line errors naming it; :func:`dumps` writes a
mapping: configurations, sweep definitions, record sidecars, a dataset's truth file.

The layout :func:`dumps` writes: the top-level scalars and arrays first, then one ``[table]``
per mapping, each after a blank line, and one ``[[table]]`` per element of a list of mappings.
A table whose values are all tables is written as sub-tables (``[bench.A]``); a mapping among
scalars as an inline table (``u = { channel = "X", unit = "px" }``). Floats are written with
``repr`` (so they read back bitwise), non-finite ones as ``nan`` / ``inf`` / ``-inf``; keys
are bare where TOML allows it, else quoted.

Layer 0: imports nothing from foldfin outside :mod:`foldfin.formats`.
"""

from __future__ import annotations

import math
import os
import sys
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from foldfin.formats.paths import regular_input
from foldfin.formats.text import shown

__all__ = ["INT64_MAX", "check_integers", "dumps", "read_toml", "toml_key", "toml_string",
           "toml_value"]

INT64_MAX = 2**63 - 1
"""The largest TOML integer (the format's integers are signed 64-bit)."""

_BARE_KEY_CHARS = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-")


# --------------------------------------------------------------------------- reading

def read_toml(path: str | Path, where: str | None = None) -> dict[str, Any]:
    """Parse the TOML file ``path``.

    A syntax error or text that is not UTF-8 raises ValueError "PATH: malformed TOML: ..."
    (tomllib's messages name a line and column, never the text); an integer beyond 64 bits
    raises ValueError "WHERE: key: ..." (:func:`check_integers`; ``where``, the name the
    caller's own messages give the file, defaults to the path); a directory, device, pipe
    or socket raises :class:`~foldfin.formats.paths.PathError` (a ValueError) before it is
    opened, so a FIFO cannot block; OSError (a missing file, ...) propagates unchanged.
    """
    path = Path(path)
    if os.path.exists(path):  # a missing file: read_bytes' own FileNotFoundError
        regular_input(path, "TOML file")
    data = path.read_bytes()
    try:
        document = tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: malformed TOML: not UTF-8 text ({exc.reason})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: malformed TOML: {exc}") from None
    except ValueError:  # Python's own limit on the digits of an int read from text
        raise ValueError(f"{path}: malformed TOML: an integer of more than "
                         f"{sys.get_int_max_str_digits()} digits; TOML integers are 64-bit "
                         f"(at most {INT64_MAX})") from None
    check_integers(document, str(path) if where is None else where)
    return document


def check_integers(value: Any, where: str, path: str = "") -> None:
    """Refuse (ValueError ``where: path: ...``) any integer in the parsed TOML ``value`` that
    fits no signed 64-bit integer: TOML's integers are 64-bit, and a longer one fits no
    float either (``OverflowError`` wherever it is used as a number). Paths count array
    items from 1, as :mod:`foldfin.formats.schema` does."""
    if isinstance(value, Mapping):
        for key, item in value.items():
            name = shown(str(key), quoted=False)
            check_integers(item, where, f"{path}.{name}" if path else name)
    elif isinstance(value, list):
        for k, item in enumerate(value, 1):
            check_integers(item, where, f"{path}[{k}]")
    elif isinstance(value, int) and not isinstance(value, bool) \
            and not -INT64_MAX - 1 <= value <= INT64_MAX:
        raise ValueError(f"{where}: {path}: the integer {shown(value)} "
                         f"fits no 64-bit integer; TOML integers lie in [{-INT64_MAX - 1}, "
                         f"{INT64_MAX}]")


# --------------------------------------------------------------------------- scalars

def toml_key(key: str) -> str:
    """``key`` as a TOML key: bare when possible, else a quoted basic string."""
    if key and all(ch in _BARE_KEY_CHARS for ch in key):
        return key
    return toml_string(key)


def toml_string(text: str) -> str:
    """``text`` as a TOML basic string (quotes, backslashes and control characters escaped)."""
    out = ['"']
    for ch in text:
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ch == "\r":
            out.append("\\r")
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def toml_value(value: Any) -> str:
    """A str, bool, int or float as a TOML value; floats via ``repr`` (bitwise round trip).

    Anything else raises TypeError (arrays and tables are :func:`dumps`' job).
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        text = repr(value)
        # repr never omits the integer part; make sure TOML sees a float, not an int.
        if not any(ch in text for ch in ".eE"):
            text += ".0"
        return text
    if isinstance(value, str):
        return toml_string(value)
    raise TypeError(f"cannot write {type(value).__name__} value {value!r} as TOML")


# --------------------------------------------------------------------------- documents

def _plain(value: Any) -> Any:
    """numpy scalars as the Python scalars they hold (exactly)."""
    if type(value).__module__ == "numpy" and hasattr(value, "item"):
        return value.item()
    return value


def _is_table_array(value: Any) -> bool:
    return (isinstance(value, (list, tuple)) and bool(value)
            and all(isinstance(v, Mapping) for v in value))


def _inline(value: Any) -> str:
    """Any value as an inline TOML value (mappings as inline tables)."""
    value = _plain(value)
    if isinstance(value, Mapping):
        return "{ " + ", ".join(f"{toml_key(str(k))} = {_inline(v)}"
                                for k, v in value.items()) + " }"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_inline(v) for v in value) + "]"
    return toml_value(value)


def _table(path: list[str], table: Mapping[str, Any], lines: list[str]) -> None:
    """Append ``table`` (at the dotted ``path``; the root when empty) to ``lines``."""
    sub_tables = bool(table) and all(isinstance(v, Mapping) for v in table.values())
    if path and not sub_tables:
        if lines:
            lines.append("")
        lines.append(f"[{'.'.join(path)}]")
    nested: list[tuple[str, Any]] = []
    for key, value in table.items():
        if sub_tables or (not path and (isinstance(value, Mapping)
                                        or _is_table_array(value))):
            nested.append((key, value))
        else:
            lines.append(f"{toml_key(str(key))} = {_inline(value)}")
    for key, value in nested:
        if isinstance(value, Mapping):
            _table([*path, toml_key(str(key))], value, lines)
        else:
            for item in value:
                if lines:
                    lines.append("")
                lines.append(f"[[{'.'.join([*path, toml_key(str(key))])}]]")
                lines += [f"{toml_key(str(k))} = {_inline(v)}" for k, v in item.items()]


def dumps(mapping: Mapping[str, Any], *, header: str | None = None) -> str:
    """TOML text of ``mapping`` (layout in the module docstring).

    ``header`` becomes ``#`` comment lines at the top, followed by a blank line. Values may be
    str, bool, int, float (numpy scalars included), lists and mappings; anything else raises
    TypeError. ``tomllib.loads(dumps(m))`` equals ``m`` (tuples read back as lists).
    """
    lines: list[str] = []
    if header:
        lines += [f"# {line}".rstrip() for line in header.splitlines()]
        lines.append("")
    body: list[str] = []
    _table([], mapping, body)
    return "\n".join(lines + body) + "\n"
