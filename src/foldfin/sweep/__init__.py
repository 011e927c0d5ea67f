"""Declarative sweeps: run a grid or a list of configurations, resumably, in parallel.

The public API in one place (``docs/sweeps.md`` has the file format and the store schema)::

    from foldfin.sweep import Sweep, run_sweep

    sweep = Sweep(grid={"fin": ["T1", "T2", "T3", "T4"],
                        "drive.frequency": [0.5, 0.75, 1.0, 1.25]},
                  fixed={"drive.mode": "straight", "run.duration": 20.0})
    result = run_sweep(sweep, "out/sweep.sqlite")     # resumes if the store exists
    result.table                                      # tidy pandas.DataFrame
    result.to_xarray()                                # dims: fin, drive.frequency
    result.export("out")                              # results.csv/.parquet/.nc

    run_sweep("study.toml", "out/study.sqlite", workers=2, retry_failed=True)
    run_sweep(sweep, "out/sweep.sqlite", scheduler="tcp://host:8786")   # on Dask
    load_results("out/sweep.sqlite").table            # read a store, run nothing

* :class:`Sweep` (:mod:`foldfin.sweep.spec`): the definition, validated as a whole.
* :func:`run_sweep`, :class:`SweepResult`, :func:`load_results` (:mod:`foldfin.sweep.run`):
  running, on local processes (:mod:`foldfin.sweep.task`: :func:`run_point`, the task of
  one point) or on Dask (:mod:`foldfin.sweep.dask_run`).
* :class:`SweepStore` (:mod:`foldfin.sweep.store`): the SQLite store and why SQLite.
* :func:`tidy_table`, :func:`to_xarray`, :func:`export`, :func:`read_table`
  (:mod:`foldfin.sweep.table`).
* ``foldfin sweep``: :mod:`foldfin.cli.sweep`.
"""

from __future__ import annotations

from foldfin.parallel.pool import default_workers
from foldfin.sweep.run import SweepResult, load_results, run_sweep
from foldfin.sweep.spec import PSEUDO_KEYS, Point, Sweep, canonical_json
from foldfin.sweep.store import SweepStore, read_definition
from foldfin.sweep.table import export, read_table, tidy_table, to_xarray
from foldfin.sweep.task import run_point

__all__ = ["PSEUDO_KEYS", "Point", "Sweep", "SweepResult", "SweepStore", "canonical_json",
           "default_workers", "export", "load_results", "read_definition", "read_table",
           "run_point", "run_sweep", "tidy_table", "to_xarray"]
