"""Free-swimming experiments and how a simulation is compared with them (Secs. 4.4, 5.2-5.3).

An :class:`Experiment` is one run in the tank: the records (encoder, IMU, camera) that share
an ``experiment`` name and its drive conditions. :class:`SwimProblem` turns a set of them and
a parameter vector into the residual vector of a least-squares fit, in the paper's form:

* radius and speed: the relative errors ``(R_sim - R_exp) / R_exp`` and
  ``(V_sim - V_exp) / V_exp`` of the steady-state turning radius and speed, each weighted;
* hinge (and optionally panel) angles: residuals ``(y_sim - y_exp) / (|mean y_exp| sqrt(N))``
  whose sum of squares is the square of Eq. 18's nRMSE.

The *same* estimator measures the camera track and the simulated track (sampled at the camera's
frames over the same whole steady cycles): the radius of a circle fit (:func:`foldfin.metrics.
fit_circle`), the speed ``R |Omega|`` from the slope of the polar angle about its centre (in
straight swimming, the slope of the position along the track's principal direction). So the
within-stroke wiggle of the path, which the model reproduces, biases neither side.

Time alignment: records with ``align = "xcorr"`` get their offset from a global search against
the simulation at the initial parameters, and the offset is then profiled out of every residual
evaluation by a fixed number of Gauss-Newton steps (it is a nuisance parameter that costs no
simulation). The steady window is fixed once, from the initial simulation.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from foldfin.config.params import Config
from foldfin.formats.text import shown
from foldfin.identification.align import estimate_offset, require_time_zero
from foldfin.identification.evaluate import Evaluator, SimData
from foldfin.identification.record_format import SWIM_KINDS, Conditions, Record, RecordError
from foldfin.metrics import driven_fin, fit_circle

__all__ = [
    "Experiment",
    "ExperimentSetup",
    "SeriesBlock",
    "SwimObjective",
    "SwimProblem",
    "TrackSummary",
    "group_experiments",
    "camera_noise",
    "experiment_residuals",
    "prepare_experiment",
    "require_camera_time_zero",
    "rigid_align",
    "track_summary",
    "track_summary_se",
]


# --------------------------------------------------------------------------- experiments

@dataclass
class Experiment:
    """One free-swimming run: its records by kind and its drive conditions."""

    name: str
    conditions: Conditions
    records: dict[str, Record]

    @property
    def encoder(self) -> Record | None:
        return self.records.get("encoder")

    @property
    def imu(self) -> Record | None:
        return self.records.get("imu")

    @property
    def camera(self) -> Record | None:
        return self.records.get("camera")

    @property
    def mode(self) -> str:
        return self.conditions.mode or "straight"

    @property
    def frequency(self) -> float:
        return float(self.conditions.frequency_hz or 0.0)

    def label(self) -> str:
        return f"{self.mode} {self.frequency:g} Hz"


def group_experiments(records: Iterable[Record]) -> list[Experiment]:
    """Group swim records by ``experiment``; their drive conditions must agree.

    Sorted by mode, then frequency. At most one record of each kind per experiment.
    """
    groups: dict[str, Experiment] = {}
    for record in records:
        if record.kind not in SWIM_KINDS:
            continue
        exp = groups.get(record.experiment)
        if exp is None:
            groups[record.experiment] = Experiment(record.experiment, record.conditions,
                                                   {record.kind: record})
            continue
        if record.kind in exp.records:
            raise RecordError(f"{record.sidecar_path}: kind: experiment {shown(record.experiment)} "
                              f"already has a {record.kind} record "
                              f"({exp.records[record.kind].sidecar_path.name})")
        if record.conditions.key() != exp.conditions.key():
            other = next(iter(exp.records.values()))
            raise RecordError(f"{record.sidecar_path}: conditions: differ from those of "
                              f"{other.sidecar_path.name} in the same experiment "
                              f"{shown(record.experiment)}")
        exp.records[record.kind] = record
    return sorted(groups.values(), key=lambda e: (e.mode, e.frequency, e.name))


# --------------------------------------------------------------------------- track estimators

@dataclass(frozen=True)
class TrackSummary:
    """Steady-state summary of a planar track over a window."""

    radius: float
    """Turning radius (m); NaN in straight swimming."""
    speed: float
    """Mean speed along the track (m/s): R |Omega| when turning, else the slope along the
    principal direction."""
    yaw_rate: float
    """Mean angular rate about the fitted centre (rad/s); NaN in straight swimming."""
    centre: tuple[float, float]
    n: int


def track_summary(t: Any, x: Any, y: Any, *, turning: bool) -> TrackSummary:
    """Radius and speed of the points ``(x, y)`` at times ``t`` (one window)."""

    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if t.size < 5:
        raise ValueError(f"track: only {t.size} point(s) in the steady window (need 5)")
    if turning:
        xc, yc, radius, _ = fit_circle(x, y)
        if not math.isfinite(radius):
            return TrackSummary(math.inf, math.nan, 0.0, (xc, yc), t.size)
        phi = np.unwrap(np.arctan2(y - yc, x - xc))
        omega = float(np.polyfit(t, phi, 1)[0])
        return TrackSummary(float(radius), float(radius * abs(omega)), omega, (xc, yc), t.size)
    pts = np.column_stack([x - x.mean(), y - y.mean()])
    _, _, vt = np.linalg.svd(pts, full_matrices=False)
    s = pts @ vt[0]
    speed = abs(float(np.polyfit(t, s, 1)[0]))
    return TrackSummary(math.nan, speed, math.nan, (float(x.mean()), float(y.mean())), t.size)


def track_summary_se(t: Any, x: Any, y: Any, summary: TrackSummary,
                     sigma: float) -> tuple[float, float]:
    """Standard errors (radius, speed) of :func:`track_summary` for white position noise of
    standard deviation ``sigma`` (m) per coordinate, to first order.

    Radius: the geometric circle fit's ``sigma^2 (J^T J)^-1`` with ``J_i = d(|p_i - c| - R)/d(c,
    R)``; speed: the polar-angle slope's regression error with ``sigma_phi = sigma / R``.
    """
    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if not (sigma > 0) or t.size < 5:
        return math.nan, math.nan
    tt = t - t.mean()
    sxx = float(tt @ tt)
    if math.isfinite(summary.radius):
        xc, yc = summary.centre
        rho = np.hypot(x - xc, y - yc)
        jac = np.column_stack([-(x - xc) / rho, -(y - yc) / rho, -np.ones_like(rho)])
        cov = sigma**2 * np.linalg.pinv(jac.T @ jac)
        se_r = math.sqrt(max(cov[2, 2], 0.0))
        se_omega = sigma / summary.radius / math.sqrt(sxx)
        se_v = math.hypot(abs(summary.yaw_rate) * se_r, summary.radius * se_omega)
        return se_r, se_v
    return math.nan, sigma / math.sqrt(sxx)


def rigid_align(src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotation ``R`` and translation ``c`` minimising ``|src R^T + c - dst|`` (Kabsch, 2-D,
    no reflection); returns ``(aligned src, R, c)``. ``src``, ``dst``: (n, 2)."""
    src = np.asarray(src, dtype=np.float64)
    dst = np.asarray(dst, dtype=np.float64)
    ms, md = src.mean(axis=0), dst.mean(axis=0)
    h = (src - ms).T @ (dst - md)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    rot = vt.T @ np.diag([1.0, d]) @ u.T
    c = md - ms @ rot.T
    return src @ rot.T + c, rot, c


def camera_noise(tau: np.ndarray, points: np.ndarray, sim: SimData) -> float:
    """Position noise per coordinate (m) of camera ``points`` at drive times ``tau``: the RMS
    distance to the simulated track after a rigid alignment and a time shift of up to one
    and a half frames (the LED marks the start only to a frame), divided by sqrt 2."""
    dt = float(np.median(np.diff(tau))) if tau.size > 1 else 0.0
    best = math.inf
    for shift in np.linspace(-1.5 * dt, 1.5 * dt, 31):
        t = tau + shift
        pts_sim = np.column_stack([np.interp(t, sim.time, sim["X"]),
                                   np.interp(t, sim.time, sim["Y"])])
        aligned, _, _ = rigid_align(pts_sim, points)
        best = min(best, float(np.mean(np.sum((aligned - points) ** 2, axis=1))))
    return math.sqrt(best / 2.0)


# --------------------------------------------------------------------------- objective

@dataclass(frozen=True)
class SwimObjective:
    """What the fit compares, and how much each part weighs (the paper's form by default)."""

    radius: float = 1.0
    """Weight of the relative errors of the steady turning radius."""
    speed: float = 1.0
    """Weight of the relative errors of the steady speed."""
    hinge: float = 1.0
    """Weight of the hinge angles' nRMSE (Eq. 18)."""
    panels: float = 0.0
    """Weight of the panel angles' nRMSE (IMU; a constant bias per channel is profiled out)."""
    hinge_channels: tuple[str, ...] | None = None
    """Encoder channels used (default: the driven fin's hinge -- both fins in straight
    swimming; the passive fin of a turn drifts with the flow and is left to the report)."""
    steady_from_s: float | None = None
    """Start of the steady window on drive time (default: the initial simulation's)."""
    pre_drive_s: float = 0.5
    """Encoder samples from this long before the drive start take part (the onset aligns)."""
    offset_bounds_s: tuple[float, float] = (-3.0, 3.0)
    """Search range of an estimated (``align = "xcorr"``) clock offset, s."""
    sample_rate_hz: float = 200.0
    """Output rate of the simulations (the records are interpolated by cubic splines)."""

    def __post_init__(self) -> None:
        for name in ("radius", "speed", "hinge", "panels"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value < 0:
                raise ValueError(f"objective.{name}: must be a number >= 0, got {shown(value)}")
        if self.radius == self.speed == self.hinge == self.panels == 0:
            raise ValueError("objective: every weight is 0; nothing to fit")
        for name in ("sample_rate_hz", "pre_drive_s", "steady_from_s"):
            value = getattr(self, name)
            if value is None and name == "steady_from_s":
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise ValueError(f"objective.{name}: expected a finite number, got "
                                 f"{shown(value)}")
        if not self.sample_rate_hz > 0:
            raise ValueError(f"objective.sample_rate_hz: must be > 0, got "
                             f"{shown(self.sample_rate_hz)}")
        if self.pre_drive_s < 0:
            raise ValueError(f"objective.pre_drive_s: must be >= 0, got "
                             f"{shown(self.pre_drive_s)}")


@dataclass
class SeriesBlock:
    """Time-series residuals of one clock of one experiment (encoder or IMU)."""

    kind: str
    """``"hinge"`` (encoder) or ``"panels"`` (IMU)."""
    channels: list[str]
    t_record: np.ndarray
    """The samples compared, on the record's own clock (s)."""
    values: list[np.ndarray]
    """Each channel's measured values at ``t_record`` (rad)."""
    norms: list[float]
    """Each channel's Eq. 18 normaliser (rad): its steady mean, or mean absolute value."""
    offset0: float
    """The clock offset (s) the residuals start from."""
    profile_offset: bool
    """The offset is estimated (``align = "xcorr"``): refined in every residual evaluation."""
    remove_bias: bool
    """A constant bias per channel is profiled out (IMU)."""
    weight: float


@dataclass
class ExperimentSetup:
    """An experiment prepared for fitting (:func:`prepare_experiment`): windows, offsets,
    measured summaries, blocks."""

    experiment: Experiment
    duration: float
    """The run length later simulations need (s)."""
    window: tuple[float, float]
    """The steady window on drive time (s): whole cycles where a camera record is compared."""
    camera_time: np.ndarray | None = None
    """The camera's frames on drive time (s)."""
    camera_sel: np.ndarray | None = None
    """The frames inside ``window``."""
    measured: TrackSummary | None = None
    blocks: list[SeriesBlock] = field(default_factory=list)
    clock_offsets: dict[str, float] = field(default_factory=dict)


_PENALTY = 1.0
"""Residual given to every element of a part whose simulation failed (100 % error)."""


def _block_model(t_record: np.ndarray, splines: Sequence[Any], starts: Sequence[float],
                 offset: float, deriv: bool = False) -> list[np.ndarray]:
    """Simulated channels (or their time derivatives) at record times ``t_record`` for clock
    ``offset``; before the drive start the model rests at its initial value."""
    tau = t_record - offset
    before = tau < 0
    out = []
    for spline, y0 in zip(splines, starts):
        if deriv:
            out.append(np.where(before, 0.0, spline(np.maximum(tau, 0.0), 1)))
        else:
            out.append(np.where(before, y0, spline(np.maximum(tau, 0.0))))
    return out


def _driven_channels(mode: str) -> tuple[str, ...]:
    """Hinge channels of the driven fin(s): both in straight swimming, else the driving one."""
    if mode == "straight":
        return ("theta_R", "theta_L")
    return ("theta_L",) if mode == "turn-right" else ("theta_R",)


def _alignment_channel(record: Record, mode: str) -> str:
    """The channel that times a record best: the driven fin's (its motion starts with the
    drive), else the one with the most rapid motion."""

    fin = driven_fin(mode)
    preferred = [c for c in record.channels if c.endswith(f"_{fin}") or f"_{fin}" in c]
    pool = preferred or list(record.channels)
    return max(pool, key=lambda c: float(np.var(np.diff(record.channels[c]))))


def require_camera_time_zero(exp: Experiment, obj: SwimObjective) -> None:
    """Refuse (RecordError, one line) an experiment whose camera record's time zero was
    assumed (:func:`~foldfin.identification.align.require_time_zero`) where ``obj`` compares
    its steady window (a radius or speed weight above 0); a check made before any run."""
    if exp.camera is not None and (obj.radius > 0 or obj.speed > 0):
        require_time_zero(exp.camera, "the camera's steady window (its speed and turning "
                                      "radius)")


def prepare_experiment(exp: Experiment, sim: SimData, obj: SwimObjective) -> ExperimentSetup:
    """An experiment prepared against its simulation at the initial parameters: the steady
    window, the clock offsets (known, else estimated, :func:`~foldfin.identification.align.
    estimate_offset`), the duration later simulations need, the camera's measured summary and
    the encoder/IMU residual blocks. Raises RecordError or ValueError for an experiment that
    cannot be compared."""
    period = 1.0 / exp.frequency
    t_steady = obj.steady_from_s
    if t_steady is None:
        steady = sim.metrics.get("steady_from_s")
        if sim.metrics.get("status") != "ok" or steady is None:
            raise ValueError(f"experiment {shown(exp.name)}: the simulation at the initial "
                             "parameters does not reach a steady state "
                             f"({sim.metrics.get('message', '')}); set "
                             "objective.steady_from_s")
        t_steady = float(steady)
    duration = float(sim.time[-1])
    setup = ExperimentSetup(exp, duration, (t_steady, duration))
    # --- clock offsets: known ones, then estimated ones against the initial simulation
    offsets: dict[str, float] = {}
    for r in exp.records.values():
        if r.align != "xcorr":
            offsets.setdefault(r.clock, float(r.offset_s or 0.0))
    for r in sorted(exp.records.values(), key=lambda r: r.kind != "encoder"):
        if r.align == "xcorr" and r.clock not in offsets:
            if r.kind == "camera":
                raise RecordError(f"{r.sidecar_path}: time.align: a camera record needs "
                                  "'led', 'offset' or 'none'")
            ch = _alignment_channel(r, exp.mode)
            offsets[r.clock] = estimate_offset(r.time, r.channels[ch], sim.time, sim[ch],
                                               bounds=obj.offset_bounds_s)
    setup.clock_offsets = offsets
    # later simulations need only cover the records (the profiled offsets move < 0.2 s)
    ends = [float(r.time[-1]) - offsets[r.clock] for r in exp.records.values()
            if r.time is not None]
    duration = min(duration, max(max(ends) + 0.5, 4.0 * period))
    setup.duration = duration
    setup.window = (t_steady, duration)
    # --- camera: window and measured summary
    cam = exp.camera
    t_end = duration
    if cam is not None and (obj.radius > 0 or obj.speed > 0):
        require_camera_time_zero(exp, obj)
        tau = cam.time - offsets[cam.clock]
        t_end = min(duration, float(tau[-1]))
        n_cycles = math.floor((t_end - t_steady) / period + 1e-9)
        if n_cycles < 2:
            raise RecordError(f"{cam.data_path}: column 'X': the camera record ends at "
                              f"{t_end:.3g} s of drive time, {max(n_cycles, 0)} whole "
                              f"cycle(s) after the steady start {t_steady:.3g} s (need 2)")
        window = (t_steady, t_steady + n_cycles * period)
        sel = (tau >= window[0] - 1e-9) & (tau <= window[1] + 1e-9)
        setup.window = window
        setup.camera_time = tau
        setup.camera_sel = sel
        setup.measured = track_summary(tau[sel], cam["X"][sel], cam["Y"][sel],
                                       turning=exp.mode != "straight")
    # --- encoder / IMU blocks
    for r, weight, kind in ((exp.encoder, obj.hinge, "hinge"),
                            (exp.imu, obj.panels, "panels")):
        if r is None or weight <= 0:
            continue
        channels = list(r.channels)
        if kind == "hinge":
            wanted = obj.hinge_channels if obj.hinge_channels is not None \
                else _driven_channels(exp.mode)
            channels = [c for c in channels if c in wanted]
        if not channels:
            continue
        s0 = offsets[r.clock]
        tau = r.time - s0
        keep = (tau >= -obj.pre_drive_s) & (tau <= duration - 0.1)
        in_window = (tau >= setup.window[0]) & (tau <= setup.window[1])
        if np.count_nonzero(keep) < 10:
            raise RecordError(f"{r.data_path}: column {shown(channels[0])}: fewer than 10 "
                              "samples overlap the simulated run")
        norms = []
        for c in channels:
            ref = r.channels[c][in_window] if in_window.any() else r.channels[c][keep]
            norm = abs(float(np.mean(ref))) if kind == "hinge" \
                else float(np.mean(np.abs(ref)))
            if not norm > 0:
                raise RecordError(f"{r.data_path}: column {shown(c)}: its steady mean is 0; "
                                  "Eq. 18 cannot normalise by it")
            norms.append(norm)
        setup.blocks.append(SeriesBlock(
            kind, channels, r.time[keep], [r.channels[c][keep] for c in channels], norms,
            s0, r.align == "xcorr", kind == "panels", weight))
    if setup.measured is None and not setup.blocks:
        raise ValueError(f"experiment {shown(exp.name)}: nothing to compare (no camera record "
                         "for radius/speed, no encoder record for the hinge, or their "
                         "weights are 0)")
    return setup


def experiment_residuals(setup: ExperimentSetup, sim: SimData, obj: SwimObjective
                         ) -> tuple[np.ndarray, dict[str, Any]]:
    """The residuals of one prepared experiment for one simulation, and what they saw (the
    track summary, the profiled clock offsets); a failed simulation gets the penalty."""
    from scipy.interpolate import CubicSpline

    exp = setup.experiment
    info: dict[str, Any] = {"ok": sim.ok, "message": sim.message}
    out: list[np.ndarray] = []
    if setup.measured is not None:
        turning = exp.mode != "straight"
        n_scalar = int(turning and obj.radius > 0) + int(obj.speed > 0)
        summary = None
        if sim.ok:
            sel = setup.camera_sel
            tau = setup.camera_time[sel]
            try:
                summary = track_summary(tau, np.interp(tau, sim.time, sim["X"]),
                                        np.interp(tau, sim.time, sim["Y"]), turning=turning)
            except ValueError:
                summary = None
        if summary is None or not math.isfinite(summary.speed):
            out.append(np.full(n_scalar, _PENALTY))
        else:
            vals = []
            if turning and obj.radius > 0:
                vals.append(obj.radius * (summary.radius / setup.measured.radius - 1.0))
            if obj.speed > 0:
                vals.append(obj.speed * (summary.speed / setup.measured.speed - 1.0))
            out.append(np.array(vals))
            info["summary"] = summary
    offsets: dict[str, float] = {}
    for block in setup.blocks:
        n = block.t_record.size
        if not sim.ok:
            out.append(np.full(n * len(block.channels), block.weight * _PENALTY
                               / math.sqrt(n)))
            continue
        splines = [CubicSpline(sim.time, sim[c]) for c in block.channels]
        starts = [float(sim[c][0]) for c in block.channels]
        scale = [block.weight / (nm * math.sqrt(n)) for nm in block.norms]
        s = block.offset0
        if block.profile_offset:
            for _ in range(4):
                f = _block_model(block.t_record, splines, starts, s)
                g = _block_model(block.t_record, splines, starts, s, deriv=True)
                num = den = 0.0
                for yv, fv, gv, sc in zip(block.values, f, g, scale):
                    r = yv - fv
                    if block.remove_bias:
                        r = r - r.mean()
                        gv = gv - gv.mean()
                    num += sc * sc * float(r @ gv)
                    den += sc * sc * float(gv @ gv)
                if den <= 0:
                    break
                s -= float(np.clip(num / den, -0.05, 0.05))
        offsets[block.kind] = s
        for yv, fv, sc in zip(block.values,
                              _block_model(block.t_record, splines, starts, s), scale):
            r = fv - yv
            if block.remove_bias:
                r = r - r.mean()
            out.append(sc * r)
    info["offsets"] = offsets
    return np.concatenate(out) if out else np.empty(0), info


class SwimProblem:
    """Residuals of simulations against free-swimming experiments.

    ``base``: the configuration every simulation starts from (the drive conditions of each
    experiment, the run length and the parameter values are applied on top). Call
    :meth:`prepare` once, with the starting values of what is fitted (and of the frozen ones),
    before :meth:`evaluate`: it prepares each experiment (:func:`prepare_experiment`) and lays
    out the residual vector; each evaluation then computes every experiment's residuals
    (:func:`experiment_residuals`).
    """

    def __init__(self, base: Config, experiments: Sequence[Experiment],
                 objective: SwimObjective | None = None) -> None:
        if not experiments:
            raise ValueError("no free-swimming experiments to fit")
        self.base = base
        self.experiments = list(experiments)
        self.objective = objective or SwimObjective()
        self.setups: list[ExperimentSetup] = []
        self.labels: list[str] = []
        self.group_kind: dict[str, str] = {}
        self._durations: dict[str, float] = {}

    # ----------------------------------------------------------------- configs
    def duration_for(self, exp: Experiment) -> float:
        ends = []
        for r in exp.records.values():
            if r.time is None:
                continue
            offset = r.offset_s if r.offset_s is not None else 0.0
            ends.append(float(r.time[-1]) - offset)
        # an estimated offset may shift the record by up to the search range
        margin = max(abs(b) for b in self.objective.offset_bounds_s) \
            if any(r.align == "xcorr" for r in exp.records.values()) else 0.0
        period = 1.0 / exp.frequency if exp.frequency > 0 else 1.0
        return max(max(ends) + margin + 0.25, 4.0 * period)

    def config_for(self, exp: Experiment, values: Mapping[str, float]) -> Config:
        duration = self._durations.get(exp.name) or self.duration_for(exp)
        over = {**exp.conditions.drive_overrides(),
                "run.duration": duration,
                "run.sample_rate": self.objective.sample_rate_hz, **values}
        return self.base.with_overrides(over)

    def configs(self, values_list: Sequence[Mapping[str, float]]) -> list[Config]:
        return [self.config_for(exp, values) for values in values_list
                for exp in self.experiments]

    # ----------------------------------------------------------------- prepare
    def prepare(self, evaluator: Evaluator, values: Mapping[str, float]) -> list[SimData]:
        """Fix the steady windows, the initial clock offsets and the residual layout from
        simulations at ``values``; returns those simulations."""
        self._durations = {}
        sims = evaluator.run(self.configs([values]))
        self.setups = []
        for exp, sim in zip(self.experiments, sims):
            if not sim.ok:
                raise ValueError(f"experiment {shown(exp.name)}: the simulation at the initial "
                                 f"parameters failed: {sim.message}")
            setup = prepare_experiment(exp, sim, self.objective)
            self._durations[exp.name] = setup.duration
            self.setups.append(setup)
        self.labels, self.group_kind = [], {}
        for setup in self.setups:
            self.labels += self._labels(setup)
        return sims

    def _labels(self, setup: ExperimentSetup) -> list[str]:
        obj = self.objective
        out: list[str] = []
        if setup.measured is not None:
            if setup.experiment.mode != "straight" and obj.radius > 0:
                out.append("radius")
                self.group_kind["radius"] = "scalar"
            if obj.speed > 0:
                out.append("speed")
                self.group_kind["speed"] = "scalar"
        for block in setup.blocks:
            for c in block.channels:
                g = f"{block.kind}:{setup.experiment.name}:{c}"
                out += [g] * block.t_record.size
                self.group_kind[g] = "series"
        return out

    # ----------------------------------------------------------------- residuals
    def residuals(self, sims: Sequence[SimData]) -> tuple[np.ndarray, list[dict[str, Any]]]:
        """The residual vector for one parameter vector (one simulation per experiment)."""
        parts, infos = [], []
        for setup, sim in zip(self.setups, sims):
            r, info = experiment_residuals(setup, sim, self.objective)
            parts.append(r)
            infos.append(info)
        return np.concatenate(parts), infos

    def evaluate(self, evaluator: Evaluator, values_list: Sequence[Mapping[str, float]]
                 ) -> list[tuple[np.ndarray, list[dict[str, Any]], list[SimData]]]:
        """``(residuals, infos, simulations)`` for each parameter mapping; all simulations
        run in one parallel batch."""
        configs, index = [], []
        for k, values in enumerate(values_list):
            for exp in self.experiments:
                try:
                    configs.append(self.config_for(exp, values))
                    index.append(k)
                except ValueError as exc:  # an invalid value: a failed evaluation
                    configs.append(None)
                    index.append((k, str(exc)))
        runnable = [c for c in configs if c is not None]
        sims_iter = iter(evaluator.run(runnable))
        sims = [next(sims_iter) if c is not None else SimData(False, str(i[1]))
                for c, i in zip(configs, index)]
        n = len(self.experiments)
        out = []
        for k in range(len(values_list)):
            chunk = sims[k * n:(k + 1) * n]
            r, infos = self.residuals(chunk)
            out.append((r, infos, chunk))
        return out

    # ----------------------------------------------------------------- noise floors
    def scalar_noise(self, sims: Sequence[SimData]) -> dict[str, list[float]]:
        """Measurement-noise standard errors of the weighted radius/speed residuals.

        The camera's position noise is the RMS of the camera track minus the simulated track
        (rigidly aligned, over the steady window) at the fitted parameters; it is propagated
        by :func:`track_summary_se`.
        """
        obj = self.objective
        out: dict[str, list[float]] = {"radius": [], "speed": []}
        for setup, sim in zip(self.setups, sims):
            if setup.measured is None or not sim.ok:
                continue
            cam = setup.experiment.camera
            sel = setup.camera_sel
            tau = setup.camera_time[sel]
            pts_cam = np.column_stack([cam["X"][sel], cam["Y"][sel]])
            sigma = camera_noise(tau, pts_cam, sim)
            se_r, se_v = track_summary_se(tau, pts_cam[:, 0], pts_cam[:, 1], setup.measured,
                                          sigma)
            if setup.experiment.mode != "straight" and obj.radius > 0:
                out["radius"].append(obj.radius * se_r / setup.measured.radius)
            if obj.speed > 0:
                out["speed"].append(obj.speed * se_v / setup.measured.speed)
        return out
