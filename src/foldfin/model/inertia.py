"""Centroidal inertias of the fins' rigid parts (A8, or computed from the geometry).

* :func:`part_inertias` -- hinge bar and panel inertias in the parts' natural axes;
* :func:`local_inertia_tensors` -- the 3x3 tensor of each part in its own A4 frame, which
  :func:`foldfin.model.packing.gen_params` packs for the generated code;
* :func:`with_geometry` -- a configuration of another fin geometry whose masses and inertias
  follow it (a panel twice as large is not as light as the paper's).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from foldfin.config.params import Config
from foldfin.model.layout import PART_NAMES

_GAUSS_8 = np.polynomial.legendre.leggauss(8)
"""Gauss-Legendre nodes and weights on [-1, 1], 8 points (computed once)."""


def part_inertias(config: Config) -> dict[str, tuple[float, ...]]:
    """Centroidal inertias (kg m^2) in the part's natural axes.

    ``"hinge"``: (about the span axis, about z, about the normal); ``"panel"``: (about the span
    axis, about the chord axis, about the normal, span-chord product of inertia). With
    ``options.inertia == "geometry"``: a uniform bar L_0 + L by b_H by its thickness, and a
    uniform trapezoid plate of thickness m_F / (rho_F area). With ``"table"``: Table II values
    in the places A8 prints them (I^l about span and normal, I^w about the chord axis, I^e the
    product; hinge I^l about span and z, I^w about the normal).
    """
    hinge, panel = config.hinge, config.panel
    if config.options.inertia == "table":
        return {"hinge": (hinge.inertia_l, hinge.inertia_l, hinge.inertia_w),
                "panel": (panel.inertia_l, panel.inertia_w, panel.inertia_l, panel.inertia_e)}
    length = config.hinge_length
    height = hinge.width
    thick = hinge.mass / (panel.density * length * height)
    m = hinge.mass
    hinge_i = (m * (height**2 + thick**2) / 12, m * (length**2 + thick**2) / 12,
               m * (length**2 + height**2) / 12)
    ds, dd, span, area = panel.root_chord, panel.tip_chord - panel.root_chord, panel.span, \
        panel.area
    ell, w = _GAUSS_8  # exact for these polynomial moments
    ell = 0.5 * span * (ell + 1)
    w = 0.5 * span * w
    d = ds + dd * ell / span
    var_chord = np.sum(w * d**3 / 3) / area - panel.centroid_chord**2
    var_span = np.sum(w * ell**2 * d) / area - panel.centroid_span**2
    cov = np.sum(w * ell * d**2 / 2) / area - panel.centroid_span * panel.centroid_chord
    t2 = panel.thickness**2 / 12
    mf = panel.mass
    panel_i = (mf * (var_chord + t2), mf * (var_span + t2), mf * (var_chord + var_span),
               -mf * cov)
    return {"hinge": hinge_i, "panel": panel_i}


# axes (span, chord or z, normal) of each part's own A4 frame: index of x=0, y=1, z=2
_PART_AXES = {"HL": (0, 2, 1), "HR": (1, 2, 0), "L1": (0, 2, 1), "L2": (0, 1, 2),
              "R1": (1, 2, 0), "R2": (1, 0, 2)}


def local_inertia_tensors(config: Config) -> dict[str, np.ndarray]:
    """3x3 centroidal inertia tensor of each part in its own A4 frame, kg m^2."""
    ins = part_inertias(config)
    tensors = {}
    for name in PART_NAMES:
        span, second, normal = _PART_AXES[name]
        tensor = np.zeros((3, 3))
        if name.startswith("H"):
            i_s, i_z, i_n = ins["hinge"]
            tensor[span, span], tensor[second, second], tensor[normal, normal] = i_s, i_z, i_n
        else:
            i_s, i_c, i_n, i_sc = ins["panel"]
            tensor[span, span], tensor[second, second], tensor[normal, normal] = i_s, i_c, i_n
            tensor[span, second] = tensor[second, span] = i_sc
        tensors[name] = tensor
    return tensors


GEOMETRY_FIELDS = ("panel.span", "panel.root_chord", "panel.tip_chord", "panel.thickness",
                   "hinge.root_offset")
"""What :func:`with_geometry` changes: the panel's span L, chords d_s and d_p and thickness
(m), and the hinge bar's root offset L_0 (m). ``panel.thickness`` is not a stored field: it
is ``mass / (density area)``, and setting it sets the mass."""


def with_geometry(config: Config, *, span: float | None = None,
                  root_chord: float | None = None, tip_chord: float | None = None,
                  thickness: float | None = None, root_offset: float | None = None) -> Config:
    """``config`` with a fin of another geometry, its masses and inertias following it.

    Each panel stays a uniform plate of the base's material (``panel.density``) and, unless
    given, of the base's thickness ``t = m_F / (rho_F A)``: its mass becomes
    ``m_F = rho_F t L (d_s + d_p) / 2`` (Eq. 7's ``V_F = m_F / rho_F``). The hinge bar keeps its
    cross-section and material, so its mass scales with its length ``L_0 + L`` (Eq. 4). The
    strip geometry (A1-A6) and the ``inertia = "geometry"`` inertias follow the new lengths
    and masses by construction. The Table II inertias (read with ``inertia = "table"``) are
    the paper's measured values of the paper's parts: each is scaled by the ratio of the same
    uniform-part inertia of the new geometry to that of the base, so the paper's fin keeps
    them exactly and another fin gets them as a uniform part would change (the normal-axis
    ``inertia_c`` keeps its ratio to ``inertia_l + inertia_w``).

    Arguments left ``None`` keep the base's value; the result is validated as every
    configuration is (a trapezoid, a plate thinner than its chords, positive lengths).
    """
    panel, hinge = config.panel, config.hinge
    new_t = panel.thickness if thickness is None else thickness
    for name, value in (("span", span), ("root_chord", root_chord), ("tip_chord", tip_chord),
                        ("thickness", thickness), ("root_offset", root_offset)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                                  or not math.isfinite(value) or value <= 0):
            raise ValueError(f"with_geometry: {name} must be a length > 0 (m), got {value!r}")
    new_span = panel.span if span is None else float(span)
    new_root = panel.root_chord if root_chord is None else float(root_chord)
    new_tip = panel.tip_chord if tip_chord is None else float(tip_chord)
    # the mass of the new outline at the new thickness, set together with the outline: the
    # old mass on a much smaller outline could read as a plate thicker than its chords
    new_panel = dataclasses.replace(
        panel, span=new_span, root_chord=new_root, tip_chord=new_tip,
        mass=panel.density * (new_span * (new_root + new_tip) / 2) * new_t)
    new_hinge = dataclasses.replace(
        hinge, root_offset=hinge.root_offset if root_offset is None else float(root_offset))
    length_ratio = (new_hinge.root_offset + new_panel.span) / config.hinge_length
    new_hinge = dataclasses.replace(new_hinge, mass=hinge.mass * length_ratio)
    out = dataclasses.replace(config, panel=new_panel, hinge=new_hinge)
    # the Table II inertias, scaled as the uniform parts' (same axes as part_inertias reads)
    geometric = dataclasses.replace(config.options, inertia="geometry")
    before = part_inertias(dataclasses.replace(config, options=geometric))
    after = part_inertias(dataclasses.replace(out, options=geometric))
    p0, p1 = before["panel"], after["panel"]
    h0, h1 = before["hinge"], after["hinge"]
    il = panel.inertia_l * float(p1[0] / p0[0])
    iw = panel.inertia_w * float(p1[1] / p0[1])
    # the normal axis keeps the table's own ratio to the in-plane sum (a plate's I_c = I_l +
    # I_w), so that scaling l and w differently cannot break the table's triangle relation
    ic = panel.inertia_c * (il + iw) / (panel.inertia_l + panel.inertia_w)
    new_panel = dataclasses.replace(new_panel, inertia_l=il, inertia_w=iw, inertia_c=ic,
                                    inertia_e=panel.inertia_e * float(p1[3] / p0[3]))
    new_hinge = dataclasses.replace(new_hinge, inertia_l=hinge.inertia_l * float(h1[0] / h0[0]),
                                    inertia_w=hinge.inertia_w * float(h1[2] / h0[2]))
    return dataclasses.replace(out, panel=new_panel, hinge=new_hinge)
