"""Configuration files: a Config from a preset plus a TOML file, the file of a Config, and
``--set KEY=VALUE`` overrides. The TOML codec is :mod:`foldfin.formats.toml`; which fields a
preset or fin type owns is :mod:`foldfin.config.provenance`.

A configuration file holds an optional ``preset = "paper" | "literal"`` and
``fin = "T1" .. "T4"`` (the base, :func:`foldfin.config.presets.get_config`), then ``[section]``
tables whose fields override that base::

    preset = "paper"
    fin = "T2"

    [drive]
    frequency = 1.0
    mode = "turn-left"

    [run]
    duration = 30.0

:func:`dump_toml` writes every field of a :class:`~foldfin.config.params.Config` (floats with
``repr`` so they round-trip bitwise), so ``load_toml(dump_toml(c, p))`` equals ``c``.

A *study file* (DESIGN.toml, SENS.toml, FIT.toml, COURSE.toml) starts from the same base:
``preset``, ``fin``, an optional ``config`` file and a ``[fixed]`` table of
``section.field = value``. :func:`read_study` reads one (refusing an empty file),
:func:`read_base` turns its base into a :class:`StudyBase`, and :func:`flat_table` flattens a
TOML table into ``section.field`` keys (also the sweep's ``[fixed]``, ``[grid]`` and
``[[points]]``).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from foldfin.config.params import Config, field_kind
from foldfin.config.presets import FIN_FIELDS, FIN_TYPES, PRESETS, get_config
from foldfin.config.provenance import DEFAULT_FIN, DEFAULT_PRESET, owned_values, preset_fields
from foldfin.formats import toml
from foldfin.formats.paths import write_text_atomic
from foldfin.formats.schema import Text, fail
from foldfin.formats.text import known, shown
from foldfin.formats.toml import read_toml

# --------------------------------------------------------------------------- building

def split_document(data: dict[str, Any], source: str = "config") -> tuple[
        str | None, str | None, dict[str, Any]]:
    """Split a parsed configuration document into ``(preset, fin, sections)``."""
    sections = dict(data)
    preset = sections.pop("preset", None)
    fin = sections.pop("fin", None)
    if preset is not None and (not isinstance(preset, str) or preset not in PRESETS):
        raise ValueError(f"{source}: preset: unknown preset {shown(preset)}; known: "
                         f"{', '.join(PRESETS)}")
    if fin is not None and (not isinstance(fin, str) or fin not in FIN_TYPES):
        raise ValueError(f"{source}: fin: unknown fin type {shown(fin)}; known: "
                         f"{', '.join(FIN_TYPES)}")
    return preset, fin, sections


def build_config(path: str | Path | None = None, *, preset: str | None = None,
                 fin: str | None = None) -> tuple[Config, str, str]:
    """The configuration of file ``path`` (optional) with explicit ``preset`` / ``fin``.

    Returns ``(config, preset, fin)`` with the names actually used. The base is
    ``get_config(preset, fin)``, each name taken from the argument when given, else from the
    file, else the default (``paper``, ``T2``); the file's tables are applied on top. A
    ``preset`` or ``fin`` passed explicitly wins over the file: the fields that distinguish
    the presets (respectively the fin types' joint stiffnesses and damping) are set to the
    chosen one's values again after the file's tables, so that ``--fin T4 --config run.toml``
    runs fin T4 even when ``run.toml`` lists every field.
    """
    file_preset = file_fin = None
    sections: dict[str, Any] = {}
    if path is not None:
        document = read_toml(path)
        if not document:
            raise ValueError(f"{path}: the configuration file is empty (no preset, fin or "
                             "table); give at least one, or leave out the file for the "
                             "defaults")
        file_preset, file_fin, sections = split_document(document, str(path))
    use_preset = preset or file_preset or DEFAULT_PRESET
    use_fin = fin or file_fin or DEFAULT_FIN
    config = get_config(use_preset, use_fin)
    if sections:
        try:
            config = config.replace_nested(sections)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
    pinned: dict[str, Any] = {}
    if path is not None and preset is not None:
        pinned.update(owned_values(get_config(use_preset, use_fin), preset_fields(use_fin)))
    if path is not None and fin is not None:
        pinned.update(owned_values(get_config(use_preset, use_fin), FIN_FIELDS))
    if pinned:
        config = config.with_overrides(pinned)
    return config, use_preset, use_fin


def load_toml(path: str | Path, *, preset: str | None = None, fin: str | None = None) -> Config:
    """The :class:`Config` described by the TOML file ``path`` (see the module docstring).

    ``preset`` / ``fin``, when given, win over the file's (see :func:`build_config`).
    Malformed TOML, an unknown preset, fin, section or key, or an invalid value raise
    ValueError naming the file, the field and the value; I/O failures raise OSError.
    """
    return build_config(path, preset=preset, fin=fin)[0]


# --------------------------------------------------------------------------- writing

def to_toml(config: Config, *, preset: str | None = None, fin: str | None = None,
            header: str | None = None) -> str:
    """TOML text of every field of ``config`` (optionally naming its ``preset`` / ``fin``).

    ``header`` becomes the file's leading ``#`` comment lines."""
    names = {k: v for k, v in (("preset", preset), ("fin", fin)) if v is not None}
    return toml.dumps({**names, **config.to_dict()}, header=header)


def dump_toml(config: Config, path: str | Path, *, preset: str | None = None,
              fin: str | None = None, header: str | None = None) -> Path:
    """Write every field of ``config`` to the TOML file ``path``; returns the path.

    ``preset`` and ``fin`` are recorded as the file's base. Loading the file with
    :func:`load_toml` gives a Config equal to ``config``.
    """
    return write_text_atomic(path, to_toml(config, preset=preset, fin=fin, header=header))


# --------------------------------------------------------------------------- --set parsing

_NONFINITE = {"nan": math.nan, "+nan": math.nan, "-nan": math.nan,
              "inf": math.inf, "+inf": math.inf, "-inf": -math.inf,
              "infinity": math.inf, "+infinity": math.inf, "-infinity": -math.inf}


def parse_value(text: str) -> Any:
    """A ``--set`` value: a TOML scalar (number, true/false, quoted string), else a bare string.

    ``nan`` / ``inf`` (any case) become floats, so that validation rejects them by field name;
    an integer of any length stays an int, which validation refuses by name where it fits
    no field.
    """
    stripped = text.strip()
    if stripped.lower() in _NONFINITE:
        return _NONFINITE[stripped.lower()]
    try:
        value = tomllib.loads(f"v = {stripped}")["v"]
    except tomllib.TOMLDecodeError:
        value = None
    except ValueError:  # an integer beyond Python's digit limit: kept as the text given
        return stripped
    else:
        if isinstance(value, (bool, int, float, str)):
            return value
    for convert in (int, float):  # Python spellings TOML refuses, e.g. "1." or ".5"
        try:
            return convert(stripped)
        except ValueError:
            pass
    return stripped


def check_key(key: str, *, echo: bool = True) -> None:
    """Raise ValueError unless ``key`` names a field as ``section.field``; with
    ``echo=False`` the message leaves the key out (the caller's path already shows it)."""
    sections = Config().to_dict()
    section, _, name = key.partition(".")
    shown_key = f" {shown(key)}" if echo else ""
    if not name:
        raise ValueError(f"{shown(key) + ': ' if echo else ''}expected section.field, e.g. "
                         "body.mass")
    if section not in sections:
        raise ValueError(f"unknown key{shown_key}: no section {shown(section, 30)}; known "
                         f"sections: {', '.join(sections)}")
    if name not in sections[section]:
        # the key holds the field's name: echoed once
        raise ValueError(f"unknown key{shown_key}: section {shown(section, 30)} has no field "
                         f"of that name; known: {known(name, sections[section])}")


def parse_set(items: list[str] | tuple[str, ...] | None) -> dict[str, Any]:
    """``["section.field=value", ...]`` -> ``{"section.field": value}`` (later items win).

    An item without ``=``, with an empty key or with a key that names no field raises
    ValueError naming the item.
    """
    overrides: dict[str, Any] = {}
    for item in items or ():
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep:
            raise ValueError(f"--set {shown(item)}: expected KEY=VALUE (e.g. body.mass=1.1)")
        if not key:
            raise ValueError(f"--set {shown(item)}: empty key; expected KEY=VALUE")
        try:
            check_key(key)
        except ValueError as exc:
            raise ValueError(f"--set {shown(item)}: {exc}") from None
        overrides[key] = parse_value(raw)
    return overrides


# --------------------------------------------------------------------------- study files

def read_study(path: str | Path, needs: str, docs: str, where: str | None = None
               ) -> dict[str, Any]:
    """The parsed TOML of a study file; an empty one is refused in one line ``where: ...``
    (``where`` defaults to ``path``) saying what it ``needs`` ("one [[variable]] and one
    [[objective]]") and where the format is (``docs``)."""
    document = read_toml(path, where)
    if not document:
        raise ValueError(f"{where or path}: the file is empty; give at least {needs} ({docs})")
    return document


def flat_table(table: Any, where: str) -> dict[str, Any]:
    """``{section: {field: v}}`` (TOML's reading of ``section.field = v``) as
    ``{"section.field": v}``, a quoted ``"section.field"`` key kept as it is.

    Raises ValueError ``where: ...`` (``where`` is the table's place in its file) when
    ``table`` is not a table, a key is not a string, or two spellings give one key.
    """
    if not isinstance(table, Mapping):
        raise ValueError(f"{where}: expected a table of keys, got {shown(table)}")
    flat: dict[str, Any] = {}
    for name, value in table.items():
        if not isinstance(name, str):
            raise ValueError(f"{where}: key {shown(name)} is not a string")
        if isinstance(value, Mapping):
            for sub, v in flat_table(value, f"{where}.{name}").items():
                key = f"{name}.{sub}"
                if key in flat:
                    raise ValueError(f"{where}: duplicate key {shown(key, quoted=False)}")
                flat[key] = v
        elif name in flat:
            raise ValueError(f"{where}: duplicate key {shown(name, quoted=False)}")
        else:
            flat[name] = value
    return flat


@dataclass(frozen=True)
class StudyBase:
    """The base of a study file: the configuration of its ``preset``, ``fin`` and ``config``
    file, and its ``[fixed]`` values (flat ``section.field`` -> value, not yet applied)."""

    config: Config
    preset: str
    fin: str
    label: str
    """``"paper, T2"``, or ``"robot.toml (paper, T2)"`` with a configuration file."""
    fixed: dict[str, Any] = field(default_factory=dict)

    @property
    def fixed_config(self) -> Config:
        """:attr:`config` with the ``[fixed]`` values applied."""
        return self.config.with_overrides(self.fixed)


def read_base(document: Mapping[str, Any], where: str, folder: Path | None = None
              ) -> StudyBase:
    """The :class:`StudyBase` of a parsed study file ``where``: ``preset``, ``fin``,
    ``config`` (a path relative to ``folder``) and ``[fixed]``, each ``[fixed]`` key checked
    as a field and its value typed by the field's kind, then the whole applied on the base.
    Refusals are one line ``where: preset: ...`` or ``where: fixed.section.field: ...``; a
    bad configuration file is refused naming that file."""
    split_document({k: document[k] for k in ("preset", "fin") if k in document}, where)
    config_path = None
    if "config" in document:
        Text(what="a path").check(document["config"], where, "config")
        config_path = Path(document["config"])
        if folder is not None and not config_path.is_absolute():
            config_path = folder / config_path
    config, preset, fin = build_config(config_path, preset=document.get("preset"),
                                       fin=document.get("fin"))
    label = (f"{document['config']} ({preset}, {fin})" if "config" in document
             else f"{preset}, {fin}")
    try:
        fixed = flat_table(document.get("fixed", {}), "fixed")
    except ValueError as exc:
        raise fail(where, "", str(exc)) from None
    for key, value in fixed.items():
        path = f"fixed.{shown(key, quoted=False)}"
        try:
            check_key(key, echo=False)
        except ValueError as exc:
            raise fail(where, path, str(exc)) from None
        field_kind(key).check(value, where, path)
    try:
        config.with_overrides(fixed)
    except ValueError as exc:
        raise fail(where, "fixed", str(exc)) from None
    return StudyBase(config, preset, fin, label, fixed)
