"""Panel materials: Young's modulus, density and structural loss factor, with their sources.

A named material (``panel.material``) fills ``panel.youngs_modulus``, ``panel.density`` and
``panel.loss_factor`` when a configuration sets the name and not the values
(:meth:`foldfin.config.params.Config.replace_nested`); any value given beside the name is
used as given. The values are room-temperature, small-strain figures of the grades used for
printed or cut fin panels; each varies with grade, print orientation and infill by tens of
per cent, which is why a bench fit (``foldfin bench-table``) exists.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Material:
    """One panel material."""

    name: str
    youngs_modulus: float
    """E, Pa."""
    density: float
    """rho_F, kg/m^3."""
    loss_factor: float
    """eta: structural loss factor (ratio of the energy lost to 2 pi times the energy stored per
    cycle), dimensionless; the first mode's damping ratio is eta / 2."""
    source: str


MATERIALS: dict[str, Material] = {m.name: m for m in (
    Material("PLA", 3.5e9, 1209.0, 0.02,
             "E: printed PLA, 2.3-3.6 GPa across makers' data sheets (Ultimaker PLA TDS 2.35 "
             "GPa printed; NatureWorks Ingeo 4043D 3.6 GPa moulded), 3.5 GPa taken; density: "
             "the paper's Table II (1209 kg/m^3); eta: Ashby, Materials Selection in "
             "Mechanical Design (4th ed.), loss-coefficient chart, glassy polymers 0.01-0.03"),
    Material("TPU", 26e6, 1220.0, 0.10,
             "E and density: Ultimaker TPU 95A technical data sheet (tensile modulus 26 MPa, "
             "1.22 g/cm^3); eta: Ashby's chart, elastomers 0.05-0.3 (0.1 for a 95A "
             "thermoplastic polyurethane)"),
    Material("silicone", 1.0e6, 1100.0, 0.15,
             "E: cured silicone rubber of Shore 30-40A, 0.5-2 MPa (Smooth-On Dragon Skin / "
             "Mold Star data sheets give 100 % moduli 0.3-0.7 MPa; Dow Sylgard 184 1-3 MPa), "
             "1 MPa taken; density 1.07-1.14 g/cm^3 in the same sheets; eta: Ashby's chart, "
             "elastomers 0.05-0.3"),
    Material("PET", 4.0e9, 1390.0, 0.015,
             "E and density: DuPont Teijin Mylar polyester film data sheet (tensile modulus "
             "about 3.8-4.9 GPa, 1.39 g/cm^3); eta: Ashby's chart, glassy polymers "
             "0.01-0.03"),
)}
"""The named materials. ``"custom"`` names none: every value is the configuration's own."""

CUSTOM = "custom"
MATERIAL_NAMES = (*MATERIALS, CUSTOM)
MATERIAL_FIELDS = ("youngs_modulus", "density", "loss_factor")
"""The ``panel`` fields a named material fills."""
