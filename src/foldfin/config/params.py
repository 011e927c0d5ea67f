"""Parameters of the robot, the fluid, the drive and the model readings.

Every subsystem is a frozen dataclass. Each field carries its SI unit in its docstring;
derived quantities are properties (never stored), and construction validates every field,
raising :class:`ValueError` that names the field and the bad value.

The values that the paper prints (Section 2, Tables I and II, Sections 4.3-4.4) are the
defaults; see :mod:`foldfin.config.presets` for the named presets and ``docs/model.md`` for every
reading of the paper that the options in :class:`ModelOptions` make explicit.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from dataclasses import dataclass, field
from typing import Any

from foldfin.config.materials import CUSTOM, MATERIAL_FIELDS, MATERIAL_NAMES, MATERIALS
from foldfin.formats.schema import Boolean, Integer, Number, Text, is_finite_number
from foldfin.formats.text import known, shown

MAX_SEGMENTS = 12
"""The most segments a panel may have: beyond it the beam checks are converged to round-off
(docs/model.md, "Flexible panels") and every segment only adds cost."""

ADDED_MASS_LAWS = ("strip", "potential")
"""``panel.added_mass``: the strip law alone, or with the chordwise modes of the bent panel."""

INT64_MAX = 2**63 - 1
"""The largest value of an int field: every int field reaches the compiled (numba) code as a
signed 64-bit integer, which a larger Python int would overflow there."""


def _check_number(owner: str, name: str, value: Any, *, positive: bool = False,
                  nonnegative: bool = False, integer: bool = False) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{owner}.{name}: expected a number, got {shown(value)}")
    if integer and isinstance(value, int) and not -INT64_MAX - 1 <= value <= INT64_MAX:
        raise ValueError(f"{owner}.{name}: must be at most {INT64_MAX} in magnitude (a 64-bit "
                         f"integer), got {shown(value)}")
    if isinstance(value, int) and not is_finite_number(value):
        raise ValueError(f"{owner}.{name}: must be a number a float can hold (at most "
                         f"{sys.float_info.max:.4g} in magnitude), got {shown(value)}")
    if not is_finite_number(value):
        raise ValueError(f"{owner}.{name}: must be finite, got {shown(value)}")
    if positive and not value > 0:
        raise ValueError(f"{owner}.{name}: must be > 0, got {shown(value)}")
    if nonnegative and not value >= 0:
        raise ValueError(f"{owner}.{name}: must be >= 0, got {shown(value)}")


def _check_angle(owner: str, name: str, value: float, limit: float, limit_text: str) -> None:
    """An angle in radians: beyond ``limit`` it cannot be right, and was most likely given in
    degrees."""
    if abs(value) > limit:
        raise ValueError(f"{owner}.{name}: an angle in radians must be within +-{limit_text}, "
                         f"got {shown(value)} (degrees? {shown(value)} deg is "
                         f"{math.radians(value):.6g} rad)")


def _check_choice(owner: str, name: str, value: Any, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ValueError(f"{owner}.{name}: must be one of {', '.join(choices)}; got {shown(value)}")


class _Validated:
    """Mixin: validate numeric fields after construction.

    Subclasses list fields in ``_positive`` (> 0), ``_nonnegative`` (>= 0) and ``_choices``
    (name -> allowed strings); every other float field must merely be finite.
    """

    _section: str = ""
    """The section's name in a configuration file (``body``): messages name a field as the
    file spells it, ``body.mass``."""
    _positive: tuple[str, ...] = ()
    _nonnegative: tuple[str, ...] = ()
    _choices: dict[str, tuple[str, ...]] = {}

    def __post_init__(self) -> None:
        owner = self._section
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if f.name in self._choices:
                _check_choice(owner, f.name, value, self._choices[f.name])
            elif f.type in ("float", "int"):
                _check_number(owner, f.name, value, positive=f.name in self._positive,
                              nonnegative=f.name in self._nonnegative,
                              integer=f.type == "int")
                if f.type == "int" and not isinstance(value, int):
                    raise ValueError(f"{owner}.{f.name}: expected an integer, got {shown(value)}")
            elif f.type == "bool" and not isinstance(value, bool):
                raise ValueError(f"{owner}.{f.name}: expected true or false, got {shown(value)}")


@dataclass(frozen=True)
class Body(_Validated):
    """Rigid body of the robot (Section 2, Table II, Fig. 4)."""

    _section = "body"

    mass: float = 1.0410
    """m_b: mass of the body without the fins, kg (Table II)."""
    inertia_z: float = 0.0055
    """J_b: body moment of inertia about the vertical axis through the centre of buoyancy,
    kg m^2."""
    length: float = 0.4
    """Total body length BL, m (Section 2); used for BL/s and BL units."""
    semi_axis_a: float = 0.160
    """a: semi-major axis of the prolate spheroid that approximates the hull, m (Table II)."""
    semi_axis_b: float = 0.026
    """b: semi-minor axis of the spheroid, m (Table II)."""
    hinge_x: float = 0.034
    """a_1: x_B coordinate of both fin shafts, m (Table II, A6)."""
    hinge_y: float = 0.032
    """b_1: |y_B| coordinate of the fin shafts (left at +b_1, right at -b_1), m (Table II, A6)."""

    _positive = ("mass", "inertia_z", "length", "semi_axis_a", "semi_axis_b", "hinge_y")

    def __post_init__(self) -> None:
        super().__post_init__()
        # a prolate spheroid (b <= a) that fits in the body, with the shafts on its length
        if self.semi_axis_b > self.semi_axis_a:
            raise ValueError(f"body.semi_axis_b: must be at most semi_axis_a "
                             f"({shown(self.semi_axis_a)}) for a prolate hull, got "
                             f"{shown(self.semi_axis_b)}")
        if 2 * self.semi_axis_a > self.length * (1 + 1e-9):
            raise ValueError(f"body.semi_axis_a: the hull (2 a = {shown(2 * self.semi_axis_a)} m) "
                             f"cannot be longer than the body (length {shown(self.length)} m)")
        if abs(self.hinge_x) >= self.semi_axis_a:
            raise ValueError(f"body.hinge_x: the fin shafts must lie within the hull "
                             f"(|hinge_x| < semi_axis_a = {shown(self.semi_axis_a)}), got "
                             f"{shown(self.hinge_x)}")


@dataclass(frozen=True)
class HingeBase(_Validated):
    """The rigid hinge base of one fin: a bar from the shaft to the panel tips (Fig. 3, 5)."""

    _section = "hinge"

    mass: float = 0.003
    """m_H: mass of one hinge base, kg (Section 2)."""
    width: float = 0.010
    """b_H: height of the hinge bar (its extent along z), m (Section 2)."""
    root_offset: float = 0.015
    """L_0: distance from the shaft axis to the panels' short edge, m (Section 2)."""
    inertia_w: float = 7.5e-6
    """I_CH^w = I_CH^c: centroidal inertia printed in Table II, kg m^2 (used only with
    ``ModelOptions.inertia = "table"``)."""
    inertia_l: float = 1.6e-8
    """I_CH^l: centroidal inertia printed in Table II, kg m^2 (``inertia = "table"`` only)."""

    _positive = ("mass", "width", "root_offset", "inertia_w", "inertia_l")


@dataclass(frozen=True)
class FinPanel(_Validated):
    """One trapezoidal fin panel (Fig. 3(b)); both panels of both fins are alike."""

    _section = "panel"

    mass: float = 0.003
    """m_F: mass of one panel, kg (Section 2)."""
    span: float = 0.080
    """L: span of the panel along the hinge, m (Section 2)."""
    root_chord: float = 0.010
    """d_s: chord of the short edge (nearest the shaft), m (Section 2)."""
    tip_chord: float = 0.040
    """d_p: chord of the long edge (the tip), m (Section 2)."""
    density: float = 1209.0
    """rho_F: density of the PLA panel, kg/m^3 (Table II)."""
    inertia_l: float = 7.36e-7
    """I_CF^l, Table II, kg m^2 (``ModelOptions.inertia = "table"`` only)."""
    inertia_c: float = 12.69e-6
    """I_CF^c, Table II, kg m^2; printed but used nowhere in A8 (kept for completeness)."""
    inertia_w: float = 11.97e-6
    """I_CF^w, Table II, kg m^2 (``inertia = "table"`` only)."""
    inertia_e: float = -2.54e-6
    """I_CF^e: product of inertia, Table II, kg m^2 (``inertia = "table"`` only)."""
    segments: int = 1
    """n: rigid segments along the chord of each panel, joined by bending springs at the
    Gauss-Legendre stations of the longest chord (docs/model.md, "Flexible panels"); 1 is the
    paper's rigid panel."""
    material: str = "PLA"
    """The panel's material (:data:`foldfin.config.materials.MATERIALS`: PLA, TPU, silicone,
    PET, or custom); setting it alone also sets ``youngs_modulus``, ``density`` and
    ``loss_factor`` from its table, keeping the thickness."""
    youngs_modulus: float = 3.5e9
    """E: Young's modulus of the panel material, Pa (PLA: makers' data sheets); with the
    thickness it gives the bending stiffness E t^3 / 12 per unit width. Read only with
    ``segments`` > 1."""
    loss_factor: float = 0.02
    """eta: structural loss factor of the panel material, dimensionless (PLA: Ashby's
    loss-coefficient chart); the bending dampers give every mode of the clamped panel in air
    the damping ratio eta / 2 (``flexible.segments.modal_damping``; docs/model.md, "Loss
    factor -> modal dampers"). Read only with ``segments`` > 1."""
    added_mass: str = "strip"
    """The fluid's added mass on a bending panel's strips (:data:`ADDED_MASS_LAWS`): "strip",
    Eqs. 1-2 on each strip's mean normal velocity; "potential", that law plus the
    acyclic potential-flow added mass ``rho pi (d/2)^2 / m`` per unit span of each chordwise
    mode ``U_{m-1}``, m >= 3, of the strip's normal velocity (Newman, *Marine
    Hydrodynamics*, 1977, ch. 4; docs/model.md, "Flexible panels"), which a straight panel
    never excites. Read only with ``segments`` > 1."""
    modes: int = 0
    """The bending modes each panel keeps, dimensionless count: 0 keeps every one of the
    chain's ``segments`` - 1; 1 .. ``segments`` - 1 keep the lowest ``modes`` mass-normalised
    modes of the clamped straight panel in air, the bending angles constrained to
    ``beta = Phi_k eta`` (Rayleigh-Ritz, assumed modes: Shabana, *Dynamics of Multibody
    Systems*, 3rd ed., 2005, ch. 5; docs/model.md, "Flexible panels", "Choice: the lowest
    clamped modes"). Read only with ``segments`` > 1."""

    _positive = ("mass", "span", "root_chord", "tip_chord", "density", "inertia_l",
                 "inertia_c", "inertia_w", "youngs_modulus")
    _nonnegative = ("loss_factor", "modes")
    _choices = {"material": MATERIAL_NAMES, "added_mass": ADDED_MASS_LAWS}

    def chord(self, ell: float) -> float:
        """Chord d(l) at span station ``ell`` (m, 0 at the short edge), m (A6)."""
        return self.root_chord + ell * (self.tip_chord - self.root_chord) / self.span

    @property
    def area(self) -> float:
        """Planform area L (d_s + d_p) / 2, m^2."""
        return self.span * (self.root_chord + self.tip_chord) / 2

    @property
    def volume(self) -> float:
        """V_F = m_F / rho_F, m^3 (Eq. 7)."""
        return self.mass / self.density

    @property
    def thickness(self) -> float:
        """Uniform plate thickness V_F / area, m."""
        return self.volume / self.area

    @property
    def centroid_span(self) -> float:
        """c_L: span coordinate of the centroid from the short edge, m (A7)."""
        ds, dd, span = self.root_chord, self.tip_chord - self.root_chord, self.span
        return span**2 * (ds / 2 + dd / 3) / self.area

    @property
    def centroid_chord(self) -> float:
        """c_d: chord coordinate of the centroid from the joint line, m (Eq. 7).

        Equals d(c_L)/2, so A7's substitution l = c_L in A6 lands exactly on the centroid.
        """
        ds, dd, span = self.root_chord, self.tip_chord - self.root_chord, self.span
        return span * (ds**2 + ds * dd + dd**2 / 3) / (2 * self.area)

    @property
    def inertia_about_joint(self) -> float:
        """J_p: moment of inertia about the joint line for a uniform plate, kg m^2 (Sec. 4.2)."""
        ds, dp, dd, span = self.root_chord, self.tip_chord, self.tip_chord - self.root_chord, \
            self.span
        integral_d3 = span * (dp**4 - ds**4) / (4 * dd) if dd != 0 else span * ds**3
        return self.mass * integral_d3 / (3 * self.area)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 1 <= self.segments <= MAX_SEGMENTS:
            raise ValueError(f"panel.segments: must be from 1 to {MAX_SEGMENTS}, got "
                             f"{shown(self.segments)}")
        if self.segments > 1 and self.modes > self.segments - 1:
            raise ValueError(f"panel.modes: must be from 0 to panel.segments - 1 = "
                             f"{self.segments - 1}, got {shown(self.modes)}")
        if self.tip_chord == self.root_chord:
            raise ValueError(f"panel.tip_chord: must differ from root_chord for a trapezoid, "
                             f"got {shown(self.tip_chord)}")
        # mass / density / area is the plate's thickness: not thicker than its shortest chord
        chord = min(self.root_chord, self.tip_chord)
        if self.thickness >= chord:
            raise ValueError(f"panel.mass: mass / density / area gives a plate "
                             f"{self.thickness:.6g} m thick, not less than its shortest chord "
                             f"{shown(chord)} m (mass {shown(self.mass)} kg, density "
                             f"{shown(self.density)} kg/m^3)")
        # Table II's inertias: the normal axis (c) of a plate holds about the sum of the two in
        # its plane (l, w), and the in-plane tensor [[l, e], [e, w]] is positive definite. 1 %
        # leaves room for the rounding of a printed table. inertia_c is read by no model code;
        # this is its only check.
        il, ic, iw, ie = self.inertia_l, self.inertia_c, self.inertia_w, self.inertia_e
        for name, value, others in (("inertia_c", ic, il + iw), ("inertia_l", il, ic + iw),
                                    ("inertia_w", iw, ic + il)):
            if value > 1.01 * others:
                raise ValueError(f"panel.{name}: a moment of inertia cannot exceed the sum of "
                                 f"the other two ({others:.6g} kg m^2), got {shown(value)}")
        if ie * ie >= il * iw:
            raise ValueError(f"panel.inertia_e: the product of inertia must satisfy "
                             f"inertia_e^2 < inertia_l * inertia_w ({il * iw:.6g}), got "
                             f"{shown(ie)}")


@dataclass(frozen=True)
class FlexibleJoint(_Validated):
    """The rubber joint between hinge base and panel (Fig. 3(c), Table I, Eq. 7)."""

    _section = "joint"

    k_soft: float = 0.30e-3
    """k_f: stiffness on the side that lets the panel fold, N m/rad (Table I, printed "N/rad")."""
    k_stiff: float = 7.98e-3
    """k_b: stiffness on the side that holds the panel open, N m/rad (Table I)."""
    damping: float = 4.25e-6
    """b_f: joint damping, N m s/rad (Table I, printed "Ns/rad")."""
    rest_angle: float = 0.0
    """Rest (and stiffness-switch) angle of the joint, rad, measured towards the soft side
    (positive = pre-folded). Not given by the paper; 0 in ``literal``."""

    _positive = ("k_soft", "k_stiff")
    _nonnegative = ("damping",)

    def __post_init__(self) -> None:
        super().__post_init__()
        # a joint folded by pi or more lies the panel through the hinge base
        _check_angle("joint", "rest_angle", self.rest_angle, math.pi, "pi")


@dataclass(frozen=True)
class Actuator(_Validated):
    """Motor, transmission and hinge stops of one fin (Eqs. 9-10, Section 4.1)."""

    _section = "actuator"

    damping: float = 2e-4
    """b_M: viscous damping of motor and belt drive on the hinge, N m s/rad (never given
    by the paper)."""
    stop_margin: float = math.radians(10.0)
    """Angle between the fin and the body side at which the hinge stop engages, rad
    (``hinge_stops = "spring-damper"`` only)."""
    stop_stiffness: float = 0.5
    """Stiffness of the one-sided hinge stop, N m/rad."""
    stop_damping: float = 5e-3
    """Damping of the hinge stop while engaged, N m s/rad."""
    stop_damping_depth: float = 0.0
    """delta_c: penetration of the hinge stop over which its damping builds up linearly
    from zero to :attr:`stop_damping`, rad (not in the paper; foldfin's choice). 0: the
    damping acts in full from the stop's edge, so the stop's torque jumps by
    ``stop_damping |theta'|`` there (a Kelvin-Voigt contact); > 0: it starts at zero with
    the contact, as a contact's damping does (K. H. Hunt, F. R. E. Crossley, J. Appl. Mech.
    42(2), 440-445, 1975), and error-controlled steps need not shrink to cross a jump
    (docs/model.md, "Hinge stops")."""
    servo_kp: float = 0.1
    """Proportional gain of the position servo holding a passive fin, N m/rad
    (``passive_fin = "servo"`` only)."""
    servo_kd: float = 2e-3
    """Derivative gain of that servo, N m s/rad."""

    _nonnegative = ("damping", "stop_margin", "stop_stiffness", "stop_damping",
                    "stop_damping_depth", "servo_kp", "servo_kd")

    def __post_init__(self) -> None:
        super().__post_init__()
        # the hinge turns in [margin, pi - margin]: a margin of pi/2 or more leaves no range
        if self.stop_margin >= math.pi / 2:
            _check_angle("actuator", "stop_margin", self.stop_margin, 2 * math.pi, "2 pi")
            raise ValueError(f"actuator.stop_margin: must be below pi/2 (the hinge turns in "
                             f"[margin, pi - margin]), got {shown(self.stop_margin)}")


@dataclass(frozen=True)
class BodyHydro(_Validated):
    """Body added mass (Eq. 11, Table II) and body drag, lift and yaw moment (Eq. 14)."""

    _section = "body_hydro"

    added_mass_x: float = 0.0749
    """m_x: surge added mass, kg (Table II)."""
    added_mass_y: float = 0.9145
    """m_y: sway added mass, kg (Table II)."""
    added_inertia_z: float = 0.0036
    """J_z: yaw added inertia, kg m^2 (Table II)."""
    wetted_area: float = 0.0722
    """S: wetted area of the body, m^2 (Table II)."""
    drag_coefficient: float = 0.0175
    """C_D: body drag coefficient, dimensionless (Section 4.4)."""
    lift_coefficient: float = 9.8875
    """C_L: body lift-curve coefficient, 1/rad (Section 4.4)."""
    moment_coefficient: float = 0.0123
    """C_M: yaw drag moment coefficient, N m s^2/rad^2 (Eq. 14; units implied by tau_D)."""

    _nonnegative = ("added_mass_x", "added_mass_y", "added_inertia_z", "drag_coefficient",
                    "lift_coefficient", "moment_coefficient")
    _positive = ("wetted_area",)


@dataclass(frozen=True)
class FinHydro(_Validated):
    """Morison strip model of panels and hinge bases (Eqs. 1-2, Section 5.2)."""

    _section = "fin_hydro"

    inertia_coefficient: float = 0.15
    """C_a: Morison inertia (added-mass) coefficient, dimensionless."""
    drag_coefficient: float = 1.62
    """C_d: Morison drag coefficient, dimensionless."""
    quadrature_points: int = 4
    """Gauss-Legendre points per panel and per hinge base along the span (Eqs. 3, 4, 13)."""

    _nonnegative = ("inertia_coefficient", "drag_coefficient")

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.quadrature_points, int) or not 1 <= self.quadrature_points <= 16:
            raise ValueError("fin_hydro.quadrature_points: must be an integer in 1..16, "
                             f"got {shown(self.quadrature_points)}")


@dataclass(frozen=True)
class Fluid(_Validated):
    """The water and gravity."""

    _section = "fluid"

    density: float = 1000.0
    """rho_H: water density, kg/m^3 (Table II)."""
    gravity: float = 9.81
    """g: gravitational acceleration, m/s^2 (Eq. 7)."""

    _positive = ("density",)
    _nonnegative = ("gravity",)


MODES = ("straight", "turn-left", "turn-right")


@dataclass(frozen=True)
class Drive(_Validated):
    """Stroke waveform (Eq. 16), amplitude modulation (Eq. 17) and swimming mode."""

    _section = "drive"

    frequency: float = 0.75
    """f: stroke frequency, Hz."""
    mean_amplitude: float = 0.0156
    """P_m = (P_p + P_r)/2: mean torque peak, N m (Section 4.3)."""
    eps_t: float = 1.0
    """eps_T = T_r / T_p: recovery-to-power duration ratio, dimensionless."""
    eps_p: float = 3.0
    """eps_P = P_p / P_r: power-to-recovery peak ratio, dimensionless (printed "P_p/T_r")."""
    k_delta: float = 0.48
    """k_Delta: modulation gain per radian of direction error, 1/rad (Eq. 17)."""
    theta_ref: float = math.pi / 2
    """theta_R^ref: reference direction of the right fin, rad; the left is -theta_ref (Eq. 17)."""
    mode: str = "straight"
    """"straight" (both fins driven), "turn-left" (right fin driven) or "turn-right"."""

    _positive = ("frequency", "eps_t", "eps_p")
    _nonnegative = ("k_delta", "mean_amplitude")
    _choices = {"mode": MODES}

    def __post_init__(self) -> None:
        super().__post_init__()
        _check_angle("drive", "theta_ref", self.theta_ref, 2 * math.pi, "2 pi")

    @property
    def period(self) -> float:
        """T_w = 1/f, s."""
        return 1.0 / self.frequency

    @property
    def recovery_time(self) -> float:
        """T_r = T_w eps_T / (1 + eps_T), s."""
        return self.period * self.eps_t / (1.0 + self.eps_t)

    @property
    def power_time(self) -> float:
        """T_p = T_w / (1 + eps_T), s."""
        return self.period / (1.0 + self.eps_t)

    @property
    def recovery_peak(self) -> float:
        """P_r = 2 P_m / (1 + eps_P), N m."""
        return 2.0 * self.mean_amplitude / (1.0 + self.eps_p)

    @property
    def power_peak(self) -> float:
        """P_p = eps_P P_r, N m."""
        return self.eps_p * self.recovery_peak


@dataclass(frozen=True)
class ModelOptions(_Validated):
    """Every reading of the paper that the printed text leaves open (see docs/model.md)."""

    _section = "options"

    modulation_sign: str = "stabilising"
    """Eq. 17: "stabilising" (torque reduced when the fin drifts in the direction it is
    driven) or "printed" (the sign as printed, which drives the drift further)."""
    modulation_error: str = "instantaneous"
    """Eq. 17 direction error: "instantaneous" theta - theta_ref, or "cycle-average": the mean
    of theta - theta_ref over the previous stroke cycle (the text's "average direction error")."""
    body_drag: str = "opposing-velocity"
    """Eq. 12 drag terms: "opposing-velocity" (-f_D cos(alpha), -f_D sin(alpha)) or "printed"
    (-f_D sin(alpha), -f_D cos(alpha)), which leaves no surge drag at zero sideslip."""
    soft_side: str = "recovery-trailing"
    """Which side of each joint is soft (k_f): "recovery-trailing" (the side towards which the
    panel trails in the recovery stroke) or "power-trailing" (the other)."""
    passive_fin: str = "free"
    """The non-driven fin in turning: "free" (zero torque), "locked" (held exactly at its
    reference angle) or "servo" (PD position servo to the reference)."""
    hinge_stops: str = "none"
    """"none" or "spring-damper": a stiff one-sided stop where the fin meets the body side."""
    inertia: str = "geometry"
    """"geometry" (uniform trapezoid plate and uniform bar) or "table" (Table II values placed
    as A8 prints them)."""
    coupling: str = "paper"
    """"paper" (the body feels fin fluid forces applied at the shafts and the motor reaction
    torques) or "full" (multibody: the body also feels the fins' inertia)."""
    _choices = {
        "modulation_sign": ("stabilising", "printed"),
        "modulation_error": ("instantaneous", "cycle-average"),
        "body_drag": ("opposing-velocity", "printed"),
        "soft_side": ("recovery-trailing", "power-trailing"),
        "passive_fin": ("free", "locked", "servo"),
        "hinge_stops": ("none", "spring-damper"),
        "inertia": ("geometry", "table"),
        "coupling": ("paper", "full"),
    }


CURRENT_KINDS = ("none", "uniform", "shear", "jet", "vortex")
"""The water currents of :class:`Current` (docs/model.md, "Currents")."""


@dataclass(frozen=True)
class Current(_Validated):
    """A steady water current in the tank's (inertial) plane (docs/model.md, "Currents").

    The flows along ``direction`` (uniform, shear, jet) run along the unit vector
    e = (cos direction, sin direction); n = (-sin direction, cos direction) is the axis across
    them, and s = ((x, y) - (centre_x, centre_y)) . n the distance across (m):

    * ``"uniform"``: u_c = speed e;
    * ``"shear"``: u_c = (speed + shear_gradient s) e (a linear shear along the axis n);
    * ``"jet"``: u_c = speed exp(-(s / width)^2) e (a Gaussian jet on the line through the
      centre along e, peak ``speed``);
    * ``"vortex"``: a Lamb-Oseen vortex at the centre, tangential speed
      circulation / (2 pi r) (1 - exp(-(r / core_radius)^2)) (counter-clockwise for a
      positive circulation; finite everywhere, zero at the centre);
    * ``"none"``: still water.
    """

    _section = "current"

    kind: str = "none"
    """One of :data:`CURRENT_KINDS`."""
    speed: float = 0.0
    """Uniform speed, the shear's speed on its centre line, the jet's peak speed, m/s."""
    direction: float = 0.0
    """Direction e of the uniform, shear and jet flows from the inertial x axis,
    counter-clockwise, rad."""
    shear_gradient: float = 0.0
    """d|u_c|/ds of the shear across the flow (along n), 1/s."""
    centre_x: float = 0.0
    """Inertial x of the shear's and the jet's centre line and of the vortex centre, m."""
    centre_y: float = 0.0
    """Inertial y of that point, m."""
    width: float = 0.1
    """The jet's 1/e half-width, m."""
    circulation: float = 0.0
    """The vortex's circulation Gamma, m^2/s (counter-clockwise positive)."""
    core_radius: float = 0.1
    """The vortex's core radius r_c of the Lamb-Oseen profile, m."""

    _positive = ("width", "core_radius")
    _choices = {"kind": CURRENT_KINDS}

    def __post_init__(self) -> None:
        super().__post_init__()
        _check_angle("current", "direction", self.direction, 2 * math.pi, "2 pi")


ADDED_MASS_SOURCES = ("table", "spheroid")
"""The sources of the six-degree-of-freedom body's added mass (:class:`Body3D`)."""


@dataclass(frozen=True)
class Body3D(_Validated):
    """The body in six degrees of freedom (docs/model.md, "Six degrees of freedom: the body").

    Body frame as the planar model's: origin at the centre of buoyancy (the spheroid's centre),
    x forward, y to the left, z up; the body's mass and yaw inertia are :class:`Body`'s, the
    spheroid's semi-axes ``body.semi_axis_a``, ``body.semi_axis_b``. Off by default: the
    planar model runs unless ``dynamics`` is ``"six-dof"``.
    """

    _section = "body3d"

    dynamics: str = "planar"
    """The body a run uses: "planar" (surge, sway and yaw; the paper's model) or "six-dof"."""
    inertia_x: float = 2.8149e-4
    """I_x: roll moment of inertia about the centre of gravity, kg m^2; default 2/5 m_b b^2 of a
    uniform spheroid with Table II's m_b and b (the paper gives none)."""
    inertia_y: float = 0.0055
    """I_y: pitch moment of inertia about the centre of gravity, kg m^2; default J_b of Table II
    by the hull's axial symmetry (a uniform spheroid gives m_b (a^2 + b^2)/5 = 0.00547)."""
    cg_x: float = 0.0
    """x_g: centre of gravity ahead of the centre of buoyancy, m (body frame)."""
    cg_y: float = 0.0
    """y_g: centre of gravity to the left of the centre of buoyancy, m (body frame)."""
    cg_z: float = -0.005
    """z_g: height of the centre of gravity above the centre of buoyancy, m (negative: below).
    Unknown (the paper's robot swims level but gives no ballast); -5 mm is a small ballast that
    keeps the robot upright: BG = 5 mm, a roll period of 0.48 s."""
    net_buoyancy: float = 0.0
    """B - W: buoyancy in excess of the body's weight m_b g, N; 0 is neutral (the paper's robot
    swims in a plane, Sec. 2)."""
    added_mass: str = "table"
    """"table": surge, sway and yaw from :class:`BodyHydro` (Table II), heave = sway and
    pitch = yaw by the hull's axial symmetry, no roll added inertia; "spheroid": Lamb's
    coefficients of the prolate spheroid (a, b) in all six degrees."""
    pitch_moment_coefficient: float = 0.0123
    """C_M,theta: pitch drag moment coefficient, tau = -C_M,theta q |q|, N m s^2/rad^2; default
    the yaw's C_M of Sec. 4.4 by the hull's axial symmetry."""
    roll_damping: float = 1.3e-4
    """K_p: linear roll damping of the bare hull, tau = -K_p p, N m s/rad. Unknown (no roll
    test in the paper); default the laminar skin friction of a Stokes layer,
    mu S b^2 / delta with delta = sqrt(2 nu / omega) at the default ballast's roll frequency."""
    roll_moment_coefficient: float = 0.0
    """K_pp: quadratic roll damping, tau = -K_pp p |p|, N m s^2/rad^2. Unknown; 0 because a
    smooth spheroid sheds no vortices when it rolls."""
    tank_depth: float = 1.0
    """Depth of the tank's floor below its surface, m (inertial z = 0 at the surface, -depth at
    the floor). Unknown (the paper gives no tank); 1 m."""
    slider_mass: float = 0.0
    """m_s: the centre-variation mechanism's mass that slides along x_B, kg; part of
    ``body.mass``, whose centre of gravity and inertias are those with the slider at its centre
    (x_s = 0). 0: no slider (the paper's robot has none)."""
    slider_travel: float = 0.02
    """Half-travel of the slider: x_s stays within +-travel of its centre, m. Unknown (no slider
    in the paper); 2 cm, an eighth of the hull's half-length."""
    slider_bandwidth: float = 10.0
    """omega_s: bandwidth of the slider's first-order position servo
    x_s' = omega_s (x_s,cmd - x_s), rad/s. Unknown; 10 rad/s, a lead-screw servo's."""
    slider_speed: float = 0.05
    """Speed limit of the slider along its track, |x_s'| <= speed, m/s. Unknown; 5 cm/s."""
    slider_z: float = -0.01
    """z_s: height of the slider's track above the body axis, m (negative: below). Unknown;
    1 cm below."""

    tilt_left: float = 0.0
    """beta_L: directional angle of the left fin's shaft about y_B, rad (positive leans its top
    forward; docs/model.md, "Six degrees of freedom: the fins"); the fixed angle, and the
    command of its servo until a controller sets one. 0: the planar fin."""
    tilt_right: float = 0.0
    """beta_R: directional angle of the right fin's shaft about y_B, rad."""
    tilt_limit: float = 0.6
    """Largest |beta| the shaft's servo reaches, rad. Unknown (the paper gives no mechanism);
    0.6 rad (34 deg), before a tilted fin meets the hull."""
    tilt_bandwidth: float = 20.0
    """omega_b: bandwidth of the shaft's first-order position servo, rad/s. Unknown; 20 rad/s,
    a hobby servo's under a fin's load."""
    tilt_speed: float = 3.0
    """Speed limit of the shaft's servo, |beta'| <= speed, rad/s. Unknown; 3 rad/s, a hobby
    servo's 0.2 s per 60 deg under load."""
    start_depth: float = 0.3
    """Depth of the body origin below the surface at the start of a run, m (the start is
    level, at rest). Unknown; 0.3 m, mid-depth of the default tank."""

    _positive = ("inertia_x", "inertia_y", "tank_depth", "slider_travel", "slider_bandwidth",
                 "slider_speed", "tilt_limit", "tilt_bandwidth", "tilt_speed", "start_depth")
    _nonnegative = ("pitch_moment_coefficient", "roll_damping", "roll_moment_coefficient",
                    "slider_mass")
    _choices = {"dynamics": ("planar", "six-dof"), "added_mass": ADDED_MASS_SOURCES}

    @property
    def metacentric_height(self) -> float:
        """BG = -z_g: the centre of buoyancy's height above the centre of gravity, m; of a body
        under water it is the metacentric height in roll and in pitch (Fossen 2021, Sec. 4.1)."""
        return -self.cg_z


FIXED_STEP_METHODS = ("rk4",)
"""The methods of ``solver.method`` that take the fixed step ``solver.dt`` (the others adapt
their step to ``rtol`` / ``atol``)."""


@dataclass(frozen=True)
class Solver(_Validated):
    """Integration settings of a run."""

    _section = "solver"

    method: str = "dopri5"
    """"dopri5" (adaptive Dormand-Prince 5(4)), "ros34pw2" (the adaptive linearly implicit
    Rosenbrock-W 3(2) method, for bending panels, ``panel.segments`` > 1: the bending springs
    and dampers do not bound its step) or "rk4" (fixed step)."""
    rtol: float = 1e-6
    """Relative tolerance of the adaptive method, dimensionless."""
    atol: float = 1e-8
    """Absolute tolerance of the adaptive method, in the state's units."""
    dt: float = 5e-4
    """Step of the fixed-step method, s."""
    max_steps: int = 5_000_000
    """Step budget; exceeding it fails the run."""
    min_step: float = 1e-12
    """Smallest adaptive step before the run is declared failed, s."""

    # Guards against runs that blow up (docs/errors.md, "Runs that blow up"; docs/model.md,
    # "Guards"). Each only ever ends a run, as failed; it never changes a step of a run it
    # does not end. The defaults are far beyond anything the paper's robot reaches.
    max_speed: float = 50.0
    """Bound on |v_x| and |v_y|, m/s: a larger body velocity after any accepted step fails the
    run as diverged. The robot swims at about 0.2 m/s (Sec. 5); the presets' runs (every fin,
    both modes, 0.25-1.5 Hz) stay below 0.24 m/s; 50 m/s is 200 times that, beyond any
    swimming robot."""
    max_rate: float = 1e4
    """Bound on |omega_z| and on every hinge and panel rate |theta_dot|, |gamma_dot|, rad/s:
    a larger rate after any accepted step fails the run as diverged. The robot's hinges beat
    at 0.5-1.5 Hz, rates of a few rad/s; the panels fold faster, and the largest of all these
    rates in the presets' runs (every fin, both modes, 0.25-1.5 Hz) is 33 rad/s; 1e4 rad/s
    (~1600 turns per second) is 300 times that."""
    max_angle: float = 100.0
    """Bound on every panel angle |gamma|, rad: a panel that has wound through 16 turns
    (100 rad) relative to its hinge bar has left the physics (a fold spans about pi/2; the
    presets' runs stay below 1.7 rad)."""
    min_step_per_period: float = 1e-9
    """Step-size floor relative to the stroke period: an adaptive step below
    ``min_step_per_period / drive.frequency`` (or below ``min_step``, whichever is larger)
    counts as a collapse and fails the run (stiffness: a joint stiffness or a tiny mass or
    inertia far from the robot's). The presets' runs take steps of 1e-3 T on average; a step
    of 1e-9 T (1.3 ns at 0.75 Hz) is a million times smaller."""
    max_steps_per_cycle: int = 200_000
    """Bound on the adaptive step attempts per stroke cycle, counted over each piece of the
    integration (one stroke cycle, :func:`foldfin.simulate`): a run that needs more is stiff
    (steps limited by stability, not accuracy) and fails at the end of that piece instead of
    exhausting ``max_steps`` minutes later. The presets' runs take a few hundred to a few
    thousand per cycle (at most 1207, at 0.25 Hz); 200000 attempts take about 1.5 s on one
    core. Fixed-step methods (their steps are ``dt``, known in advance) are not counted."""
    max_wall_time: float = 0.0
    """Wall-clock limit of one run, s; 0 (the default) sets none. Checked between the pieces of
    the integration (every stroke cycle): a run past it fails naming the time reached. Off by
    default because a wall-clock limit depends on the machine; a sweep of uncertain points
    may set it."""

    _positive = ("rtol", "atol", "dt", "max_steps", "min_step", "max_speed", "max_rate",
                 "max_angle", "min_step_per_period", "max_steps_per_cycle")
    _nonnegative = ("max_wall_time",)
    _choices = {"method": ("dopri5", "ros34pw2", *FIXED_STEP_METHODS)}

    @property
    def fixed_step(self) -> bool:
        """Whether :attr:`method` steps by :attr:`dt` (s) rather than adapting its step."""
        return self.method in FIXED_STEP_METHODS


@dataclass(frozen=True)
class Run(_Validated):
    """The scenario: duration, sampling and initial state."""

    _section = "run"

    duration: float = 20.0
    """Simulated time, s."""
    sample_rate: float = 200.0
    """Output samples per second, Hz."""
    initial_surge: float = 0.0
    """v_x at t = 0, m/s."""

    _positive = ("duration", "sample_rate")


@dataclass(frozen=True)
class Config:
    """A complete, immutable configuration of a foldfin run.

    Keys for overrides are ``section.field`` (e.g. ``"joint.k_soft"``, ``"drive.frequency"``).
    """

    body: Body = field(default_factory=Body)
    hinge: HingeBase = field(default_factory=HingeBase)
    panel: FinPanel = field(default_factory=FinPanel)
    joint: FlexibleJoint = field(default_factory=FlexibleJoint)
    actuator: Actuator = field(default_factory=Actuator)
    body_hydro: BodyHydro = field(default_factory=BodyHydro)
    fin_hydro: FinHydro = field(default_factory=FinHydro)
    fluid: Fluid = field(default_factory=Fluid)
    current: Current = field(default_factory=Current)
    drive: Drive = field(default_factory=Drive)
    options: ModelOptions = field(default_factory=ModelOptions)
    solver: Solver = field(default_factory=Solver)
    run: Run = field(default_factory=Run)
    body3d: Body3D = field(default_factory=Body3D)

    def __post_init__(self) -> None:
        if self.body3d.dynamics == "six-dof" and self.options.body_drag != "opposing-velocity":
            raise ValueError("options.body_drag: the six-degree-of-freedom hull has only "
                             "'opposing-velocity' (docs/model.md, \"Six degrees of freedom: "
                             f"the body\"), got {self.options.body_drag!r}")
        if self.panel.segments > 1 and self.options.inertia == "table":
            raise ValueError("options.inertia: a panel of panel.segments > 1 takes each "
                             "segment's inertia from its share of the plate ('geometry'); "
                             "Table II gives only the whole panel's, got 'table'")
        if self.panel.segments > 1 and self.panel.modes > 0 \
                and self.solver.method == "ros34pw2":
            raise ValueError(f"panel.modes: the implicit 'ros34pw2' runs every bending mode "
                             f"(panel.modes = 0), got {shown(self.panel.modes)}")

    @property
    def hinge_length(self) -> float:
        """L_0 + L: length of the hinge bar from the shaft, m (Eq. 4)."""
        return self.hinge.root_offset + self.panel.span

    @property
    def net_panel_mass(self) -> float:
        """m_BG = (rho_F - rho_H) V_F: panel weight minus buoyancy over g, kg (Eq. 7)."""
        return (self.panel.density - self.fluid.density) * self.panel.volume

    @property
    def dry_mass(self) -> float:
        """m_R = m_b + 4 m_F + 2 m_H: total dry mass of the robot, kg (Section 5.4)."""
        return self.body.mass + 4 * self.panel.mass + 2 * self.hinge.mass

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Nested ``{section: {field: value}}`` of every field (TOML-ready).

        Every field is a scalar (float, int, str), so a shallow copy of each section is the
        whole of it; ``dataclasses.asdict`` would deep-copy each value for nothing (a third of
        a design's bookkeeping in ``foldfin optimize``)."""
        return {f.name: {g.name: getattr(section, g.name) for g in _FIELDS[f.name]}
                for f in dataclasses.fields(self) for section in (getattr(self, f.name),)}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Config:
        """Build from a nested mapping; unknown sections or keys raise ValueError."""
        return cls().replace_nested(data)

    def replace_nested(self, data: dict[str, Any]) -> Config:
        """A copy with ``{section: {field: value}}`` replaced; validates every value."""
        sections = {f.name: f for f in dataclasses.fields(self)}
        changes = {}
        for section, values in data.items():
            if section not in sections:
                raise ValueError(f"unknown configuration section {shown(section)}; known: "
                                 f"{', '.join(sections)}")
            if not isinstance(values, dict):
                raise ValueError(f"{section}: expected a table of fields, got {shown(values)}")
            current = getattr(self, section)
            names = {f.name: f for f in dataclasses.fields(current)}
            for key in values:
                if key not in names:
                    name = shown(f"{section}.{key}", quoted=False)
                    raise ValueError(f"unknown key {name}; known: {known(key, names)}")
            coerced = {k: coerce(f"{section}.{k}", v) for k, v in values.items()}
            if section == "panel":
                coerced = _material_values(current, coerced)
            changes[section] = dataclasses.replace(current, **coerced)
        return dataclasses.replace(self, **changes)

    def with_overrides(self, overrides: dict[str, Any]) -> Config:
        """A copy with flat ``{"section.field": value}`` overrides applied."""
        nested: dict[str, dict[str, Any]] = {}
        for key, value in overrides.items():
            section, _, name = key.partition(".")
            if not name:
                raise ValueError(f"override key {shown(key)}: expected section.field")
            nested.setdefault(section, {})[name] = value
        return self.replace_nested(nested)


def _material_values(panel: FinPanel, changes: dict[str, Any]) -> dict[str, Any]:
    """``changes`` of the ``panel`` section with a newly named material's table values added
    (those not given beside it), and the mass that keeps the panel's thickness when the
    density changes and no mass is given."""
    name = changes.get("material")
    if not isinstance(name, str) or name == CUSTOM or name not in MATERIALS:
        return changes  # "custom" and unknown names: the values as given (the latter refused)
    material = MATERIALS[name]
    out = {k: getattr(material, k) for k in MATERIAL_FIELDS if k not in changes}
    out.update(changes)
    if "mass" not in changes and out["density"] != panel.density:
        out["mass"] = out["density"] * panel.volume
    return out


_FIELDS: dict[str, tuple[dataclasses.Field, ...]] = {
    s.name: dataclasses.fields(s.default_factory)  # type: ignore[arg-type]
    for s in dataclasses.fields(Config)}
"""The fields of each section of :class:`Config`, by section name."""

FIELD_TYPES: dict[str, str] = {
    f"{s.name}.{f.name}": str(f.type) for s in dataclasses.fields(Config)
    for f in dataclasses.fields(s.default_factory)}  # type: ignore[arg-type]
"""``section.field`` -> the type name of that field of :class:`Config` (``"float"``,
``"int"``, ``"str"``, ...)."""


def coerce(key: str, value: Any) -> Any:
    """``value`` as field ``key`` (``section.field``) takes it: an int (not a bool) for a float
    field becomes a float (unless no float holds it), an integral float for an int field an
    int; anything else, and any value of an unknown key, is returned unchanged (validation
    then names a mismatch)."""
    type_name = FIELD_TYPES.get(key)
    if type_name == "float" and isinstance(value, int) and not isinstance(value, bool) \
            and is_finite_number(value):
        return float(value)
    if type_name == "int" and isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def field_kind(key: str) -> Any:
    """The :mod:`foldfin.formats.schema` kind of field ``key`` (``section.field``): its type,
    sign and choices as its section validates them, so that a sweep or a fit file types a
    configuration value with the same rules and the one message form. The rules a section
    checks across fields (a hull inside the body) stay with the section. ``KeyError`` for
    an unknown key."""
    section, _, name = key.partition(".")
    cls = {f.name: f.default_factory for f in dataclasses.fields(Config)}[section]
    type_name = FIELD_TYPES[key]
    if name in cls._choices:
        return Text(choices=cls._choices[name])
    if type_name in ("float", "int"):
        low_open = name in cls._positive
        low = 0.0 if low_open or name in cls._nonnegative else -math.inf
        if type_name == "int":
            return Integer(minimum=1 if low_open else 0 if low == 0 else -INT64_MAX - 1)
        return Number(low=low, low_open=low_open)
    if type_name == "bool":
        return Boolean()
    return Text()
