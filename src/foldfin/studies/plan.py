"""The plan of the paper's studies: which runs, at which grids (Secs. 4.3, 5.1-5.4).

Runs are shared between figures: the T2 frequency sweeps serve Figs. 10-12 and 19-23, their
0.75 Hz runs are the transients of Figs. 13-18, and the 0.5 Hz straight T2 run is the
(eps_T, eps_P) = (1, 3) cell of Fig. 9. Beyond the paper, the panel-stiffness figure sweeps
the bending panel's Young's modulus (:func:`panel_points`); its rigid limit is the straight
0.75 Hz T2 run.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from foldfin.config.params import MAX_SEGMENTS, Config
from foldfin.config.presets import FIN_TYPES, get_config

STRAIGHT = "straight"
"""The straight-swimming mode of the plan's runs."""

PANEL_MATERIAL = "TPU"
"""The material of the panel-stiffness figure's bending panels: its density and loss factor
(:data:`foldfin.config.materials.MATERIALS`), the fin's own thickness, the swept modulus."""


# --------------------------------------------------------------------------- the plan

def _frequencies(lo: float, hi: float, step: float) -> tuple[float, ...]:
    n = int(round((hi - lo) / step)) + 1
    return tuple(round(lo + k * step, 10) for k in range(n))


@dataclass(frozen=True)
class Plan:
    """What to run: the grids of the paper's studies."""

    frequencies: tuple[float, ...] = _frequencies(0.5, 2.25, 0.25)
    """Stroke frequencies of Figs. 10-12 and 19-23, Hz (Sec. 5.1: 0.5-2.25 Hz, step 0.25)."""
    fins: tuple[str, ...] = tuple(FIN_TYPES)
    """Fin types of Figs. 10-12."""
    eps_t: tuple[float, ...] = (0.25, 0.5, 1.0, 2.0, 3.0, 4.0)
    """eps_T values of Fig. 9 (Sec. 4.3)."""
    eps_p: tuple[float, ...] = (1.0, 2.0, 3.0, 4.0)
    """eps_P values of Fig. 9 (Sec. 4.3)."""
    eps_frequency: float = 0.5
    """Frequency of Fig. 9, Hz."""
    transient_frequency: float = 0.75
    """Frequency of the transients of Figs. 13-18, Hz (Sec. 5.2)."""
    main_fin: str = "T2"
    """The fin of Figs. 9, 13-23 (Sec. 5.2: the best fin type)."""
    turn_mode: str = "turn-left"
    """Turning mode (Sec. 5.2: left turning, right fin driven)."""
    panel_moduli: tuple[float, ...] = (1e6, 2e6, 6e6, 26e6, 100e6, 400e6)
    """Young's moduli E of the panel-stiffness figure, Pa (TPU is 26 MPa): bending panels of
    :data:`PANEL_MATERIAL` with ``panel_segments`` segments, the main fin straight at the
    transient frequency; empty: no such figure's runs."""
    panel_segments: int = 3
    """Segments per bending panel of that figure (n = 3: the static deflection is exact)."""
    name: str = "full"
    """A label for the report."""

    def __post_init__(self) -> None:
        for fin in (*self.fins, self.main_fin):
            if fin not in FIN_TYPES:
                raise ValueError(f"plan: unknown fin type {fin!r}; known: {', '.join(FIN_TYPES)}")
        if self.main_fin not in self.fins:
            raise ValueError(f"plan: main_fin {self.main_fin!r} must be one of fins")
        if self.transient_frequency not in self.frequencies:
            raise ValueError("plan: transient_frequency must be one of frequencies")
        if not (self.frequencies and self.eps_t and self.eps_p):
            raise ValueError("plan: empty frequency or ratio grid")
        if not all(e > 0 for e in self.panel_moduli):
            raise ValueError(f"plan: panel_moduli must be positive (Pa), got "
                             f"{self.panel_moduli!r}")
        if not 2 <= self.panel_segments <= MAX_SEGMENTS:
            raise ValueError(f"plan: panel_segments must be in [2, {MAX_SEGMENTS}], got "
                             f"{self.panel_segments!r}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


FULL = Plan()
"""Every study at the paper's grids: 24 + 64 = 88 runs less the shared one, 87 runs, and 6
bending-panel runs."""

QUICK = Plan(frequencies=(0.5, 0.75, 1.0), fins=("T2", "T4"), eps_t=(0.5, 1.0),
             eps_p=(2.0, 3.0), panel_moduli=(6e6, 26e6), name="quick")
"""A reduced plan (every figure, fewer points: 15 runs and 2 bending-panel runs) for tests
and a first look."""


@dataclass(frozen=True)
class StudyPoint:
    """One run of the plan; the key that shares runs between figures."""

    fin: str
    mode: str
    frequency: float
    eps_t: float
    eps_p: float
    segments: int = 1
    """Segments per panel: 1, the fin's rigid panel; more, a bending panel of
    :data:`PANEL_MATERIAL`."""
    youngs_modulus: float = 0.0
    """The bending panel's E, Pa (0 for the rigid panel)."""

    @property
    def label(self) -> str:
        panel = (f" {PANEL_MATERIAL} panel n={self.segments} E={self.youngs_modulus:g} Pa"
                 if self.segments > 1 else "")
        return (f"{self.fin} {self.mode} {self.frequency:g} Hz "
                f"eps_T={self.eps_t:g} eps_P={self.eps_p:g}{panel}")


def plan_points(plan: Plan, base: Config) -> list[StudyPoint]:
    """The distinct runs of ``plan``; sweep points use ``base``'s eps_T, eps_P (paper: 1, 3)."""
    eps_t0, eps_p0 = base.drive.eps_t, base.drive.eps_p
    points: list[StudyPoint] = []
    seen: set[StudyPoint] = set()

    def add(point: StudyPoint) -> None:
        if point not in seen:
            seen.add(point)
            points.append(point)

    for fin in plan.fins:
        for mode in (STRAIGHT, plan.turn_mode):
            for f in plan.frequencies:
                add(StudyPoint(fin, mode, float(f), eps_t0, eps_p0))
    for et in plan.eps_t:
        for ep in plan.eps_p:
            add(StudyPoint(plan.main_fin, STRAIGHT, float(plan.eps_frequency), float(et),
                           float(ep)))
    return points


def panel_points(plan: Plan, base: Config) -> list[StudyPoint]:
    """The runs of the panel-stiffness figure: the main fin straight at the transient
    frequency with ``base``'s eps_T, eps_P and a bending panel of each ``plan.panel_moduli``
    (the rigid limit is that point of :func:`plan_points`)."""
    return [StudyPoint(plan.main_fin, STRAIGHT, float(plan.transient_frequency),
                       base.drive.eps_t, base.drive.eps_p, plan.panel_segments, float(e))
            for e in plan.panel_moduli]


def panel_values(point: StudyPoint) -> dict[str, Any]:
    """The ``panel`` fields of ``point`` (none for the rigid panel)."""
    if point.segments == 1:
        return {}
    return {"panel.segments": point.segments, "panel.material": PANEL_MATERIAL,
            "panel.youngs_modulus": point.youngs_modulus}


def point_config(point: StudyPoint, preset: str, duration: float | None = None) -> Config:
    """The configuration of ``point`` in preset ``preset``."""
    over: dict[str, Any] = {"drive.mode": point.mode, "drive.frequency": point.frequency,
                            "drive.eps_t": point.eps_t, "drive.eps_p": point.eps_p,
                            **panel_values(point)}
    if duration is not None:
        over["run.duration"] = float(duration)
    return get_config(preset, point.fin).with_overrides(over)


def plan_tasks(plan: Plan, preset: str, duration: float | None = None) -> list[dict[str, Any]]:
    """One task per distinct run: ``{"point", "config" (nested dict), "keep"}``.

    ``keep`` is set on the runs whose time series the transient figures need (the main fin at
    the transient frequency, straight and turning).
    """
    base = get_config(preset, plan.main_fin)
    tasks = []
    for point in plan_points(plan, base):
        keep = (point.fin == plan.main_fin and point.frequency == plan.transient_frequency
                and point.eps_t == base.drive.eps_t and point.eps_p == base.drive.eps_p)
        tasks.append({"point": point, "config": point_config(point, preset, duration).to_dict(),
                      "keep": keep})
    return tasks


