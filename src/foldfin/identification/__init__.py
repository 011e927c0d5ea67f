"""Identification: from raw tank and bench measurements to model coefficients with confidence.

The pipeline of Section 4 of the paper, module by module:

* :mod:`~foldfin.identification.records` -- the record formats (CSV/Parquet data plus a TOML
  sidecar), loaders that validate before anything is fitted, unit conversion, resampling and
  time-offset alignment;
* :mod:`~foldfin.identification.bench` -- joint stiffness from load-deflection tests, joint
  damping from free-decay traces, and the Table I builder (Sec. 4.2);
* :mod:`~foldfin.identification.body` -- the drop-test drag fit and the added masses of a
  prolate spheroid from Lamb's k-factors (Sec. 4.4);
* :mod:`~foldfin.identification.fit` -- parameters with bounds and frozen flags, staged fits of
  simulations to free-swimming records (global start + least squares, in parallel),
  confidence intervals, correlations and identifiability warnings (Secs. 4.4, 5.2);
* :mod:`~foldfin.identification.pipeline` -- ``FIT.toml``: the whole pipeline from one file;
* :mod:`~foldfin.identification.report` -- the validation report (Markdown and HTML);
* :mod:`~foldfin.identification.synthetic` -- the synthetic example tank dataset;
* ``foldfin identify`` and ``foldfin bench-table``: :mod:`foldfin.cli.identify`.

See ``docs/identification.md``.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "bench_table": "bench", "fit_free_decay": "bench", "fit_stiffness": "bench",
    "fit_drop_test": "body", "spheroid_added_mass": "body", "spheroid_k_factors": "body",
    "IdentifiabilityWarning": "fit", "Parameter": "fit", "fit_parameters": "fit",
    "Evaluator": "evaluate", "identify": "pipeline", "load_fit_spec": "pipeline",
    "Record": "record_format", "RecordError": "record_format", "estimate_offset": "align",
    "load_record": "record_load", "load_records": "record_load", "Objective": "swim",
    "SwimProblem": "swim", "group_experiments": "swim",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    """Import on first use, so that ``foldfin --version`` does not pay for numpy here."""
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
