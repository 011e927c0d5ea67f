"""``foldfin reproduce`` and ``foldfin animate``; wire them with ``register(app)``.

Both follow :mod:`foldfin.cli`'s conventions: bad input exits 2 with one ``error: ...`` line on
stderr, before anything is simulated; a failed run exits 1. The commands hold no physics: they
build configurations, call :mod:`foldfin.studies` / :mod:`foldfin.views.animate` and report.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Annotated, Any

import typer

from foldfin.cli import common
from foldfin.cli.options import (
    ConfigOption,
    DurationOption,
    FinOption,
    FrequencyOption,
    ModeOption,
    PresetOption,
    SetOption,
)
from foldfin.cli.workers import check_parallel
from foldfin.config.params import Config
from foldfin.config.presets import PRESETS, get_config
from foldfin.formats.paths import atomic_path
from foldfin.progress import Progress

__all__ = ["animate_command", "register", "register_animate", "register_reproduce",
           "reproduce_command"]

_DEFAULT = Config()


# --------------------------------------------------------------------------- reproduce

def reproduce_command(
    out: Annotated[Path, typer.Option(
        "--out", metavar="DIR", help="Write figures/, data/, report.md, report.html, ... here.")
    ] = Path("reproduce"),
    preset: Annotated[str, typer.Option(
        "--preset", metavar="NAME", help=f"Model preset: {', '.join(PRESETS)}.")] = "paper",
    workers: Annotated[int | None, typer.Option(
        "--workers", metavar="N", help="Parallel processes \\[default: every available core].")
    ] = None,
    quick: Annotated[bool, typer.Option(
        "--quick", help="A reduced plan (fins T2, T4; 0.5-1 Hz; a 2x2 ratio grid): every "
                        "figure and file, in a fraction of the time.")] = False,
    duration: Annotated[str | None, typer.Option(
        "--duration", metavar="S", help="Simulated time of each run, s \\[default: the "
                                        "preset's run.duration].")] = None,
) -> None:
    """Compute every figure and table of the paper's Sections 4.3-5.4 with the model.

    Writes each figure as PNG and SVG with the CSV behind it, every run (runs.csv), the
    comparison with the paper's numbers (comparison.csv) and a report in Markdown and in one
    self-contained HTML file.
    """
    from foldfin.parallel import default_workers
    from foldfin.studies import FULL, QUICK, check_plan, plan_points, reproduce

    started = time.perf_counter()
    if preset not in PRESETS:
        raise common.fail(f"--preset: unknown preset {preset!r}; known: {', '.join(PRESETS)}")
    check_parallel(workers)
    common.check_out(out)
    plan = QUICK if quick else FULL
    seconds: float | None = None
    try:
        if duration is not None:
            seconds = common.positive_number(duration, "--duration", "s")
        points = plan_points(plan, get_config(preset, plan.main_fin))
        # Every run and every retry, too short or too large, refused before any runs.
        check_plan(plan, preset, seconds, check=common.check_duration)
    except ValueError as exc:
        raise common.fail(str(exc)) from None
    n_workers = default_workers() if workers is None else workers

    bar = Progress("simulating", len(points))

    def on_done(done: int, total: int) -> None:
        bar.update(done, total=total,
                   description="drawing figures and the report" if done == total else None)

    common.claim_out(out, "reproduce")
    with common.writing_outputs():
        with bar:
            manifest = reproduce(out, preset=preset, plan=plan, workers=n_workers,
                                 duration=seconds, on_done=on_done,
                                 command="foldfin " + " ".join(sys.argv[1:]))

    from rich.console import Console

    console = Console()
    if not console.is_terminal:  # logs and pipes: wide enough for the table
        console = Console(width=200)
    console.print(comparison_table(manifest["comparisons"]))
    for name in ("report.html", "report.md", "comparison.csv", "runs.csv"):
        console.print(f"wrote {out / name}", highlight=False)
    console.print(f"wrote {out / 'figures'} ({2 * len(manifest['figures'])} files) and "
                  f"{out / 'data'}", highlight=False)
    timings = manifest["timings_s"]
    elapsed = time.perf_counter() - started
    console.print(
        f"reproduce: {manifest['n_runs']} runs and {len(manifest['figures'])} figures in "
        f"{elapsed:.1f} s on {n_workers} worker(s) (runs {timings.get('runs_s', 0):.1f} s, "
        f"figures {timings.get('figures_s', 0):.1f} s)", highlight=False)
    if manifest["n_failed"]:
        sys.stderr.write(f"warning: {manifest['n_failed']} run(s) gave no steady measurement; "
                         f"see the status column of {out / 'runs.csv'}\n")


def comparison_table(rows: list[dict[str, Any]]) -> Any:
    """The model-vs-paper table as rich renders it."""
    from rich.table import Table

    from foldfin.studies import format_rel

    table = Table(title="model vs paper", title_justify="left")
    for column, justify in (("quantity", "left"), ("source", "left"), ("paper", "left"),
                            ("model", "left"), ("rel. diff.", "right"), ("agrees", "center")):
        table.add_column(column, justify=justify)  # type: ignore[arg-type]
    for row in rows:
        rel = row.get("rel_diff")
        hi = row.get("rel_diff_hi")
        rel_text = format_rel((rel, hi) if hi is not None and rel is not None
                              else rel if isinstance(rel, float) else None)
        table.add_row(row["quantity"], row["source"], row["paper"], row["model"], rel_text,
                      row.get("agrees") or "—")
    return table


# --------------------------------------------------------------------------- animate

def _parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(part) for part in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"--size: expected WIDTHxHEIGHT, e.g. 640x480; got {text!r}") from None
    if not (64 <= w <= 4096 and 64 <= h <= 4096):
        raise ValueError(f"--size: width and height must be 64..4096, got {text!r}")
    return w, h


def _animation_options(out: Path, fps: int, speedup: str, size: str
                       ) -> tuple[float, int, int]:
    """``(speed-up, width, height)`` of the animation options; ValueError (or
    MP4Unavailable) names the option that cannot work."""
    from foldfin.views.animate import ffmpeg_exe

    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"--out: {out.name}: the animation must be a .gif or an .mp4")
    if out.is_dir():
        raise ValueError(f"--out: {out} is a directory")
    if out.is_symlink():
        raise ValueError(f"--out: {out} is a symbolic link; foldfin does not write through "
                         "links")
    if out.exists() and not out.is_file():
        raise ValueError(f"--out: {out} exists and is not a regular file")
    if not 1 <= fps <= 120:
        raise ValueError(f"--fps: must be 1..120, got {fps}")
    factor = common.positive_number(speedup, "--speedup")
    width, height = _parse_size(size)
    if suffix == ".mp4":
        if width % 2 or height % 2:
            raise ValueError(f"--size: an MP4 needs an even width and height, got {size}")
        ffmpeg_exe()
    return float(factor), width, height


def animate_command(
    out: Annotated[Path, typer.Option(
        "--out", metavar="FILE", help="run.gif or run.mp4 (MP4 needs imageio-ffmpeg).")],
    preset: PresetOption = None,
    fin: FinOption = None,
    mode: ModeOption = None,
    frequency: FrequencyOption = None,
    duration: DurationOption = None,
    config_file: ConfigOption = None,
    set_items: SetOption = None,
    fps: Annotated[int, typer.Option(
        "--fps", metavar="N", help="Frames per second of the animation.")] = 20,
    speedup: Annotated[str, typer.Option(
        "--speedup", metavar="X", help="Simulated seconds per second of animation.")] = "1",
    thrust_arrows: Annotated[bool, typer.Option(
        "--thrust-arrows", help="Draw each fin's thrust as an arrow.")] = False,
    size: Annotated[str, typer.Option(
        "--size", metavar="WxH", help="Frame size in pixels.")] = "640x480",
) -> None:
    """Animate a run seen from above: body, both fins with each panel's fold, the path,
    time and speed; a six-DOF run from the side too (depth, pitch). Writes a GIF, or an MP4
    where imageio-ffmpeg provides an ffmpeg."""
    from foldfin.views.animate import MP4Unavailable, check_animation

    try:
        factor, width, height = _animation_options(out, fps, speedup, size)
        config, used_preset, used_fin = common.config_from_options(
            config_file, preset, fin, mode, frequency, duration, set_items)
        # a still, too many frames or too much memory is refused before simulating
        check_animation(config.run.duration, fps, factor, width, height, out.suffix)
    except MP4Unavailable as exc:
        raise common.fail(f"--out: {out.name}: {exc}") from None
    except ValueError as exc:
        raise common.fail(str(exc)) from None
    except OSError as exc:
        raise common.fail(common.os_message(exc)) from None

    from rich.console import Console

    from foldfin.views.animate import animate

    console = Console()
    started = time.perf_counter()
    result = common.run_simulation(config, show_progress=True)
    failed = getattr(result, "status", "success") != "success"
    title = f"{used_preset} {used_fin} {config.drive.mode} {config.drive.frequency:g} Hz"
    if set_items or config_file is not None:
        title += " (custom)"
    try:
        with common.writing_outputs():
            out.parent.mkdir(parents=True, exist_ok=True)
            with atomic_path(out) as tmp:  # a temporary file, then a rename: never a partial one
                n = animate(result, tmp, fps=fps, speedup=float(factor), width=width,
                            height=height, thrust_arrows=thrust_arrows, title=title)
    except ValueError as exc:  # e.g. a run that failed before its first sample
        common.error(str(exc))
        raise typer.Exit(common.EXIT_FAILED) from None
    console.print(f"wrote {out} ({n} frames at {fps} fps, {float(factor):g}x, "
                  f"{time.perf_counter() - started:.1f} s)", highlight=False)
    if failed:
        common.error(f"run {getattr(result, 'status', 'failed')}: "
                     f"{getattr(result, 'message', '') or 'no message'}")
        raise typer.Exit(common.EXIT_FAILED)


# --------------------------------------------------------------------------- wiring

REPRODUCE_HELP = (
    "Compute every figure and table of the paper's Sections 4.3-5.4 with the model.\n\n"
    "Writes each figure as PNG and SVG with the CSV behind it, every run (runs.csv), the "
    "comparison with the paper's numbers (comparison.csv) and a report in Markdown and in "
    "one self-contained HTML file; prints the comparison and the time taken.")
ANIMATE_HELP = (
    "Animate a run seen from above: body, fins with each panel's fold, path, time, speed.\n\n"
    "Takes the options of simulate. Writes a GIF, or an MP4 where the Python package "
    "imageio-ffmpeg provides an ffmpeg.")


def register_reproduce(app: typer.Typer) -> None:
    """Add ``reproduce`` to ``app``."""
    app.command("reproduce", help=REPRODUCE_HELP)(reproduce_command)


def register_animate(app: typer.Typer) -> None:
    """Add ``animate`` to ``app``."""
    app.command("animate", help=ANIMATE_HELP)(animate_command)


def register(app: typer.Typer) -> None:
    """Add ``reproduce`` and ``animate`` to ``app`` (e.g. :data:`foldfin.cli.app`)."""
    register_reproduce(app)
    register_animate(app)
