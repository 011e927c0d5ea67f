"""Bench tests of a bending panel: its bending stiffness E t^3 / 12 and loss factor eta.

A panel clamped at its joint line, in air, is filmed edge-on (``foldfin track-panel`` with a
``[bending]`` table) and its normal deflection tracked at two chord stations: near the tip
(channel ``tip``) and at mid-chord (``mid``), m. Its records are the bench's two kinds with
these channels in place of ``angle``:

* ``load_deflection``: static tip loads ``force`` (N, normal to the panel at
  ``conditions.load_station_m``, default the longest chord D) against the deflections. The
  linearised clamped panel (:mod:`foldfin.model.flexible.beam`) deflects at a station ``s`` by
  ``w = F c(s) / (E t^3)`` with ``c(s)`` (m^2) the deflection per newton of the panel whose
  ``E t^3`` is 1 N m (its springs scale as E t^3), so one ordinary least-squares line through
  the origin of ``w`` on ``x = F c(s)`` has the slope ``1 / (E t^3)``; all points of a fin's
  records are pooled.
* ``free_decay``: the tip released from a static shape. A damped sinusoid fitted to it
  (:func:`fit_ringdown`) gives the damped frequency and the decay rate ``sigma``, so the
  natural frequency ``omega_n`` and ``zeta = sigma / omega_n`` (the logarithmic decrement is
  ``2 pi sigma / omega_d``); a least-squares fit of the whole trace, because a stiff panel
  rings with few frames a cycle (TPU: 35 Hz, 7 frames at 240 fps), too few for the extremes
  of :func:`~foldfin.identification.bench.fit_free_decay`. The first bending frequency scales
  as ``sqrt(E t^3)`` at a given mass
  (:func:`~foldfin.model.flexible.beam.first_frequency`), so ``E t^3 = (omega_n /
  omega_unit)^2`` with ``omega_unit`` the first frequency of the panel whose E t^3 is 1 N m;
  the structural damping ``eta k_j / omega_1`` of the model damps the first mode at ``zeta =
  eta / 2`` exactly, so ``eta = 2 zeta``.

The panel (the trapezoid, thickness, density and the segments of the chain the fit refers to)
comes from the record's conditions (``panel_span_m``, ``panel_root_chord_m``,
``panel_tip_chord_m``, ``panel_thickness_m``, ``panel_density_kg_m3``, ``panel_segments``;
each absent key the paper's panel, :class:`~foldfin.config.params.FinPanel`, and
:data:`~foldfin.config.params.MAX_SEGMENTS` segments), the stations of the tracked points from
``tip_station_m`` and ``mid_station_m``. The static and the dynamic E t^3 are combined by
inverse-variance weighting; E is ``E t^3 / t^3``.

Units: SI throughout (m, N, N m, rad/s; Hz where a name says so).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from foldfin.config.params import MAX_SEGMENTS, FinPanel
from foldfin.formats.document import Block, Document, to_markdown
from foldfin.formats.text import shown
from foldfin.identification.bench import fit_line, rows_csv
from foldfin.identification.record_format import Record, RecordError
from foldfin.model.flexible.beam import clamped_panel
from foldfin.model.flexible.segments import Outline, Segments, chain

__all__ = ["DISAGREEMENT", "BenchPanel", "BendingRow", "Ringdown", "bending_blocks",
           "bending_csv", "bending_markdown", "bending_records", "bending_table", "fit_ringdown",
           "point_load", "static_shape"]


def point_load(seg: Segments, force: float, station: float) -> np.ndarray:
    """The generalised forces (N m) on the bending angles of a force ``force`` (N) normal to
    the straight panel of segments ``seg`` at chord station ``station`` (m):
    ``Q_a = F max(station - x_a, 0)``."""
    return force * np.maximum(station - seg.edges[1:-1], 0.0)


def static_shape(seg: Segments, force: float, station: float) -> np.ndarray:
    """The bending angles (rad) of the clamped panel of segments ``seg`` under ``force`` (N)
    at ``station`` (m), linear theory: ``K^-1 Q``."""
    return np.linalg.solve(np.diag(seg.stiffness), point_load(seg, force, station))


DISAGREEMENT = 0.05
"""The relative difference of the static and the dynamic E t^3 beyond which a row notes it:
five times what the synthetic bench's tracking errs by (about 1 %, docs/identification.md);
their standard errors leave out such biases (codec, geometry), so they set no bound."""

_KEYS = {"span": "panel_span_m", "root_chord": "panel_root_chord_m",
         "tip_chord": "panel_tip_chord_m", "thickness": "panel_thickness_m",
         "density": "panel_density_kg_m3"}
"""Each dimension of :class:`BenchPanel` -> its key in a record's ``[conditions]``."""


@dataclass(frozen=True)
class BenchPanel:
    """The panel a bending record was measured on (SI): the trapezoid, the plate's
    ``thickness`` (m) and ``density`` (kg/m^3), and the ``segments`` of the chain the fit
    refers to."""

    span: float
    root_chord: float
    tip_chord: float
    thickness: float
    density: float
    segments: int = MAX_SEGMENTS

    def __post_init__(self) -> None:
        for name, key in _KEYS.items():
            if not getattr(self, name) > 0:
                raise ValueError(f"{key}: must be > 0, got {shown(getattr(self, name))}")
        if not 2 <= self.segments <= MAX_SEGMENTS:
            raise ValueError(f"panel_segments: must be from 2 to {MAX_SEGMENTS}, got "
                             f"{shown(self.segments)}")

    @classmethod
    def from_conditions(cls, conditions: Mapping[str, Any]) -> BenchPanel:
        """The panel of a record's ``[conditions]`` (see the module's docstring)."""
        paper = FinPanel()
        n = conditions.get("panel_segments", MAX_SEGMENTS)
        if isinstance(n, bool) or not isinstance(n, int):
            raise ValueError(f"panel_segments: expected an integer, got {shown(n)}")
        return cls(**{name: float(conditions.get(key, getattr(paper, name)))
                      for name, key in _KEYS.items()}, segments=n)

    @property
    def longest(self) -> float:
        """D: the longest chord, m (the free edge's station)."""
        return max(self.root_chord, self.tip_chord)

    def unit_chain(self) -> Segments:
        """The segments of this panel with E t^3 = 1 N m and no damping."""
        return chain(Outline(self.span, self.root_chord, self.tip_chord), self.segments,
                     thickness=self.thickness, density=self.density,
                     youngs_modulus=1.0 / self.thickness**3, loss_factor=0.0, n_gauss=2)

    def compliance(self, station: float, load_station: float) -> float:
        """c(s): the deflection (m) at ``station`` (m) per newton at ``load_station`` (m) of
        this panel with E t^3 = 1 N m, m^2."""
        seg = self.unit_chain()
        beta = static_shape(seg, 1.0, load_station)
        return float(clamped_panel(seg).point_deflection(beta, station))

    def unit_frequency(self) -> float:
        """omega_unit: the first bending frequency (rad/s) of this panel with E t^3 = 1 N m."""
        return float(clamped_panel(self.unit_chain()).modes()[0][0])


@dataclass(frozen=True)
class BendingRow:
    """One fin's bending panel from the bench, with standard errors (SI)."""

    fin: str
    bending_stiffness: float
    """E t^3 / 12 per unit width, N m (static and dynamic combined)."""
    bending_stiffness_se: float
    youngs_modulus: float
    """E = 12 D / t^3 at the record's thickness, Pa."""
    youngs_modulus_se: float
    et3_static: float
    """E t^3 from the load-deflection records, N m (NaN without one)."""
    et3_static_se: float
    et3_dynamic: float
    """E t^3 from the free-decay frequency, N m (NaN without one)."""
    et3_dynamic_se: float
    loss_factor: float
    """eta = 2 zeta of the first mode (NaN without a free decay)."""
    loss_factor_se: float
    natural_frequency_hz: float
    thickness: float
    shape_ratio: float
    """Measured mid/tip deflection over the model's (1: the panel bends as the chain of
    ``segments`` does; NaN without a mid channel)."""
    n_load_points: int
    n_decay_records: int
    sources: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["sources"] = list(self.sources)
        out["notes"] = list(self.notes)
        return out


def bending_records(records: Iterable[Record]) -> list[Record]:
    """The records of a bending panel among ``records``: bench kinds with a ``tip``
    channel."""
    return [r for r in records if r.kind in ("load_deflection", "free_decay") and "tip" in r]


def _panel(record: Record) -> BenchPanel:
    try:
        return BenchPanel.from_conditions(record.conditions.extra)
    except ValueError as exc:
        raise RecordError(f"{record.sidecar_path}: conditions.{exc}") from None


def _station(record: Record, name: str, panel: BenchPanel) -> float:
    value = record.conditions.extra.get(f"{name}_station_m")
    if value is None:
        if name == "mid":
            return 0.5 * panel.longest
        raise RecordError(f"{record.sidecar_path}: conditions.tip_station_m: missing; a "
                          "bending record needs the chord station of its tip point (m)")
    if not 0 < float(value) <= panel.longest:
        raise RecordError(f"{record.sidecar_path}: conditions.{name}_station_m: expected a "
                          f"station in (0, {panel.longest:.6g}] m, got {shown(value)}")
    return float(value)


@dataclass(frozen=True)
class Ringdown:
    """A damped sinusoid ``x = c + e^(-sigma tau) (a cos(omega_d tau) + b sin(omega_d tau))``
    fitted to a free decay from ``start`` (s) on (``tau = t - start``), with standard
    errors."""

    damped_frequency: float
    """omega_d, rad/s."""
    damped_frequency_se: float
    decay_rate: float
    """sigma, 1/s."""
    decay_rate_se: float
    start: float
    n: int

    @property
    def natural_frequency(self) -> float:
        """omega_n = sqrt(omega_d^2 + sigma^2), rad/s."""
        return math.hypot(self.damped_frequency, self.decay_rate)

    @property
    def zeta(self) -> float:
        """The damping ratio sigma / omega_n."""
        return self.decay_rate / self.natural_frequency

    @property
    def log_decrement(self) -> float:
        """delta = 2 pi sigma / omega_d: ln of the ratio of successive peaks."""
        return 2 * math.pi * self.decay_rate / self.damped_frequency


def fit_ringdown(t: Any, x: Any) -> Ringdown:
    """The :class:`Ringdown` of a free-decay trace ``x(t)`` (any unit; ``t`` in s) by least
    squares, started where the trace first crosses its rest value (the median of its last
    fifth) after its largest excursion, past the hold, and fitted again a period later where
    six cycles or more follow, past the higher modes. The initial frequency is the peak of the
    windowed, 8 x zero-padded spectrum of that part, the initial decay rate the ratio of its two
    halves' energies; the standard errors are ``s^2 (J^T J)^-1``. Unlike the extremes of
    :func:`~foldfin.identification.bench.fit_free_decay` it needs no samples near each peak:
    any rate above twice the frequency will do. ValueError without an oscillation (a trace
    that never crosses its rest value, or fewer than 2 fitted cycles after it does)."""
    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    good = np.isfinite(t) & np.isfinite(x)
    t, x = t[good], x[good]
    rest = float(np.median(x[-max(5, x.size // 5):]))
    dev = x - rest
    peak = int(np.argmax(np.abs(dev)))
    cross = np.flatnonzero(np.sign(dev[peak:]) != np.sign(dev[peak]))
    if cross.size == 0 or x.size - (peak + int(cross[0])) < 20:
        raise ValueError("free decay: the trace never returns through its rest value; no "
                         "oscillation to fit")
    i0 = peak + int(cross[0])
    omega, sigma, cov = _ringdown_from(t, dev, i0)
    cycles = omega * float(t[-1] - t[i0]) / (2 * math.pi)
    if not cycles >= 2:
        raise ValueError(f"free decay: {cycles:.3g} cycle(s) of oscillation after the release "
                         "(need 2); no ringing to fit")
    if cycles >= 6:  # again a period later: every mode rings at the loss factor's damping
        # ratio, and by then the higher ones (at four times the first's frequency and more)
        # have decayed through four times as many of their periods
        i0 = int(np.searchsorted(t, t[i0] + 2 * math.pi / omega))
        omega, sigma, cov = _ringdown_from(t, dev, i0)
    if not sigma > 0:
        raise ValueError(f"free decay: the trace does not decay (sigma = {sigma:.3g} 1/s)")
    return Ringdown(omega, float(math.sqrt(cov[4, 4])), sigma, float(math.sqrt(cov[3, 3])),
                    float(t[i0]), int(t.size - i0))


def _ringdown_from(t: np.ndarray, dev: np.ndarray, i0: int
                   ) -> tuple[float, float, np.ndarray]:
    """(omega rad/s, sigma 1/s, covariance) of the damped sinusoid fitted to the deviation
    ``dev`` from sample ``i0`` on (:func:`fit_ringdown`)."""
    from scipy.optimize import least_squares

    tau, y = t[i0:] - t[i0], dev[i0:]
    dt = float(np.median(np.diff(tau)))
    spectrum = np.abs(np.fft.rfft(y * np.hanning(y.size), 8 * y.size))
    omega0 = 2 * math.pi * float(np.argmax(spectrum[1:]) + 1) / (8 * y.size * dt)
    half = y.size // 2
    energy = float(np.sum(y[:half] ** 2)), float(np.sum(y[half:2 * half] ** 2))
    sigma0 = max(math.log(max(energy[0], 1e-300) / max(energy[1], 1e-300)) / (half * dt), 0.0)

    def model(p: np.ndarray) -> np.ndarray:
        c, a, b, sigma, omega = p
        env = np.exp(-sigma * tau)
        return c + env * (a * np.cos(omega * tau) + b * np.sin(omega * tau))

    basis = np.exp(-sigma0 * tau)[:, None] * np.column_stack([np.cos(omega0 * tau),
                                                             np.sin(omega0 * tau)])
    ab, *_ = np.linalg.lstsq(basis, y, rcond=None)
    fit = least_squares(lambda p: model(p) - y, [0.0, ab[0], ab[1], sigma0, omega0],
                        x_scale="jac")
    resid = fit.fun
    s2 = float(resid @ resid) / max(y.size - 5, 1)
    cov = s2 * np.linalg.pinv(fit.jac.T @ fit.jac)
    return abs(float(fit.x[4])), float(fit.x[3]), cov


def _combine(values: Sequence[tuple[float, float]]) -> tuple[float, float]:
    """Inverse-variance mean and its standard error of (value, se) pairs (finite ones)."""
    pairs = [(v, s) for v, s in values if math.isfinite(v) and s > 0]
    if not pairs:
        return math.nan, math.nan
    w = np.array([1.0 / s**2 for _, s in pairs])
    v = np.array([v for v, _ in pairs])
    return float(w @ v / w.sum()), float(1.0 / math.sqrt(w.sum()))


def _bending_row(fin: str, group: Sequence[Record]) -> BendingRow:
    nan = math.nan
    notes: list[str] = []
    panels = {_panel(r) for r in group}
    if len(panels) > 1:
        raise RecordError(f"{group[0].sidecar_path}: conditions: the bending records of fin "
                          f"{shown(fin)} describe different panels")
    panel = panels.pop()
    loads = [r for r in group if r.kind == "load_deflection"]
    decays = [r for r in group if r.kind == "free_decay"]
    static = static_se = ratio = nan
    x_all, w_all, ratios = [], [], []
    for r in loads:
        if "force" not in r:
            raise RecordError(f"{r.sidecar_path}: columns: a bending load-deflection record "
                              "needs 'force' (the tip load)")
        load_at = float(r.conditions.extra.get("load_station_m", panel.longest))
        c_tip = panel.compliance(_station(r, "tip", panel), load_at)
        x_all.append(r["force"] * c_tip)
        w_all.append(r["tip"])
        if "mid" in r:
            c_mid = panel.compliance(_station(r, "mid", panel), load_at)
            slope_mid = fit_line(r["force"], r["mid"], through_origin=True).slope
            slope_tip = fit_line(r["force"], r["tip"], through_origin=True).slope
            ratios.append((slope_mid / slope_tip) / (c_mid / c_tip))
    n_points = int(sum(x.size for x in x_all))
    if loads:
        try:
            line = fit_line(np.concatenate(x_all), np.concatenate(w_all), through_origin=True)
        except ValueError as exc:
            raise RecordError(f"{loads[0].sidecar_path}: column 'tip': {exc}") from None
        if not line.slope > 0:
            raise RecordError(f"{loads[0].sidecar_path}: column 'tip': the deflection does not "
                              f"follow the load (slope {line.slope:.3g} 1/(N m)); is the force "
                              "the one that bends the panel towards +tip?")
        static, static_se = 1.0 / line.slope, line.slope_se / line.slope**2
        ratio = float(np.mean(ratios)) if ratios else nan
    else:
        notes.append("no load-deflection record: E t^3 from the free decay alone")
    dynamic: list[tuple[float, float]] = []
    etas: list[tuple[float, float]] = []
    freqs = []
    omega_unit = panel.unit_frequency() if decays else nan
    for r in decays:
        try:
            fit = fit_ringdown(r.time, r["tip"])
        except ValueError as exc:
            raise RecordError(f"{r.data_path}: column 'tip': {exc}") from None
        omega = fit.natural_frequency
        omega_se = math.hypot(fit.damped_frequency * fit.damped_frequency_se,
                              fit.decay_rate * fit.decay_rate_se) / omega
        et3 = (omega / omega_unit) ** 2
        dynamic.append((et3, 2 * et3 * omega_se / omega))  # E t^3 ~ omega_n^2
        etas.append((2 * fit.zeta, 2 * fit.decay_rate_se / omega))
        freqs.append(omega / (2 * math.pi))
    if not decays:
        notes.append("no free-decay record: eta not measured")
    dyn, dyn_se = _combine(dynamic)
    eta, eta_se = _combine(etas)
    et3, et3_se = _combine([(static, static_se), (dyn, dyn_se)])
    if loads and decays and abs(dyn / static - 1) > DISAGREEMENT:
        notes.append(f"E t^3 from the decay differs from the static one by "
                     f"{100 * (dyn / static - 1):+.1f} %: a decay filmed at fewer than 4 frames "
                     "a cycle aliases; a panel other than the conditions' misleads both")
    t3 = panel.thickness**3
    return BendingRow(
        fin=fin, bending_stiffness=et3 / 12, bending_stiffness_se=et3_se / 12,
        youngs_modulus=et3 / t3, youngs_modulus_se=et3_se / t3,
        et3_static=static, et3_static_se=static_se, et3_dynamic=dyn, et3_dynamic_se=dyn_se,
        loss_factor=eta, loss_factor_se=eta_se,
        natural_frequency_hz=float(np.mean(freqs)) if freqs else nan,
        thickness=panel.thickness, shape_ratio=ratio, n_load_points=n_points,
        n_decay_records=len(decays), sources=tuple(r.sidecar_path.name for r in group),
        notes=tuple(notes))


def bending_table(records: Iterable[Record]) -> list[BendingRow]:
    """One :class:`BendingRow` per fin (``conditions.fin``, else the experiment) of the
    bending records among ``records`` (:func:`bending_records`); empty without any."""
    fins: dict[str, list[Record]] = {}
    for r in bending_records(records):
        fins.setdefault(str(r.conditions.fin or r.experiment), []).append(r)
    return [_bending_row(fin, group) for fin, group in fins.items()]


def _pm(value: float, se: float, fmt: str) -> str:
    if not math.isfinite(value):
        return "—"
    return f"{value:{fmt}} ± {se:.2g}" if math.isfinite(se) else f"{value:{fmt}}"


def bending_blocks(rows: Sequence[BendingRow]) -> list[Block]:
    """The bending table (values ± one standard error) and its notes, as document blocks."""
    doc = Document()
    doc.table(["Fin type", "E t³/12 (N m)", "E (MPa)", "η", "f₁ (Hz)", "E t³ static (N m)",
               "E t³ decay (N m)", "mid/tip vs model"],
              [[r.fin, _pm(r.bending_stiffness, r.bending_stiffness_se, ".4g"),
                _pm(r.youngs_modulus / 1e6, r.youngs_modulus_se / 1e6, ".4g"),
                _pm(r.loss_factor, r.loss_factor_se, ".4f"),
                _pm(r.natural_frequency_hz, math.nan, ".4g"),
                _pm(r.et3_static, r.et3_static_se, ".4g"),
                _pm(r.et3_dynamic, r.et3_dynamic_se, ".4g"),
                _pm(r.shape_ratio, math.nan, ".3f")] for r in rows])
    notes = [f"{r.fin}: {note}" for r in rows for note in r.notes]
    if notes:
        doc.ul(notes)
    return doc.blocks


def bending_markdown(rows: Sequence[BendingRow]) -> str:
    """The bending table as Markdown."""
    return to_markdown(bending_blocks(rows))


def bending_csv(rows: Sequence[BendingRow]) -> str:
    """The bending table as CSV, SI units, one row per fin."""
    return rows_csv(rows, BendingRow)
