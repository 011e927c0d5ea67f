"""``model.inertia.with_geometry``: a fin of another geometry has the masses and inertias of that
geometry (issue 9: no design keeps the paper's panel mass on a panel twice as large)."""

import dataclasses
import math

import pytest

from foldfin.config.presets import FIN_TYPES, PRESETS, get_config
from foldfin.model.inertia import part_inertias, with_geometry

PAPER_PANEL = {"span": 0.080, "root_chord": 0.010, "tip_chord": 0.040}  # Section 2, m
PAPER_MASS = 0.003  # m_F, kg (Section 2)
PAPER_DENSITY = 1209.0  # rho_F, kg/m^3 (Table II)
PAPER_J_P = 8.5e-7  # J_p, panel about its joint in air, kg m^2 (Sec. 4.2, docs/model.md)


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("fin", sorted(FIN_TYPES))
def test_the_same_geometry_gives_the_same_configuration_bitwise(preset, fin):
    config = get_config(preset, fin)
    assert with_geometry(config) == config
    assert with_geometry(config, span=config.panel.span,
                         thickness=config.panel.thickness) == config


def test_the_papers_panel_rebuilt_from_another_has_the_papers_mass_and_inertia():
    other = with_geometry(get_config("paper", "T2"), span=0.13, root_chord=0.02,
                          tip_chord=0.05, thickness=0.002)
    assert other.panel.mass != pytest.approx(PAPER_MASS, rel=0.1)
    thickness = PAPER_MASS / (PAPER_DENSITY * 0.080 * (0.010 + 0.040) / 2)  # 1.24 mm
    back = with_geometry(other, **PAPER_PANEL, thickness=thickness,
                         root_offset=get_config().hinge.root_offset)
    # density x volume of the paper's plate; round-off of a few operations only
    assert back.panel.mass == pytest.approx(PAPER_MASS, rel=1e-12)
    # the paper's J_p is printed to two digits; the uniform plate gives 8.5000e-7 exactly
    assert back.panel.inertia_about_joint == pytest.approx(PAPER_J_P, rel=5e-3)
    # the hinge bar and the Table II values come back too (a ratio and its inverse: round-off)
    base = get_config("paper", "T2")
    for section in ("panel", "hinge"):
        for f in dataclasses.fields(getattr(base, section)):
            value, expected = (getattr(getattr(c, section), f.name) for c in (back, base))
            if isinstance(expected, str):  # the material's name
                assert value == expected, (section, f.name)
            else:
                assert value == pytest.approx(expected, rel=1e-12), (section, f.name)


@pytest.mark.parametrize("k", [0.5, 2.0, 3.0])
def test_a_panel_scaled_by_k_at_its_thickness_has_k2_the_mass_and_k4_the_inertias(k):
    # a uniform plate of fixed thickness: mass ~ area ~ k^2; in-plane second moments ~
    # mass x length^2 ~ k^4 (the thickness term t^2/12 does not scale: the plate stays as
    # thick, so the comparison leaves it out)
    base = get_config("paper", "T2")
    p = base.panel
    scaled = with_geometry(base, span=k * p.span, root_chord=k * p.root_chord,
                           tip_chord=k * p.tip_chord)
    assert scaled.panel.mass == pytest.approx(k**2 * p.mass, rel=1e-12)
    assert scaled.panel.thickness == pytest.approx(p.thickness, rel=1e-12)
    assert scaled.panel.inertia_about_joint == pytest.approx(k**4 * p.inertia_about_joint,
                                                             rel=1e-12)
    t2 = p.thickness**2 / 12
    geo = dataclasses.replace(base.options, inertia="geometry")
    i0 = part_inertias(dataclasses.replace(base, options=geo))["panel"]
    i1 = part_inertias(dataclasses.replace(scaled, options=geo))["panel"]
    m0, m1 = p.mass, scaled.panel.mass
    assert i1[0] - m1 * t2 == pytest.approx(k**4 * (i0[0] - m0 * t2), rel=1e-9)
    assert i1[2] == pytest.approx(k**4 * i0[2], rel=1e-9)  # normal axis: no t term
    assert i1[3] == pytest.approx(k**4 * i0[3], rel=1e-9)  # the product of inertia
    # Table II's measured values follow the same laws (they scale as the uniform plate's)
    assert scaled.panel.inertia_e == pytest.approx(k**4 * p.inertia_e, rel=1e-9)


def test_a_panel_twice_as_long_is_twice_as_heavy_and_so_is_its_share_of_the_hinge():
    base = get_config("paper", "T2")
    longer = with_geometry(base, span=2 * base.panel.span)
    assert longer.panel.mass == pytest.approx(2 * base.panel.mass, rel=1e-12)
    # the hinge bar (L_0 + L, same section) grows with its length
    ratio = (base.hinge.root_offset + 2 * base.panel.span) / base.hinge_length
    assert longer.hinge.mass == pytest.approx(ratio * base.hinge.mass, rel=1e-12)
    assert longer.dry_mass > base.dry_mass
    # a thicker plate of the same outline: mass in proportion
    thicker = with_geometry(base, thickness=2 * base.panel.thickness)
    assert thicker.panel.mass == pytest.approx(2 * base.panel.mass, rel=1e-12)
    assert thicker.panel.span == base.panel.span and thicker.hinge == base.hinge


@pytest.mark.parametrize(("kwargs", "words"), [
    ({"span": -0.08}, "span must be a length > 0"),
    ({"thickness": 0.0}, "thickness must be a length > 0"),
    ({"root_chord": math.nan}, "root_chord must be a length > 0"),
    ({"tip_chord": "0.04"}, "tip_chord must be a length > 0"),
    ({"thickness": 0.02}, "panel.mass: mass / density / area gives a plate"),  # > d_s = 1 cm
    ({"root_chord": 0.04}, "panel.tip_chord: must differ from root_chord"),
])
def test_a_geometry_that_cannot_exist_is_refused_naming_it(kwargs, words):
    with pytest.raises(ValueError, match=words.replace("(", r"\(")):
        with_geometry(get_config("paper", "T2"), **kwargs)


def test_a_small_outline_with_a_thin_plate_is_not_refused_on_the_way():
    # a panel a tenth the size at a tenth of the thickness: with the paper's 3 g on the small
    # outline the plate would read 124 mm thick (beyond its 1 mm chord) before the thickness
    # is applied; the outline and its mass are set together
    config = get_config("paper", "T2")
    small = with_geometry(config, span=0.008, root_chord=0.001, tip_chord=0.004,
                          thickness=1.24e-4)
    assert small.panel.thickness == pytest.approx(1.24e-4, rel=1e-12)
    assert small.panel.mass == pytest.approx(config.panel.density * small.panel.area * 1.24e-4,
                                             rel=1e-12)
