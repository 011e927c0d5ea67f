"""The validation report of an identification: Markdown plus one self-contained HTML file.

Contents: the fitted values with their intervals (and the known truth for synthetic data), the
correlations and identifiability warnings of each stage, the bench Table I, the drop test and
the added masses against Table II, the steady-state comparison with the paper's relative errors
(straight speed, turning speed, turning radius), the nRMSE table in the form of Table III, and,
for every experiment, measured and simulated channels overlaid.

nRMSE (Eq. 18, :func:`foldfin.metrics.nrmse`) over the record from the drive start, normalised
by the measured channel's mean over the steady window; panel angles change sign, so they are
normalised by the mean of their absolute value instead. Velocity ``v_x`` is measured by
differentiating the camera track (Savitzky-Golay, quadratic, about a third of a second) and
projecting it on the measured heading; the model's track, sampled at the same frames, is
differentiated the same way. The IMU's constant bias is left in Table III and reported, with
the nRMSE once it is removed, in a table of its own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from foldfin import paper_values as pv
from foldfin.config.params import BodyHydro
from foldfin.formats.document import Document, to_html, to_markdown
from foldfin.formats.paths import write_text_atomic
from foldfin.identification.bench import table_blocks
from foldfin.identification.body import drop_position
from foldfin.identification.result import IdentificationResult
from foldfin.identification.swim import Experiment, rigid_align, track_summary
from foldfin.metrics import nrmse, savgol_derivative, savgol_window
from foldfin.views.figure_files import png_bytes, pyplot

DPI = 90
"""Resolution of the report's PNG figures, dots per inch."""

__all__ = ["ExperimentComparison", "build_report", "compare_experiment", "write_report"]

TABLE_III_ROWS = tuple(channel for channel, _, _ in pv.TABLE_III)
"""The channels of Table III, in the paper's order."""
_PAPER_NRMSE = {"straight": {channel: s for channel, s, _ in pv.TABLE_III},
                "turning": {channel: t for channel, _, t in pv.TABLE_III}}
_STEADY_ERRORS = {"straight speed": "rel_error_straight_speed",
                  "turning speed": "rel_error_turning_speed",
                  "turning radius": "rel_error_turning_radius"}
"""Each mean steady-state relative error of the report -> its key in :mod:`foldfin.paper_values`."""


@dataclass
class ExperimentComparison:
    """One experiment, measured against the fitted model."""

    experiment: Experiment
    series: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = field(default_factory=dict)
    """channel -> (drive time, measured, model)."""
    nrmse: dict[str, float] = field(default_factory=dict)
    path: tuple[np.ndarray, np.ndarray] | None = None
    """(measured XY, model XY rigidly aligned onto it), over the record from the start."""
    steady: dict[str, float] = field(default_factory=dict)
    offsets: dict[str, float] = field(default_factory=dict)
    norms: dict[str, float] = field(default_factory=dict)
    bias: dict[str, float] = field(default_factory=dict)
    """IMU channels: mean of measured minus model (rad), the sensor's constant bias."""
    nrmse_unbiased: dict[str, float] = field(default_factory=dict)


def _camera_vx(t: np.ndarray, x: np.ndarray, y: np.ndarray,
               heading: np.ndarray | None) -> np.ndarray:
    """Forward speed (m/s) of a track sampled at times ``t`` (s): the Savitzky-Golay velocity
    (quadratic over about a third of a second, at most the whole track) along ``heading``
    (rad; None: the speed). A gap (NaN) stays one: the loader fills short ones and refuses
    the rest."""
    dt = float(np.median(np.diff(t)))
    window = min(savgol_window(0.33, 1.0 / dt, 2), (t.size - 1) | 1)
    vx = savgol_derivative(x, dt, window, 2)
    vy = savgol_derivative(y, dt, window, 2)
    if heading is None:
        return np.hypot(vx, vy)
    return vx * np.cos(heading) + vy * np.sin(heading)


def compare_experiment(setup: Any, sim: Any, info: dict[str, Any]) -> ExperimentComparison:
    """Measured and simulated channels of one prepared experiment (see the module docstring)."""

    exp: Experiment = setup.experiment
    comp = ExperimentComparison(exp, offsets={**setup.clock_offsets})
    if not sim.ok:
        return comp
    window = setup.window
    hinge_offset = info.get("offsets", {}).get("hinge")
    enc = exp.encoder
    if enc is not None and hinge_offset is not None:
        comp.offsets[enc.clock] = hinge_offset

    def add(name: str, tau: np.ndarray, measured: np.ndarray, absolute: bool) -> None:
        model = np.interp(np.maximum(tau, 0.0), sim.time, sim[name])
        comp.series[name] = (tau, measured, model)
        after = tau >= 0
        steady = (tau >= window[0]) & (tau <= window[1])
        ref = measured[steady] if steady.any() else measured[after]
        norm = float(np.mean(np.abs(ref))) if absolute else float(np.mean(ref))
        if after.sum() >= 2 and norm != 0 and math.isfinite(norm):
            comp.norms[name] = norm
            comp.nrmse[name] = nrmse(model[after], measured[after], ref_mean=norm)

    for rec, absolute in ((exp.encoder, False), (exp.imu, True)):
        if rec is None:
            continue
        offset = comp.offsets.get(rec.clock, rec.offset_s or 0.0)
        tau = rec.time - offset
        keep = tau >= -0.5
        for ch in rec.channels:
            if ch in sim.channels:
                add(ch, tau[keep], rec[ch][keep], absolute)
                if absolute:  # IMU: its constant bias, and the nRMSE without it
                    t_c, meas_c, model_c = comp.series[ch]
                    bias = float(np.mean(meas_c - model_c))
                    comp.bias[ch] = bias
                    after = t_c >= 0
                    norm = comp.norms.get(ch)
                    if norm and after.sum() >= 2:
                        comp.nrmse_unbiased[ch] = nrmse(model_c[after], meas_c[after] - bias,
                                                        ref_mean=norm)
    cam = exp.camera
    if cam is not None and setup.camera_time is not None:
        tau = setup.camera_time
        keep = tau >= 0
        t = tau[keep]
        meas = np.column_stack([cam["X"][keep], cam["Y"][keep]])
        model = np.column_stack([np.interp(t, sim.time, sim["X"]),
                                 np.interp(t, sim.time, sim["Y"])])
        aligned, rot, _ = rigid_align(model, meas)
        comp.path = (meas, aligned)
        if t.size > 8:
            # both sides differentiated alike: the model's track sampled at the frames
            heading = cam["heading"][keep] if "heading" in cam.channels else None
            vx_meas = _camera_vx(t, meas[:, 0], meas[:, 1], heading)
            psi = np.interp(t, sim.time, sim["psi"]) if heading is not None else None
            add_vx = _camera_vx(t, model[:, 0], model[:, 1], psi)
            comp.series["v_x"] = (t, vx_meas, add_vx)
            steady = (t >= window[0]) & (t <= window[1])
            norm = float(np.mean(vx_meas[steady])) if steady.any() else float(np.mean(vx_meas))
            if norm:
                comp.nrmse["v_x"] = nrmse(add_vx, vx_meas, ref_mean=norm)
        if setup.measured is not None:
            sel = setup.camera_sel
            ts = tau[sel]
            model_s = track_summary(ts, np.interp(ts, sim.time, sim["X"]),
                                    np.interp(ts, sim.time, sim["Y"]),
                                    turning=exp.mode != "straight")
            comp.steady = {"radius_measured": setup.measured.radius,
                           "radius_model": model_s.radius,
                           "speed_measured": setup.measured.speed,
                           "speed_model": model_s.speed}
    m = sim.metrics or {}
    comp.steady.update({"model_mean_speed_m_s": m.get("mean_speed_m_s"),
                        "model_turning_radius_m": m.get("turning_radius_m"),
                        "model_steady_from_s": m.get("steady_from_s")})
    return comp


# --------------------------------------------------------------------------- formatting

def _number(value: Any, digits: int = 4) -> str:
    """``value`` to ``digits`` significant digits; a dash for a missing one or NaN."""
    if value is None:
        return "—"
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(v):
        return "—" if math.isnan(v) else ("∞" if v > 0 else "-∞")
    return f"{v:.{digits}g}"


def _signed_percent(value: float) -> str:
    """A relative difference (``0.012``) as a signed percentage (``+1.20 %``)."""
    return "—" if not math.isfinite(value) else f"{100 * value:+.2f} %"


def _truth_values(result: IdentificationResult) -> dict[str, float]:
    truth = result.spec.truth or {}
    values = truth.get("values", {})
    return {str(k): float(v) for k, v in values.items() if isinstance(v, (int, float))}


# --------------------------------------------------------------------------- figures

def _experiment_figure(comp: ExperimentComparison) -> bytes:
    plt = pyplot()

    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5))
    ax = axes[0, 0]
    for ch, colour in (("theta_R", "C0"), ("theta_L", "C1")):
        if ch in comp.series:
            t, meas, model = comp.series[ch]
            ax.plot(t, np.degrees(meas), ".", ms=1.5, color=colour, alpha=0.5,
                    label=f"{ch} measured")
            ax.plot(t, np.degrees(model), "-", lw=0.9, color=colour, label=f"{ch} model")
    ax.set(xlabel="drive time (s)", ylabel="hinge angle (deg)", title="hinges (encoder)")
    ax.legend(fontsize=7, loc="best")
    ax = axes[0, 1]
    for k, ch in enumerate(("gamma_R1", "gamma_R2", "gamma_L1", "gamma_L2")):
        if ch in comp.series:
            t, meas, model = comp.series[ch]
            ax.plot(t, np.degrees(meas), ".", ms=1.2, color=f"C{k}", alpha=0.4)
            ax.plot(t, np.degrees(model), "-", lw=0.8, color=f"C{k}", label=ch)
    ax.set(xlabel="drive time (s)", ylabel="panel angle (deg)",
           title="panels (IMU: dots; model: lines)")
    ax.legend(fontsize=7, loc="best")
    ax = axes[1, 0]
    if comp.path is not None:
        meas, model = comp.path
        ax.plot(meas[:, 0], meas[:, 1], ".", ms=1.5, alpha=0.5, label="camera")
        ax.plot(model[:, 0], model[:, 1], "-", lw=1.0, label="model (rigidly aligned)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=7)
    ax.set(xlabel="X (m)", ylabel="Y (m)", title="path")
    ax = axes[1, 1]
    if "v_x" in comp.series:
        t, meas, model = comp.series["v_x"]
        ax.plot(t, meas, ".", ms=1.5, alpha=0.5, label="camera (differentiated)")
        ax.plot(t, model, "-", lw=0.9, label="model")
        ax.legend(fontsize=7)
    ax.set(xlabel="drive time (s)", ylabel="v_x (m/s)", title="surge velocity")
    fig.suptitle(comp.experiment.label())
    fig.tight_layout()
    return png_bytes(fig, DPI)


def _steady_figure(comps: Sequence[ExperimentComparison]) -> bytes | None:
    plt = pyplot()

    turning = [c for c in comps if c.experiment.mode != "straight" and c.steady]
    straight = [c for c in comps if c.experiment.mode == "straight" and c.steady]
    if not turning and not straight:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for group, marker, name in ((turning, "o", "turning"), (straight, "s", "straight")):
        if not group:
            continue
        f = [c.experiment.frequency for c in group]
        axes[0].plot(f, [c.steady.get("speed_measured") for c in group], marker,
                     mfc="none", label=f"{name} measured")
        axes[0].plot(f, [c.steady.get("speed_model") for c in group], marker + "-",
                     ms=3, label=f"{name} model")
        if name == "turning":
            axes[1].plot(f, [c.steady.get("radius_measured") for c in group], marker,
                         mfc="none", label="measured")
            axes[1].plot(f, [c.steady.get("radius_model") for c in group], marker + "-",
                         ms=3, label="model")
    axes[0].set(xlabel="frequency (Hz)", ylabel="steady speed (m/s)",
                title="speed (Figs. 19-20)")
    axes[1].set(xlabel="frequency (Hz)", ylabel="turning radius (m)",
                title="turning radius (Fig. 21)")
    for ax in axes:
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return png_bytes(fig, DPI)


def _drop_figure(result: IdentificationResult) -> bytes | None:
    plt = pyplot()


    fit, rec = result.drop_fit, result.drop_record
    if fit is None or rec is None:
        return None
    x = rec["x"]
    model = drop_position(rec.time, fit.drag_coefficient, fit.release_time, 0.0,
                          **fit.model)
    sign = 1.0 if x[-1] >= x[0] else -1.0
    model = fit.x0 + sign * model
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    axes[0].plot(rec.time, x, ".", ms=2, label="measured")
    axes[0].plot(rec.time, model, "-", lw=1, label=f"fit, C_D = {fit.drag_coefficient:.4g}")
    axes[0].set(xlabel="t (s)", ylabel="x (m)", title="drop test")
    axes[0].legend(fontsize=8)
    axes[1].plot(rec.time, 1e3 * (x - model), ".", ms=2)
    axes[1].set(xlabel="t (s)", ylabel="residual (mm)", title="residual")
    fig.tight_layout()
    return png_bytes(fig, DPI)


# --------------------------------------------------------------------------- the report

def _nearest(comps: Sequence[ExperimentComparison], straight: bool,
             f: float) -> ExperimentComparison | None:
    pool = [c for c in comps if (c.experiment.mode == "straight") == straight and c.nrmse]
    if not pool:
        return None
    return min(pool, key=lambda c: abs(c.experiment.frequency - f))


_WARNING_WORDS = ("not identifiable", "collinear", "ill-conditioned")


def _is_warning(item: str) -> bool:
    """An identifiability warning (shown as one in the HTML)."""
    return any(word in item for word in _WARNING_WORDS)


def _fitted_values(doc: Document, result: IdentificationResult,
                   truth: dict[str, float]) -> None:
    """The fitted values of every stage, with intervals, correlations and warnings."""
    doc.h(2, "Fitted values")
    for st in result.stages:
        conf = int(round(100 * st.confidence))
        doc.h(3, f"Stage `{st.stage}` ({st.method})")
        doc.p(f"{len(st.free)} free parameter(s), {st.n_residuals} residuals, "
              f"{st.n_simulations} simulations in {st.wall_s:.1f} s; cost "
              f"{st.initial_cost:.4g} → {st.cost:.4g} ({st.message}).")
        header = ["parameter", "key", "value", "std. error", f"{conf} % interval", "initial",
                  "bounds"]
        if truth:
            header += ["truth", "error", "truth inside"]
        rows = []
        for e in st.estimates:
            row = [e.label, f"`{e.name}`", _number(e.value, 6),
                   "frozen" if e.frozen else _number(e.se, 3),
                   "—" if e.frozen else f"[{_number(e.ci[0], 6)}, {_number(e.ci[1], 6)}]",
                   _number(e.initial, 6), f"[{_number(e.lower)}, {_number(e.upper)}]"]
            if truth:
                tv = truth.get(e.name)
                if tv is None or e.frozen:
                    row += ["—", "—", "—"]
                else:
                    row += [_number(tv, 6), _signed_percent(e.value / tv - 1),
                            "yes" if e.ci[0] <= tv <= e.ci[1] else "**no**"]
            rows.append(row)
        doc.table(header, rows, verdicts="truth inside")
        names = [next(e.label for e in st.estimates if e.name == n) for n in st.free]
        if len(names) > 1:
            doc.p("Correlations of the estimates:")
            doc.table([""] + names, [[n] + [_number(st.correlation[i, j], 3)
                                            for j in range(len(names))]
                                     for i, n in enumerate(names)])
        ident = st.identifiability
        doc.p(f"Identifiability: condition number of the noise-weighted, relative Jacobian "
              f"{_number(ident.condition_number, 3)}; relative standard errors "
              + ", ".join(f"{n} {100 * v:.2g} %" for n, v in ident.relative_se.items()) + ".")
        if st.warnings:
            doc.p("Warnings:")
            doc.ul(st.warnings, flag=_is_warning)
        else:
            doc.p("No identifiability warnings: every free parameter is determined by the data.")
        groups = [[g, str(int(v["n"])), _number(v["rms"], 3), _number(v["sigma"], 3),
                   _number(v["floor"], 3), _number(v["inflation"], 3)]
                  for g, v in st.groups.items()]
        doc.p("Residual groups (weighted units): the noise level σ of each enters the "
              "intervals; 'floor' is the camera-noise bound of radius and speed, 'inflation' "
              "the autocorrelation factor of a time series.")
        doc.table(["group", "n", "rms", "σ", "floor", "inflation"], groups)



def _bench_and_body(doc: Document, result: IdentificationResult,
                    truth: dict[str, float]) -> None:
    """Table I from the bench, the drop test's C_D and the added masses (Secs. 4.2, 4.4)."""
    spec = result.spec
    if result.bench_rows:
        doc.h(2, "Bench tests (Table I)")
        doc.p("Stiffness: one least-squares line per side of the joint; damping: logarithmic "
              "decrement of the free decay, exact relation δ = 2πζ/√(1-ζ²), "
              "b_f = 2ζ√(k_f J_p). Values ± one standard error.")
        for block in table_blocks(result.bench_rows):
            if block.kind == "ul":
                doc.ul(block.items, flag=_is_warning)
            else:
                doc.blocks.append(block)
        if result.bench_row is not None and "bench" in result.applied:
            doc.p(f"Fin `{result.bench_row.fin}` sets the joint of the swimming model: "
                  + ", ".join(f"`{k}` = {_number(v, 5)}"
                              for k, v in result.applied["bench"].items())
                  + ".")
        bench_truth = (spec.truth or {}).get("bench", {})
        if bench_truth:
            rows = []
            for r in result.bench_rows:
                tv = bench_truth.get(r.fin)
                if not tv:
                    continue
                for key, val, se in (("k_soft", r.k_soft, r.k_soft_se),
                                     ("k_stiff", r.k_stiff, r.k_stiff_se),
                                     ("damping", r.damping, r.damping_se)):
                    t = float(tv[key])
                    rows.append([r.fin, key, _number(val, 5), _number(se, 3), _number(t, 5),
                                 _signed_percent(val / t - 1),
                                 "yes" if abs(val - t) <= 1.96 * se else "**no**"])
            doc.table(["fin", "quantity", "estimate", "std. error", "truth", "error",
                       "truth within 1.96 se"], rows, verdicts="truth within 1.96 se")
    doc.h(2, "Body coefficients")
    if result.drop_fit is not None:
        d = result.drop_fit
        doc.p(f"Drop test (model: (m + m_x + M) dv/dt = M g − ½ ρ S C_D v², whole record "
              f"fitted): C_D = {d.drag_coefficient:.5g} ± {d.drag_coefficient_se:.2g} "
              f"(95 % interval [{d.ci95[0]:.5g}, {d.ci95[1]:.5g}]), release at "
              f"{d.release_time:.3f} s, terminal speed {d.terminal_speed:.3f} m/s, RMS residual "
              f"{1e3 * d.rms_residual:.2f} mm over {d.n} samples.")
        tv = truth.get("body_hydro.drag_coefficient")
        if tv:
            doc.p(f"Known C_D = {tv:.5g}: error {_signed_percent(d.drag_coefficient / tv - 1)}, "
                  f"{'inside' if d.ci95[0] <= tv <= d.ci95[1] else 'outside'} the interval.")
        png = _drop_figure(result)
        if png:
            caption = "Drop test: measured position and the fitted model"
            doc.figure("figures/drop_test.png", caption, png=png, caption=caption)
    s = result.spheroid
    cfg = result.config.body_hydro
    table2 = BodyHydro()  # the values Table II prints are the defaults
    doc.p(f"Added masses from a prolate spheroid a = {s.a:g} m, b = {s.b:g} m (a/b = "
          f"{s.a / s.b:.3g}; Lamb's k1 = {s.k1:.4f}, k2 = {s.k2:.4f}, k' = {s.k_rot:.4f}; "
          f"displaced mass {s.displaced_mass:.4g} kg). The model uses the "
          f"{'spheroid' if spec.added_mass == 'spheroid' else 'configuration'}'s values.")
    doc.table(["", "m_x (kg)", "m_y (kg)", "J_z (kg m²)"],
              [["spheroid (Lamb)", _number(s.m_x), _number(s.m_y), _number(s.j_z)],
               ["Table II", _number(table2.added_mass_x), _number(table2.added_mass_y),
                _number(table2.added_inertia_z)],
               ["used", _number(cfg.added_mass_x), _number(cfg.added_mass_y),
                _number(cfg.added_inertia_z)]])



def _steady_state(doc: Document, comps: list[ExperimentComparison]) -> None:
    """Steady radius and speed, measured against simulated, and their mean errors."""
    doc.h(2, "Steady state")
    doc.p("Radius and speed of the camera track and of the simulated track by the same "
          "estimator over the same whole steady cycles (circle fit; speed R|Ω|, straight: "
          "slope along the track).")
    rows = []
    errs: dict[str, list[float]] = {k: [] for k in _STEADY_ERRORS}
    for c in comps:
        st = c.steady
        if "speed_measured" not in st:
            continue
        ev = st["speed_model"] / st["speed_measured"] - 1
        er = (st["radius_model"] / st["radius_measured"] - 1
              if c.experiment.mode != "straight" else math.nan)
        key = "straight speed" if c.experiment.mode == "straight" else "turning speed"
        errs[key].append(abs(ev))
        if math.isfinite(er):
            errs["turning radius"].append(abs(er))
        rows.append([c.experiment.mode, _number(c.experiment.frequency),
                     _number(st["speed_measured"]), _number(st["speed_model"]),
                     _signed_percent(ev), _number(st.get("radius_measured")),
                     _number(st.get("radius_model")), _signed_percent(er)])
    doc.table(["mode", "f (Hz)", "V measured (m/s)", "V model", "error", "R measured (m)",
               "R model", "error"], rows)
    doc.table(["mean relative error", "this fit", "paper (Sec. 5.3)"],
              [[k, f"{100 * float(np.mean(v)):.2f} %" if v else "—",
                pv.get(_STEADY_ERRORS[k]).text] for k, v in errs.items()])
    png = _steady_figure(comps)
    if png:
        caption = "Steady speed and turning radius against frequency"
        doc.figure("figures/steady_state.png", caption, png=png, caption=caption)


def _nrmse(doc: Document, comps: list[ExperimentComparison], spec: Any) -> None:
    """nRMSE in the form of Table III at the report frequency, then of every experiment."""
    doc.h(2, "nRMSE (Table III)")
    f_rep = float(spec.report.get("frequency_hz", 0.75))
    cols = [("straight", _nearest(comps, True, f_rep)),
            ("turning", _nearest(comps, False, f_rep))]
    cols = [(n, c) for n, c in cols if c is not None]
    if cols:
        header = ["Δ"] + [f"{n} ({c.experiment.frequency:g} Hz)" for n, c in cols] \
            + [f"paper {n}" for n, _ in cols]
        rows = []
        for ch in TABLE_III_ROWS:
            rows.append([f"Δ{ch}"] + [_number(c.nrmse.get(ch), 3) for _, c in cols]
                        + [str(_PAPER_NRMSE[n][ch]) for n, _ in cols])
        doc.table(header, rows)
    doc.p("Every experiment (Eq. 18 over the record from the drive start; panel angles "
          "normalised by their mean absolute value, and with the IMU bias left in):")
    doc.table(["experiment"] + [f"Δ{ch}" for ch in TABLE_III_ROWS],
              [[c.experiment.label()] + [_number(c.nrmse.get(ch), 3) for ch in TABLE_III_ROWS]
               for c in comps])
    imu_ch = TABLE_III_ROWS[3:]
    if any(c.bias for c in comps):
        doc.p("The IMU channels' constant bias (mean of measured minus model, degrees) and "
              "their nRMSE once it is removed:")
        doc.table(["experiment"] + [f"bias {ch} (deg)" for ch in imu_ch]
                  + [f"Δ{ch} unbiased" for ch in imu_ch],
                  [[c.experiment.label()] + [_number(math.degrees(c.bias[ch]), 3)
                                             if ch in c.bias else "—" for ch in imu_ch]
                   + [_number(c.nrmse_unbiased.get(ch), 3) for ch in imu_ch]
                   for c in comps if c.bias])


def _experiments(doc: Document, comps: list[ExperimentComparison]) -> None:
    """One figure per experiment: measured and simulated channels."""
    doc.h(2, "Experiments")
    for c in comps:
        doc.h(3, c.experiment.label())
        doc.p(f"Records: {', '.join(sorted(r.name for r in c.experiment.records.values()))}"
              f"; clock offsets (record time of the drive start): "
              + ", ".join(f"{k} {v:.4f} s" for k, v in c.offsets.items()) + ".")
        name = f"{c.experiment.name}.png".replace(" ", "_")
        caption = f"{c.experiment.label()}: measured and simulated channels"
        doc.figure(f"figures/{name}", caption, png=_experiment_figure(c), caption=caption)


def build_report(result: IdentificationResult) -> Document:
    """The report of ``result`` as a :class:`~foldfin.formats.document.Document`; figures
    carry their PNG bytes under ``figures/``."""
    doc = Document()
    spec = result.spec
    doc.h(1, spec.title)
    doc.p(f"Fit file `{spec.path.name}`; base configuration: {spec.base_label}. "
          f"{result.n_simulations} simulations in {result.wall_s:.1f} s.")
    truth = _truth_values(result)
    _fitted_values(doc, result, truth)
    _bench_and_body(doc, result, truth)
    comps = []
    if result.validation is not None:
        for setup, sim, info in zip(result.validation.setups, result.validation_sims,
                                    result.validation_infos):
            comps.append(compare_experiment(setup, sim, info))
    if comps:
        _steady_state(doc, comps)
        _nrmse(doc, comps, spec)
        _experiments(doc, comps)
    if result.warnings:
        doc.h(2, "All warnings")
        doc.ul(result.warnings, flag=_is_warning)
    return doc


def write_report(result: IdentificationResult, out: str | Path) -> list[Path]:
    """Write ``report.md`` (figures in ``figures/``) and a self-contained ``report.html``."""
    out = Path(out)
    doc = build_report(result)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    written = []
    for src, png in doc.images().items():
        (out / src).write_bytes(png)
        written.append(out / src)
    write_text_atomic(out / "report.md", to_markdown(doc.blocks))  # temporary file, rename
    write_text_atomic(out / "report.html", to_html(doc.blocks, result.spec.title))
    return written + [out / "report.md", out / "report.html"]
