"""The definition of a sweep: a base configuration and a grid or a list of points over it.

A :class:`Sweep` is immutable and validated as a whole when it is built: every value is
checked against its configuration field, every point's :class:`~foldfin.config.params.Config` is
built and its duration checked, so that a bad definition raises one-line ValueError before
any run starts. Its :attr:`Sweep.definition_hash` (SHA-256 of the canonical JSON of what
determines the results: base, fixed overrides, grid or points, never the name) identifies
the store it writes (:mod:`foldfin.sweep.store`).

TOML form (``docs/sweeps.md``)::

    name = "frequency-by-fin"   # optional label
    preset = "paper"            # base preset (default "paper")
    fin = "T2"                  # base fin type (default "T2")

    [fixed]                     # overrides applied to every point
    run.duration = 20.0

    [grid]                      # cartesian product; the first key varies slowest
    fin = ["T1", "T2", "T3", "T4"]
    drive.frequency = [0.5, 1.0, 1.5]

or, instead of ``[grid]``, an explicit list of points::

    [[points]]
    fin = "T1"
    drive.frequency = 0.5

Swept keys are any ``section.field`` of the configuration and the pseudo-keys ``preset``
and ``fin``. A point's configuration is ``get_config(preset, fin)``, then ``[fixed]``, then
the point's own overrides.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

from foldfin.config.files import check_key, flat_table
from foldfin.config.params import Config, coerce, field_kind
from foldfin.config.presets import FIN_TYPES, PRESETS, get_config
from foldfin.config.provenance import flatten
from foldfin.formats import toml
from foldfin.formats.schema import Anything, Table, TableList, Text, validate
from foldfin.formats.text import shown
from foldfin.formats.toml import read_toml
from foldfin.model.scenario import check_run

__all__ = ["FORMAT_VERSION", "MAX_POINTS", "PSEUDO_KEYS", "Point", "Sweep", "canonical_json"]

MAX_POINTS = 100_000
"""The most points a :class:`Sweep` builds unless told otherwise (``max_points=``,
``foldfin sweep --max-points``). Building a point validates its configuration (about
0.25 ms each): 100 000 points take about half a minute and some hundred megabytes, and
run for hours at any rate; a grid of 100 million would take most of an hour to build
and gigabytes of memory before its first run. The count is the product of the grid's
lengths, so it is refused before any point is built."""

FORMAT_VERSION = 1
"""Version of the definition format; part of the hash."""

PSEUDO_KEYS = ("preset", "fin")
"""Swept keys that choose the base configuration rather than override a field."""

_KEYS = Table(extra=Anything(), what="a table of section.field = value")

SWEEP_FILE = Table({
    "name": Text(empty=True), "description": Text(empty=True),
    "preset": Text(choices=PRESETS), "fin": Text(choices=tuple(FIN_TYPES)),
    "fixed": _KEYS, "grid": Table(extra=Anything(), what="a table of section.field = [values]"),
    "points": TableList(_KEYS),
})
"""The document form of a sweep (docs/sweeps.md). The values under ``fixed``, ``grid`` and
``points`` are configuration fields: each is typed by :func:`~foldfin.config.params.field_kind`
of its key, then checked by its configuration section, and reported at its path
(``grid.drive.frequency[2]``, ``points[3].joint.k_soft``)."""


def canonical_json(data: Any) -> str:
    """Canonical JSON: sorted keys, no spaces, floats as ``repr`` (bitwise round trip)."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False,
                      ensure_ascii=True)


@dataclass(frozen=True)
class Point:
    """One point of a sweep.

    ``values`` holds the effective value of every swept key at this point (for a list of
    points, a key the point does not set takes its value from the base); ``key`` is their
    canonical JSON, the point's identity in a store.
    """

    index: int
    """Position in the sweep (grid: C order, first key slowest)."""
    values: dict[str, Any]
    """Swept key -> value at this point."""
    preset: str
    fin: str
    overrides: dict[str, Any]
    """Every ``section.field`` override on top of ``get_config(preset, fin)`` (fixed, then
    the point's)."""

    @property
    def key(self) -> str:
        """Canonical JSON of :attr:`values`."""
        return canonical_json(self.values)

    def config(self) -> Config:
        """The configuration of this point."""
        return _base_config(self.preset, self.fin).with_overrides(self.overrides)

    @property
    def duration(self) -> float:
        """The simulated time of this point's run, s (without building its configuration)."""
        if "run.duration" in self.overrides:
            return float(self.overrides["run.duration"])
        return float(_base_config(self.preset, self.fin).run.duration)

    @property
    def six_dof(self) -> bool:
        """Whether this point runs the six-degree-of-freedom robot (``body3d.dynamics``),
        without building its configuration."""
        dynamics = self.overrides.get("body3d.dynamics",
                                      _base_config(self.preset, self.fin).body3d.dynamics)
        return dynamics == "six-dof"


class Sweep:
    """A sweep: ``grid`` (a cartesian product) or ``points`` (an explicit list) over a base.

    Parameters
    ----------
    grid:
        ``{key: values}``; keys are ``section.field`` (or nested ``{section: {field:
        values}}``) or ``preset`` / ``fin``; the first key varies slowest.
    points:
        A list of ``{key: value}`` mappings (flat or nested, as ``grid``).
    preset, fin:
        The base (:func:`foldfin.config.presets.get_config`).
    fixed:
        ``{section.field: value}`` overrides applied to every point.
    name, description:
        Labels; not part of :attr:`definition_hash`.

    max_points:
        The most points to build (default :data:`MAX_POINTS`); a grid whose product of
        lengths exceeds it is refused before any point is built.

    Give exactly one of ``grid`` and ``points``. Every problem (unknown key, empty grid,
    a value of the wrong type, a point whose configuration is invalid or too short to reach
    a steady cycle, duplicate points) raises ValueError with one line naming it.

    >>> sweep = Sweep(grid={"fin": ["T1", "T2"], "drive.frequency": [0.5, 1.0]},
    ...               fixed={"run.duration": 20.0})
    >>> len(sweep), sweep.keys, sweep.shape
    (4, ('fin', 'drive.frequency'), (2, 2))
    """

    def __init__(self, grid: Mapping[str, Any] | None = None, *,
                 points: Iterable[Mapping[str, Any]] | None = None, preset: str = "paper",
                 fin: str = "T2", fixed: Mapping[str, Any] | None = None,
                 name: str = "sweep", description: str = "", source: str = "sweep",
                 max_points: int | None = None) -> None:
        self._source = source
        limit = MAX_POINTS if max_points is None else max_points
        for key, value in (("name", name), ("description", description)):
            if not isinstance(value, str):
                raise self._error(f"{key}: expected a string, got {shown(value)}")
        self.name, self.description = name, description
        self.preset = self._pseudo("preset", preset)
        self.fin = self._pseudo("fin", fin)
        self.fixed = self._fixed(fixed or {})
        if (grid is None) == (points is None):
            raise self._error("give exactly one of a grid and a list of points")
        self.kind = "grid" if grid is not None else "points"
        if grid is not None:
            self.grid: dict[str, tuple[Any, ...]] | None = self._grid(grid, limit)
            self._points_in: tuple[dict[str, Any], ...] | None = None
            self.keys: tuple[str, ...] = tuple(self.grid)
        else:
            self.grid = None
            self._points_in = self._point_list(points)
            self.keys = tuple(dict.fromkeys(k for p in self._points_in for k in p))
            if len(self._points_in) > limit:
                raise self._error(
                    f"points: {len(self._points_in):,} points, more than the limit of "
                    f"{limit:,}; split the sweep, or raise the limit (foldfin sweep "
                    "--max-points)")
        self.points: tuple[Point, ...] = self._build_points()

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "sweep",
                  max_points: int | None = None) -> Sweep:
        """A sweep from its document form (the parsed TOML, or :meth:`to_dict`)."""
        data = validate(SWEEP_FILE, data, source)
        kwargs = {k: data[k] for k in ("name", "description", "preset", "fin", "fixed",
                                       "points") if k in data}
        return cls(data.get("grid"), source=source, max_points=max_points, **kwargs)

    @classmethod
    def from_toml(cls, path: str | Path, max_points: int | None = None) -> Sweep:
        """A sweep from the TOML file ``path``; errors name the file (OSError propagates)."""
        return cls.from_dict(read_toml(path), source=str(path), max_points=max_points)

    @classmethod
    def coerce(cls, sweep: Sweep | Mapping[str, Any] | str | Path) -> Sweep:
        """``sweep`` itself, or the sweep of a document or of a TOML file path."""
        if isinstance(sweep, Sweep):
            return sweep
        if isinstance(sweep, Mapping):
            return cls.from_dict(sweep)
        return cls.from_toml(sweep)

    # ------------------------------------------------------------------ views
    def __len__(self) -> int:
        return len(self.points)

    def __repr__(self) -> str:
        return (f"Sweep({self.name!r}, {self.kind}, keys={list(self.keys)}, "
                f"points={len(self)}, hash={self.definition_hash[:12]})")

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Sweep) and other.definition_hash == self.definition_hash

    def __hash__(self) -> int:
        return hash(self.definition_hash)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid: the number of values of each key; points: ``(len(points),)``."""
        if self.grid is not None:
            return tuple(len(v) for v in self.grid.values())
        return (len(self.points),)

    def to_dict(self) -> dict[str, Any]:
        """The document form (JSON- and TOML-ready); ``Sweep.from_dict`` inverts it."""
        doc: dict[str, Any] = {"name": self.name}
        if self.description:
            doc["description"] = self.description
        doc.update(preset=self.preset, fin=self.fin, fixed=dict(self.fixed))
        if self.grid is not None:
            doc["grid"] = {k: list(v) for k, v in self.grid.items()}
        else:
            doc["points"] = [dict(p) for p in self._points_in or ()]
        return doc

    def to_toml(self) -> str:
        """TOML text of :meth:`to_dict` (floats via ``repr``: a bitwise round trip)."""
        return toml.dumps(self.to_dict())

    @cached_property
    def definition_hash(self) -> str:
        """SHA-256 (hex) of the canonical JSON of everything that determines the results."""
        body: dict[str, Any] = {"format": FORMAT_VERSION, "preset": self.preset,
                                "fin": self.fin, "fixed": self.fixed}
        if self.grid is not None:
            body["grid"] = [[k, list(v)] for k, v in self.grid.items()]
        else:
            body["points"] = list(self._points_in or ())
        return hashlib.sha256(canonical_json(body).encode()).hexdigest()

    # ------------------------------------------------------------------ validation
    def _error(self, message: str) -> ValueError:
        return ValueError(f"{self._source}: {' '.join(str(message).split())}")

    def _pseudo(self, key: str, value: Any, path: str = "") -> str:
        known = PRESETS if key == "preset" else tuple(FIN_TYPES)
        return Text(choices=known).check(value, self._source, path or key)

    def _check_key(self, key: str, path: str) -> None:
        if key in PSEUDO_KEYS:
            return
        try:
            check_key(key, echo=False)
        except ValueError as exc:
            raise self._error(f"{path}: {exc}") from None

    def _value(self, key: str, value: Any, path: str) -> Any:
        """``value`` normalised to the type of field ``key`` (typed by its schema kind, then
        checked alone on the base); ``path`` is where it stands in the file."""
        value = _plain(value)
        if key in PSEUDO_KEYS:
            return self._pseudo(key, value, path)
        value = coerce(key, field_kind(key).check(value, self._source, path))
        try:
            _base_config(self.preset, self.fin).with_overrides({key: value})
        except ValueError as exc:
            # the section names the field as Class.field; the path says where it stands
            problem = str(exc).split(": ", 1)[-1]
            raise self._error(f"{path}: {problem}") from None
        return value

    def _fixed(self, fixed: Any) -> dict[str, Any]:
        flat = self._flat(fixed, "fixed")
        out = {}
        for key, value in flat.items():
            path = f"fixed.{shown(key, quoted=False)}"
            if key in PSEUDO_KEYS:
                raise self._error(f"{path}: set the base {key} at the top level")
            self._check_key(key, path)
            out[key] = self._value(key, value, path)
        return out

    def _grid(self, grid: Any, limit: int) -> dict[str, tuple[Any, ...]]:
        flat = self._flat(grid, "grid")
        if not flat:
            raise self._error("grid: empty grid: give at least one key with values")
        # the count first, from the lengths alone: no value is checked for a grid refused
        lengths = [len(v) if isinstance(v, (list, tuple)) else 1 for v in flat.values()]
        if math.prod(lengths) > limit:
            sizes = " x ".join(str(n) for n in lengths)
            raise self._error(
                f"grid: {sizes} = {math.prod(lengths):,} points, more than the limit of "
                f"{limit:,}; split the sweep, or raise the limit (foldfin sweep --max-points)")
        out = {}
        for key, values in flat.items():
            path = f"grid.{shown(key, quoted=False)}"
            self._check_key(key, path)
            if key in self.fixed:
                raise self._error(f"{path}: both fixed and swept")
            if isinstance(values, (str, bytes, Mapping)) or not isinstance(values, Iterable):
                raise self._error(f"{path}: expected a list of values, got {shown(values)}")
            values = tuple(self._value(key, v, f"{path}[{k}]")
                           for k, v in enumerate(values, start=1))
            if not values:
                raise self._error(f"{path}: expected a list of values, got an empty list")
            seen: dict[str, Any] = {}
            for v in values:
                tag = canonical_json(v)
                if tag in seen:
                    raise self._error(f"{path}: value {shown(v)} appears twice")
                seen[tag] = v
            out[key] = values
        return out

    def _point_list(self, points: Any) -> tuple[dict[str, Any], ...]:
        if isinstance(points, (str, bytes, Mapping)) or not isinstance(points, Iterable):
            raise self._error(f"points: expected an array of tables ([[points]]), got "
                              f"{shown(points)}")
        out = []
        for i, point in enumerate(points, start=1):
            flat = self._flat(point, f"points[{i}]")
            normal = {}
            for key, value in flat.items():
                path = f"points[{i}].{shown(key, quoted=False)}"
                self._check_key(key, path)
                if key in self.fixed:
                    raise self._error(f"{path}: both fixed and swept")
                normal[key] = self._value(key, value, path)
            out.append(normal)
        if not out:
            raise self._error("points: empty list of points")
        return tuple(out)

    def _flat(self, table: Any, where: str) -> dict[str, Any]:
        try:
            return flat_table(table, where)
        except ValueError as exc:
            raise self._error(str(exc)) from None

    def _build_points(self) -> tuple[Point, ...]:

        if self.grid is not None:
            combos: Iterable[dict[str, Any]] = (
                dict(zip(self.keys, combo)) for combo in itertools.product(*self.grid.values()))
        else:
            combos = self._points_in or ()
        points, seen = [], {}
        for index, given in enumerate(combos):
            preset = given.get("preset", self.preset)
            fin = given.get("fin", self.fin)
            overrides = {**self.fixed, **{k: v for k, v in given.items()
                                          if k not in PSEUDO_KEYS}}
            where = f"{self.kind} point {index} ({_describe(given)})"
            try:
                config = _base_config(preset, fin).with_overrides(overrides)
                check_run(config)
            except ValueError as exc:
                raise self._error(f"{where}: {exc}") from None
            flat = flatten(config)
            values = {k: (preset if k == "preset" else fin if k == "fin" else flat[k])
                      for k in self.keys}
            point = Point(index, values, preset, fin, overrides)
            if point.key in seen:
                raise self._error(f"{where} repeats point {seen[point.key]}")
            seen[point.key] = index
            points.append(point)
        return tuple(points)


# --------------------------------------------------------------------------- helpers

_BASES: dict[tuple[str, str], Config] = {}


def _base_config(preset: str, fin: str) -> Config:
    """``get_config(preset, fin)``, cached (the paper preset reads its calibration file)."""
    if (preset, fin) not in _BASES:
        _BASES[(preset, fin)] = get_config(preset, fin)
    return _BASES[(preset, fin)]


def _plain(value: Any) -> Any:
    """numpy scalars as Python scalars."""
    if type(value).__module__ == "numpy" and hasattr(value, "item"):
        return value.item()
    return value


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _describe(values: Mapping[str, Any]) -> str:
    return ", ".join(f"{k}={_show(v)}" for k, v in values.items()) or "base"
