"""Synthetic tank experiments: the example dataset that ships with foldfin.

The simulator, run with a known parameter set (:data:`TRUTH`) that differs from the presets,
generates the records an experimenter would bring home, with realistic defects
(:class:`Defects`):

* hinge encoders: 2024 pulses per revolution, counts floored, 100 Hz, on an on-board logger
  that started an unknown 0.4-1.0 s before the drive (no LED in its data);
* panel IMUs: 50 Hz on the same logger, white noise and a constant bias per panel;
* overhead camera: 30 fps, pixel coordinates (y down, 960 px/m) with pixel noise, the tank's
  axes rotated with respect to the robot's start, a heading with noise, and the LED that marks
  the drive start (so the camera's offset is known only to one frame);
* bench: load-deflection tests (force gauge in mN on a lever arm) and free-decay traces
  (240 fps camera, degrees) of two fin types, from the analytic joint models plus noise;
* drop test: the body pulled by a falling mass, filmed at 60 fps (mm, noise).

:func:`make_example_tank` writes everything, with a ``fit.toml`` that runs the whole pipeline
and a ``truth.toml`` that records the true values. ``scripts/make_example_tank.py`` writes the
shipped copy in ``src/foldfin/data/example_tank/``; the generation is seeded and deterministic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.config.files import dump_toml
from foldfin.config.params import Config, FinPanel
from foldfin.config.presets import literal
from foldfin.formats import toml
from foldfin.identification.bench import damped_oscillation
from foldfin.identification.body import drop_position
from foldfin.identification.record_format import write_record
from foldfin.simulation import simulate

__all__ = [
    "BENCH_FINS",
    "DROP_TEST",
    "FREQUENCIES",
    "STRAIGHT_FREQUENCIES",
    "TRUTH",
    "Defects",
    "make_example_tank",
    "nominal_config",
    "truth_config",
    "write_bench_records",
    "write_drop_record",
    "write_swim_experiment",
]

TRUTH: dict[str, float] = {
    # hydrodynamics (fitted by the pipeline); presets: 9.8875, 0.0123, 0.15, 1.62, 0.0175
    "body_hydro.lift_coefficient": 8.4,
    "body_hydro.moment_coefficient": 0.0145,
    "fin_hydro.inertia_coefficient": 0.21,
    "fin_hydro.drag_coefficient": 1.85,
    "body_hydro.drag_coefficient": 0.021,
    # the joint of fin type "A" (bench); T2: 0.30e-3, 7.98e-3, 4.25e-6
    "joint.k_soft": 0.36e-3,
    "joint.k_stiff": 8.8e-3,
    "joint.damping": 4.9e-6,
}
"""The known parameter set of the example tank (differs from every preset)."""

BENCH_FINS: dict[str, tuple[float, float, float]] = {
    "A": (TRUTH["joint.k_soft"], TRUTH["joint.k_stiff"], TRUTH["joint.damping"]),
    "B": (0.55e-3, 14.0e-3, 4.1e-6),
}
"""Fin types on the bench: (k_f N m/rad, k_b N m/rad, b_f N m s/rad); "A" swims."""

DROP_TEST = {"falling_mass_kg": 0.05, "release_s": 0.6, "duration_s": 3.4, "fps": 60.0,
             "noise_mm": 0.5}
"""The drop test: falling mass, release time, record length, frame rate, position noise."""

FREQUENCIES = tuple(0.5 + 0.25 * k for k in range(8))
"""Turning experiments: 0.5-2.25 Hz in steps of 0.25 Hz (Sec. 4.4)."""
STRAIGHT_FREQUENCIES = (0.5, 0.75, 1.25)
"""Straight-swimming experiments (for validation)."""


@dataclass(frozen=True)
class Defects:
    """The imperfections of the synthetic sensors."""

    encoder_rate_hz: float = 100.0
    counts_per_rev: int = 2024
    onboard_lead_s: tuple[float, float] = (0.4, 1.0)
    """The on-board logger starts this long (uniform) before the drive."""
    imu_rate_hz: float = 50.0
    imu_noise_deg: float = 0.4
    imu_bias_deg: tuple[float, float, float, float] = (1.8, -1.2, 0.9, -2.1)
    """Bias of gamma_R1, gamma_R2, gamma_L1, gamma_L2."""
    camera_fps: float = 30.0
    camera_lead_s: tuple[float, float] = (0.3, 0.9)
    px_per_m: float = 960.0
    pixel_noise_px: float = 0.6
    heading_noise_deg: float = 1.0
    tank_rotation_deg: tuple[float, float] = (-30.0, 30.0)
    image_height_px: float = 1080.0
    bench_torque_noise_mn: float = 0.05
    decay_noise_deg: float = 0.1


def nominal_config(fin: str = "T2") -> Config:
    """The example robot as its builder would first describe it: the paper's robot (the
    ``literal`` preset) with fin ``fin``; the fit starts from here."""

    return literal(fin)


def truth_config() -> Config:
    """The configuration that generates the example records: :func:`nominal_config` with
    :data:`TRUTH`."""
    return nominal_config().with_overrides(TRUTH)


# --------------------------------------------------------------------------- swimming

def _simulate_fine(config: Config) -> Any:

    result = simulate(config.with_overrides({"run.sample_rate": 1000.0}))
    if result.status != "success":
        raise RuntimeError(f"synthetic run failed: {result.message}")
    return result


def _at(result: Any, name: str, tau: np.ndarray) -> np.ndarray:
    """Channel ``name`` at drive times ``tau`` (cubic spline; at rest before t = 0)."""
    from scipy.interpolate import CubicSpline

    y = np.asarray(result[name])
    spline = CubicSpline(result.time, y)
    return np.where(tau < 0, y[0], spline(np.clip(tau, 0.0, result.time[-1])))


def _conditions(config: Config, fin: str) -> dict[str, Any]:
    d = config.drive
    return {"fin": fin, "mode": d.mode, "frequency_hz": d.frequency,
            "mean_amplitude_n_m": d.mean_amplitude, "eps_t": d.eps_t, "eps_p": d.eps_p}


def experiment_name(mode: str, frequency: float) -> str:
    return f"{mode}_{frequency:.2f}Hz"


def write_swim_experiment(directory: str | Path, config: Config, rng: np.random.Generator, *,
                          fin: str = "A", defects: Defects = Defects(),
                          kinds: Sequence[str] = ("encoder", "imu", "camera")) -> list[Path]:
    """Simulate ``config`` (its drive and run length) and write its records; returns the
    sidecars. Random draws happen in a fixed order, so a seeded generator reproduces them."""
    directory = Path(directory)
    d = defects
    result = _simulate_fine(config)
    duration = config.run.duration
    name = experiment_name(config.drive.mode, config.drive.frequency)
    cond = _conditions(config, fin)
    paths = []
    # ---- on-board logger: encoder + IMU share one clock
    lead = float(rng.uniform(*d.onboard_lead_s))
    t_enc = np.arange(0.0, lead + duration + 1e-9, 1.0 / d.encoder_rate_hz)
    t_enc = t_enc[t_enc - lead <= duration]
    step = 2 * math.pi / d.counts_per_rev
    zero = {"theta_R": 90.0, "theta_L": -90.0}
    enc_cols: dict[str, Any] = {"t": np.round(t_enc, 6)}
    for ch in ("theta_R", "theta_L"):
        theta = _at(result, ch, t_enc - lead)
        enc_cols[ch] = np.floor((theta - math.radians(zero[ch])) / step).astype(np.int64)
    if "encoder" in kinds:
        paths.append(write_record(directory, f"{name}_encoder", "encoder", enc_cols, {
            "experiment": name,
            "sensor": f"motor encoders, {d.counts_per_rev} pulses/rev, on-board logger",
            "sample_rate_hz": d.encoder_rate_hz,
            "time": {"column": "t", "unit": "s", "clock": "onboard", "align": "xcorr"},
            "columns": {"t": "s", "theta_R": "counts", "theta_L": "counts"},
            "sensor_settings": {"counts_per_rev": d.counts_per_rev, "rounding": "floor",
                                "zero_deg": zero},
            "conditions": cond}))
    t_imu = np.arange(0.0, lead + duration + 1e-9, 1.0 / d.imu_rate_hz)
    t_imu = t_imu[t_imu - lead <= duration]
    imu_cols: dict[str, Any] = {"t": np.round(t_imu, 6)}
    for ch, bias in zip(("gamma_R1", "gamma_R2", "gamma_L1", "gamma_L2"), d.imu_bias_deg):
        g = np.degrees(_at(result, ch, t_imu - lead))
        imu_cols[ch] = (g + bias + rng.normal(0.0, d.imu_noise_deg, t_imu.size)).astype(
            np.float32)
    if "imu" in kinds:
        paths.append(write_record(directory, f"{name}_imu", "imu", imu_cols, {
            "experiment": name,
            "sensor": "GY-86 IMUs on the panels (tilt angle), on-board logger",
            "sample_rate_hz": d.imu_rate_hz,
            "time": {"column": "t", "unit": "s", "clock": "onboard", "align": "xcorr"},
            "columns": {"t": "s", "gamma_R1": "deg", "gamma_R2": "deg", "gamma_L1": "deg",
                        "gamma_L2": "deg"},
            "conditions": cond}, fmt="parquet"))
    # ---- overhead camera with the LED
    lead_c = float(rng.uniform(*d.camera_lead_s))
    frames = np.arange(0, int(math.floor((lead_c + duration) * d.camera_fps)) + 1)
    t_cam = frames / d.camera_fps
    tau = t_cam - lead_c
    rot = math.radians(float(rng.uniform(*d.tank_rotation_deg)))
    origin = np.array([rng.uniform(0.35, 0.6), rng.uniform(0.15, 0.3)])  # m in the tank
    x, y = _at(result, "X", tau), _at(result, "Y", tau)
    xt = origin[0] + math.cos(rot) * x - math.sin(rot) * y
    yt = origin[1] + math.sin(rot) * x + math.cos(rot) * y
    u = d.px_per_m * xt + rng.normal(0.0, d.pixel_noise_px, frames.size)
    v = d.image_height_px - d.px_per_m * yt + rng.normal(0.0, d.pixel_noise_px, frames.size)
    heading = -np.degrees(_at(result, "psi", tau) + rot) \
        + rng.normal(0.0, d.heading_noise_deg, frames.size)
    cam_cols = {"frame": frames, "u": np.round(u, 2), "v": np.round(v, 2),
                "heading": np.round(heading, 2), "led": (tau >= 0).astype(np.int64)}
    if "camera" in kinds:
        paths.append(write_record(directory, f"{name}_camera", "camera", cam_cols, {
            "experiment": name,
            "sensor": f"overhead camera, 1920x1080 at {d.camera_fps:g} fps, tracked markers",
            "sample_rate_hz": d.camera_fps,
            "time": {"column": "frame", "unit": "frame", "clock": "camera", "align": "led"},
            "columns": {"frame": "frame", "u": {"channel": "X", "unit": "px"},
                        "v": {"channel": "Y", "unit": "px"}, "heading": "deg", "led": "1"},
            "sensor_settings": {"px_per_m": d.px_per_m, "y_axis": "down"},
            "conditions": cond}))
    return paths


# --------------------------------------------------------------------------- bench, drop

def write_bench_records(directory: str | Path, fin: str, joint: tuple[float, float, float],
                        rng: np.random.Generator, *, defects: Defects = Defects(),
                        inertia: float | None = None) -> list[Path]:
    """A load-deflection test and a free-decay trace of fin type ``fin``."""

    directory = Path(directory)
    k_soft, k_stiff, damping = joint
    d = defects
    arm = 0.040  # m
    angles = np.arange(-25.0, 25.0 + 1e-9, 2.5)
    theta = np.radians(angles)
    torque = np.where(theta >= 0, k_soft * theta, k_stiff * theta)
    force_mn = torque / arm * 1e3 + rng.normal(0.0, d.bench_torque_noise_mn, angles.size)
    paths = [write_record(directory, f"{fin}_load_deflection", "load_deflection",
                          {"angle": angles, "force": np.round(force_mn, 4)}, {
        "experiment": f"{fin}_load_deflection",
        "sensor": "protractor and force gauge (mN) on a lever arm",
        "columns": {"angle": "deg", "force": "mN"},
        "conditions": {"fin": fin, "soft_side": "positive", "lever_arm_m": arm}})]
    j = FinPanel().inertia_about_joint if inertia is None else inertia
    fps, hold, length = 240.0, 0.1, 2.0
    t = np.arange(0.0, length, 1.0 / fps)
    rest, release = 3.0, 15.0  # deg: rest angle of the rig, release deflection (soft side)
    x = np.where(t < hold, rest + release,
                 rest + np.degrees(damped_oscillation(np.maximum(t - hold, 0.0),
                                                      stiffness=k_soft, damping=damping,
                                                      inertia=j,
                                                      amplitude=math.radians(release))))
    x = x + rng.normal(0.0, d.decay_noise_deg, t.size)
    paths.append(write_record(directory, f"{fin}_free_decay", "free_decay",
                              {"t": np.round(t, 6), "angle": np.round(x, 4)}, {
        "experiment": f"{fin}_free_decay",
        "sensor": "camera at 240 fps, 512x384, panel angle tracked",
        "sample_rate_hz": fps,
        "time": {"column": "t", "unit": "s"},
        "columns": {"t": "s", "angle": "deg"},
        "conditions": {"fin": fin, "joint_side": "soft", "panel_inertia_kg_m2": j}}))
    return paths


def write_drop_record(directory: str | Path, config: Config, rng: np.random.Generator
                      ) -> Path:
    """The drop test of the body of ``config`` (its C_D, m_x, S, water)."""
    p = DROP_TEST
    t = np.arange(0.0, p["duration_s"], 1.0 / p["fps"])
    body_mass = config.dry_mass
    x = drop_position(t, config.body_hydro.drag_coefficient, p["release_s"], 0.12,
                      falling_mass=p["falling_mass_kg"], body_mass=body_mass,
                      added_mass=config.body_hydro.added_mass_x,
                      wetted_area=config.body_hydro.wetted_area,
                      density=config.fluid.density, gravity=config.fluid.gravity)
    x_mm = 1e3 * x + rng.normal(0.0, p["noise_mm"], t.size)
    return write_record(directory, "drop_test", "drop_test",
                        {"t": np.round(t, 6), "x": np.round(x_mm, 3)}, {
        "experiment": "drop_test",
        "sensor": f"camera at {p['fps']:g} fps beside the tank, body marker (mm)",
        "sample_rate_hz": p["fps"],
        "time": {"column": "t", "unit": "s"},
        "columns": {"t": "s", "x": "mm"},
        "conditions": {"falling_mass_kg": p["falling_mass_kg"], "body_mass_kg": body_mass,
                       "wetted_area_m2": config.body_hydro.wetted_area,
                       "water_density_kg_m3": config.fluid.density,
                       "gravity_m_s2": config.fluid.gravity}})


# --------------------------------------------------------------------------- the dataset

FIT_TOML = '''\
# foldfin identify: the whole pipeline on the example tank (docs/identification.md).
# Paths are relative to this file.

config = "robot.toml"        # the robot as first described (the paper's robot, fin T2)
truth = "truth.toml"         # synthetic data only: the values the records were made with

[bench]                      # Sec. 4.2: joint stiffness and damping of the swimming fin
records = ["bench"]
fin = "A"

[body]                       # Sec. 4.4
drop_test = "drop/drop_test.toml"
added_mass = "config"        # "spheroid" would use Lamb's k-factors of (a, b); see the report

[records]                    # free-swimming records (encoder, IMU, camera)
swim = ["swim"]

[objective]                  # the paper's objective: relative errors + hinge nRMSE (Eq. 18)
radius = 1.0
speed = 1.0
hinge = 1.0
panels = 0.0

[[stage]]                    # C_L, C_M, C_a, C_d from the turning records (Sec. 4.4)
name = "hydrodynamics"
modes = ["turn-left", "turn-right"]
method = "multistart"
starts = 8

[stage.parameters]
"body_hydro.lift_coefficient" = { initial = 9.8875, lower = 2.0, upper = 30.0 }
"body_hydro.moment_coefficient" = { initial = 0.0123, lower = 0.002, upper = 0.06 }
"fin_hydro.inertia_coefficient" = { initial = 0.15, lower = 0.02, upper = 1.0 }
"fin_hydro.drag_coefficient" = { initial = 1.62, lower = 0.4, upper = 4.0 }
"actuator.damping" = { initial = 2e-4, frozen = true }

[report]
frequency_hz = 0.75          # the experiment of the Table III columns (nearest available)
'''


def make_example_tank(directory: str | Path, *, seed: int = 2024,
                      frequencies: Sequence[float] = FREQUENCIES,
                      straight: Sequence[float] = STRAIGHT_FREQUENCIES,
                      duration: float = 20.0, defects: Defects = Defects(),
                      with_bench: bool = True, with_drop: bool = True) -> Path:
    """Write the example tank dataset into ``directory``; returns the path of its fit.toml.

    ``frequencies``: turning (``turn-left``) experiments; ``straight``: straight ones;
    ``duration``: drive time of each swimming record (s). Seeded and deterministic.
    """

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    truth = truth_config()
    runs = [("turn-left", f) for f in frequencies] + [("straight", f) for f in straight]
    for mode, f in runs:
        config = truth.with_overrides({"drive.mode": mode, "drive.frequency": float(f),
                                       "run.duration": float(duration)})
        write_swim_experiment(directory / "swim", config, rng, defects=defects)
    if with_bench:
        for fin, joint in BENCH_FINS.items():
            write_bench_records(directory / "bench", fin, joint, rng, defects=defects)
    if with_drop:
        write_drop_record(directory / "drop", truth, rng)
    dump_toml(nominal_config(), directory / "robot.toml", preset="literal", fin="T2",
              header="The example robot as first described: the paper's robot with fin T2.\n"
                     "foldfin identify replaces what the records determine.")
    truth_doc = {"note": "synthetic example tank: the values the records were generated with",
                 "seed": seed, "values": dict(TRUTH),
                 "drop_test": {k: v for k, v in DROP_TEST.items()},
                 "bench": {fin: {"k_soft": k, "k_stiff": kb, "damping": b}
                           for fin, (k, kb, b) in BENCH_FINS.items()}}
    (directory / "truth.toml").write_text(toml.dumps(truth_doc), encoding="utf-8")
    fit = directory / "fit.toml"
    fit.write_text(FIT_TOML, encoding="utf-8")
    return fit

