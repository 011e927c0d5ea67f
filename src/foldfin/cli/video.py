"""``foldfin track``, ``foldfin track-panel``, ``foldfin render-swim``, ``foldfin render-panel``.

From camera to records (docs/video.md): ``track`` turns an overhead video of the robot into
the camera record ``foldfin identify`` reads, ``track-panel`` a side view of a bench panel
into the free-decay or load-deflection record ``foldfin bench-table`` reads; the two
``render-*`` commands film synthetic videos of the example tank's robot and bench, with their
truth, to try them on. Bad input (a missing or unreadable video, a sidecar that fails
validation, points that give no homography, a marker or LED never found, OpenCV missing)
exits with status 2 and one line ``error: ...``, before anything is written.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer

from foldfin.cli import common

__all__ = ["register", "render_panel_command", "render_swim_command", "track_command",
           "track_panel_command"]

_VIDEO = Annotated[Path, typer.Argument(metavar="VIDEO", help="The video file (any format "
                                                              "OpenCV reads).")]
_OUT = Annotated[Path, typer.Option("--out", metavar="DIR", help="Output folder.")]
_SIDECAR = Annotated[Path | None, typer.Option(
    "--sidecar", metavar="VIDEO.toml",
    help="The video's sidecar \\[default: the video's name with .toml].")]


def _require_opencv() -> None:
    """Exit 2 with one line naming the extra ``[video]`` when OpenCV is missing."""
    from foldfin.video.opencv import VideoUnavailable, cv2

    try:
        cv2()
    except VideoUnavailable as exc:
        raise common.fail(str(exc)) from None


def _progress(label: str, total: int, quiet: bool) -> Any:
    from foldfin.progress import Progress

    return Progress(label, total=max(total, 1), enabled=not quiet, rate="frames/s")


def _open_input(video: Path, out: Path, sidecar: Path | None,
                load: Callable[[Path], Any]) -> tuple[Any, Any]:
    """The opening of a tracking command: OpenCV present, ``out`` writable, the sidecar
    (``--sidecar``, or the video's name with ``.toml``) read by ``load`` and the video opened;
    checked against the video (:func:`~foldfin.video.spec.check_against_video`); returns the
    spec and the :class:`~foldfin.video.source.VideoInfo`. Bad input exits 2 with one line,
    before anything is written."""
    _require_opencv()
    from foldfin.video.source import open_video
    from foldfin.video.spec import check_against_video, sidecar_of

    common.check_out(out)
    with common.reading_input():
        spec = load(sidecar if sidecar is not None else sidecar_of(video))
        info = open_video(video)
        check_against_video(spec, info)
    return spec, info


@contextmanager
def _tracking(label: str, total: int, quiet: bool) -> Iterator[Any]:
    """The tracking pass of a command: a progress bar over ``total`` frames (yielded, to call
    after each frame); a video, sidecar or tracking refusal of :mod:`foldfin.video`, or a file
    that cannot be read, exits 2 with one line."""
    from foldfin.video import HomographyError, SpecError, TrackError, VideoError

    with _progress(label, total, quiet) as bar:
        try:
            yield bar
        except (HomographyError, SpecError, TrackError, VideoError) as exc:
            raise common.fail(str(exc)) from None
        except OSError as exc:
            raise common.fail(common.os_message(exc)) from None


def track_command(
    video: _VIDEO,
    out: _OUT,
    sidecar: _SIDECAR = None,
    preview: Annotated[bool, typer.Option(
        "--preview", help="Also write preview.png: a contact sheet of 12 frames with the "
                          "tank, the markers, the pose and the LED drawn over them.")] = False,
    json_output: Annotated[bool, typer.Option(
        "--json", help="Print only one JSON object of the results on stdout.")] = False,
) -> None:
    """Track the robot in an overhead video and write its camera record for identify.

    The sidecar (VIDEO.toml, docs/video.md) gives four or more known points of the tank,
    the markers on the robot (or \\[blob] for an unmarked one), the LED and the run's
    conditions.
    """
    from foldfin.video.preview import ContactSheet
    from foldfin.video.spec import load_track_spec
    from foldfin.video.track import homography_of, track_video, write_camera_record

    spec, info = _open_input(video, out, sidecar, load_track_spec)
    with common.reading_input():
        homography = homography_of(spec, info)
    sheet = None
    if preview:
        sheet = ContactSheet(info.frame_count, info.fps, homography, spec.points_m)
    with _tracking("tracking", info.frame_count, json_output) as bar:
        track = track_video(video, spec, on_frame=bar,
                            keep=None if sheet is None else sheet.keep)
    with common.writing_outputs():
        common.claim_out(out, "track")
        record = write_camera_record(track, spec, out)
        if sheet is not None:
            on = math.inf if track.offset_s is None else track.offset_s
            sheet.write(out / "preview.png",
                        lambda k: k / track.fps + track.exposure_s / 2 > on)
    summary = {
        "video": str(video), "record": str(record), "method": track.method,
        "status": track.status, "frames": int(track.frame.size), "gaps": track.gaps,
        "frames_per_second": round(track.frames_per_second, 1),
        "homography_rms_mm": round(1e3 * homography.rms_m, 3),
        "homography_rms_px": round(homography.rms_px, 3),
        "refined_moved_px": None if homography.moved_px is None
        else [round(float(d), 3) for d in homography.moved_px],
        "time_zero_s": None if track.offset_s is None else round(track.offset_s, 6),
        "time_zero_missing": track.time_zero_missing,
        "led_frame": None if track.onset is None else track.onset.frame,
        "preview": str(out / "preview.png") if sheet is not None else None,
    }
    if track.time_zero_missing is not None:
        sys.stderr.write(f"warning: {common.one_line(track.time_zero_missing)}\n")
    if json_output:
        sys.stdout.write(json.dumps(summary, allow_nan=False) + "\n")
        return
    if track.offset_s is None:
        zero = "time zero missing (identify refuses the record until [time] offset_s is given)"
    else:
        led = ("given offset_s" if track.onset is None else f"LED on at frame "
               f"{track.onset.frame} (lit {track.onset.fraction:.2f} of its exposure)")
        zero = f"time zero {track.offset_s:.4f} s ({led})"
    typer.echo(f"{track.frame.size} frames ({track.method}, {summary['frames_per_second']:g} "
               f"frames/s), {track.gaps} gap(s); homography residual "
               f"{summary['homography_rms_mm']:g} mm ({summary['homography_rms_px']:g} px) RMS "
               f"over {len(spec.points_m)} points; {zero}")
    if homography.moved_px is not None:
        typer.echo("known points refined on the video, moved (px): "
                   + ", ".join(f"{d:.2f}" for d in summary["refined_moved_px"]))
    typer.echo(f"wrote {record}" + (f", {summary['preview']}" if sheet is not None else ""))


def track_panel_command(
    video: _VIDEO,
    out: _OUT,
    sidecar: _SIDECAR = None,
    json_output: Annotated[bool, typer.Option(
        "--json", help="Print only one JSON object of the results on stdout.")] = False,
) -> None:
    """Track a bench panel in a side-view video and write its bench record.

    The sidecar gives the record's kind (free_decay or load_deflection) and the pivot, with
    the annulus where a panel's angle on its joint is measured, or a [bending] table: the
    stations of a bending panel's tip and mid-chord points (docs/video.md); bench-table reads
    the record.
    """
    from foldfin.video.bending import track_bending, write_bending_record
    from foldfin.video.panel import track_panel, write_panel_record
    from foldfin.video.spec import load_panel_spec

    spec, info = _open_input(video, out, sidecar, load_panel_spec)
    tracker, writer = ((track_panel, write_panel_record) if spec.bending is None
                       else (track_bending, write_bending_record))
    with _tracking("tracking the panel", info.frame_count, json_output) as bar:
        track = tracker(video, spec, on_frame=bar)
    with common.writing_outputs():
        common.claim_out(out, "track-panel")
        record = writer(track, spec, out)
    gaps = int((track.quality == 0).sum())
    if json_output:
        sys.stdout.write(json.dumps({"video": str(video), "record": str(record),
                                     "kind": spec.kind, "frames": int(track.frame.size),
                                     "gaps": gaps,
                                     "frames_per_second": round(track.frames_per_second, 1)},
                                    allow_nan=False) + "\n")
        return
    typer.echo(f"{track.frame.size} frames ({track.frames_per_second:.0f} frames/s), "
               f"{gaps} gap(s); {spec.kind} record")
    typer.echo(f"wrote {record}")


def render_swim_command(
    out: _OUT,
    mode: Annotated[str, typer.Option("--mode", help="Swimming mode of the run.")
                    ] = "turn-left",
    frequency: Annotated[float, typer.Option("--frequency", metavar="HZ",
                                             help="Stroke frequency, Hz.")] = 0.75,
    duration: Annotated[float, typer.Option("--duration", metavar="S",
                                            help="Drive time filmed, s.")] = 6.0,
    lead: Annotated[float, typer.Option("--lead", metavar="S",
                                        help="Filmed before the drive (LED off), s.")] = 0.5,
    unmarked: Annotated[bool, typer.Option(
        "--unmarked", help="An unmarked robot (tracked by background subtraction).")] = False,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the noise.")] = 0,
) -> None:
    """Film a synthetic overhead video of the example tank's robot, with its truth.

    Writes DIR/<mode>_<f>Hz.mp4 (640 x 480, 30 fps, a 3 m x 2 m tank in perspective), its
    sidecar .toml for foldfin track and _truth.csv (the true pose per frame).
    """
    _require_opencv()
    from foldfin.identification.synthetic import experiment_name, truth_config
    from foldfin.video.markers import MarkerLayout
    from foldfin.video.render import TankCamera, check_frames, render_swim
    from foldfin.views.animate import FinGeometry

    common.check_out(out)
    if not (math.isfinite(lead) and lead >= 0 and math.isfinite(duration) and duration > 0):
        raise common.fail(f"--lead must be a finite time >= 0 and --duration one > 0, got "
                          f"--lead {lead:g}, --duration {duration:g}")
    camera = TankCamera()
    try:
        check_frames((lead + duration) * camera.fps + 1, camera.width, camera.height,
                     f"--lead {lead:g} s and --duration {duration:g} s")
    except ValueError as exc:
        raise common.fail(str(exc)) from None
    try:
        config = truth_config().with_overrides({"drive.mode": mode, "drive.frequency": frequency,
                                                "run.duration": duration,
                                                "run.sample_rate": 200.0})
        common.check_duration(config)
    except ValueError as exc:
        raise common.fail(str(exc)) from None
    result = common.run_simulation(config, True)
    if result.status != "success":
        common.error(f"the run failed: {result.message}")
        raise typer.Exit(common.EXIT_FAILED)
    name = experiment_name(mode, frequency)
    d = config.drive
    sidecar = {"record": {"experiment": name},
               "conditions": {"fin": "A", "mode": d.mode, "frequency_hz": d.frequency,
                              "mean_amplitude_n_m": d.mean_amplitude, "eps_t": d.eps_t,
                              "eps_p": d.eps_p}}
    with common.writing_outputs():
        common.claim_out(out, "render-swim")
        n = int(round((lead + duration) * camera.fps)) + 1
        with _progress("filming", n, False) as bar:
            truth = render_swim(result, out / f"{name}.mp4",
                                geometry=FinGeometry.from_config(config),
                                markers=None if unmarked else MarkerLayout(),
                                lead_s=lead, seed=seed, sidecar=sidecar, on_frame=bar)
    typer.echo(f"wrote {truth.video}, {truth.sidecar}, "
               f"{truth.video.with_name(truth.video.stem + '_truth.csv')}")


def render_panel_command(
    out: _OUT,
    kind: Annotated[str, typer.Option("--kind", help="free_decay or load_deflection.")
                    ] = "free_decay",
    fin: Annotated[str, typer.Option("--fin", help="Bench fin type of the example tank "
                                                   "(A or B).")] = "A",
    seed: Annotated[int, typer.Option("--seed", help="Seed of the noise.")] = 0,
    material: Annotated[str | None, typer.Option(
        "--material", help="Film a bending panel of this material (PLA, TPU, silicone, PET) "
                           "clamped in air instead of a fin's joint.")] = None,
    segments: Annotated[int, typer.Option(
        "--segments", help="Segments of the bending panel (with --material).")] = 4,
) -> None:
    """Film a synthetic bench video (240 fps, side view) of an example-tank fin's joint
    (512 x 384), or of a bending panel (--material; 320 x 128, 5000 px/m).

    Writes DIR/<fin>_<kind>.mp4 (DIR/<material>_<kind>.mp4), its sidecar .toml for foldfin
    track-panel and _truth.csv.
    """
    _require_opencv()
    from foldfin.config.params import FinPanel
    from foldfin.identification.synthetic import BENCH_FINS
    from foldfin.video.render import bench_motion, render_panel
    from foldfin.video.spec import PANEL_KINDS

    common.check_out(out)
    if kind not in PANEL_KINDS:
        raise common.fail(f"--kind: expected {' or '.join(PANEL_KINDS)}, got {kind!r}")
    if material is not None:
        _render_bending(out, kind, material, segments, seed)
        return
    if fin not in BENCH_FINS:
        raise common.fail(f"--fin: expected one of {', '.join(BENCH_FINS)}, got {fin!r}")
    k_soft, k_stiff, damping = BENCH_FINS[fin]
    inertia = FinPanel().inertia_about_joint
    motion = bench_motion(kind, fin, k_soft, k_stiff, damping, inertia)
    with common.writing_outputs():
        common.claim_out(out, "render-panel")
        path = render_panel(motion, out / f"{fin}_{kind}.mp4", seed=seed,
                            record={"record": {"experiment": f"{fin}_{kind}"}})
    typer.echo(f"wrote {out / f'{fin}_{kind}.mp4'}, {path}")


def _render_bending(out: Path, kind: str, material: str, segments: int, seed: int) -> None:
    """``render-panel --material``: a bending panel's bench video."""
    from foldfin.config.params import Config
    from foldfin.video.render_bending import BendingCamera, bending_bench_motion, render_bending

    try:
        config = Config().with_overrides({"panel.material": material,
                                          "panel.segments": segments})
    except ValueError as exc:
        raise common.fail(f"--material/--segments: {common.one_line(str(exc))}") from None
    if segments < 2:
        raise common.fail(f"--segments: a bending panel needs >= 2, got {segments}")
    motion = bending_bench_motion(kind, config, fin=material)
    name = f"{material}_{kind}"
    f1 = motion.truth["first_frequency_hz"]
    if kind == "free_decay" and not BendingCamera().fps >= 4 * f1:
        raise common.fail(f"--material: a {material} panel rings at {f1:.4g} Hz, too fast for "
                          f"the {BendingCamera().fps:g} frames/s bench camera (4 frames a "
                          "cycle); film its load_deflection")
    with common.writing_outputs():
        common.claim_out(out, "render-panel")
        path = render_bending(motion, out / f"{name}.mp4", seed=seed,
                              record={"record": {"experiment": name}})
    typer.echo(f"wrote {out / f'{name}.mp4'}, {path}")


def register(app: typer.Typer) -> None:
    """Add ``track``, ``track-panel``, ``render-swim`` and ``render-panel`` to ``app``."""
    app.command("track")(track_command)
    app.command("track-panel")(track_panel_command)
    app.command("render-swim")(render_swim_command)
    app.command("render-panel")(render_panel_command)
