"""Which fields a preset or a fin type owns, and which preset and fin a configuration came from.

A fin type *is* a :class:`~foldfin.config.params.FlexibleJoint`: it owns
:data:`~foldfin.config.presets.FIN_FIELDS`, under every preset. A preset owns the fields in
which the presets differ (:func:`preset_fields`). :mod:`foldfin.config.files` uses these to
let an explicit ``--preset`` / ``--fin`` win over a file; :func:`guess_preset_and_fin` labels
a configuration (plot titles), never its physics.
"""

from __future__ import annotations

from typing import Any

from foldfin.config.params import Config
from foldfin.config.presets import FIN_FIELDS, FIN_TYPES, PRESETS, get_config

__all__ = ["DEFAULT_FIN", "DEFAULT_PRESET", "flatten", "guess_preset_and_fin", "owned_values",
           "preset_fields"]

DEFAULT_PRESET = "paper"
"""The preset of a configuration that names none (a file, the command line)."""
DEFAULT_FIN = "T2"
"""The fin type of a configuration that names none."""


def flatten(config: Config) -> dict[str, Any]:
    """``{"section.field": value}`` of every field of ``config``."""
    return {f"{section}.{key}": value for section, table in config.to_dict().items()
            for key, value in table.items()}


def _ne(a: Any, b: Any) -> bool:
    """Values differ, or differ in type (``1`` is not ``1.0`` here)."""
    return type(a) is not type(b) or a != b


def _differing(configs: list[Config]) -> tuple[str, ...]:
    """The ``section.field`` keys in which ``configs`` differ, in field order."""
    flats = [flatten(c) for c in configs]
    return tuple(k for k in flats[0] if any(_ne(f[k], flats[0][k]) for f in flats[1:]))


def preset_fields(fin: str = DEFAULT_FIN) -> tuple[str, ...]:
    """The ``section.field`` keys in which the presets differ (for fin type ``fin``)."""
    return _differing([get_config(p, fin) for p in PRESETS])


def owned_values(config: Config, keys: tuple[str, ...]) -> dict[str, Any]:
    """``{key: value}`` of ``config`` for the ``section.field`` ``keys``."""
    flat = flatten(config)
    return {k: flat[k] for k in keys}


def guess_preset_and_fin(config: Config) -> tuple[str | None, str | None]:
    """Best guess of ``(preset, fin)`` that ``config`` was built from; None where no match.

    The fin type is the one whose joint fields (:data:`~foldfin.config.presets.FIN_FIELDS`)
    match ``config``'s; the preset the one whose distinguishing fields match. Used only for
    labels (plot titles), never for physics.
    """
    flat = flatten(config)
    fin = next((f for f, joint in FIN_TYPES.items()
                if all(not _ne(flat[k], getattr(joint, k.partition(".")[2]))
                       for k in FIN_FIELDS)), None)
    preset = next((p for p in PRESETS
                   if all(not _ne(flat[k], v) for k, v in
                          owned_values(get_config(p, fin or DEFAULT_FIN),
                                       preset_fields(fin or DEFAULT_FIN)).items())), None)
    return preset, fin
