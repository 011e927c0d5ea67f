"""A sweep's results as a tidy pandas table, as an xarray Dataset, and as CSV/Parquet/NetCDF.

Columns of the tidy table, in order: ``point`` (the point's index), one column per swept
key (named by the key, e.g. ``fin``, ``drive.frequency``), ``status``, ``message``, every
field of :class:`foldfin.metrics.Metrics` (units in ``metrics.METRIC_UNITS``), the fields of
:class:`foldfin.metrics.DepthMetrics` when a point runs the six-degree-of-freedom robot
(units in ``metrics.DEPTH_METRIC_UNITS``; NaN for a planar point), ``wall_s``
(seconds the run took) and ``attempts``. Missing values (a metric that could not be measured,
a turning metric in straight swimming) are NaN.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from foldfin.formats.paths import atomic_path, write_bytes_atomic, write_text_atomic
from foldfin.metrics import DEPTH_METRIC_UNITS, METRIC_UNITS
from foldfin.sweep.spec import Sweep
from foldfin.sweep.sqlite import DEPTH_COLUMNS
from foldfin.sweep.store import METRIC_COLUMNS
from foldfin.version import __version__

__all__ = ["EXPORT_FORMATS", "export", "read_table", "tidy_table", "to_xarray"]

EXPORT_FORMATS = {"csv": ".csv", "parquet": ".parquet", "netcdf": ".nc"}
"""Format name -> file suffix of :func:`export`."""

_INFO = ("wall_s", "attempts")


def tidy_table(sweep: Sweep, columns: list[str], rows: list[tuple[Any, ...]]) -> Any:
    """The tidy ``pandas.DataFrame`` of the store rows ``(columns, rows)``."""
    import numpy as np
    import pandas as pd

    raw = {name: [row[i] for row in rows] for i, name in enumerate(columns)}
    metric_names = [n for n in METRIC_COLUMNS if n not in ("status", "message")]
    if any(point.six_dof for point in sweep.points):  # a six-degree-of-freedom run's
        metric_names += list(DEPTH_COLUMNS)
    order = ["point", *sweep.keys, "status", "message", *metric_names, *_INFO]
    data: dict[str, Any] = {}
    for name in order:
        values = raw.get(name, [None] * len(rows))
        if name in ("point", "attempts") or METRIC_COLUMNS.get(name) == "INTEGER":
            # nullable only where a value is missing (a point whose run raised)
            data[name] = (pd.array(values, dtype="Int64") if None in values
                          else np.array(values, dtype=np.int64))
        elif name in ("status", "message"):
            data[name] = pd.Series(["" if v is None else str(v) for v in values])
        elif name in sweep.keys:
            data[name] = _typed(values)
        elif name == "wall_s" or {**METRIC_COLUMNS, **DEPTH_COLUMNS}.get(name) == "REAL":
            data[name] = np.array([np.nan if v is None else v for v in values],
                                  dtype=np.float64)
        else:
            data[name] = pd.Series(values)
    return pd.DataFrame(data, columns=order)


def _typed(values: list[Any]) -> Any:
    import numpy as np

    if values and all(isinstance(v, float) for v in values):
        return np.array(values, dtype=np.float64)
    if values and all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=np.int64)
    return np.array(values, dtype=object)


def to_xarray(sweep: Sweep, table: Any) -> Any:
    """The table as an ``xarray.Dataset``.

    A grid has one dimension per swept key (coordinates: the grid's values, in its order);
    a list of points has the dimension ``point``, with the swept keys as coordinates along
    it. Points not in the table are NaN (numbers) or ``""`` (status, message). Attributes
    hold the units, the definition and its hash.
    """
    import numpy as np
    import pandas as pd

    if sweep.grid is not None:
        dims = list(sweep.keys)
        shape = sweep.shape
        coords = {k: list(v) for k, v in sweep.grid.items()}
    else:
        dims, shape = ["point"], (len(sweep),)
        coords = {"point": np.arange(len(sweep))}
        coords.update({k: ("point", _typed([p.values[k] for p in sweep.points]))
                       for k in sweep.keys})
    xr = _xarray()
    index = table["point"].to_numpy(dtype=np.int64)
    variables = {}
    for name in table.columns:
        if name == "point" or name in sweep.keys:
            continue
        column = table[name]
        if not pd.api.types.is_numeric_dtype(column):
            values = np.full(shape, "", dtype=object)
            values.reshape(-1)[index] = ["" if v is None else str(v) for v in column]
        else:
            values = np.full(shape, np.nan)
            values.reshape(-1)[index] = column.to_numpy(dtype=np.float64, na_value=np.nan)
            if name in ("attempts",) or METRIC_COLUMNS.get(name) == "INTEGER":
                values = np.where(np.isnan(values), -1, values).astype(np.int64)
        units = {**METRIC_UNITS, **DEPTH_METRIC_UNITS}
        attrs = {"units": units.get(name, "s" if name == "wall_s" else "")}
        variables[name] = (dims, values, attrs)
    return xr.Dataset(variables, coords=coords, attrs={
        "title": f"foldfin sweep {sweep.name}",
        "definition_hash": sweep.definition_hash,
        "definition": json.dumps(sweep.to_dict()),
        "foldfin_version": __version__,
        "missing_integers": "-1 marks a point not in the table"})


def _xarray() -> Any:
    try:
        import xarray
    except ImportError:
        raise ImportError("the sweep's Dataset needs xarray: pip install xarray") from None
    return xarray


def export(sweep: Sweep, table: Any, directory: str | Path,
           formats: Sequence[str] = ("csv", "parquet", "netcdf"),
           stem: str = "results") -> list[Path]:
    """Write the table as ``stem.csv`` / ``stem.parquet`` and the Dataset as ``stem.nc``.

    CSV floats are written with ``repr`` precision; :func:`read_table` reads them back
    bitwise (with pandas < 3 pass ``float_precision="round_trip"`` to ``read_csv``).
    NetCDF uses the netCDF4 library when it is installed, else scipy (NetCDF 3).
    """
    unknown = [f for f in formats if f not in EXPORT_FORMATS]
    if unknown:
        raise ValueError(f"formats: unknown format {unknown[0]!r}; known: "
                         f"{', '.join(EXPORT_FORMATS)}")
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for fmt in formats:
        path = directory / f"{stem}{EXPORT_FORMATS[fmt]}"
        if fmt == "csv":  # each file: a temporary one, then a rename; never a partial file
            write_text_atomic(path, table.to_csv(index=False))
        elif fmt == "parquet":
            write_bytes_atomic(path, table.to_parquet(None, index=False))
        else:
            with atomic_path(path) as tmp:
                to_xarray(sweep, table).to_netcdf(tmp)
        written.append(path)
    return written


def read_table(path: str | Path) -> Any:
    """A table written by :func:`export` as CSV or Parquet, read back (bitwise for floats)."""
    import pandas as pd

    path = Path(path)
    if path.suffix == ".parquet":
        return pd.read_parquet(path)
    # pandas >= 3 parses floats exactly by default (and deprecates float_precision)
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    table = pd.read_csv(path, keep_default_na=False, na_values=[""], **exact)
    for name in ("status", "message"):
        if name in table:
            table[name] = table[name].astype(object).where(table[name].notna(), "")
    return table
