"""The record loader: a sidecar and its data file read, checked and converted to SI.

:func:`load_record` reads one record (its sidecar, or its data file beside it) in the format
of :mod:`~foldfin.identification.record_format`: the data table, its columns against the
sidecar's, the time axis against the declared rate, NaN gaps, the unit conversion, the angle
offsets, the clock's alignment and a plausibility check; :func:`load_records` collects the
records of folders, globs and lists of files.

Every loader validates before returning and raises
:class:`~foldfin.identification.record_format.RecordError` (a ValueError) with one line naming
the file, the column and the problem.
"""

from __future__ import annotations

import glob
import math
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.formats.paths import PathError, regular_input
from foldfin.formats.schema import SchemaError, validate
from foldfin.formats.text import shown
from foldfin.identification.align import warn_time_zero_assumed
from foldfin.identification.record_format import (
    ANGLE_COUNTS_PER_REV,
    KINDS,
    SI_UNITS,
    SIDECAR,
    SWIM_KINDS,
    UNIT_FACTORS,
    Conditions,
    KindSpec,
    Record,
    RecordError,
    convert,
    read_sidecar,
)

__all__ = [
    "DATA_SUFFIXES",
    "PLAUSIBLE",
    "ImplausibleRecordWarning",
    "UnpairedDataWarning",
    "load_record",
    "load_records",
]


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
        if unit not in UNIT_FACTORS[quantity]:
            raise _fail(sc_path, f"columns.{shown(col, quoted=False)}",
                        f"unknown unit {shown(unit)} for {'an' if quantity[0] in 'aeiou' else 'a'} "
                        f"{quantity}; known: "
                        f"{', '.join(repr(u) for u in UNIT_FACTORS[quantity])}")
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
    return Conditions.from_table(raw)



class ImplausibleRecordWarning(UserWarning):
    """A record's values are legal but implausible for a tank experiment: most likely a wrong
    unit in the sidecar (millimetres declared as metres, degrees as radians, a wrong rate)."""


PLAUSIBLE = {"length": (20.0, 10.0, "m"), "angle": (4 * math.pi, 1e3, "rad")}
"""Quantity -> (largest span of values, largest rate of change per second, SI unit) that a
tank record can have: a body a tank's length across at most 10 m/s; a hinge or panel angle
within two turns at most 1000 rad/s. The camera's heading has no span (it accumulates
turns); its rate is bounded by :data:`HEADING_RATE_MAX`."""

TILT_KINDS = ("imu",)
"""Kinds whose angles are tilts of a panel from level: within a half-turn, |angle| <= pi."""
HINGE_KINDS = ("encoder",)
"""Kinds whose angles are a fin's hinge: it swings within one turn, a span <= 2 pi (the
example tank's widest is 4.9 rad); a wider span is a wrong ``counts_per_rev`` or unit."""
HEADING_RATE_MAX = 20.0
"""The fastest a body turns in a tank, rad/s (three turns a second; the example tank's
tracked heading, with its noise, turns at up to 3.5 rad/s): a faster heading is degrees
declared as radians or a wrong time."""
MIN_SAMPLES_PER_STROKE = 2.0
"""Fewer samples per stroke (``sample_rate_hz / frequency_hz``) than Nyquist's two cannot
hold the stroke: a time in ms declared as s, or a wrong rate."""
LONGEST_ARM_M = 1.0
"""The longest lever arm of a joint test, m: the robot's body is 0.4 m long; an arm of more
than a metre is a length in mm or cm declared as m."""
GRAVITY_BAND = (9.7, 9.9)
"""Gravity on the Earth's surface, m/s^2 (9.78 at the equator to 9.83 at the poles)."""

_ALLOW_IMPLAUSIBLE_HINT = "set allow_implausible = true in the sidecar to silence this"


def _implausible(sc_path: Path, where: str, problem: str) -> None:
    warnings.warn(f"{sc_path}: {where}: implausible for a tank: {problem} "
                  f"{_ALLOW_IMPLAUSIBLE_HINT}", ImplausibleRecordWarning, stacklevel=4)


def _check_plausible_conditions(conditions: Conditions, time_si: np.ndarray | None,
                                rate: float | None, kind: str, sc_path: Path,
                                timing: bool) -> None:
    """Warn where the conditions or the record's timing contradict what the tool knows: the
    stroke (``frequency_hz``) against the sampling and the duration (when ``timing``), the
    lever arm against the body's size, gravity."""
    f = conditions.frequency_hz
    if (timing and f is not None and kind in SWIM_KINDS and time_si is not None
            and time_si.size > 1):
        if rate is not None and rate / f < MIN_SAMPLES_PER_STROKE:
            _implausible(sc_path, "sample_rate_hz",
                         f"{rate:.6g} Hz is {rate / f:.3g} samples per stroke at "
                         f"frequency_hz = {f:g} (fewer than {MIN_SAMPLES_PER_STROKE:g}); are "
                         "the time's unit and frequency_hz right?")
        duration = float(time_si[-1] - time_si[0])
        if duration < 1.0 / f:
            _implausible(sc_path, "time",
                         f"the record lasts {duration:.6g} s, less than one stroke "
                         f"({1.0 / f:.6g} s at frequency_hz = {f:g}); is the time's unit right?")
    arm = conditions.extra.get("lever_arm_m")
    if arm is not None and arm > LONGEST_ARM_M:
        _implausible(sc_path, "conditions.lever_arm_m",
                     f"{shown(arm)} m is longer than {LONGEST_ARM_M:g} m; is it in mm or cm?")
    g = conditions.extra.get("gravity_m_s2")
    if g is not None and not GRAVITY_BAND[0] <= g <= GRAVITY_BAND[1]:
        _implausible(sc_path, "conditions.gravity_m_s2",
                     f"{shown(g)} m/s^2 is outside [{GRAVITY_BAND[0]:g}, {GRAVITY_BAND[1]:g}]; "
                     "is its unit right?")


def _check_plausible(channels: Mapping[str, np.ndarray], time_si: np.ndarray | None,
                     specs: Mapping[str, tuple[str, str]], spec: KindSpec, kind: str,
                     sc_path: Path) -> bool:
    """Warn (one line, :class:`ImplausibleRecordWarning`) where a channel's span or rate of
    change cannot come from a tank (the sign of a wrong unit), where a channel is constant
    (no sensor behind it), and where a tilt exceeds a half-turn (degrees declared as
    radians); whether it warned."""
    warned = False
    for col, (channel, unit) in specs.items():
        if channel not in channels:
            continue
        quantity = spec.channels[channel]
        x = channels[channel]
        if quantity != "flag" and x.size > 1 and float(np.max(x)) == float(np.min(x)):
            warned = True
            _implausible(sc_path, f"column {shown(col)}",
                         f"every value is {float(x[0]):.6g} {SI_UNITS[quantity]}: a constant "
                         "channel holds nothing to fit; is the sensor connected, the column "
                         "the right one?")
            continue
        if quantity == "angle" and kind in TILT_KINDS and x.size:
            peak = float(np.max(np.abs(x)))
            if peak > math.pi:
                warned = True
                _implausible(sc_path, f"column {shown(col)}",
                             f"a tilt of {peak:.6g} rad, beyond a half-turn from level; is "
                             f"its unit {shown(unit)} right (degrees declared as rad?)")
                continue
        if quantity == "angle" and kind in HINGE_KINDS and x.size:
            span = float(np.max(x) - np.min(x))
            if span > 2 * math.pi:
                warned = True
                _implausible(sc_path, f"column {shown(col)}",
                             f"the hinge swings over {span:.6g} rad, more than a turn; are "
                             f"its unit {shown(unit)} and sensor_settings.counts_per_rev right?")
                continue
        if channel == "heading":
            if time_si is not None and x.size > 1:
                turn = float(np.max(np.abs(np.diff(x)) / np.diff(time_si)))
                if turn > HEADING_RATE_MAX:
                    warned = True
                    _implausible(sc_path, f"column {shown(col)}",
                                 f"the body turns at up to {turn:.6g} rad/s (more than "
                                 f"{HEADING_RATE_MAX:g} rad/s); is its unit {shown(unit)} "
                                 "(or the time's) right?")
            continue
        if quantity not in PLAUSIBLE:
            continue
        span_max, rate_max, si = PLAUSIBLE[quantity]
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
            warned = True
            warnings.warn(f"{sc_path}: column {shown(col)}: {problem}, implausible for a tank; "
                          f"is its unit {shown(unit)} (or the time's) right? "
                          f"{_ALLOW_IMPLAUSIBLE_HINT}",
                          ImplausibleRecordWarning, stacklevel=3)
    return warned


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
        if align == "none" and kind in SWIM_KINDS:
            warn_time_zero_assumed(sc_path, stacklevel=4)
    if align == "offset" and offset is None:
        raise _fail(sc_path, "time.offset_s", "missing; align = 'offset' needs it: add "
                    "[time] offset_s = the drive start on the record's clock, s")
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
    if (kind == "load_deflection" and "angle" in channels and "force" in channels
            and "torque" not in channels):
        arm = conditions.extra.get("lever_arm_m")
        if arm is None:
            raise _fail(sc_path, "conditions.lever_arm_m",
                        "missing; a force column needs the lever arm to give a torque")

    if not sidecar.get("allow_implausible", False):
        # one slip of the time's unit is said once: by a channel, else by the stroke
        warned = _check_plausible(channels, time_si, specs, spec, kind, sc_path)
        _check_plausible_conditions(conditions, time_si, rate, kind, sc_path, not warned)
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
                  sample_rate_hz=None if rate is None else float(rate), sidecar=sidecar,
                  align_assumed=("align" not in time_table and align == "none"
                                 and kind in SWIM_KINDS))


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

