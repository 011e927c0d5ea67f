"""Benchmark: from camera to coefficients, on synthetic videos with their truth.

1. **Swim**: the example tank's turn at 0.75 Hz (20 s, the truth configuration) filmed by
   ``foldfin.video.render`` (640 x 480 over the 3 m x 2 m tank in perspective, two 70 mm
   ArUco markers, the LED at the drive start, lighting gradient, 2-level sensor noise, motion
   blur over a 1/60 s exposure, MPEG-4 compression, the known points clicked with 0.3 px
   error), tracked by ``track_video`` on one core (OpenCV and BLAS limited to one thread):
   position and heading RMS against the truth, the LED onset's error in frames, frames per
   second over the whole tracking (the LED search pass included). The unmarked fallback on the
   same run is reported too. Targets: 2 mm, 1 deg, one frame, 100 frames/s.
2. **Bench**: fin A's free decay (2 s at 240 fps) and load-deflection test (21 loads) filmed
   from the side, tracked by ``track_panel``: the angle's RMS error, and k_f, k_b, b_f fitted
   (``bench_table``) from the tracked records against the same fits of the true angles.
   Targets: 0.5 deg; 3 %.
3. **End to end** (``--e2e``): every swimming experiment of the shipped example tank filmed
   and tracked, the tracked camera records put in place of the shipped ones, and
   ``foldfin identify`` run on both datasets: C_L, C_M, C_a, C_d from the videos against the
   95 % intervals from the shipped CSV records.

``--quick`` films 2 s of a turn at 2 Hz (four strokes, the shortest run the simulator takes)
instead of 20 s at 0.75 Hz, films the bench at 30 fps instead of 240, leaves out the
tracking's warm-up pass (its frames per second then count OpenCV's first calls), the two
re-trackings with the known points as clicked and exact, and the end-to-end part: the same
code in seconds.

Last line, one JSON object: ``{"fps": <r>, "pos_rms_mm": <e>, "heading_rms_deg": <e>,
"led_frame_err": <n>}``.
Usage: python benchmarks/bench_track.py [--quick] [--e2e] [--workers N] [--keep DIR]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core: numpy's BLAS too
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import functools  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import shutil  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from importlib import resources  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from foldfin.config.params import FinPanel  # noqa: E402
from foldfin.identification.bench import bench_table  # noqa: E402
from foldfin.identification.record_format import write_record  # noqa: E402
from foldfin.identification.synthetic import (  # noqa: E402
    BENCH_FINS,
    FREQUENCIES,
    STRAIGHT_FREQUENCIES,
    TRUTH,
    experiment_name,
    truth_config,
)
from foldfin.simulation import simulate  # noqa: E402
from foldfin.video import (  # noqa: E402
    load_panel_spec,
    load_track_spec,
    render_panel,
    render_swim,
    track_panel,
    track_video,
    write_camera_record,
    write_panel_record,
)
from foldfin.video.homography import apply, refine_points  # noqa: E402
from foldfin.video.opencv import cv2  # noqa: E402
from foldfin.video.render import BenchCamera, TankCamera, bench_motion  # noqa: E402
from foldfin.video.source import open_video  # noqa: E402
from foldfin.video.track import reference_frame  # noqa: E402
from foldfin.views.animate import FinGeometry  # noqa: E402

FIT_KEYS = ("body_hydro.lift_coefficient", "body_hydro.moment_coefficient",
            "fin_hydro.inertia_coefficient", "fin_hydro.drag_coefficient")
LABELS = dict(zip(FIT_KEYS, ("C_L", "C_M", "C_a", "C_d")))


@functools.lru_cache(maxsize=1)
def simulate_once(config):
    """``simulate(config)``, kept for the next call: the marked and the unmarked film of one
    swim, filmed one after the other, share one run."""
    return simulate(config)


def film_swim(folder: Path, mode: str, frequency: float, *, lead_s: float, seed: int,
              markers: bool = True, rotation_deg: float = 10.0, duration: float = 20.0):
    config = truth_config().with_overrides({"drive.mode": mode, "drive.frequency": frequency,
                                            "run.duration": duration, "run.sample_rate": 200.0})
    result = simulate_once(config)
    d = config.drive
    name = experiment_name(mode, frequency)
    sidecar = {"record": {"experiment": name},
               "conditions": {"fin": "A", "mode": d.mode, "frequency_hz": d.frequency,
                              "mean_amplitude_n_m": d.mean_amplitude, "eps_t": d.eps_t,
                              "eps_p": d.eps_p}}
    kwargs = {} if markers else {"markers": None}
    return render_swim(result, folder / f"{name}{'' if markers else '_unmarked'}.mp4",
                       geometry=FinGeometry.from_config(config), lead_s=lead_s, seed=seed,
                       rotation_deg=rotation_deg, sidecar=sidecar, **kwargs)


def swim_errors(truth, track) -> tuple[float, float, float, int]:
    good = track.quality > 0
    pos = np.hypot(track.x - truth.x, track.y - truth.y)[good]
    head = np.degrees(track.heading - truth.heading)[good]
    head = (head + 180.0) % 360.0 - 180.0
    return (1e3 * math.sqrt(np.mean(pos ** 2)), math.sqrt(np.mean(head ** 2)),
            (track.offset_s - truth.led_onset_s) * track.fps, int((~good).sum()))


def _rms_px(diff: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum(diff ** 2, axis=1))))


def part_swim(folder: Path, frequency: float, duration: float, *, full: bool = True
              ) -> tuple[float, float, float, float]:
    """(frames/s, position RMS mm, heading RMS deg, LED onset error in frames) of the swim;
    ``full`` False (``--quick``) leaves out the warm-up pass and the two comparisons."""
    print(f"1. swim: turn-left {frequency:g} Hz, {duration:g} s, 640 x 480 at 30 fps")
    start = time.perf_counter()
    truth = film_swim(folder, "turn-left", frequency, lead_s=0.62, seed=11, duration=duration)
    print(f"   filmed {truth.frame.size} frames in {time.perf_counter() - start:.1f} s")
    spec = load_track_spec(truth.sidecar)
    if full:
        track_video(truth.video, spec)  # warm: OpenCV's and scipy's first calls load code
    start = time.perf_counter()
    track = track_video(truth.video, spec)
    wall = time.perf_counter() - start
    fps = truth.frame.size / wall
    pos, head, led, gaps = swim_errors(truth, track)
    print(f"   markers: position RMS {pos:.3f} mm (target 2), heading RMS {head:.3f} deg "
          f"(target 1), LED onset {led:+.3f} frames (target 1), {gaps} gap(s), "
          f"{fps:.0f} frames/s on one core ({track.frames_per_second:.0f} in the tracking "
          f"pass alone; target 100); homography residual {1e3 * track.homography.rms_m:.2f} mm "
          f"({track.homography.rms_px:.2f} px) RMS")
    camera = TankCamera()
    true_px = apply(camera.tank_to_image(), camera.known_points_m())
    clicked = np.asarray(spec.points_px)
    refined = clicked if not spec.refine else refine_points(
        reference_frame(open_video(truth.video)), clicked, spec.points_m,
        window_px=spec.refine_window_px).points_px
    print(f"   known points: clicked {_rms_px(clicked - true_px):.3f} px RMS from the true "
          f"pixels, refined on the video {_rms_px(refined - true_px):.3f} px (moved "
          + ", ".join(f"{d:.2f}" for d in np.linalg.norm(refined - clicked, axis=1)) + " px)")
    if full:  # the two comparisons that split the error
        cpos, chead, _, _ = swim_errors(truth, track_video(
            truth.video, dataclasses.replace(spec, refine=False)))
        print(f"   the same with the known points as clicked (refine = false): position RMS "
              f"{cpos:.3f} mm, heading RMS {chead:.3f} deg")
        exact = dataclasses.replace(spec, refine=False, points_px=tuple(map(tuple, true_px)))
        epos, ehead, _, _ = swim_errors(truth, track_video(truth.video, exact))
        print(f"   the same with the known points exact (no click error): position RMS "
              f"{epos:.3f} mm, heading RMS {ehead:.3f} deg: the rest is the homography's")
    blob = film_swim(folder, "turn-left", frequency, lead_s=0.62, seed=12, markers=False,
                     duration=duration)
    start = time.perf_counter()
    btrack = track_video(blob.video, load_track_spec(blob.sidecar))
    bfps = blob.frame.size / (time.perf_counter() - start)
    bpos, bhead, bled, bgaps = swim_errors(blob, btrack)
    print(f"   unmarked (background subtraction): position RMS {bpos:.2f} mm, heading RMS "
          f"{bhead:.2f} deg, LED {bled:+.3f} frames, {bgaps} gap(s), {bfps:.0f} frames/s")
    return fps, pos, head, led


def part_bench(folder: Path, camera: BenchCamera) -> None:
    print(f"2. bench: fin A, {camera.fps:g} fps, {camera.width} x {camera.height}")
    k_soft, k_stiff, damping = BENCH_FINS["A"]
    inertia = FinPanel().inertia_about_joint
    tracked, true = folder / "bench_tracked", folder / "bench_true"
    for kind in ("free_decay", "load_deflection"):
        motion = bench_motion(kind, "A", k_soft, k_stiff, damping, inertia, seed=5)
        video = folder / f"A_{kind}.mp4"
        sidecar = render_panel(motion, video, camera=camera, seed=6,
                               record={"record": {"experiment": f"A_{kind}"}})
        spec = load_panel_spec(sidecar)
        start = time.perf_counter()
        track = track_panel(video, spec)
        fps = track.frame.size / (time.perf_counter() - start)
        write_panel_record(track, spec, tracked)
        angle = pd.read_csv(video.with_name(f"A_{kind}_truth.csv"))["angle"].to_numpy()
        cond = dict(spec.conditions)
        if kind == "free_decay":
            err = np.degrees(track.angle) - angle
            print(f"   free decay: angle RMS error {math.sqrt(np.mean(err ** 2)):.3f} deg "
                  f"(target 0.5), max {np.max(np.abs(err)):.3f} deg, {fps:.0f} frames/s")
            t = np.arange(angle.size) / track.fps
            write_record(true, "A_free_decay", "free_decay",
                         {"t": np.round(t, 7), "angle": angle},
                         {"experiment": "A_free_decay", "sample_rate_hz": track.fps,
                          "time": {"column": "t", "unit": "s"},
                          "columns": {"t": "s", "angle": "deg"}, "conditions": cond})
        else:
            held = [float(np.mean(angle[a:b + 1])) for a, b in spec.load_frames]
            tracked_held = [math.degrees(float(np.nanmean(track.angle[a:b + 1])))
                            for a, b in spec.load_frames]
            err = np.array(tracked_held) - np.array(held)
            print(f"   load-deflection: {len(held)} loads, held angle error RMS "
                  f"{math.sqrt(np.mean(err ** 2)):.3f} deg")
            write_record(true, "A_load_deflection", "load_deflection",
                         {"angle": np.round(held, 5), "force": list(spec.load_force)},
                         {"experiment": "A_load_deflection",
                          "columns": {"angle": "deg", "force": spec.load_unit},
                          "conditions": cond})
    (row_t,), (row_v,) = bench_table(true), bench_table(tracked)
    for (name, label), known in zip((("k_soft", "k_f"), ("k_stiff", "k_b"), ("damping", "b_f")),
                                    BENCH_FINS["A"]):
        a, b = getattr(row_t, name), getattr(row_v, name)
        print(f"   {label}: tracked {b:.5g}, true angle {a:.5g}: {100 * (b / a - 1):+.2f} % "
              f"(target 3 %); truth {known:.4g}")


def part_e2e(folder: Path, workers: int) -> None:
    from foldfin.identification.pipeline import identify

    print("3. end to end: every swimming experiment of the example tank filmed and tracked")
    shipped = Path(str(resources.files("foldfin.data") / "example_tank"))
    video_tank = folder / "tank_from_video"
    shutil.copytree(shipped, video_tank)
    rng = np.random.default_rng(2024)
    runs = [("turn-left", f) for f in FREQUENCIES] + [("straight", f)
                                                       for f in STRAIGHT_FREQUENCIES]
    films = folder / "films"
    films.mkdir()
    start = time.perf_counter()
    for k, (mode, f) in enumerate(runs):
        truth = film_swim(films, mode, f, lead_s=float(rng.uniform(0.3, 0.9)), seed=100 + k,
                          rotation_deg=float(rng.uniform(-30, 30)) if mode != "straight"
                          else 10.0)
        spec = load_track_spec(truth.sidecar)
        track = track_video(truth.video, spec)
        pos, head, led, gaps = swim_errors(truth, track)
        name = experiment_name(mode, f)
        for old in (video_tank / "swim").glob(f"{name}_camera.*"):
            old.unlink()
        write_camera_record(track, spec, video_tank / "swim")
        print(f"   {name}: {track.frame.size} frames, position {pos:.2f} mm, heading "
              f"{head:.2f} deg, LED {led:+.2f} frames, {gaps} gap(s)")
    print(f"   filmed and tracked in {time.perf_counter() - start:.0f} s")
    fits = {}
    for label, tank in (("CSV records", shipped), ("videos", video_tank)):
        start = time.perf_counter()
        result = identify(tank / "fit.toml", folder / f"identify_{label.split()[0]}",
                          workers=workers or None, progress=False, report=False)
        fits[label] = {e.name: e for e in result.stages[-1].estimates}
        print(f"   identify from the {label}: {time.perf_counter() - start:.0f} s")
    for key in FIT_KEYS:
        ref, vid = fits["CSV records"][key], fits["videos"][key]
        inside = ref.ci[0] <= vid.value <= ref.ci[1]
        print(f"   {LABELS[key]}: from videos {vid.value:.6g} [{vid.ci[0]:.6g}, {vid.ci[1]:.6g}], "
              f"from CSV {ref.value:.6g} [{ref.ci[0]:.6g}, {ref.ci[1]:.6g}], truth "
              f"{TRUTH[key]:g}: {'inside' if inside else 'OUTSIDE'} the CSV interval")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--e2e", action="store_true", help="also the end-to-end identify")
    parser.add_argument("--workers", type=int, default=0, help="identify's workers (0: all)")
    parser.add_argument("--keep", type=Path, help="keep the videos and records here")
    parser.add_argument("--quick", action="store_true",
                        help="2 s of swim at 2 Hz, bench at 30 fps, no end-to-end part")
    args = parser.parse_args()
    cv2().setNumThreads(1)
    folder = args.keep or Path(tempfile.mkdtemp(prefix="bench_track_"))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        fps, pos, head, led = part_swim(folder, *((2.0, 2.0) if args.quick else (0.75, 20.0)),
                                        full=not args.quick)
        part_bench(folder, BenchCamera(fps=30.0) if args.quick else BenchCamera())
        if args.e2e and not args.quick:
            part_e2e(folder, args.workers)
    finally:
        if args.keep is None:
            shutil.rmtree(folder, ignore_errors=True)
    print(json.dumps({"fps": round(fps), "pos_rms_mm": round(pos, 3),
                      "heading_rms_deg": round(head, 3), "led_frame_err": round(abs(led), 3)}))


if __name__ == "__main__":
    main()
