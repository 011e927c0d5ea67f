"""The numbers the paper reports in Sections 4.3-5.4, each with the section and figure it is from.

This module is data only: what `foldfin reproduce` sets beside the model's figures. Nothing here
is an input of the model (the inputs the paper prints live in :mod:`foldfin.config.params`).

Every entry is a :class:`PaperValue` whose ``kind`` says how the model is compared with it:

``value``
    a number; relative difference ``(model - paper) / paper``.
``range``
    a band ``(lo, hi)`` that the model's values over a sweep should span; the model's minimum
    and maximum are compared with ``lo`` and ``hi``.
``upper``
    an upper bound; the model's maximum over a sweep must stay below it.
``location``
    where a curve peaks, a frequency ``value`` (Hz) or a band ``(lo, hi)``.
``cell``
    a grid cell ``(eps_T, eps_P)`` (Fig. 9).
``claim``
    a statement about a trend or an ordering (``value`` is the expected answer as text).
``reference``
    a number that compares simulation with the experiment (nRMSE, relative errors); the model
    alone cannot reproduce it without the experimental records, so it is reported as printed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["KINDS", "PAPER", "PAPER_VALUES", "TABLE_III", "TABLE_IV", "PaperValue", "by_figure",
           "get"]

KINDS = ("value", "range", "upper", "location", "cell", "claim", "reference")

PAPER = ("Dynamic Analysis of a Robotic Fish Propelled by Flexible Folding Pectoral Fins "
         "(Sections 4.3-5.4)")
"""The source of every value here."""


@dataclass(frozen=True)
class PaperValue:
    """One number (or band, or claim) that the paper reports."""

    key: str
    """Identifier, unique in :data:`PAPER_VALUES`."""
    quantity: str
    """What is measured, in words."""
    kind: str
    """How the model is compared with it (one of :data:`KINDS`)."""
    value: Any
    """The number, the band ``(lo, hi)``, the cell ``(eps_T, eps_P)`` or the expected claim."""
    unit: str
    """SI-style unit of ``value`` ("" for dimensionless or text)."""
    text: str
    """The value as the paper prints it."""
    source: str
    """Section, figure or table of the paper."""
    figures: tuple[str, ...]
    """The ids of the reproduced figures (``fig09`` ... ``fig23``, ``table3``, ``table4``) that
    show this value."""
    note: str = ""
    """Context (which fin, mode and frequency range the paper means)."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"PaperValue {self.key}: unknown kind {self.kind!r}")


_SWEEP = "fin T2, 0.5-2.25 Hz"

PAPER_VALUES: tuple[PaperValue, ...] = (
    # ---------------------------------------------------------------- Sec. 4.3, Fig. 9
    PaperValue("fig9_best_cell", "ratios of the fastest cell of the eps_T x eps_P grid", "cell",
               (1.0, 3.0), "", "eps_T = 1, eps_P = 3", "Sec. 4.3, Fig. 9", ("fig09",),
               "fin T2, straight, 0.5 Hz, P_m = 0.0156 N m; these ratios drive every later run"),
    # ---------------------------------------------------------------- Sec. 5.1, Figs. 10-12
    PaperValue("straight_speed_max", "highest straight speed of fin T2", "value", 0.231, "m/s",
               "0.231 m/s (0.58 BL/s)", "Abstract; Sec. 5.1, Fig. 10; Table IV",
               ("fig10", "fig19", "table4"), _SWEEP),
    PaperValue("straight_speed_max_bl", "highest straight speed of fin T2, in body lengths",
               "value", 0.58, "BL/s", "0.58 BL/s", "Abstract; Sec. 5.1, Fig. 10; Table IV",
               ("fig10", "fig19", "table4"), _SWEEP + "; BL = 0.4 m"),
    PaperValue("straight_speed_075", "straight speed of fin T2 at 0.75 Hz", "value", 0.231,
               "m/s", "0.231 m/s (0.58 BL/s) at 0.75 Hz", "Abstract; Secs. 5.2-5.3, Figs. 13, 19",
               ("fig13", "fig19"), "the paper's speed peak is at 0.75 Hz"),
    PaperValue("turning_speed_max", "highest turning speed of fin T2", "value", 0.147, "m/s",
               "0.147 m/s (0.37 BL/s)", "Sec. 5.1, Fig. 11", ("fig11", "fig20"),
               _SWEEP + ", left turn (right fin driven)"),
    PaperValue("turning_speed_max_bl", "highest turning speed of fin T2, in body lengths",
               "value", 0.37, "BL/s", "0.37 BL/s", "Sec. 5.1, Fig. 11", ("fig11", "fig20"),
               _SWEEP + ", left turn"),
    PaperValue("peak_band", "frequency of the highest straight speed (fin T2)", "location",
               (0.75, 1.0), "Hz", "the speed is highest between 0.75 and 1 Hz",
               "Sec. 5.1, Fig. 10", ("fig10",), "all fin types, experiment"),
    PaperValue("fastest_fin", "fin type with the highest straight speed", "claim", "T2", "",
               "T2 (the robot swims best with T2)", "Secs. 5.1-5.2, Fig. 10", ("fig10",),
               "highest straight speed over the frequency sweep"),
    PaperValue("slowest_fin", "fin type with the lowest straight speeds", "claim", "T4", "",
               "T4, the stiffest joint, has the lowest speed range", "Sec. 5.1, Fig. 10",
               ("fig10",), "mean straight speed over the frequency sweep"),
    PaperValue("stiff_fins_peak_later", "T3, T4 peak at a higher frequency than T1, T2",
               "claim", "yes", "", "T3, T4 attain their highest speed at a higher frequency "
               "than T1, T2", "Sec. 5.1, Fig. 10", ("fig10",), "straight swimming"),
    PaperValue("radius_falls_with_frequency", "turning radius falls as frequency rises",
               "claim", "yes", "", "generally, the radius values reduce as the frequency "
               "increases", "Sec. 5.1, Fig. 12", ("fig12",),
               "sign of the least-squares slope of radius vs frequency, every fin"),
    PaperValue("stiff_fins_smaller_radius", "T3, T4 turn tighter than T1, T2", "claim", "yes",
               "", "the turning radius of T3, T4 is generally lower than the others",
               "Sec. 5.1, Fig. 12", ("fig12",), "mean radius over the frequency sweep"),
    # ---------------------------------------------------------------- Sec. 5.3, Figs. 19-21
    PaperValue("straight_peak_frequency", "frequency of the highest straight speed (T2)",
               "location", 0.75, "Hz", "0.75 Hz", "Sec. 5.3, Fig. 19", ("fig19",),
               "simulation and experiment"),
    PaperValue("turning_peak_frequency", "frequency of the highest turning speed (T2)",
               "location", 0.75, "Hz", "0.75 Hz", "Sec. 5.3, Fig. 20", ("fig20",),
               "simulation and experiment"),
    PaperValue("turning_radius_range", "turning radius of fin T2 over the frequency sweep",
               "range", (0.25, 0.33), "m", "0.25-0.33 m (0.63-0.83 BL)",
               "Sec. 5.3, Fig. 21; Table IV", ("fig12", "fig21", "table4"), _SWEEP),
    PaperValue("turning_radius_range_bl", "turning radius of fin T2, in body lengths", "range",
               (0.63, 0.83), "BL", "0.63-0.83 BL", "Table IV", ("fig21", "table4"), _SWEEP),
    PaperValue("rel_error_straight_speed", "mean relative error, straight speed, simulation vs "
               "experiment", "reference", 0.089, "", "8.9 %", "Sec. 5.3, Fig. 19", ("fig19",),
               "needs the experimental records"),
    PaperValue("rel_error_turning_speed", "mean relative error, turning speed, simulation vs "
               "experiment", "reference", 0.158, "", "15.8 %", "Sec. 5.3, Fig. 20", ("fig20",),
               "needs the experimental records"),
    PaperValue("rel_error_turning_radius", "mean relative error, turning radius, simulation vs "
               "experiment", "reference", 0.095, "", "9.5 %", "Sec. 5.3, Fig. 21", ("fig21",),
               "needs the experimental records"),
    # ---------------------------------------------------------------- Sec. 5.4, Figs. 22-23
    PaperValue("input_power_max", "mean input power over the frequency sweep", "upper", 0.102,
               "W", "< 102 mW", "Sec. 5.4, Fig. 22", ("fig22",), _SWEEP + ", straight"),
    PaperValue("cot_range", "cost of transport over the frequency sweep", "range", (0.42, 0.58),
               "J/(kg m)", "0.42-0.58 J/kg/m", "Sec. 5.4, Fig. 22", ("fig22",),
               _SWEEP + ", straight"),
    PaperValue("cot_bl_range", "cost of transport per body length", "range", (0.17, 0.23),
               "J/(kg BL)", "0.17-0.23 J/kg/BL", "Sec. 5.4, Fig. 22", ("fig22",),
               _SWEEP + ", straight"),
    PaperValue("mechanical_efficiency_max", "highest mechanical efficiency eta_m", "value",
               0.1153, "", "11.53 %", "Sec. 5.4, Fig. 23", ("fig23",), _SWEEP + ", straight"),
    PaperValue("efficiency_falls_with_frequency", "the robot swims more efficiently at lower "
               "frequencies", "claim", "yes", "", "the robot swims more efficiently at lower "
               "frequencies", "Sec. 5.4, Fig. 23", ("fig23",),
               "sign of the least-squares slope of eta vs frequency"),
    PaperValue("strouhal_075", "Strouhal number at 0.75 Hz", "value", 0.5, "", "St = 0.5",
               "Sec. 5.4, Fig. 23", ("fig23",), "fin T2, straight; optimal band 0.2-0.4"),
)
"""Every number of Sections 4.3-5.4 that a model run can be compared with."""

TABLE_III: tuple[tuple[str, float, float], ...] = (
    # (quantity, straight swimming, turning) -- Sec. 5.2, Table III, nRMSE of Eq. 18
    ("v_x", 0.0039, 0.0044),
    ("theta_R", 0.0068, 0.0097),
    ("theta_L", 0.0076, 0.0939),
    ("gamma_R1", 0.0294, 0.0314),
    ("gamma_R2", 0.0301, 0.0342),
    ("gamma_L1", 0.0221, 0.0419),
    ("gamma_L2", 0.0298, 0.0330),
)
"""Table III (Sec. 5.2): nRMSE (Eq. 18) between simulation and experiment at 0.75 Hz, fin T2.
These compare the model with the experimental records, which the paper does not publish; they
are reported beside Figs. 13-18 as printed."""

TABLE_IV: tuple[dict[str, Any], ...] = (
    {"reference": "Ref. [16]", "speed_m_s": 0.045, "speed_bl_s": 0.33,
     "radius_m": (0.16, 0.18), "radius_bl": (1.07, 1.20)},
    {"reference": "Ref. [17]", "speed_m_s": 0.040, "speed_bl_s": 0.27,
     "radius_m": (0.16, 0.23), "radius_bl": (1.07, 1.53)},
    {"reference": "Ref. [18]", "speed_m_s": 0.045, "speed_bl_s": 0.30,
     "radius_m": (0.23, 0.24), "radius_bl": (1.53, 1.60)},
    {"reference": "Ref. [37]", "speed_m_s": 0.035, "speed_bl_s": 0.09,
     "radius_m": None, "radius_bl": None},
    {"reference": "Present study (paper)", "speed_m_s": 0.231, "speed_bl_s": 0.58,
     "radius_m": (0.25, 0.33), "radius_bl": (0.63, 0.83)},
)
"""Table IV (Sec. 5.4): highest average speed and average turning radius of several robots."""

_BY_KEY = {value.key: value for value in PAPER_VALUES}
if len(_BY_KEY) != len(PAPER_VALUES):  # pragma: no cover - a data error
    raise RuntimeError("paper_values: duplicate keys")


def get(key: str) -> PaperValue:
    """The paper value named ``key``."""
    return _BY_KEY[key]


def by_figure(figure: str) -> tuple[PaperValue, ...]:
    """The paper values shown with figure ``figure`` (e.g. ``"fig10"``)."""
    return tuple(value for value in PAPER_VALUES if figure in value.figures)
