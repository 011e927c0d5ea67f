"""Every study of the paper's Sections 4.3-5.4, run with the model: ``foldfin reproduce``.

:func:`reproduce` plans the runs (:class:`Plan`), runs each distinct configuration once
(:func:`run_point`, in parallel through :func:`parallel_map`), gathers one row per run
(:func:`runs_table`), derives the table behind each figure (:func:`figure_tables`), compares
the model with the numbers the paper reports (:func:`compare`, data in
:mod:`foldfin.paper_values`) and writes figures (:mod:`foldfin.studies.figures`), CSVs and a
Markdown and a self-contained HTML report (:mod:`foldfin.studies.report`).

Runs are shared between figures: the T2 frequency sweeps serve Figs. 10-12 and 19-23, their
0.75 Hz runs are the transients of Figs. 13-18, and the 0.5 Hz straight T2 run is the
(eps_T, eps_P) = (1, 3) cell of Fig. 9. Nothing here holds physics: every number comes from
:func:`foldfin.simulation.simulate` and :func:`foldfin.metrics.performance.analyse`.
"""
from __future__ import annotations

import json
import platform
import sys
import time
from collections.abc import Callable, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from foldfin.config.files import dump_toml
from foldfin.formats.jsonable import jsonable
from foldfin.formats.paths import write_text_atomic
from foldfin.studies import report
from foldfin.studies.compare import Comparison, compare
from foldfin.studies.figures import FIGURES, render_all
from foldfin.studies.plan import FULL, STRAIGHT, Plan
from foldfin.studies.run import STORE_DIR, Study, run_study
from foldfin.studies.tables import FIGURE_IDS, TABLE_IDS, TABLE_STEMS, figure_tables
from foldfin.version import __version__


def expected_files(out: str | Path) -> list[Path]:
    """Every file :func:`reproduce` writes into ``out``."""
    out = Path(out)
    files = [out / name for name in ("report.md", "report.html", "comparison.csv", "runs.csv",
                                     "config.toml", "manifest.json")]
    for fig in FIGURE_IDS:
        stem = FIGURES[fig].stem
        files += [out / "figures" / f"{stem}.png", out / "figures" / f"{stem}.svg",
                  out / "data" / f"{stem}.csv"]
    files += [out / "data" / f"{TABLE_STEMS[t]}.csv" for t in TABLE_IDS]
    return files


def environment() -> dict[str, str]:
    """Versions of what produced a study."""
    import matplotlib
    import numba

    return {"foldfin": __version__, "python": platform.python_version(),
            "numpy": np.__version__, "numba": numba.__version__, "pandas": pd.__version__,
            "matplotlib": matplotlib.__version__, "platform": platform.platform()}


def reproduce(out: str | Path, *, preset: str = "paper", plan: Plan = FULL, workers: int = 1,
              duration: float | None = None,
              on_done: Callable[[int, int], None] | None = None,
              command: str | None = None) -> dict[str, Any]:
    """Run every study of ``plan`` and write figures, CSVs and reports into ``out``.

    The runs are kept in ``out/store/`` (SQLite sweep stores) as they finish: a reproduction
    killed at any moment and started again with the same plan, preset and duration resumes
    there and recomputes nothing; the numbers are bitwise those of an uninterrupted run.

    Returns the manifest (also written as ``manifest.json``): versions, plan, preset, timings,
    the files written and the comparisons.
    """
    start = time.perf_counter()
    out = Path(out)
    study = run_study(plan, preset, workers=workers, duration=duration, on_done=on_done,
                      store_dir=out / STORE_DIR)
    tables = figure_tables(study)
    comparisons = compare(study, tables)

    (out / "figures").mkdir(parents=True, exist_ok=True)
    (out / "data").mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    stems = render_all(tables, out, context=figure_context(study, comparisons),
                       workers=workers)
    study.timings["figures_s"] = time.perf_counter() - t0
    for table_id in TABLE_IDS:
        _write_csv(tables[table_id], out / "data" / f"{TABLE_STEMS[table_id]}.csv")
    _write_csv(study.runs, out / "runs.csv")
    _write_csv(pd.DataFrame([c.to_row() for c in comparisons]), out / "comparison.csv")
    dump_toml(study.base, out / "config.toml", preset=preset, fin=plan.main_fin,
              header=(f"foldfin {__version__}: base configuration of `foldfin reproduce` "
                      f"(preset {preset}, fin {plan.main_fin}); each run overrides drive.mode, "
                      "drive.frequency, drive.eps_t, drive.eps_p and the fin type"))

    manifest = {
        "foldfin_version": __version__, "created": datetime.now(UTC).isoformat(
            timespec="seconds"), "command": command or " ".join(sys.argv),
        "preset": preset, "plan": plan.to_dict(), "workers": workers,
        "n_runs": int(len(study.runs) + len(study.panels)),
        "n_failed": sum(int((frame["status"] != "ok").sum())
                        for frame in (study.runs, study.panels) if len(frame)),
        "environment": environment(), "figures": stems,
        "timings_s": {}, "comparisons": [c.to_row() for c in comparisons],
    }
    study.timings["total_s"] = time.perf_counter() - start
    manifest["timings_s"] = {k: round(v, 3) for k, v in study.timings.items()}
    report.write_reports(out, study=study, tables=tables, comparisons=comparisons,
                         manifest=manifest, stems=stems)
    study.timings["total_s"] = time.perf_counter() - start
    manifest["timings_s"] = {k: round(v, 3) for k, v in study.timings.items()}
    written = jsonable({k: v for k, v in manifest.items() if k != "study"})
    write_text_atomic(out / "manifest.json", json.dumps(written, indent=2) + "\n")
    manifest["study"] = study
    return manifest


def figure_context(study: Study, comparisons: Sequence[Comparison]) -> dict[str, Any]:
    """Labels and model numbers the figures print (plain, picklable data)."""
    runs = study.runs
    base = study.base.drive
    plan = study.plan
    notes: dict[str, float] = {}
    for kind, mode in (("straight", STRAIGHT), ("turning", plan.turn_mode)):
        row = runs[(runs["fin"] == plan.main_fin) & (runs["mode"] == mode)
                   & (runs["frequency_hz"] == plan.transient_frequency)
                   & (runs["eps_t"] == base.eps_t) & (runs["eps_p"] == base.eps_p)]
        if len(row):
            notes[f"{kind}_mean_speed"] = float(row["mean_speed_m_s"].iloc[0])
            notes[f"{kind}_steady_from"] = float(row["steady_from_s"].iloc[0])
    return {"preset": study.preset, "body_length": study.body_length,
            "version": __version__, "main_fin": plan.main_fin, "fins": list(plan.fins),
            "transient_frequency": plan.transient_frequency, "turn_mode": plan.turn_mode,
            "eps_frequency": plan.eps_frequency, "default_eps": (base.eps_t, base.eps_p),
            "notes": notes}


def _write_csv(frame: pd.DataFrame, path: Path) -> None:
    frame.to_csv(path, index=False, float_format="%.10g")

