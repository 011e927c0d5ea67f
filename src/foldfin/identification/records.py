"""Experimental records: formats, sidecars, loaders, validation, units, resampling, offsets.

A record is one data file (CSV, or Parquet for ``.parquet``/``.pq``) plus a TOML *sidecar*
that says what it holds. The sidecar is the entry point: :func:`load_record` takes it (or the
data file, whose sidecar is the file of the same stem with ``.toml``)::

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
the offset to be estimated against a simulation (:func:`estimate_offset`, profiled during the
fit); ``"none"`` means the record already runs on drive time.

Every loader validates before returning and raises :class:`RecordError` (a ValueError) with
one line naming the file, the column and the problem.
"""

from __future__ import annotations

import dataclasses
import glob
import math
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.config.params import MODES
from foldfin.formats import toml
from foldfin.formats.paths import PathError, regular_input
from foldfin.formats.schema import (
    Anything,
    Boolean,
    Integer,
    ListOf,
    Number,
    OneOf,
    SchemaError,
    Table,
    Text,
    validate,
)
from foldfin.formats.text import shown
from foldfin.formats.toml import read_toml

__all__ = [
    "ANGLE_COUNTS_PER_REV",
    "KINDS",
    "SI_UNITS",
    "SWIM_KINDS",
    "Conditions",
    "Record",
    "RecordError",
    "convert",
    "estimate_offset",
    "load_record",
    "load_records",
    "read_sidecar",
    "refine_offset",
    "resample",
    "resample_record",
    "write_record",
]

ANGLE_COUNTS_PER_REV = 2024
"""Encoder resolution of the paper's motors, pulses per revolution (Sec. 4.1)."""


class RecordError(ValueError):
    """A record that cannot be used; the message is one line: file, column, problem."""


# --------------------------------------------------------------------------- units

_G0 = 9.80665
_UNIT_FACTORS: dict[str, dict[str, float | None]] = {
    # None: needs a sensor setting (frame rate, encoder resolution, pixel scale)
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "min": 60.0, "frame": None},
    "angle": {"rad": 1.0, "mrad": 1e-3, "deg": math.pi / 180.0, "counts": None},
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "px": None},
    "torque": {"N m": 1.0, "N*m": 1.0, "Nm": 1.0, "N mm": 1e-3, "N*mm": 1e-3, "mN m": 1e-3},
    "force": {"N": 1.0, "mN": 1e-3, "gf": _G0 * 1e-3, "kgf": _G0},
    "flag": {"1": 1.0, "": 1.0},
}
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
    if quantity not in _UNIT_FACTORS:
        raise ValueError(f"unknown quantity {shown(quantity)}")
    units = _UNIT_FACTORS[quantity]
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
    "load_deflection": KindSpec({"angle": "angle", "torque": "torque", "force": "force"},
                                (("angle",), ("torque", "force")), False, 6,
                                "joint load-deflection test (static)"),
    "free_decay": KindSpec({"angle": "angle"}, (("angle",),), True, 20,
                           "free-decay trace of a panel in air"),
    "drop_test": KindSpec({"x": "length"}, (("x",),), True, 10,
                          "drop test: body position pulled by a falling mass",
                          ("falling_mass_kg", "body_mass_kg", "wetted_area_m2")),
}
"""Record kinds and their channels (see docs/identification.md)."""

SWIM_KINDS = ("encoder", "imu", "camera")
"""Kinds recorded during free swimming (they carry the drive conditions)."""

_ALIGN = ("none", "offset", "led", "xcorr")
_POSITIVE = Number(low=0.0, low_open=True)
_NAME = Text(what="a name")
_DEGREES = Table(extra=Number(unit="deg"), what="a table {channel = degrees}")

SIDECAR = Table({
    "format": _NAME, "version": Integer(minimum=1), "notes": Anything(),
    "kind": Text(choices=tuple(KINDS)),
    "data": Text(what="a data file name (relative to the sidecar)"),
    "experiment": _NAME, "sensor": _NAME,
    "sample_rate_hz": Number(low=0.0, low_open=True, unit="Hz"),
    "max_gap_samples": Integer(minimum=0), "rows": Integer(minimum=1),
    "ignore": ListOf(_NAME, what="a list of column names"),
    "allow_implausible": Boolean(),
    "time": Table({"column": _NAME, "unit": Text(what="a unit"), "clock": _NAME,
                   "offset_s": Number(unit="s"), "align": Text(choices=_ALIGN)}),
    "columns": Table(extra=OneOf((Text(what="a unit string"),
                                  Table({"channel": _NAME, "unit": Text(what="a unit")},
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


# --------------------------------------------------------------------------- loading

def _fail(path: Path, where: str, problem: str) -> RecordError:
    return RecordError(" ".join(f"{path}: {where}: {problem}".split()))


def _sidecar_for(path: Path) -> Path:
    if path.suffix.lower() == ".toml":
        return path
    sidecar = path.with_suffix(".toml")
    if not sidecar.exists():
        raise RecordError(f"{path}: no sidecar {sidecar.name} next to the data file")
    return sidecar


def _read_table(path: Path) -> Any:
    import pandas as pd

    suffix = path.suffix.lower()
    if suffix not in (".parquet", ".pq", ".csv", ".txt"):
        raise RecordError(f"{path}: unknown data format {shown(suffix)}; use .csv or .parquet")
    try:
        regular_input(path, "data file")  # a FIFO, device or folder is refused unopened
    except PathError as exc:
        raise RecordError(str(exc)) from None
    try:
        if suffix in (".parquet", ".pq"):
            frame = pd.read_parquet(path)
        else:
            frame = pd.read_csv(path, comment="#", skipinitialspace=True)
    except FileNotFoundError:
        raise RecordError(f"{path}: data file not found") from None
    except OSError as exc:
        raise RecordError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        # pandas' tokenizer messages name a line and field counts, never the text
        raise RecordError(f"{path}: cannot parse: {' '.join(str(exc).split())}") from None
    except Exception as exc:  # other parse errors may quote bytes of the file: not echoed
        raise RecordError(f"{path}: cannot parse as {suffix.lstrip('.')} "
                          f"({type(exc).__name__})") from None
    if len(frame.columns) < 2:
        # every record has a time column and a channel; a one-column "table" is another
        # kind of file (a text file read as CSV): its header is not echoed
        raise RecordError(f"{path}: not a record table: {len(frame.columns)} column(s); a "
                          "record has a time column and at least one channel")
    return frame


def _numeric_column(frame: Any, name: str, path: Path) -> np.ndarray:
    import pandas as pd

    raw = frame[name]
    values = pd.to_numeric(raw, errors="coerce").to_numpy(dtype=np.float64)
    bad = np.flatnonzero(np.isnan(values) & raw.notna().to_numpy())
    if bad.size:
        i = int(bad[0])
        raise _fail(path, f"column {shown(name)}",
                    f"non-numeric value {shown(raw.iloc[i])} at row {i + 1}")
    return values


def _nan_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    padded = np.concatenate(([False], mask, [False]))
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2])]


def _fill_gaps(values: np.ndarray, axis: np.ndarray, name: str, path: Path,
               max_gap: int) -> np.ndarray:
    mask = np.isnan(values)
    if not mask.any():
        return values
    for a, b in _nan_runs(mask):
        n = b - a
        where = f"rows {a + 1}-{b}" if n > 1 else f"row {a + 1}"
        at = ""
        if axis is not None and np.isfinite(axis[a]) and np.isfinite(axis[b - 1]):
            at = (f" (t = {axis[a]:.6g} s)" if n == 1
                  else f" (t = {axis[a]:.6g}-{axis[b - 1]:.6g} s)")
        if n > max_gap or a == 0 or b == values.size:
            limit = (f"; max_gap_samples = {max_gap} allows interior gaps up to {max_gap}"
                     if max_gap else "; set max_gap_samples in the sidecar to interpolate "
                     "short interior gaps")
            raise _fail(path, f"column {shown(name)}",
                        f"NaN gap of {n} sample(s) at {where}{at}{limit}")
    good = ~mask
    x = axis if axis is not None else np.arange(values.size, dtype=np.float64)
    out = values.copy()
    out[mask] = np.interp(x[mask], x[good], values[good])
    return out


def _column_specs(sidecar: dict[str, Any], sc_path: Path, spec: KindSpec,
                  kind: str) -> dict[str, tuple[str, str]]:
    """Data column -> (channel, unit) from the sidecar's ``[columns]``."""
    out: dict[str, tuple[str, str]] = {}
    time_col = sidecar.get("time", {}).get("column", "t")
    for col, entry in sidecar["columns"].items():  # typed by SIDECAR: a unit or a table
        if isinstance(entry, str):
            channel, unit = col, entry
        else:
            channel, unit = entry.get("channel", col), entry["unit"]
        if col == time_col:
            channel = "__time__"
        elif channel not in spec.channels:
            raise _fail(sc_path, f"columns.{shown(col, quoted=False)}",
                        f"unknown channel {shown(channel)} for a {kind} record; known: "
                        f"{', '.join(spec.channels)}")
        quantity = "time" if channel == "__time__" else spec.channels[channel]
        if unit not in _UNIT_FACTORS[quantity]:
            raise _fail(sc_path, f"columns.{shown(col, quoted=False)}",
                        f"unknown unit {shown(unit)} for {'an' if quantity[0] in 'aeiou' else 'a'} "
                        f"{quantity}; known: "
                        f"{', '.join(repr(u) for u in _UNIT_FACTORS[quantity])}")
        out[col] = (channel, unit)
    channels = [c for c, _ in out.values()]
    dup = {c for c in channels if channels.count(c) > 1}
    if dup:
        raise _fail(sc_path, "columns", f"channel {shown(sorted(dup)[0])} given by more than one "
                    "column")
    return out


def _check_conditions(sidecar: dict[str, Any], sc_path: Path, spec: KindSpec,
                      kind: str) -> Conditions:

    raw = sidecar.get("conditions", {})  # typed by SIDECAR
    for key in spec.required_conditions:
        if key not in raw:
            raise _fail(sc_path, f"conditions.{key}", f"missing; a {kind} record needs it")
    return Conditions(**{k: v for k, v in raw.items() if k in _SWIM_CONDITION_KEYS},
                      extra={k: v for k, v in raw.items() if k not in _SWIM_CONDITION_KEYS})



class ImplausibleRecordWarning(UserWarning):
    """A record's values are legal but implausible for a tank experiment: most likely a wrong
    unit in the sidecar (millimetres declared as metres, degrees as radians, a wrong rate)."""


PLAUSIBLE = {"length": (20.0, 10.0, "m"), "angle": (4 * math.pi, 1e3, "rad")}
"""Quantity -> (largest span of values, largest rate of change per second, SI unit) that a
tank record can have: a body a tank's length across at most 10 m/s; a hinge or panel angle
within two turns at most 1000 rad/s. The camera's heading is exempt (it accumulates turns)."""

_SILENCE = "set allow_implausible = true in the sidecar to silence this"


def _check_plausible(channels: Mapping[str, np.ndarray], time_si: np.ndarray | None,
                     specs: Mapping[str, tuple[str, str]], spec: KindSpec, sc_path: Path,
                     allow: bool) -> None:
    """Warn (one line, :class:`ImplausibleRecordWarning`) where a channel's span or rate of
    change cannot come from a tank: the sign of a wrong unit."""
    if allow:
        return
    for col, (channel, unit) in specs.items():
        if channel not in channels or channel == "heading":
            continue
        quantity = spec.channels[channel]
        if quantity not in PLAUSIBLE:
            continue
        span_max, rate_max, si = PLAUSIBLE[quantity]
        x = channels[channel]
        span = float(np.max(x) - np.min(x)) if x.size else 0.0
        problem = None
        if span > span_max:
            problem = f"its values span {span:.6g} {si} (more than {span_max:.6g} {si})"
        elif time_si is not None and x.size > 1:
            dt = np.diff(time_si)
            rate = float(np.max(np.abs(np.diff(x)) / dt))
            if rate > rate_max:
                problem = (f"it changes at up to {rate:.6g} {si}/s (more than {rate_max:.6g} "
                           f"{si}/s at the record's sampling)")
        if problem is not None:
            warnings.warn(f"{sc_path}: column {shown(col)}: {problem}, implausible for a tank; "
                          f"is its unit {shown(unit)} (or the time's) right? {_SILENCE}",
                          ImplausibleRecordWarning, stacklevel=3)


def _check_finite(values: np.ndarray, col: str, path: Path) -> None:
    """After the gap filling, every value is finite (an ``inf`` or an overflow is refused)."""
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        i = int(bad[0])
        raise _fail(path, f"column {shown(col)}",
                    f"non-finite value {shown(float(values[i]))} at row {i + 1}")


def _open_sidecar(path: Path) -> tuple[Path, dict[str, Any]]:
    """The sidecar of ``path`` and its parsed content; unreadable or unknown keys refused."""
    sc_path = _sidecar_for(path)
    try:
        sidecar = read_sidecar(sc_path)
    except FileNotFoundError:
        raise RecordError(f"{sc_path}: sidecar not found") from None
    except OSError as exc:
        raise RecordError(f"{sc_path}: cannot read: {exc.strerror or exc}") from None
    try:
        return sc_path, validate(SIDECAR, sidecar, str(sc_path))
    except SchemaError as exc:
        raise RecordError(str(exc)) from None


def _match_columns(frame: Any, specs: dict[str, tuple[str, str]], ignore: list[str],
                   sidecar: dict[str, Any], spec: Any, kind: str, sc_path: Path,
                   data_path: Path) -> set[str]:
    """Check that the sidecar's columns and the data's agree; the channels present."""
    data_cols = [str(c) for c in frame.columns]
    for col in specs:
        if col not in data_cols:
            raise _fail(sc_path, f"columns.{shown(col, quoted=False)}",
                        f"listed in the sidecar but not in "
                        f"{data_path.name} (its columns: {', '.join(data_cols) or 'none'})")
    for col in data_cols:
        if col not in specs and col not in ignore:
            raise _fail(data_path, f"column {shown(col)}", f"not described in the sidecar "
                        f"{sc_path.name} (add it to [columns] or to ignore)")
    if "rows" in sidecar and sidecar["rows"] != len(frame):
        raise _fail(data_path, "rows", f"the sidecar says {shown(sidecar['rows'])} rows, the data "
                    f"have {len(frame)}")
    channels_present = {ch for ch, _ in specs.values()}
    for group in spec.required:
        if not channels_present & set(group):
            need = group[0] if len(group) == 1 else "one of " + ", ".join(group)
            raise _fail(sc_path, "columns", f"a {kind} record needs {need}")
    return channels_present


def _time_axis(frame: Any, specs: dict[str, tuple[str, str]], time_table: dict[str, Any],
               spec: Any, kind: str, rate: float | None, sc_path: Path, data_path: Path
               ) -> tuple[np.ndarray | None, float | None]:
    """The time column in s (None for a record without one) and the sample rate, Hz (the
    declared one, checked against the data, else the measured one)."""
    time_col = time_table.get("column", "t")
    time_unit = time_table.get("unit")
    time_si = None
    if time_col in specs:
        time_unit = specs[time_col][1] if time_unit is None else time_unit
        if time_unit != specs[time_col][1]:
            raise _fail(sc_path, f"columns.{shown(time_col, quoted=False)}",
                        f"[time] unit {shown(time_unit)} differs "
                        f"from [columns] unit {shown(specs[time_col][1])}")
    elif spec.needs_time:
        raise _fail(sc_path, f"columns.{shown(time_col, quoted=False)}",
                    f"a {kind} record needs a time column (set [time] column and list it in "
                    f"[columns])")
    n = len(frame)
    if n < spec.min_samples:
        col = time_col if time_col in specs else next(iter(specs))
        raise _fail(data_path, f"column {shown(col)}", f"too few samples: {n} (a {kind} record "
                    f"needs at least {spec.min_samples})")
    if time_col not in specs:
        return time_si, rate
    raw_t = _numeric_column(frame, time_col, data_path)
    if np.isnan(raw_t).any():
        a, b = _nan_runs(np.isnan(raw_t))[0]
        raise _fail(data_path, f"column {shown(time_col)}",
                    f"NaN gap of {b - a} sample(s) at row {a + 1} of the time column")
    try:
        time_si = convert(raw_t, time_unit, "time", sample_rate_hz=rate)
    except ValueError as exc:
        raise _fail(sc_path, f"columns.{shown(time_col, quoted=False)}", str(exc)) from None
    steps = np.diff(time_si)
    bad = np.flatnonzero(~(steps > 0))
    if bad.size:
        i = int(bad[0])
        raise _fail(data_path, f"column {shown(time_col)}",
                    f"time is not strictly increasing at row {i + 2} "
                    f"({shown(raw_t[i + 1])} after {shown(raw_t[i])})")
    median = float(np.median(steps))
    measured_rate = 1.0 / median
    if rate is not None and abs(measured_rate / rate - 1.0) > 0.01:
        raise _fail(sc_path, "sample_rate_hz",
                    f"{shown(rate)} Hz, but the data are sampled at {measured_rate:.6g} Hz "
                    f"(median step {median:.6g} s of column {shown(time_col)})")
    return time_si, measured_rate if rate is None else rate


def _angle_offsets(settings: dict[str, Any], channels_present: set[str], sc_path: Path
                   ) -> tuple[Mapping[str, float], Mapping[str, float]]:
    """``(zero_deg, bias_deg)`` of ``[sensor_settings]``: per-channel angle offsets, deg."""
    zero = settings.get("zero_deg", {})  # typed by SIDECAR: {name = degrees}
    bias = settings.get("bias_deg", {})
    for name, table in (("zero_deg", zero), ("bias_deg", bias)):
        for ch in table:
            if ch not in channels_present:
                known = ", ".join(sorted(channels_present))
                raise _fail(sc_path, f"sensor_settings.{name}.{shown(ch, quoted=False)}",
                            f"no such channel in this record ({known})")
    return zero, bias


def _alignment(time_table: dict[str, Any], settings: dict[str, Any],
               channels: dict[str, np.ndarray], specs: dict[str, tuple[str, str]], kind: str,
               time_si: np.ndarray | None, sc_path: Path, data_path: Path
               ) -> tuple[str, float | None]:
    """How the record's clock is aligned (``[time] align``) and its offset, s."""
    align = time_table.get("align")  # typed by SIDECAR
    offset = time_table.get("offset_s")
    if align is None:
        align = ("offset" if offset is not None else "led" if "led" in channels
                 else "xcorr" if kind in ("encoder", "imu") else "none")
    if align == "offset" and offset is None:
        raise _fail(sc_path, "time.offset_s", "missing; align = 'offset' needs it")
    if align == "led":
        if "led" not in channels:
            raise _fail(sc_path, "time.align", "align = 'led' needs an 'led' column")
        threshold = float(settings.get("led_threshold", 0.5))
        on = np.flatnonzero(channels["led"] >= threshold)
        if on.size == 0:
            led_col = next(c for c, (ch, _) in specs.items() if ch == "led")
            raise _fail(data_path, f"column {shown(led_col)}", f"the LED never turns on "
                        f"(no value >= {threshold:g})")
        offset = float(time_si[on[0]])
    if align == "none":
        offset = 0.0
    return align, offset


def load_record(path: str | Path) -> Record:
    """Load and validate one record from its sidecar (or its data file); SI units.

    Checks, each refused with one line naming file, column and problem: the sidecar's keys,
    kind and units; that the sidecar's columns and the data's columns match; numeric values;
    NaN gaps (interior gaps up to ``max_gap_samples`` are interpolated, default 0); strictly
    increasing time; the minimum number of samples of the kind; the declared sample rate (and
    ``rows``, if given) against the data; the conditions.
    """
    sc_path, sidecar = _open_sidecar(Path(path))
    kind = sidecar["kind"]  # SIDECAR has typed every key; what follows is the kind's
    spec = KINDS[kind]
    data_path = sc_path.parent / sidecar["data"]
    time_table = sidecar.get("time", {})
    settings = sidecar.get("sensor_settings", {})
    rate = sidecar.get("sample_rate_hz")
    max_gap = sidecar.get("max_gap_samples", 0)
    conditions = _check_conditions(sidecar, sc_path, spec, kind)
    specs = _column_specs(sidecar, sc_path, spec, kind)
    ignore = sidecar.get("ignore", [])

    frame = _read_table(data_path)
    channels_present = _match_columns(frame, specs, ignore, sidecar, spec, kind, sc_path,
                                      data_path)
    time_si, rate = _time_axis(frame, specs, time_table, spec, kind, rate, sc_path, data_path)
    counts = settings.get("counts_per_rev", ANGLE_COUNTS_PER_REV)
    rounding = settings.get("rounding", "round")
    px = settings.get("px_per_m")
    zero, bias = _angle_offsets(settings, channels_present, sc_path)
    channels: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}
    source_units: dict[str, str] = {}
    for col, (channel, unit) in specs.items():
        if channel == "__time__":
            continue
        quantity = spec.channels[channel]
        values = _numeric_column(frame, col, data_path)
        values = _fill_gaps(values, time_si, col, data_path, max_gap)
        _check_finite(values, col, data_path)
        try:
            si = convert(values, unit, quantity, sample_rate_hz=rate, counts_per_rev=counts,
                         px_per_m=px, rounding=rounding)
        except ValueError as exc:
            raise _fail(sc_path, f"columns.{shown(col, quoted=False)}", str(exc)) from None
        _check_finite(si, col, data_path)
        if quantity == "angle":
            si = si + math.radians(zero.get(channel, 0.0)) - math.radians(bias.get(channel, 0.0))
        channels[channel] = si
        units[channel] = SI_UNITS[quantity]
        source_units[channel] = unit
    if kind == "camera" and settings.get("y_axis", "up") == "down":
        # image rows grow downwards: flip to a right-handed frame (x right, y up, angles CCW)
        channels["Y"] = -channels["Y"]
        if "heading" in channels:
            channels["heading"] = -channels["heading"]
    if kind == "load_deflection" and "force" in channels and "torque" not in channels:
        arm = conditions.extra.get("lever_arm_m")
        if arm is None:
            raise _fail(sc_path, "conditions.lever_arm_m",
                        "missing; a force column needs the lever arm to give a torque")

    allow = sidecar.get("allow_implausible", False)
    _check_plausible(channels, time_si, specs, spec, sc_path, allow)
    align, offset = _alignment(time_table, settings, channels, specs, kind, time_si, sc_path,
                               data_path)
    experiment = sidecar.get("experiment")
    if experiment is None:
        stem = sc_path.stem
        experiment = stem[: -len(kind) - 1] if stem.endswith("_" + kind) else stem
    clock = str(time_table.get("clock", f"{experiment}:{sc_path.stem}"))
    return Record(kind=kind, sidecar_path=sc_path, data_path=data_path,
                  experiment=str(experiment), sensor=str(sidecar.get("sensor", "")),
                  time=time_si, channels=channels, units=units, source_units=source_units,
                  conditions=conditions, clock=clock, align=align,
                  offset_s=None if offset is None else float(offset),
                  sample_rate_hz=None if rate is None else float(rate), sidecar=sidecar)


def load_records(sources: str | Path | Iterable[str | Path], *, base: str | Path | None = None,
                 kinds: Iterable[str] | None = None) -> list[Record]:
    """Load every record named by ``sources``: sidecars, data files, folders or glob patterns.

    A folder contributes each ``*.toml`` in it (recursively) that has a ``kind`` key; other
    TOML files (e.g. a FIT.toml) are skipped. Relative patterns are taken from ``base``.
    ``kinds`` keeps only those kinds. A pattern that matches nothing raises RecordError.
    """
    if isinstance(sources, (str, Path)):
        sources = [sources]
    base_path = Path(base) if base is not None else Path.cwd()
    wanted = set(kinds) if kinds is not None else None
    paths: list[Path] = []
    for source in sources:
        source_path = Path(source)
        if not source_path.is_absolute():
            source_path = base_path / source_path
        if source_path.is_dir():
            found = sorted(source_path.rglob("*.toml"))
            sidecars = [p for p in found if _is_sidecar(p)]
            paths += sidecars
            _warn_unpaired(source_path, sidecars)
        elif any(ch in str(source) for ch in "*?["):
            matches = sorted(Path(p) for p in glob.glob(str(source_path), recursive=True))
            if not matches:
                raise RecordError(f"{source_path}: no file matches this pattern")
            for p in matches:
                if p.suffix.lower() != ".toml":
                    paths.append(_sidecar_for(p))
                elif _is_sidecar(p):
                    paths.append(p)
        else:
            if not source_path.exists():
                raise RecordError(f"{source_path}: no such record")
            paths.append(_sidecar_for(source_path))
    seen: set[Path] = set()
    records = []
    for p in paths:
        if p in seen:
            continue
        seen.add(p)
        if wanted is not None:
            kind = read_sidecar(p).get("kind")
            if kind is not None and kind not in wanted:
                continue  # (a sidecar without its kind is loaded, to be refused)
        records.append(load_record(p))
    return records


class UnpairedDataWarning(UserWarning):
    """A data file in a folder of records has no sidecar, so it is not loaded."""


DATA_SUFFIXES = (".csv", ".parquet")
"""The data files of a record: one in a folder that no sidecar names is warned about."""


def _warn_unpaired(folder: Path, sidecars: list[Path]) -> None:
    named = set()
    for p in sidecars:
        try:
            data = read_sidecar(p).get("data")
        except RecordError:
            continue
        if isinstance(data, str):
            named.add((p.parent / data).resolve())
    lone = sorted(p for p in folder.rglob("*") if p.suffix.lower() in DATA_SUFFIXES
                  and p.is_file() and p.resolve() not in named)
    if lone:
        more = f" and {len(lone) - 1} more" if len(lone) > 1 else ""
        warnings.warn(f"{lone[0]}{more}: a data file without a sidecar is not loaded; give it "
                      "a sidecar (.toml), or move it out of the folder to silence this",
                      UnpairedDataWarning, stacklevel=3)


_SIDECAR_MARKS = ("kind", "data", "columns")
"""A TOML file in a records folder with any of these keys is a sidecar (one without ``kind``
is a broken one, refused, never skipped); a FIT.toml or a configuration has none of them."""


def _is_sidecar(path: Path) -> bool:
    try:
        return any(key in read_sidecar(path) for key in _SIDECAR_MARKS)
    except RecordError:
        return True  # let load_record report it


# --------------------------------------------------------------------------- writing

def write_record(directory: str | Path, stem: str, kind: str, columns: Mapping[str, Any],
                 sidecar: Mapping[str, Any], *, fmt: str = "csv",
                 float_format: str | None = None) -> Path:
    """Write ``columns`` (name -> array, in the units the sidecar declares) as
    ``stem.csv``/``stem.parquet`` plus the sidecar ``stem.toml``; returns the sidecar's path.

    ``sidecar`` holds every key but ``kind`` and ``data``, which this fills in. Integer
    arrays are written as integers.
    """
    import pandas as pd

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


# --------------------------------------------------------------------------- resampling

def resample(t: Any, y: Any, t_new: Any, *, extrapolate: bool = False) -> np.ndarray:
    """Linear interpolation of ``(t, y)`` at ``t_new``.

    Outside ``[t[0], t[-1]]`` the result is NaN unless ``extrapolate`` (then the end values
    are held).
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    t_new = np.asarray(t_new, dtype=np.float64)
    if t.ndim != 1 or t.shape != y.shape or t.size < 2:
        raise ValueError("resample: t and y must be 1-D of the same length >= 2")
    if extrapolate:
        return np.interp(t_new, t, y)
    return np.interp(t_new, t, y, left=np.nan, right=np.nan)


def resample_record(record: Record, rate_hz: float, *, start: float | None = None,
                    end: float | None = None) -> Record:
    """A copy of ``record`` resampled at ``rate_hz`` on its own clock, between ``start`` and
    ``end`` (default: its whole span)."""
    if record.time is None:
        raise ValueError(f"{record.name}: a {record.kind} record has no time axis")
    if not rate_hz > 0:
        raise ValueError(f"rate_hz must be > 0, got {shown(rate_hz)}")
    t0 = record.time[0] if start is None else start
    t1 = record.time[-1] if end is None else end
    n = int(math.floor((t1 - t0) * rate_hz + 1e-9)) + 1
    t_new = t0 + np.arange(n) / rate_hz
    channels = {k: resample(record.time, v, t_new) for k, v in record.channels.items()}
    return dataclasses.replace(record, time=t_new, channels=channels, sample_rate_hz=rate_hz)


# --------------------------------------------------------------------------- time offsets

def _sse_at(t: np.ndarray, y: np.ndarray, t_ref: np.ndarray, y_ref: np.ndarray,
            shifts: np.ndarray) -> np.ndarray:
    out = np.empty(shifts.size)
    for k, s in enumerate(shifts):
        r = y - np.interp(t - s, t_ref, y_ref)
        out[k] = float(np.dot(r, r))
    return out


def refine_offset(t: Any, y: Any, t_ref: Any, y_ref: Any, offset: float, *,
                  iterations: int = 4, max_step: float | None = None) -> float:
    """Gauss-Newton refinement of the offset ``s`` minimising ``sum (y - y_ref(t - s))^2``.

    ``y_ref`` is held at its end values outside its range. Deterministic (a fixed number of
    iterations from ``offset``), so a residual that profiles the offset out this way stays a
    smooth function of the model parameters. Several channels: pass 2-D ``y``/``y_ref`` of
    shape (n_channels, n).
    """
    t = np.asarray(t, dtype=np.float64)
    t_ref = np.asarray(t_ref, dtype=np.float64)
    y = np.atleast_2d(np.asarray(y, dtype=np.float64))
    y_ref = np.atleast_2d(np.asarray(y_ref, dtype=np.float64))
    dref = np.gradient(y_ref, t_ref, axis=1)
    dt = float(np.median(np.diff(t_ref)))
    max_step = 10 * dt if max_step is None else max_step
    s = float(offset)
    for _ in range(iterations):
        num = den = 0.0
        for yc, rc, dc in zip(y, y_ref, dref):
            tau = t - s
            r = yc - np.interp(tau, t_ref, rc)
            g = np.interp(tau, t_ref, dc)  # d r / d s
            num += float(np.dot(r, g))
            den += float(np.dot(g, g))
        if den <= 0:
            break
        step = -num / den
        s += float(np.clip(step, -max_step, max_step))
    return s


def estimate_offset(t: Any, y: Any, t_ref: Any, y_ref: Any, *,
                    bounds: tuple[float, float] = (-2.0, 2.0),
                    step: float | None = None) -> float:
    """The offset ``s`` (s) such that ``y(t) ~ y_ref(t - s)``: a record sampled at its own
    clock ``t`` against a reference on drive time ``t_ref``.

    Global search of the sum of squared differences on a grid of ``step`` (default half the
    record's sample interval) over ``bounds``, a parabola through the best three points, then
    :func:`refine_offset`. ``y_ref`` is held at its end values outside its range, so a record
    that starts before the drive aligns on the onset of motion.
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    t_ref = np.asarray(t_ref, dtype=np.float64)
    y_ref = np.asarray(y_ref, dtype=np.float64)
    if t.shape != y.shape or t_ref.shape != y_ref.shape or t.size < 3 or t_ref.size < 3:
        raise ValueError("estimate_offset: need matching 1-D (t, y) and (t_ref, y_ref) of "
                         "at least 3 samples")
    lo, hi = float(bounds[0]), float(bounds[1])
    if not hi > lo:
        raise ValueError(f"estimate_offset: bounds must be increasing, got {shown(bounds)}")
    if step is None:
        step = 0.5 * float(np.median(np.diff(t)))
    shifts = np.arange(lo, hi + 0.5 * step, step)
    sse = _sse_at(t, y, t_ref, y_ref, shifts)
    k = int(np.argmin(sse))
    best = float(shifts[k])
    if 0 < k < shifts.size - 1:
        a, b, c = sse[k - 1], sse[k], sse[k + 1]
        den = a - 2 * b + c
        if den > 0:
            best += 0.5 * step * (a - c) / den
    return refine_offset(t, y, t_ref, y_ref, best, max_step=step)
