"""Preset registry: the paper's robot, its fin types T1-T4 and the two model readings.

* Fin types (Table I): the joint stiffnesses k_f, k_b and damping b_f of T1-T4.
* ``literal``: the paper read literally, fixed only where it cannot run (docs/model.md).
* ``paper`` (default): ``literal`` plus the values the paper never gives (b_M, joint rest
  angle, modulation averaging, hinge stops, the passive fin), calibrated by
  ``scripts/calibrate_paper.py`` to the paper's T2 figures and stored in
  ``foldfin/data/paper_calibration.toml``.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from typing import Any

from foldfin.config.params import Config, FlexibleJoint
from foldfin.formats.text import shown

FIN_TYPES: dict[str, FlexibleJoint] = {
    # Table I. The printed "0.20^{-3}" reads 0.20e-3; units N m/rad and N m s/rad.
    "T1": FlexibleJoint(k_soft=0.20e-3, k_stiff=4.62e-3, damping=3.48e-6),
    "T2": FlexibleJoint(k_soft=0.30e-3, k_stiff=7.98e-3, damping=4.25e-6),
    "T3": FlexibleJoint(k_soft=0.32e-3, k_stiff=12.08e-3, damping=4.03e-6),
    "T4": FlexibleJoint(k_soft=0.65e-3, k_stiff=17.27e-3, damping=3.80e-6),
}
"""Joint of each fin type (Table I); T1..T4 have 1.1, 1.6, 2.3 and 3.7 mm wide rubber joints."""

FIN_FIELDS = ("joint.k_soft", "joint.k_stiff", "joint.damping")
"""The ``section.field`` keys a fin type owns: a fin type is a :class:`FlexibleJoint`, and its
stiffnesses and damping (Table I) are the same under every preset."""

PRESETS = ("paper", "literal")
"""Names accepted by :func:`get_config`."""

CALIBRATION_FILE = "paper_calibration.toml"


def calibration() -> dict[str, Any]:
    """The calibrated overrides of the ``paper`` preset, ``{"section.field": value}``."""
    text = resources.files("foldfin.data").joinpath(CALIBRATION_FILE).read_text()
    data = tomllib.loads(text)
    return {f"{section}.{key}": value for section, table in data.get("values", {}).items()
            for key, value in table.items()}


def literal(fin: str = "T2") -> Config:
    """The literal reading of the paper with the joints of fin type ``fin``."""
    return Config(joint=fin_joint(fin))


def fin_joint(fin: str) -> FlexibleJoint:
    """Joint parameters of fin type ``fin`` (T1-T4)."""
    if fin not in FIN_TYPES:
        raise ValueError(f"fin: unknown fin type {shown(fin)}; known: {', '.join(FIN_TYPES)}")
    return FIN_TYPES[fin]


def get_config(preset: str = "paper", fin: str = "T2") -> Config:
    """The configuration of preset ``preset`` with the joints of fin type ``fin``.

    The calibrated joint rest angle applies to every fin type; k_f, k_b, b_f stay as printed.
    """
    if preset not in PRESETS:
        raise ValueError(f"preset: unknown preset {shown(preset)}; known: {', '.join(PRESETS)}")
    config = literal(fin)
    if preset == "paper":
        config = config.with_overrides(calibration())
    return config
