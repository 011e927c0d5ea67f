"""The record format: a data file plus its TOML sidecar, the kinds, units and schema, the writer.

A record is one data file (CSV, or Parquet for ``.parquet``/``.pq``) plus a TOML *sidecar*
that says what it holds. The sidecar is the entry point of the loader
(:func:`foldfin.identification.record_load.load_record`), which takes it or the data file,
whose sidecar is the file of the same stem with ``.toml``::

    kind = "encoder"                      # see KINDS
    data = "turn-left_0.75Hz_encoder.csv"  # relative to the sidecar
    experiment = "turn-left_0.75Hz"       # records of one run share it
    sensor = "motor encoder, on-board logger"
    sample_rate_hz = 100.0                # checked against the time column

    [time]
    column = "t"          # or "frame" with unit "frame" (t = frame / sample_rate_hz)
    unit = "s"
    clock = "onboard"     # records of one experiment on the same clock share one offset
    align = "xcorr"       # none | offset | led | xcorr (see below)

    [columns]             # every data column -> its unit (or {channel = "...", unit = "..."})
    theta_R = "counts"
    theta_L = "counts"

    [sensor_settings]
    counts_per_rev = 2024
    rounding = "floor"                        # encoder counts are floors: take bin centres
    zero_deg = { theta_R = 90.0, theta_L = -90.0 }   # angle at count 0

    [conditions]
    fin = "A"
    mode = "turn-left"
    frequency_hz = 0.75
    mean_amplitude_n_m = 0.0156
    eps_t = 1.0
    eps_p = 3.0

Time alignment: the model's clock starts with the drive (t = 0, the paper's LED). A record's
own time becomes drive time ``t - offset``: ``align = "offset"`` takes ``[time] offset_s``;
``"led"`` takes the first sample where the ``led`` column is on (>= 0.5); ``"xcorr"`` leaves
the offset to be estimated against a simulation
(:func:`foldfin.identification.align.estimate_offset`, profiled during the fit); ``"none"``
means the record already runs on drive time. Without ``align`` it is ``"offset"`` with an
``offset_s``, ``"led"`` with an ``led`` column, ``"xcorr"`` for an encoder or IMU record and
``"none"`` otherwise; a camera record left at ``"none"`` this way is warned of in one line
and refused by a fit whose steady window needs its time zero.

This module holds what a writer of records needs (the synthetic tank, ``foldfin track``,
``foldfin track-panel``): :data:`KINDS`, the units each quantity may be given in and their
conversion to SI, the sidecar's schema :data:`SIDECAR`, :class:`Conditions`, :class:`Record`,
:func:`read_sidecar` and :func:`write_record`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.config.params import MODES
from foldfin.formats import toml
from foldfin.formats.paths import file_name
from foldfin.formats.schema import (
    Anything,
    Boolean,
    Integer,
    ListOf,
    Number,
    OneOf,
    Table,
    Text,
)
from foldfin.formats.text import shown
from foldfin.formats.toml import read_toml

__all__ = [
    "ANGLE_COUNTS_PER_REV",
    "KINDS",
    "SIDECAR",
    "SI_UNITS",
    "SWIM_KINDS",
    "UNIT_FACTORS",
    "Conditions",
    "KindSpec",
    "Record",
    "RecordError",
    "convert",
    "read_sidecar",
    "write_record",
]

ANGLE_COUNTS_PER_REV = 2024
"""Encoder resolution of the paper's motors, pulses per revolution (Sec. 4.1)."""


class RecordError(ValueError):
    """A record that cannot be used; the message is one line: file, column, problem."""


# --------------------------------------------------------------------------- units

_STANDARD_GRAVITY = 9.80665
"""Standard gravity, m/s^2: the weight of a gram-force and a kilogram-force."""

UNIT_FACTORS: dict[str, dict[str, float | None]] = {
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "min": 60.0, "frame": None},
    "angle": {"rad": 1.0, "mrad": 1e-3, "deg": math.pi / 180.0, "counts": None},
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "px": None},
    "torque": {"N m": 1.0, "N*m": 1.0, "Nm": 1.0, "N mm": 1e-3, "N*mm": 1e-3, "mN m": 1e-3},
    "force": {"N": 1.0, "mN": 1e-3, "gf": _STANDARD_GRAVITY * 1e-3, "kgf": _STANDARD_GRAVITY},
    "flag": {"1": 1.0, "": 1.0},
}
"""Quantity -> {unit a sidecar may declare: its factor to SI}; None where the conversion needs
a sensor setting (frame rate, encoder resolution, pixel scale; see :func:`convert`)."""
SI_UNITS = {"time": "s", "angle": "rad", "length": "m", "torque": "N m", "force": "N",
            "flag": "1"}
"""The SI unit each quantity is converted to."""


def convert(values: Any, unit: str, quantity: str, *, sample_rate_hz: float | None = None,
            counts_per_rev: float = ANGLE_COUNTS_PER_REV, px_per_m: float | None = None,
            rounding: str = "round") -> np.ndarray:
    """``values`` in ``unit`` (a unit of ``quantity``) converted to SI (:data:`SI_UNITS`).

    Special units: ``frame`` (time; divided by ``sample_rate_hz``), ``counts`` (angle;
    ``2 pi / counts_per_rev`` each; with ``rounding = "floor"`` a count stands for its bin
    centre, count + 1/2), ``px`` (length; divided by ``px_per_m``). Raises ValueError for an
    unknown unit, naming the units known for the quantity.
    """
    if quantity not in UNIT_FACTORS:
        raise ValueError(f"unknown quantity {shown(quantity)}")
    units = UNIT_FACTORS[quantity]
    if unit not in units:
        raise ValueError(f"unknown unit {shown(unit)} for "
                         f"{'an' if quantity[0] in 'aeiou' else 'a'} "
                         f"{quantity}; known: {', '.join(repr(u) for u in units)}")
    x = np.asarray(values, dtype=np.float64)
    factor = units[unit]
    if factor is not None:
        return x * factor
    if unit == "frame":
        if not sample_rate_hz or sample_rate_hz <= 0:
            raise ValueError("unit 'frame' needs sample_rate_hz > 0 in the sidecar")
        return x / float(sample_rate_hz)
    if unit == "counts":
        if not counts_per_rev or counts_per_rev <= 0:
            raise ValueError("unit 'counts' needs sensor_settings.counts_per_rev > 0")
        if rounding not in ("round", "floor"):
            raise ValueError(f"sensor_settings.rounding must be 'round' or 'floor', "
                             f"got {shown(rounding)}")
        shift = 0.5 if rounding == "floor" else 0.0
        return (x + shift) * (2.0 * math.pi / float(counts_per_rev))
    # px
    if not px_per_m or px_per_m <= 0:
        raise ValueError("unit 'px' needs sensor_settings.px_per_m > 0")
    return x / float(px_per_m)


# --------------------------------------------------------------------------- kinds

@dataclass(frozen=True)
class KindSpec:
    """What a record kind holds."""

    channels: dict[str, str]
    """Channel name -> quantity."""
    required: tuple[tuple[str, ...], ...]
    """Each inner tuple: at least one of these channels must be present."""
    needs_time: bool
    min_samples: int
    description: str
    required_conditions: tuple[str, ...] = ()


_SWIM_CONDITIONS = ("mode", "frequency_hz")
KINDS: dict[str, KindSpec] = {
    "encoder": KindSpec({"theta_R": "angle", "theta_L": "angle"}, (("theta_R", "theta_L"),),
                        True, 20, "hinge angles from the motor encoders", _SWIM_CONDITIONS),
    "imu": KindSpec({f"gamma_{k}": "angle" for k in ("R1", "R2", "L1", "L2")},
                    (("gamma_R1", "gamma_R2", "gamma_L1", "gamma_L2"),), True, 20,
                    "panel angles from the IMUs on the panels", _SWIM_CONDITIONS),
    "camera": KindSpec({"X": "length", "Y": "length", "heading": "angle", "led": "flag"},
                       (("X",), ("Y",)), True, 20,
                       "overhead camera track of the body (position, heading, LED)",
                       _SWIM_CONDITIONS),
    "load_deflection": KindSpec({"angle": "angle", "torque": "torque", "force": "force",
                                 "tip": "length", "mid": "length"},
                                (("angle", "tip"), ("torque", "force")), False, 6,
                                "joint (angle) or bending panel (tip, mid deflection) "
                                "load-deflection test (static)"),
    "free_decay": KindSpec({"angle": "angle", "tip": "length", "mid": "length"},
                           (("angle", "tip"),), True, 20,
                           "free-decay trace of a panel in air: its angle on the joint, or "
                           "the deflection of a bending panel at the tip and mid-chord"),
    "drop_test": KindSpec({"x": "length"}, (("x",),), True, 10,
                          "drop test: body position pulled by a falling mass",
                          ("falling_mass_kg", "body_mass_kg", "wetted_area_m2")),
}
"""Record kinds and their channels (see docs/identification.md)."""

SWIM_KINDS = ("encoder", "imu", "camera")
"""Kinds recorded during free swimming (they carry the drive conditions)."""

_ALIGN = ("none", "offset", "led", "xcorr")
_POSITIVE = Number(low=0.0, low_open=True)
_NAME_FIELD = Text(what="a name")
_DEGREES = Table(extra=Number(unit="deg"), what="a table {channel = degrees}")

SIDECAR = Table({
    "format": _NAME_FIELD, "version": Integer(minimum=1), "notes": Anything(),
    "kind": Text(choices=tuple(KINDS)),
    "data": Text(what="a data file name (relative to the sidecar)"),
    "experiment": _NAME_FIELD, "sensor": _NAME_FIELD,
    "sample_rate_hz": Number(low=0.0, low_open=True, unit="Hz"),
    "max_gap_samples": Integer(minimum=0), "rows": Integer(minimum=1),
    "ignore": ListOf(_NAME_FIELD, what="a list of column names"),
    "allow_implausible": Boolean(),
    "time": Table({"column": _NAME_FIELD, "unit": Text(what="a unit"), "clock": _NAME_FIELD,
                   "offset_s": Number(unit="s"), "align": Text(choices=_ALIGN)}),
    "columns": Table(extra=OneOf((Text(what="a unit string"),
                                  Table({"channel": _NAME_FIELD, "unit": Text(what="a unit")},
                                        required=("unit",), what="{channel, unit}"))),
                     nonempty=True, what="a table {column = unit} of every data column"),
    "sensor_settings": Table({
        "counts_per_rev": _POSITIVE, "px_per_m": _POSITIVE,
        "rounding": Text(choices=("round", "floor")), "y_axis": Text(choices=("up", "down")),
        "zero_deg": _DEGREES, "bias_deg": _DEGREES,
        "led_threshold": Number(low=0.0, high=1.0, low_open=True),
    }),
    "conditions": Table({
        "fin": Text(what="a fin type name"), "mode": Text(choices=MODES),
        "frequency_hz": _POSITIVE, "mean_amplitude_n_m": _POSITIVE, "eps_t": _POSITIVE,
        "eps_p": _POSITIVE,
    }, by_suffix={s: _POSITIVE for s in ("_kg", "_m", "_m2", "_hz", "_n_m", "_kg_m2",
                                         "_kg_m3", "_m_s2")}, extra=Anything()),
}, required=("kind", "data", "columns"))
"""Every key of a record sidecar, typed (docs/identification.md); the loader adds what a
schema cannot say: the channels and units of the kind, the conditions a kind needs, the
agreement of sidecar and data."""
_SWIM_CONDITION_KEYS = {"fin", "mode", "frequency_hz", "mean_amplitude_n_m", "eps_t", "eps_p"}
"""The drive conditions :class:`Conditions` names; any other ``[conditions]`` key is extra."""


@dataclass(frozen=True)
class Conditions:
    """The conditions of a record (sidecar ``[conditions]``); unknown keys land in ``extra``."""

    fin: str | None = None
    mode: str | None = None
    frequency_hz: float | None = None
    mean_amplitude_n_m: float | None = None
    eps_t: float | None = None
    eps_p: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_table(cls, table: Mapping[str, Any]) -> Conditions:
        """The conditions of a sidecar's ``[conditions]`` table (typed by :data:`SIDECAR`)."""
        return cls(**{k: v for k, v in table.items() if k in _SWIM_CONDITION_KEYS},
                   extra={k: v for k, v in table.items() if k not in _SWIM_CONDITION_KEYS})

    def drive_overrides(self) -> dict[str, Any]:
        """The ``drive.*`` overrides of a :class:`foldfin.config.Config` for these conditions."""
        pairs = {"drive.mode": self.mode, "drive.frequency": self.frequency_hz,
                 "drive.mean_amplitude": self.mean_amplitude_n_m, "drive.eps_t": self.eps_t,
                 "drive.eps_p": self.eps_p}
        return {k: v for k, v in pairs.items() if v is not None}

    def key(self) -> tuple:
        """What identifies a run's drive (records of one experiment must agree on it)."""
        return (self.fin, self.mode, self.frequency_hz, self.mean_amplitude_n_m, self.eps_t,
                self.eps_p)

    def get(self, name: str, default: Any = None) -> Any:
        if name in _SWIM_CONDITION_KEYS:
            value = getattr(self, name)
            return default if value is None else value
        return self.extra.get(name, default)


@dataclass
class Record:
    """One validated record, converted to SI units.

    ``time`` runs on the record's own clock (s); :meth:`drive_time` maps it onto the model's
    clock. ``channels`` are SI arrays (angles in rad, lengths in m, torque in N m, force in N).
    """

    kind: str
    sidecar_path: Path
    data_path: Path
    experiment: str
    sensor: str
    time: np.ndarray | None
    channels: dict[str, np.ndarray]
    units: dict[str, str]
    source_units: dict[str, str]
    conditions: Conditions
    clock: str
    align: str
    offset_s: float | None
    sample_rate_hz: float | None
    sidecar: dict[str, Any]
    align_assumed: bool = False
    """The sidecar says nowhere when the drive starts (no ``[time] align``, no ``offset_s``,
    no ``led`` column) and a swim record's kind can take none from a fit (a camera): its
    time is read as drive time, ``align = "none"``, unconfirmed (see
    :func:`foldfin.identification.align.require_time_zero`)."""

    @property
    def name(self) -> str:
        return self.sidecar_path.name

    def __len__(self) -> int:
        return len(next(iter(self.channels.values()))) if self.channels else 0

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]

    def __contains__(self, name: object) -> bool:
        return name in self.channels

    def drive_time(self, offset_s: float | None = None) -> np.ndarray:
        """Time on the drive's clock, ``time - offset`` (the given one, else the record's)."""
        if self.time is None:
            raise ValueError(f"{self.name}: a {self.kind} record has no time axis")
        offset = self.offset_s if offset_s is None else offset_s
        return self.time - (offset or 0.0)


# --------------------------------------------------------------------------- sidecars

def read_sidecar(path: str | Path) -> dict[str, Any]:
    """Parse a sidecar TOML file; malformed TOML raises RecordError naming the file."""
    try:
        return read_toml(path)  # refuses a directory, device, pipe or socket
    except ValueError as exc:  # OSError propagates unchanged
        raise RecordError(str(exc)) from None


# --------------------------------------------------------------------------- writing

def write_record(directory: str | Path, stem: str, kind: str, columns: Mapping[str, Any],
                 sidecar: Mapping[str, Any], *, fmt: str = "csv",
                 float_format: str | None = None) -> Path:
    """Write ``columns`` (name -> array, in the units the sidecar declares) as
    ``stem.csv``/``stem.parquet`` plus the sidecar ``stem.toml``; returns the sidecar's path.

    ``sidecar`` holds every key but ``kind`` and ``data``, which this fills in. Integer
    arrays are written as integers. ``stem`` must be one file name
    (:func:`~foldfin.formats.paths.file_name`): a PathError otherwise, before anything is
    written.
    """
    import pandas as pd

    file_name(stem, "record name", room=len(".parquet"))
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    if fmt not in ("csv", "parquet"):
        raise ValueError(f"fmt must be 'csv' or 'parquet', got {shown(fmt)}")
    data_name = f"{stem}.{fmt}"
    frame = pd.DataFrame({k: np.asarray(v) for k, v in columns.items()})
    if fmt == "csv":
        frame.to_csv(directory / data_name, index=False, float_format=float_format,
                     lineterminator="\n")
    else:
        frame.to_parquet(directory / data_name, index=False, compression="zstd")
    content = {"kind": kind, "data": data_name, **dict(sidecar)}
    path = directory / f"{stem}.toml"
    path.write_text(toml.dumps(content), encoding="utf-8")
    return path

