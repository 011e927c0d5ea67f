"""Variables over the configuration, shared by every search that moves its fields (the fin
design of :mod:`foldfin.design`, the controller tuning of :mod:`foldfin.control.tuning`
when it moves the fin with the gains): a ``[[variable]]`` table read and checked
(:func:`read_variable`), its map from the optimiser's [0, 1] onto its bounds
(:meth:`Variable.value`), and the one configuration a set of values gives
(:func:`design_config`, the geometry through :func:`foldfin.model.inertia.with_geometry`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from foldfin.config.files import check_key
from foldfin.config.materials import MATERIAL_FIELDS
from foldfin.config.params import FIELD_TYPES, Config, field_kind
from foldfin.formats.schema import Anything, Boolean, Integer, ListOf, Number, Table, Text, fail
from foldfin.formats.text import shown
from foldfin.model.inertia import GEOMETRY_FIELDS, with_geometry

__all__ = ["FILLED_BY", "GEOMETRY_ARGS", "VARIABLE_TABLE", "Variable", "design_config",
           "read_variable", "read_variables"]

GEOMETRY_ARGS = {key: key.split(".", 1)[1] for key in GEOMETRY_FIELDS}
"""Variable key -> :func:`with_geometry`'s argument (``panel.span`` -> ``span``)."""

VARIABLE_TABLE = Table({
    "key": Text(what="a section.field"), "low": Number(), "high": Number(),
    "log": Boolean(), "integer": Boolean(),
    "choices": ListOf(Anything(), min_len=2, what="a list of at least two values"),
}, required=("key",))
"""The keys of one ``[[variable]]`` table, typed (:func:`read_variable` checks the rest)."""


@dataclass(frozen=True)
class Variable:
    """One design variable: a configuration field between ``low`` and ``high`` (in its SI
    unit; ``log``: uniform in its logarithm; ``integer``: an int field, rounded), or one of
    ``choices``."""

    key: str
    low: float = math.nan
    high: float = math.nan
    log: bool = False
    integer: bool = False
    choices: tuple[Any, ...] = ()

    def value(self, u: float) -> Any:
        """The variable's value at ``u`` in [0, 1] (the optimiser's coordinate)."""
        u = min(max(float(u), 0.0), 1.0)
        if self.choices:
            return self.choices[min(int(u * len(self.choices)), len(self.choices) - 1)]
        if self.log:
            x = math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        else:
            x = self.low + u * (self.high - self.low)
        return int(round(x)) if self.integer else x


def design_config(base: Config, fixed: Mapping[str, Any], values: Mapping[str, Any]
                  ) -> Config:
    """The configuration of variable ``values`` (key -> value) on ``base``: ``fixed``
    (``section.field`` -> value) and the plain variables as overrides, then the geometry
    (:data:`~foldfin.model.inertia.GEOMETRY_FIELDS`) through
    :func:`~foldfin.model.inertia.with_geometry`, so that the panel's mass and inertias
    follow its span, chords and thickness. The one builder of a design and of a
    sensitivity sample."""
    plain = {k: v for k, v in values.items() if k not in GEOMETRY_ARGS}
    geometry = {GEOMETRY_ARGS[k]: float(v) for k, v in values.items() if k in GEOMETRY_ARGS}
    config = base.with_overrides({**dict(fixed), **plain})
    if geometry:
        config = with_geometry(config, **geometry)
    return config


def read_variable(raw: Mapping[str, Any], where: str, path: str) -> Variable:
    """The :class:`Variable` of a ``[[variable]]`` (or ``[[parameter]]``) table at ``path``
    of file ``where``: a field or a geometry key, its bounds typed by the field's kind (or
    its choices), refused in one line ``where: path.field: ...``."""
    key = raw["key"]
    if key not in GEOMETRY_ARGS:
        try:
            check_key(key, echo=False)
        except ValueError as exc:
            raise fail(where, f"{path}.key", f"{shown(key)}: {exc}") from None
    kind = field_kind(key) if key in FIELD_TYPES else Number(low=0.0, low_open=True)
    if "choices" in raw:
        if "low" in raw or "high" in raw:
            raise fail(where, path, "give choices or low and high, not both")
        for k, value in enumerate(raw["choices"], start=1):
            kind.check(value, where, f"{path}.choices[{k}]")
        if len(set(map(repr, raw["choices"]))) != len(raw["choices"]):
            raise fail(where, f"{path}.choices", f"a value appears twice: "
                       f"{shown(raw['choices'])}")
        return Variable(key, choices=tuple(raw["choices"]))
    for bound in ("low", "high"):
        if bound not in raw:
            raise fail(where, f"{path}.{bound}", "missing; give low and high (or choices)")
    if isinstance(kind, Text) or isinstance(kind, Boolean):
        raise fail(where, path, f"{key} is not a number: give its choices")
    low, high = raw["low"], raw["high"]
    kind.check(int(low) if isinstance(kind, Integer) and float(low).is_integer() else low,
               where, f"{path}.low")
    kind.check(int(high) if isinstance(kind, Integer) and float(high).is_integer() else high,
               where, f"{path}.high")
    if not low < high:
        raise fail(where, path, f"low ({shown(low)}) must be below high ({shown(high)})")
    log = raw.get("log", False)
    if log and low <= 0:
        raise fail(where, f"{path}.low", f"a log scale needs low > 0, got {shown(low)}")
    integer = raw.get("integer", isinstance(kind, Integer))
    if isinstance(kind, Integer) and not integer:
        raise fail(where, f"{path}.integer", f"{key} is an integer field: integer = true")
    if integer and not isinstance(kind, Integer):
        raise fail(where, f"{path}.integer", f"{key} is not an integer field")
    return Variable(key, float(low), float(high), log=log, integer=integer)


FILLED_BY = {"panel.material": tuple(f"panel.{f}" for f in MATERIAL_FIELDS),
             "panel.thickness": ("panel.mass",)}
"""Variable key -> the fields its value sets on each design: a material fills its Young's
modulus, density and loss factor (:meth:`~foldfin.config.params.Config.replace_nested`), a
thickness the panel's mass (:func:`~foldfin.model.inertia.with_geometry`). A variable beside
one of these, or a ``[fixed]`` value of one, would be overwritten or would silently change
the material: :func:`read_variables` refuses it."""


def read_variables(raws, where: str, fixed) -> list[Variable]:
    """The :class:`Variable` of every ``[[variable]]`` table of ``raws`` (file ``where``), each
    by :func:`read_variable`; a key declared twice, set by ``[fixed]`` as well (``fixed``:
    its keys), or a field another variable fills (:data:`FILLED_BY`), is refused in one line
    naming it."""
    variables: list[Variable] = []
    for k, raw in enumerate(raws, start=1):
        variable = read_variable(raw, where, f"variable[{k}]")
        if any(v.key == variable.key for v in variables):
            raise fail(where, f"variable[{k}].key", f"{variable.key} is declared twice")
        if variable.key in fixed:
            raise fail(where, f"variable[{k}].key", f"{variable.key} is both fixed and a "
                       "variable")
        variables.append(variable)
    keys = [v.key for v in variables]
    for k, key in enumerate(keys, start=1):
        for filled in FILLED_BY.get(key, ()):
            if filled in keys:
                raise fail(where, f"variable[{keys.index(filled) + 1}].key",
                           f"{filled} is set on each design by the variable {key} "
                           f"(variable[{k}]): drop one of them")
            if filled in fixed:
                raise fail(where, f"fixed.{filled}", f"{shown(fixed[filled])} conflicts "
                           f"with the variable {key} (variable[{k}]), which sets {filled} on "
                           "each design: drop one of them")
    return variables
