"""A typed, labelled simulation result.

A :class:`Result` holds the sampled time axis of one run, one 1-D array per named channel
(time-major, all the same length as the time axis), the SI unit of every channel, the run's
outcome (``status``/``message``), solver statistics, the :class:`foldfin.config.params.Config` that
produced it and free-form metadata.

The standard channels, their units and meanings are listed in :data:`CHANNELS` (in the order in
which they are stored). A result may carry a subset of them (e.g. a synthetic or experimental
record) and extra channels of its own, provided each extra channel is given a unit.

Storage formats:

* :meth:`Result.save` / :meth:`Result.load`: a directory with ``timeseries.parquet`` (time and
  every channel as float64 columns; lossless) and ``result.json`` (status, message, stats,
  units, meta and the full configuration). The round trip is bitwise exact for the arrays.
* :meth:`Result.to_csv`: a plain CSV whose header names carry the unit, ``v_x [m/s]``.
* :meth:`Result.to_parquet`: one parquet file with the units, status and message in the schema
  metadata (key ``foldfin``) and each column's unit in its field metadata (key ``unit``).
* :meth:`Result.to_pandas`, :meth:`Result.to_xarray` (needs the optional package ``xarray``).

JSON written here is strict: non-finite floats in ``stats`` or ``meta`` are stored as ``null``.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.config.params import Config
from foldfin.formats.jsonable import jsonable
from foldfin.formats.paths import write_bytes_atomic, write_text_atomic
from foldfin.model.layout import RECORDED, STANDARD

__all__ = ["CHANNELS", "STATUSES", "TIME_UNIT", "Result"]

CHANNELS: dict[str, tuple[str, str]] = {
    slot.name: (slot.unit, slot.meaning) for slot in RECORDED if slot.kind == STANDARD}
"""Standard channels: name -> (SI unit, description), in storage order; the standard slots of
:data:`foldfin.model.layout.RECORDED` (the model's table of state and output slots)."""

TIME_UNIT = "s"
"""Unit of :attr:`Result.time`."""

STATUSES = ("success", "failed")
"""Allowed values of :attr:`Result.status`."""

_PARQUET_FILE = "timeseries.parquet"
_JSON_FILE = "result.json"
_FORMAT = "foldfin.result"
_FORMAT_VERSION = 1
_TIME_COLUMN = "t"


class Result:
    """Sampled time series of one run, with units, outcome, statistics and configuration.

    Parameters
    ----------
    time:
        Sample times, s; 1-D and strictly increasing (may be empty for a run that failed at
        once).
    channels:
        Mapping name -> 1-D array with one value per sample. Stored as float64 copies, standard
        channels first in :data:`CHANNELS` order, then any extra channels in the given order.
    units:
        Optional name -> unit overrides; standard channels default to their unit in
        :data:`CHANNELS`, extra channels must be given one here.
    status:
        ``"success"`` or ``"failed"``.
    message:
        Human-readable outcome (e.g. why the solver stopped).
    stats:
        Solver statistics (e.g. ``n_steps``, ``n_rejected``, ``n_rhs``, ``wall_s``).
    config:
        The :class:`~foldfin.config.params.Config` of the run (a nested dict is accepted and
        converted with :meth:`Config.from_dict`); defaults to ``Config()``.
    meta:
        Free-form metadata (version, preset name, ...); must be JSON-serialisable to be saved.

    Raises
    ------
    ValueError
        If the time axis is not 1-D or not strictly increasing, a channel is not 1-D or its
        length differs from the time axis (the message names the channel), an extra channel
        has no unit, or ``status`` is not one of :data:`STATUSES`.
    TypeError
        If ``config`` is neither a Config nor a mapping, or a unit is not a string.
    """

    def __init__(self, time: Any, channels: Mapping[str, Any], *,
                 units: Mapping[str, str] | None = None, status: str = "success",
                 message: str = "", stats: Mapping[str, Any] | None = None,
                 config: Config | Mapping[str, Any] | None = None,
                 meta: Mapping[str, Any] | None = None) -> None:
        t = np.array(time, dtype=np.float64)
        if t.ndim != 1:
            raise ValueError(f"time: expected a 1-D array, got shape {t.shape}")
        if t.size > 1:
            steps = np.diff(t)
            if not np.all(steps > 0):  # also catches NaN
                bad = int(np.argmin(np.where(np.isnan(steps), -np.inf, steps)))
                raise ValueError(f"time: must be strictly increasing; t[{bad}] = {t[bad]!r} "
                                 f"is followed by t[{bad + 1}] = {t[bad + 1]!r}")
        if status not in STATUSES:
            raise ValueError(f"status: must be one of {', '.join(STATUSES)}; got {status!r}")
        units = dict(units or {})
        for name in units:
            if name not in channels:
                raise ValueError(f"units: {name!r} is not a channel of this result")

        standard = [name for name in CHANNELS if name in channels]
        extra = [name for name in channels if name not in CHANNELS]
        self.time: np.ndarray = t
        self.channels: dict[str, np.ndarray] = {}
        self.units: dict[str, str] = {}
        for name in standard + extra:
            if not isinstance(name, str) or not name:
                raise ValueError(f"channel names must be non-empty strings; got {name!r}")
            values = np.array(channels[name], dtype=np.float64)
            if values.ndim != 1:
                raise ValueError(f"channel {name!r}: expected a 1-D array, got shape "
                                 f"{values.shape}")
            if values.shape[0] != t.shape[0]:
                raise ValueError(f"channel {name!r}: has {values.shape[0]} samples but time "
                                 f"has {t.shape[0]}")
            if name in units:
                unit = units[name]
            elif name in CHANNELS:
                unit = CHANNELS[name][0]
            else:
                raise ValueError(f"channel {name!r}: not a standard channel, so its unit must "
                                 f"be given in units=")
            if not isinstance(unit, str):
                raise TypeError(f"units[{name!r}]: expected a string, got {unit!r}")
            self.channels[name] = values
            self.units[name] = unit

        self.status: str = status
        self.message: str = str(message)
        self.stats: dict[str, Any] = dict(stats or {})
        if config is None:
            config = Config()
        elif isinstance(config, Mapping):
            config = Config.from_dict(dict(config))
        elif not isinstance(config, Config):
            raise TypeError(f"config: expected a foldfin.config.params.Config, got "
                             f"{type(config).__name__}")
        self.config: Config = config
        self.meta: dict[str, Any] = dict(meta or {})

    # ------------------------------------------------------------------ access
    @property
    def names(self) -> list[str]:
        """Channel names in storage order."""
        return list(self.channels)

    @property
    def ok(self) -> bool:
        """True when the run succeeded (``status == "success"``)."""
        return self.status == "success"

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.channels[name]
        except KeyError:
            raise KeyError(f"unknown channel {name!r}; known channels: "
                           f"{', '.join(self.channels) or '(none)'}") from None

    def __contains__(self, name: object) -> bool:
        return name in self.channels

    def __iter__(self) -> Iterator[str]:
        """Iterate over channel names (like a mapping)."""
        return iter(self.channels)

    def __len__(self) -> int:
        """Number of samples."""
        return int(self.time.shape[0])

    def __repr__(self) -> str:
        span = (f"t=[{self.time[0]:.6g}, {self.time[-1]:.6g}] s" if len(self)
                else "t=[] s")
        text = (f"Result(status={self.status!r}, n={len(self)}, {span}, "
                f"{len(self.channels)} channels, mode={self.config.drive.mode!r}")
        if self.message:
            short = self.message if len(self.message) <= 60 else self.message[:57] + "..."
            text += f", message={short!r}"
        return text + ")"

    # ----------------------------------------------------------- conversions
    def to_pandas(self):
        """DataFrame indexed by time (index name ``"t"``, s), one float64 column per channel.

        ``df.attrs["units"]`` maps each column to its unit; ``df.attrs["time_unit"]`` is
        ``"s"``; ``df.attrs["status"]`` and ``df.attrs["message"]`` carry the outcome.
        """
        import pandas as pd

        index = pd.Index(self.time.copy(), name=_TIME_COLUMN)
        df = pd.DataFrame({name: values.copy() for name, values in self.channels.items()},
                          index=index, columns=list(self.channels))
        df.attrs["units"] = dict(self.units)
        df.attrs["time_unit"] = TIME_UNIT
        df.attrs["status"] = self.status
        df.attrs["message"] = self.message
        return df

    def _column_labels(self) -> list[str]:
        return [f"{_TIME_COLUMN} [{TIME_UNIT}]"] + [f"{name} [{self.units[name]}]"
                                                    for name in self.channels]

    def to_csv(self, path: str | Path) -> Path:
        """Write a CSV with a header row ``t [s], X [m], ..., v_x [m/s], ...``.

        Floats are written with the shortest representation that round-trips (Python's
        ``repr``), so a round-trip float parser recovers them exactly (pandas >= 3 by default;
        older pandas with ``read_csv(..., float_precision="round_trip")``).
        Returns the path written.
        """
        import pandas as pd

        path = Path(path)
        data = np.column_stack([self.time, *self.channels.values()]) if len(self.channels) \
            else self.time[:, None]
        text = pd.DataFrame(data, columns=self._column_labels()).to_csv(index=False)
        write_text_atomic(path, text)  # temporary file, then rename: never a partial file
        return path

    def _arrow_table(self):
        import pyarrow as pa

        fields = [pa.field(_TIME_COLUMN, pa.float64(), nullable=False,
                           metadata={"unit": TIME_UNIT})]
        arrays = [pa.array(self.time, type=pa.float64())]
        for name, values in self.channels.items():
            fields.append(pa.field(name, pa.float64(), metadata={"unit": self.units[name]}))
            arrays.append(pa.array(values, type=pa.float64()))
        header = {"format": _FORMAT, "format_version": _FORMAT_VERSION, "units": self.units,
                  "time_unit": TIME_UNIT, "status": self.status, "message": self.message}
        schema = pa.schema(fields, metadata={"foldfin": json.dumps(header)})
        return pa.Table.from_arrays(arrays, schema=schema)

    def to_parquet(self, path: str | Path) -> Path:
        """Write one parquet file: column ``t`` then one float64 column per channel.

        The schema metadata key ``foldfin`` holds JSON with ``units``, ``time_unit``,
        ``status`` and ``message``; each field's metadata holds its ``unit``. Returns the path.
        """
        import pyarrow as pa
        import pyarrow.parquet as pq

        path = Path(path)
        sink = pa.BufferOutputStream()
        pq.write_table(self._arrow_table(), sink)
        write_bytes_atomic(path, sink.getvalue().to_pybytes())  # temporary file, then rename
        return path

    def to_xarray(self):
        """An ``xarray.Dataset`` with coordinate ``t`` and one variable per channel.

        Each variable's ``attrs`` hold ``units`` and ``description``; the dataset's ``attrs``
        hold ``status`` and ``message``. Needs the optional package ``xarray``.
        """
        try:
            import xarray as xr
        except ImportError as exc:
            raise ImportError("Result.to_xarray() needs the optional package 'xarray', which "
                              "is not installed; install it with `pip install xarray`, or use "
                              "Result.to_pandas()") from exc
        data_vars = {}
        for name, values in self.channels.items():
            attrs = {"units": self.units[name]}
            if name in CHANNELS:
                attrs["description"] = CHANNELS[name][1]
            data_vars[name] = ((_TIME_COLUMN,), values.copy(), attrs)
        coords = {_TIME_COLUMN: ((_TIME_COLUMN,), self.time.copy(), {"units": TIME_UNIT})}
        return xr.Dataset(data_vars, coords=coords,
                          attrs={"status": self.status, "message": self.message})

    # ------------------------------------------------------------ persistence
    def save(self, directory: str | Path) -> Path:
        """Write ``timeseries.parquet`` and ``result.json`` into ``directory`` (created).

        ``result.json`` holds ``status``, ``message``, ``stats``, ``units``, ``meta``, the
        channel order and the full configuration (``config.to_dict()``). Returns the directory.
        """
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        self.to_parquet(directory / _PARQUET_FILE)
        document = {
            "format": _FORMAT,
            "format_version": _FORMAT_VERSION,
            "status": self.status,
            "message": self.message,
            "n_samples": len(self),
            "channels": self.names,
            "units": self.units,
            "time_unit": TIME_UNIT,
            "stats": jsonable(self.stats),
            "meta": jsonable(self.meta),
            "config": jsonable(self.config.to_dict()),
        }
        text = json.dumps(document, indent=2, allow_nan=False)
        write_text_atomic(directory / _JSON_FILE, text + "\n")
        return directory

    @classmethod
    def load(cls, directory: str | Path) -> Result:
        """Read a result written by :meth:`save`; arrays come back bitwise equal.

        Raises
        ------
        FileNotFoundError
            If either file is missing.
        ValueError
            If the files are not a foldfin result or disagree with each other.
        """
        import pyarrow.parquet as pq

        directory = Path(directory)
        json_path, parquet_path = directory / _JSON_FILE, directory / _PARQUET_FILE
        for path in (json_path, parquet_path):
            if not path.is_file():
                raise FileNotFoundError(f"{path}: not found; expected a directory written by "
                                        f"Result.save()")
        document = json.loads(json_path.read_text(encoding="utf-8"))
        if document.get("format") != _FORMAT:
            raise ValueError(f"{json_path}: not a foldfin result (format "
                             f"{document.get('format')!r})")
        if document.get("format_version", 0) > _FORMAT_VERSION:
            raise ValueError(f"{json_path}: format version {document['format_version']} is "
                             f"newer than this foldfin reads ({_FORMAT_VERSION})")
        table = pq.read_table(parquet_path)
        columns = table.column_names
        if not columns or columns[0] != _TIME_COLUMN:
            raise ValueError(f"{parquet_path}: expected the first column to be "
                             f"{_TIME_COLUMN!r}, got {columns[:1]}")
        names = document.get("channels", columns[1:])
        if list(names) != columns[1:]:
            raise ValueError(f"{directory}: the channels in {_JSON_FILE} ({names}) differ from "
                             f"the columns of {_PARQUET_FILE} ({columns[1:]})")

        def column(name: str) -> np.ndarray:
            return table.column(name).to_numpy().astype(np.float64, copy=False)

        return cls(column(_TIME_COLUMN), {name: column(name) for name in names},
                   units=document.get("units", {}), status=document["status"],
                   message=document.get("message", ""), stats=document.get("stats", {}),
                   config=Config.from_dict(document.get("config", {})),
                   meta=document.get("meta", {}))
