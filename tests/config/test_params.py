"""Parameters: validation names the field and the value; derived values from first principles."""

import math

import numpy as np
import pytest
from scipy.integrate import dblquad

from foldfin.config.params import Config, Drive, FinPanel
from foldfin.config.presets import FIN_TYPES, calibration, get_config


@pytest.mark.parametrize("key,value,needle", [
    ("body.mass", -1.0, "body.mass"),
    ("panel.span", 0.0, "panel.span"),
    ("drive.frequency", math.nan, "drive.frequency"),
    ("joint.k_soft", math.inf, "joint.k_soft"),
    ("solver.max_steps", 10.5, "solver.max_steps"),
    ("drive.mode", "backwards", "drive.mode"),
    ("options.coupling", "loose", "options.coupling"),
    ("fluid.density", "water", "fluid.density"),
])
def test_validation_names_field_and_value(key, value, needle):
    with pytest.raises(ValueError) as err:
        Config().with_overrides({key: value})
    assert needle in str(err.value) and repr(value) in str(err.value)


def test_unknown_keys_are_refused():
    with pytest.raises(ValueError, match="nosuch"):
        Config().with_overrides({"body.nosuch": 1.0})
    with pytest.raises(ValueError, match="hull"):
        Config().with_overrides({"hull.mass": 1.0})


def test_panel_centroid_and_inertia_by_direct_integration():
    """c_L, c_d and J_p against a 2-D integral over the trapezoid (span s, chord c)."""
    p = FinPanel()
    area = dblquad(lambda c, s: 1.0, 0, p.span, 0, lambda s: p.chord(s))[0]
    c_l = dblquad(lambda c, s: s, 0, p.span, 0, lambda s: p.chord(s))[0] / area
    c_d = dblquad(lambda c, s: c, 0, p.span, 0, lambda s: p.chord(s))[0] / area
    j_p = p.mass * dblquad(lambda c, s: c * c, 0, p.span, 0, lambda s: p.chord(s))[0] / area
    assert p.area == pytest.approx(area, rel=1e-10)
    assert p.centroid_span == pytest.approx(c_l, rel=1e-10)
    assert p.centroid_chord == pytest.approx(c_d, rel=1e-10)
    assert p.inertia_about_joint == pytest.approx(j_p, rel=1e-10)
    assert p.centroid_chord == pytest.approx(p.chord(p.centroid_span) / 2)  # A7 identity
    assert p.thickness == pytest.approx(p.mass / (p.density * area))


def test_robot_masses_and_drive_derived_values():
    c = Config()
    assert c.dry_mass == pytest.approx(1.059)  # Sec. 2: the robot weighs 1.059 kg
    assert c.net_panel_mass == pytest.approx((1209 - 1000) * 0.003 / 1209)
    d = Drive(frequency=0.5, eps_t=1.0, eps_p=3.0, mean_amplitude=0.0156)
    assert d.recovery_time + d.power_time == pytest.approx(2.0)
    assert d.power_peak / d.recovery_peak == pytest.approx(3.0)
    assert (d.power_peak + d.recovery_peak) / 2 == pytest.approx(0.0156)


def test_fin_types_are_table_one():
    assert [FIN_TYPES[t].k_stiff for t in ("T1", "T2", "T3", "T4")] == [4.62e-3, 7.98e-3,
                                                                         12.08e-3, 17.27e-3]
    assert np.all(np.diff([FIN_TYPES[t].k_stiff for t in FIN_TYPES]) > 0)
    assert FIN_TYPES["T2"].k_soft == 0.30e-3 and FIN_TYPES["T2"].damping == 4.25e-6


def test_paper_preset_keeps_every_printed_parameter():
    """The calibration touches only what the paper never gives."""
    allowed = {"actuator.damping", "actuator.stop_margin", "actuator.stop_stiffness",
               "actuator.stop_damping", "actuator.servo_kp",
               "actuator.servo_kd", "joint.rest_angle", "options.modulation_error",
               "options.hinge_stops", "options.passive_fin"}
    assert set(calibration()) <= allowed
    paper, literal = get_config("paper", "T3").to_dict(), get_config("literal", "T3").to_dict()
    for section, fields in literal.items():
        for name, value in fields.items():
            if f"{section}.{name}" not in allowed:
                assert paper[section][name] == value, (section, name)


def test_geometric_panel_inertia_by_direct_integration():
    """Centroidal inertias of the uniform trapezoid plate (span s, chord c, thickness t)."""
    from foldfin.model.inertia import part_inertias

    c = Config()
    p = c.panel
    i_s, i_c, i_n, i_sc = part_inertias(c)["panel"]
    cl, cd, area, m = p.centroid_span, p.centroid_chord, p.area, p.mass

    def moment(f):
        return m * dblquad(lambda y, x: f(x, y), 0, p.span, 0, lambda x: p.chord(x))[0] / area

    t2 = p.thickness**2 / 12
    assert i_s == pytest.approx(moment(lambda s, ch: (ch - cd) ** 2) + m * t2, rel=1e-9)
    assert i_c == pytest.approx(moment(lambda s, ch: (s - cl) ** 2) + m * t2, rel=1e-9)
    assert i_n == pytest.approx(moment(lambda s, ch: (s - cl) ** 2 + (ch - cd) ** 2), rel=1e-9)
    assert i_sc == pytest.approx(-moment(lambda s, ch: (s - cl) * (ch - cd)), rel=1e-9)
    assert i_sc < 0  # the panel widens outwards: span and chord offsets correlate


def test_to_dict_is_every_field_of_every_section_and_every_value_a_scalar():
    # to_dict copies each section shallowly: right only while every field is a scalar (a
    # list or table field would be shared with the frozen config); it must equal asdict
    import dataclasses

    for preset in ("paper", "literal"):
        for fin in ("T1", "T2", "T3", "T4"):
            config = get_config(preset, fin)
            data = config.to_dict()
            assert data == {f.name: dataclasses.asdict(getattr(config, f.name))
                            for f in dataclasses.fields(config)}
            assert all(type(v) in (float, int, str) for s in data.values() for v in s.values())
