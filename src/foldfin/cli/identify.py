"""``foldfin identify FIT.toml [--out DIR]`` and ``foldfin bench-table FOLDER``.

:func:`register` adds both commands to a typer app (``foldfin.cli.app``). Bad input (a record
or FIT.toml that fails validation, a missing file) exits with status 2 and one line
``error: FILE: column/key: problem`` on stderr, as the rest of the foldfin CLI does.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any

import typer

from foldfin.cli import common
from foldfin.cli.workers import check_parallel
from foldfin.formats.paths import PathError, write_text_atomic

__all__ = ["bench_table_command", "identify_command", "register"]

def identify_command(
    fit_file: Annotated[Path, typer.Argument(metavar="FIT.toml",
                                             help="The identification to run.")],
    out: Annotated[Path | None, typer.Option(
        "--out", metavar="DIR",
        help="Write fit.json, fitted.toml, table_I.md/.csv, report.md, report.html here.")
    ] = None,
    workers: Annotated[int | None, typer.Option(
        "--workers", metavar="N", help="Processes for the simulations (0: all cores) "
        "\\[default: the file's fit.workers, else all cores].")] = None,
    no_report: Annotated[bool, typer.Option("--no-report",
                                            help="Skip the Markdown/HTML report.")] = False,
    json_output: Annotated[bool, typer.Option(
        "--json", help="Print only one JSON object of the results on stdout.")] = False,
) -> None:
    """Fit the model to measurements: bench tests, drop test, then the fit stages.

    The pipeline of Section 4 of the paper, described by FIT.toml (docs/identification.md).
    """
    from foldfin.identification.pipeline import identify
    from foldfin.identification.spec import load_fit_spec

    common.check_out(out)
    check_parallel(workers, zero_is_all=True)
    with common.reading_input():
        spec = load_fit_spec(fit_file)
    from rich.console import Console

    console = Console(stderr=True)
    log = None if json_output else (lambda m: console.print(m, highlight=False))
    import warnings

    from foldfin.identification.fit_stats import IdentifiabilityWarning

    try:
        with warnings.catch_warnings():  # printed below, once, as "warning: ..." lines
            warnings.simplefilter("ignore", IdentifiabilityWarning)
            result = identify(spec, out, workers=workers, progress=not json_output,
                              report=not no_report, log=log)
    except ValueError as exc:
        raise common.fail(str(exc)) from None
    except OSError as exc:
        raise common.fail(common.os_message(exc)) from None
    if json_output:
        sys.stdout.write(json.dumps(result.to_dict(), allow_nan=False) + "\n")
        return
    _print_summary(result)
    if out is not None:
        Console().print(f"wrote {out}/fit.json, fitted.toml"
                        + ("" if no_report else ", report.md, report.html"), highlight=False)


def _print_summary(result: Any) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    for st in result.stages:
        table = Table(title=f"stage {st.stage}: {st.n_simulations} simulations, "
                            f"{st.wall_s:.1f} s", title_justify="left")
        for col in ("parameter", "value", "std. error", f"{int(100 * st.confidence)} % interval"):
            table.add_column(col, justify="left" if col == "parameter" else "right")
        for e in st.estimates:
            if e.frozen:
                table.add_row(e.label, f"{e.value:.6g}", "frozen", "")
            else:
                table.add_row(e.label, f"{e.value:.6g}", f"{e.se:.3g}",
                              f"[{e.ci[0]:.6g}, {e.ci[1]:.6g}]")
        console.print(table)
        for w in st.warnings:
            sys.stderr.write(f"warning: {' '.join(w.split())}\n")
    if result.drop_fit is not None:
        d = result.drop_fit
        console.print(f"drop test: C_D = {d.drag_coefficient:.5g} ± {d.drag_coefficient_se:.2g}",
                      highlight=False)


def bench_table_command(
    folder: Annotated[Path, typer.Argument(metavar="FOLDER",
                                           help="Folder of load-deflection and free-decay "
                                                "records (sidecars).")],
    out: Annotated[Path | None, typer.Option(
        "--out", metavar="DIR", help="Write table_I.md and table_I.csv here.")] = None,
    json_output: Annotated[bool, typer.Option(
        "--json", help="Print only one JSON array of the rows on stdout.")] = False,
) -> None:
    """Table I (k_f, k_b, b_f per fin type) from bench-test records (Sec. 4.2), and a bending
    panel's E t^3 / 12, E and loss factor from its tip and mid-chord records."""
    from foldfin.identification.bench import bench_table, table_csv, table_markdown
    from foldfin.identification.bending import (
        bending_csv,
        bending_markdown,
        bending_records,
        bending_table,
    )
    from foldfin.identification.record_load import load_records

    if not folder.exists():
        raise common.fail(f"{folder}: no such file or directory")
    common.check_out(out)
    with common.reading_input():
        records = load_records(folder, kinds=("load_deflection", "free_decay"))
        bending = bending_table(records)
        bent = {id(r) for r in bending_records(records)}
        joints = [r for r in records if id(r) not in bent]
        # names the folder when it holds no bench records
        rows = bench_table(joints, source=str(folder)) if joints or not bending else []
    if out is not None:
        try:
            common.claim_out(out, "bench-table")
            if rows:
                write_text_atomic(out / "table_I.md", table_markdown(rows))
                write_text_atomic(out / "table_I.csv", table_csv(rows))
            if bending:
                write_text_atomic(out / "bending.md", bending_markdown(bending))
                write_text_atomic(out / "bending.csv", bending_csv(bending))
        except PathError as exc:  # a link or a pipe that appeared since the check
            sys.stderr.write(f"error: cannot write outputs: {common.one_line(str(exc))}\n")
            raise typer.Exit(1) from None
        except OSError as exc:
            sys.stderr.write(f"error: cannot write outputs: {common.os_message(exc)}\n")
            raise typer.Exit(1) from None
    if json_output:
        data = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                 for k, v in r.to_dict().items()} for r in [*rows, *bending]]
        sys.stdout.write(json.dumps(data, allow_nan=False) + "\n")
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title="Table I: joint stiffness and damping (± one standard error)",
                  title_justify="left")
    for col in ("fin", "k_f (N m/rad)", "k_b (N m/rad)", "b_f (N m s/rad)", "zeta",
                "paper approx. bias"):
        table.add_column(col, justify="left" if col == "fin" else "right")

    def pm(v: float, s: float) -> str:
        if not math.isfinite(v):
            return "—"
        return f"{v:.4g} ± {s:.2g}" if math.isfinite(s) else f"{v:.4g}"

    for r in rows:
        table.add_row(r.fin, pm(r.k_soft, r.k_soft_se), pm(r.k_stiff, r.k_stiff_se),
                      pm(r.damping, r.damping_se),
                      f"{r.zeta:.4f}" if math.isfinite(r.zeta) else "—",
                      f"{100 * r.approximation_bias:+.2f} %"
                      if math.isfinite(r.approximation_bias) else "—")
    console = Console()
    if rows:
        console.print(table)
    for r in rows:
        for note in r.notes:
            console.print(f"{r.fin}: {note}", highlight=False)
    if bending:
        _print_bending(console, bending)
    if out is not None:
        names = (["table_I.md", "table_I.csv"] if rows else []) + \
            (["bending.md", "bending.csv"] if bending else [])
        console.print("wrote " + ", ".join(str(out / n) for n in names), highlight=False)


def _print_bending(console: Any, rows: Sequence[Any]) -> None:
    """The bending panels' table on the console (± one standard error)."""
    from rich.table import Table

    table = Table(title="Bending panels: E t^3 / 12, E, loss factor (± one standard error)",
                  title_justify="left")
    for col in ("fin", "E t^3/12 (N m)", "E (Pa)", "eta", "f_1 (Hz)", "E t^3 static / decay"):
        table.add_column(col, justify="left" if col == "fin" else "right")

    def pm(v: float, s: float) -> str:
        if not math.isfinite(v):
            return "—"
        return f"{v:.4g} ± {s:.2g}" if math.isfinite(s) else f"{v:.4g}"

    for r in rows:
        ratio = r.et3_static / r.et3_dynamic
        table.add_row(r.fin, pm(r.bending_stiffness, r.bending_stiffness_se),
                      pm(r.youngs_modulus, r.youngs_modulus_se),
                      pm(r.loss_factor, r.loss_factor_se), pm(r.natural_frequency_hz, math.nan),
                      f"{ratio:.4f}" if math.isfinite(ratio) else "—")
    console.print(table)
    for r in rows:
        for note in r.notes:
            console.print(f"{r.fin}: {note}", highlight=False)


def register(app: typer.Typer) -> None:
    """Add ``identify`` and ``bench-table`` to ``app``."""
    app.command("identify")(identify_command)
    app.command("bench-table")(bench_table_command)
