"""Centroidal inertias of the fins' rigid parts (A8, or computed from the geometry).

* :func:`part_inertias` -- hinge bar and panel inertias in the parts' natural axes;
* :func:`local_inertia_tensors` -- the 3x3 tensor of each part in its own A4 frame, which
  :func:`foldfin.model.packing.gen_params` packs for the generated code.
"""

from __future__ import annotations

import numpy as np

from foldfin.config.params import Config
from foldfin.model.layout import PART_NAMES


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
    ell, w = np.polynomial.legendre.leggauss(8)  # exact for these polynomial moments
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
