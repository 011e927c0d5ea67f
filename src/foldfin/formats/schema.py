"""Declarative schemas of foldfin's input files, and the one validator that reads them.

``FIT.toml``, record sidecars and sweep files each declare their structure as data: a
:class:`Table` of named fields, each a small *kind* (:class:`Number`, :class:`Integer`,
:class:`Boolean`, :class:`Text`, :class:`ListOf`, :class:`Table`, :class:`TableList`,
:class:`OneOf`). :func:`validate` walks a parsed document against its schema and returns a
normalised copy (integers that are numbers become floats, a single path given where a list
is allowed becomes a list of one), or raises :class:`SchemaError` with one line::

    FILE: section.field: expected a number in (0, 1), got '0.5'
    FILE: stage[2].starts: expected an integer >= 1, got 'eight'
    FILE: fit.worker: unknown key; known: confidence, fd_step, ...
    FILE: records.swim: missing; expected a path or a list of paths

Paths into arrays of tables count from 1 (``stage[1]`` is the first ``[[stage]]``), as a
reader counts the tables in the file. No value is coerced: a quoted ``"3"`` is not a number
and a quoted ``"false"`` is not a boolean (``bool("false")`` is true).

What a schema cannot say (a key that must name a configuration field, a unit that must fit a
channel) stays with the loader, which reports it in the same form with :func:`fail`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from foldfin.formats.text import shown

__all__ = ["Anything", "Boolean", "Integer", "ListOf", "Number", "OneOf", "SchemaError",
           "Table", "TableList", "Text", "fail", "is_finite_number", "validate"]

INT64_MAX = 2**63 - 1
"""The largest integer a schema accepts by default: integers reach numba as int64."""


class SchemaError(ValueError):
    """A document does not fit its schema: one line, ``file: path: problem``."""


def fail(where: str, path: str, problem: str) -> SchemaError:
    """The error ``where: path: problem`` (``path`` may be empty: the whole document)."""
    return SchemaError(f"{where}: {path}: {problem}" if path else f"{where}: {problem}")


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _is_number(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float))


def is_finite_number(value: Any) -> bool:
    """Whether ``value`` is an int or float (not a bool) that is a finite float: an int too
    large for any float (``10**400``) is not, where ``math.isfinite`` would raise
    ``OverflowError``."""
    if not _is_number(value):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


@dataclass(frozen=True)
class Anything:
    """Any TOML value: a free-form field the loader does not interpret (``notes``)."""

    expected: str = "any value"

    def check(self, value: Any, where: str, path: str) -> Any:  # noqa: ARG002
        return value


@dataclass(frozen=True)
class Number:
    """A finite real number (a TOML integer or float; never a string or a boolean)."""

    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False
    unit: str = ""
    """Said in the message (``"Hz"``, ``"s"``); the value itself is never converted."""

    @property
    def expected(self) -> str:
        unit = f" ({self.unit})" if self.unit else ""
        if self.low == -math.inf and self.high == math.inf:
            return f"a finite number{unit}"
        if self.high == math.inf:
            return f"a number {'>' if self.low_open else '>='} {self.low:g}{unit}"
        if self.low == -math.inf:
            return f"a number {'<' if self.high_open else '<='} {self.high:g}{unit}"
        lo, hi = "(" if self.low_open else "[", ")" if self.high_open else "]"
        return f"a number in {lo}{self.low:g}, {self.high:g}{hi}{unit}"

    def check(self, value: Any, where: str, path: str) -> float:
        if not is_finite_number(value):
            raise fail(where, path, f"expected {self.expected}, got {shown(value)}")
        if value < self.low or (self.low_open and value == self.low) or value > self.high \
                or (self.high_open and value == self.high):
            raise fail(where, path, f"expected {self.expected}, got {shown(value)}")
        return float(value)


@dataclass(frozen=True)
class Integer:
    """An integer within [minimum, maximum]; a float with an integral value is taken."""

    minimum: int = -INT64_MAX - 1
    maximum: int = INT64_MAX

    @property
    def expected(self) -> str:
        if self.minimum > -INT64_MAX - 1 and self.maximum < INT64_MAX:
            return f"an integer in [{self.minimum}, {self.maximum}]"
        if self.minimum > -INT64_MAX - 1:
            return f"an integer >= {self.minimum}"
        return "an integer"

    def check(self, value: Any, where: str, path: str) -> int:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, int) and not isinstance(value, bool) and value > self.maximum:
            width = " (a 64-bit integer)" if self.maximum == INT64_MAX else ""
            raise fail(where, path, f"expected an integer <= {self.maximum}{width}, got "
                       f"{shown(value)}")
        if isinstance(value, bool) or not isinstance(value, int) \
                or not self.minimum <= value <= self.maximum:
            raise fail(where, path, f"expected {self.expected}, got {shown(value)}")
        return value


@dataclass(frozen=True)
class Boolean:
    """``true`` or ``false``, unquoted."""

    expected: str = "true or false (unquoted)"

    def check(self, value: Any, where: str, path: str) -> bool:
        if not isinstance(value, bool):
            raise fail(where, path, f"expected {self.expected}, got {shown(value)}")
        return value


@dataclass(frozen=True)
class Text:
    """A non-empty string, one of ``choices`` where given."""

    choices: tuple[str, ...] = ()
    what: str = "a string"
    """How the message names it: ``"a path"``, ``"a name"``."""
    empty: bool = False
    """Whether ``""`` is allowed."""

    @property
    def expected(self) -> str:
        return f"one of {', '.join(self.choices)}" if self.choices else self.what

    def check(self, value: Any, where: str, path: str) -> str:
        if not isinstance(value, str) or (self.choices and value not in self.choices) \
                or (not value and not self.empty):
            raise fail(where, path, f"expected {self.expected}, got {shown(value)}")
        return value


@dataclass(frozen=True)
class ListOf:
    """A list of ``item``; with ``single``, one item alone is taken as a list of one."""

    item: Any
    min_len: int = 0
    max_len: int | None = None
    single: bool = False
    what: str = ""
    """How the message names it (default: ``a list of`` the item's description)."""

    @property
    def expected(self) -> str:
        if self.what:
            return self.what
        n = ("" if self.max_len is None or self.max_len != self.min_len
             else f" of {self.min_len}")
        return f"a list{n} of {self.item.expected}"

    def check(self, value: Any, where: str, path: str) -> list[Any]:
        if self.single and not isinstance(value, (list, Mapping)):
            value = [value]
        if not isinstance(value, list):
            raise fail(where, path, f"expected {self.expected}, got {shown(value)}")
        if len(value) < self.min_len or (self.max_len is not None and len(value) > self.max_len):
            count = (f"{self.min_len}" if self.max_len == self.min_len
                     else f"at least {self.min_len}" if self.max_len is None
                     else f"{self.min_len} to {self.max_len}")
            raise fail(where, path, f"expected {count} item(s), got {len(value)}: "
                       f"{shown(value)}")
        return [self.item.check(v, where, f"{path}[{k}]") for k, v in enumerate(value, 1)]


@dataclass(frozen=True)
class OneOf:
    """The first of ``kinds`` that takes the value (the message names them all)."""

    kinds: tuple[Any, ...]

    @property
    def expected(self) -> str:
        return " or ".join(k.expected for k in self.kinds)

    def check(self, value: Any, where: str, path: str) -> Any:
        for kind in self.kinds:
            try:
                return kind.check(value, where, path)
            except SchemaError:
                if isinstance(kind, Table) and isinstance(value, Mapping):
                    raise  # a table given for a table: its own message is the precise one
        raise fail(where, path, f"expected {self.expected}, got {shown(value)}")


@dataclass(frozen=True)
class Table:
    """A TOML table with the named ``fields``; other keys are refused unless ``extra``
    (the kind of every other key's value) is given."""

    fields: Mapping[str, Any] = field(default_factory=dict)
    required: tuple[str, ...] = ()
    extra: Any = None
    by_suffix: Mapping[str, Any] = field(default_factory=dict)
    """Suffix -> kind for keys not in ``fields`` (a unit suffix: ``_kg``, ``_hz``); the
    longest matching suffix wins, before ``extra``."""
    what: str = "a table"
    nonempty: bool = False

    @property
    def expected(self) -> str:
        return self.what

    def _by_suffix(self, key: Any) -> Any:
        if isinstance(key, str):
            for suffix in sorted(self.by_suffix, key=len, reverse=True):
                if key.endswith(suffix):
                    return self.by_suffix[suffix]
        return self.extra

    def check(self, value: Any, where: str, path: str) -> dict[str, Any]:
        if not isinstance(value, Mapping):
            raise fail(where, path, f"expected {self.expected}, got {shown(value)}")
        if self.nonempty and not value:
            raise fail(where, path, f"expected {self.expected}, got an empty table")
        out: dict[str, Any] = {}
        for key, item in value.items():
            kind = self.fields.get(key) or self._by_suffix(key)
            if kind is None:
                known = ", ".join(sorted(self.fields)) or "none"
                raise fail(where, _join(path, shown(key, quoted=False)),
                           f"unknown key; known: {known}")
            out[key] = kind.check(item, where, _join(path, shown(key, quoted=False)))
        for key in self.required:
            if key not in value:
                raise fail(where, _join(path, key),
                           f"missing; expected {self.fields[key].expected}")
        return out


@dataclass(frozen=True)
class TableList:
    """An array of tables (``[[stage]]``), each checked against ``table``."""

    table: Table
    min_len: int = 0

    @property
    def expected(self) -> str:
        return f"an array of tables ([[...]]), each {self.table.expected}"

    def check(self, value: Any, where: str, path: str) -> list[dict[str, Any]]:
        if not isinstance(value, list):
            raise fail(where, path, f"expected {self.expected}, got {shown(value)}")
        if len(value) < self.min_len:
            raise fail(where, path, f"expected at least {self.min_len} table(s), got "
                       f"{len(value)}")
        return [self.table.check(v, where, f"{path}[{k}]") for k, v in enumerate(value, 1)]


def validate(schema: Table, document: Any, where: str) -> dict[str, Any]:
    """Check ``document`` (a parsed TOML file) against ``schema``; ``where`` (the file's
    name) starts every message. Returns the normalised copy; raises :class:`SchemaError`."""
    if not isinstance(document, Mapping):
        raise fail(where, "", f"expected a table of keys, got {shown(document)}")
    return schema.check(document, where, "")
