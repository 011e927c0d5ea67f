"""Water currents (docs/model.md, "Currents"): the fields, and the relative velocity in the
engine's fluid forces."""

import math

import numpy as np
import pytest

from foldfin.config.files import dump_toml, load_toml
from foldfin.config.params import Current
from foldfin.config.presets import get_config
from foldfin.control.course import course_from_dict
from foldfin.model import engine, packing, scenario
from foldfin.model import reference_forces as law
from foldfin.model.layout import I_PSI, I_V_X, I_V_Y, N_STATE
from foldfin.simulation import simulate

FIELDS = {
    "uniform": {"current.kind": "uniform", "current.speed": 0.06, "current.direction": 0.9},
    "shear": {"current.kind": "shear", "current.speed": 0.04, "current.direction": -0.5,
              "current.shear_gradient": 0.3, "current.centre_x": 0.2, "current.centre_y": 0.1},
    "jet": {"current.kind": "jet", "current.speed": 0.08, "current.direction": 2.5,
            "current.centre_x": -0.1, "current.centre_y": 0.4, "current.width": 0.25},
    "vortex": {"current.kind": "vortex", "current.circulation": 0.04,
               "current.core_radius": 0.15, "current.centre_x": 0.3, "current.centre_y": -0.2},
}


def compiled_field(config, x, y):
    P = packing.pack(config)
    return np.array(engine.current_at(P, x, y))


def test_compiled_field_equals_the_numpy_field():
    """The compiled kernel and the reference's numpy field (written independently) agree at
    random points for every kind; both evaluate closed forms of a few operations, so they agree
    to 1e-15 m/s (a few ulps of 0.1 m/s)."""
    rng = np.random.default_rng(1)
    points = rng.normal(size=(50, 2))
    points[0] = (0.3, -0.2)  # the vortex centre itself
    for overrides in FIELDS.values():
        config = get_config("paper").with_overrides(overrides)
        want = law.water_velocity(config, points)
        got = np.array([compiled_field(config, x, y) for x, y in points])
        assert np.max(np.abs(got - want)) <= 1e-15


def test_fields_against_their_formulas():
    """Uniform: the same everywhere; shear: d|u|/ds is the gradient across the flow and the
    flow is along e; jet: the peak on the centre line, 1/e of it one width across; vortex:
    zero at the centre, Gamma/(2 pi r) (1 - 1/e) at the core radius, solid-body rotation
    Gamma/(2 pi r_c^2) near the centre, and the circulation round a circle of radius R is
    Gamma (1 - exp(-R^2/r_c^2)). Closed forms: 1e-12 is round-off with margin; the finite
    difference of a linear field is exact up to round-off of its 1e-3 m step (1e-10)."""
    base = get_config("paper")
    c = base.with_overrides(FIELDS["uniform"])
    u = 0.06 * np.array([math.cos(0.9), math.sin(0.9)])
    for x, y in ((0.0, 0.0), (3.0, -2.0)):
        np.testing.assert_allclose(compiled_field(c, x, y), u, rtol=0, atol=1e-15)

    c = base.with_overrides(FIELDS["shear"])
    e = np.array([math.cos(-0.5), math.sin(-0.5)])
    n = np.array([-e[1], e[0]])
    p0 = np.array([0.2, 0.1])
    h = 1e-3
    u0 = compiled_field(c, *p0)
    np.testing.assert_allclose(u0, 0.04 * e, atol=1e-15)
    across = (compiled_field(c, *(p0 + h * n)) - u0) / h
    np.testing.assert_allclose(across, 0.3 * e, atol=1e-10)
    along = compiled_field(c, *(p0 + 0.7 * e)) - u0
    np.testing.assert_allclose(along, 0.0, atol=1e-15)

    c = base.with_overrides(FIELDS["jet"])
    e = np.array([math.cos(2.5), math.sin(2.5)])
    n = np.array([-e[1], e[0]])
    p0 = np.array([-0.1, 0.4])
    np.testing.assert_allclose(compiled_field(c, *(p0 + 1.3 * e)), 0.08 * e, atol=1e-15)
    np.testing.assert_allclose(compiled_field(c, *(p0 - 0.25 * n)), 0.08 / math.e * e,
                               atol=1e-12)

    c = base.with_overrides(FIELDS["vortex"])
    gamma, rc, p0 = 0.04, 0.15, np.array([0.3, -0.2])
    assert np.all(compiled_field(c, *p0) == 0.0)
    v = compiled_field(c, *(p0 + [rc, 0.0]))
    np.testing.assert_allclose(v, [0.0, gamma / (2 * math.pi * rc) * (1 - 1 / math.e)],
                               atol=1e-12)
    r = 1e-6
    v = compiled_field(c, *(p0 + [0.0, r]))  # counter-clockwise: -x above the centre
    np.testing.assert_allclose(v, [-gamma * r / (2 * math.pi * rc**2), 0.0], rtol=1e-9)
    R = 0.2
    phi = np.linspace(0.0, 2 * math.pi, 400, endpoint=False)
    loop = sum(compiled_field(c, *(p0 + R * np.array([math.cos(a), math.sin(a)])))
               @ np.array([-math.sin(a), math.cos(a)]) for a in phi) * R * 2 * math.pi / 400
    assert abs(loop - gamma * (1 - math.exp(-R**2 / rc**2))) <= 1e-12


def test_current_fields_are_validated():
    with pytest.raises(ValueError, match=r"^current\.kind: must be one of"):
        Current(kind="tide")
    with pytest.raises(ValueError, match=r"^current\.core_radius: must be > 0, got 0"):
        Current(core_radius=0.0)
    with pytest.raises(ValueError, match=r"^current\.direction: an angle in radians"):
        Current(direction=90.0)


def test_no_current_is_bitwise_still_water():
    """``kind = "none"`` ignores every other current field and leaves every float of the
    right-hand side and the channels as in the default configuration (bitwise)."""
    base = get_config("paper")
    none = base.with_overrides({"current.speed": 0.3, "current.circulation": 1.0,
                                "current.shear_gradient": 2.0})
    rng = np.random.default_rng(7)
    D = scenario.initial_discrete(base)
    for _ in range(5):
        y = rng.normal(size=N_STATE) * 0.5
        outs = []
        for config in (base, none):
            W = engine.new_work()
            out, nudot, chans = np.empty(N_STATE), np.empty(9), np.empty(15)
            engine.rhs(0.4, y, packing.pack(config), D, W, out)
            engine.evaluate(0.4, y, packing.pack(config), D, W, nudot, chans)
            outs.append((out, nudot, chans))
        for a, b in zip(*outs):
            assert np.array_equal(a, b)


def test_current_enters_the_forces_only():
    """The current never touches the mass matrix (the added-mass forces keep the strips' and
    the body's own accelerations, docs/model.md "Currents"): M is bitwise the still-water M
    for every kind, while f differs."""
    base = get_config("paper")
    rng = np.random.default_rng(8)
    y = rng.normal(size=N_STATE) * 0.5
    y[0], y[1] = 0.1, 0.1  # within every field's reach (the jet is 0.25 m wide)
    D = scenario.initial_discrete(base)
    M0, f0 = np.empty((9, 9)), np.empty(9)
    engine.assemble(0.2, y, packing.pack(base), D, M0, f0, engine.new_work(), False)
    for overrides in FIELDS.values():
        M, f = np.empty((9, 9)), np.empty(9)
        engine.assemble(0.2, y, packing.pack(base.with_overrides(overrides)), D, M, f,
                        engine.new_work(), False)
        assert np.array_equal(M, M0)
        assert np.max(np.abs(f - f0)) > 1e-3 * np.max(np.abs(f0))  # the drag moved


def ground_velocity(result):
    c, s = np.cos(result["psi"]), np.sin(result["psi"])
    return (result["v_x"] * c - result["v_y"] * s, result["v_x"] * s + result["v_y"] * c)


def test_still_fins_drift_with_a_uniform_current():
    """Analytic limit: fins not driven (P_m = 0), robot at rest in a uniform current u_c. Drag
    drives the velocity relative to the water, v_r, to zero, so the velocity over ground tends
    to u_c. The drag is quadratic, m v_r' = -k v_r |v_r|, so 1/|v_r| = 1/u + (k/m) t grows
    linearly: once the free fins have swung back to trail (about 3 s), its slope over
    t = 4-12 s and 12-20 s agrees to 15 % (the lift turns the body by 0.04 rad meanwhile,
    which moves k by a few per cent), and it is at least the body's own drag over the mass,
    1/2 rho S C_D / (m_R + m_x) (the trailing fins add drag, and almost no added mass along
    the flow). A drag that read the velocity over ground would leave the robot at rest."""
    config = get_config("paper").with_overrides({
        "drive.mean_amplitude": 0.0, "current.kind": "uniform", "current.speed": 0.05,
        "current.direction": 0.4, "run.duration": 20.0, "run.sample_rate": 2.0})
    uc = 0.05 * np.array([math.cos(0.4), math.sin(0.4)])
    result = simulate(config)
    assert result.ok, result.message
    vx, vy = ground_velocity(result)
    gap = np.hypot(vx - uc[0], vy - uc[1])
    t = result.time
    assert gap[0] == pytest.approx(0.05)  # starts at rest
    late = t >= 4.0
    assert np.all(np.diff(gap[late]) < 0.0)
    inverse = 1.0 / gap
    early_slope = np.polyfit(t[late & (t <= 12.0)], inverse[late & (t <= 12.0)], 1)[0]
    late_slope = np.polyfit(t[t >= 12.0], inverse[t >= 12.0], 1)[0]
    assert late_slope == pytest.approx(early_slope, rel=0.15)
    bh = config.body_hydro
    body_only = 0.5 * config.fluid.density * bh.wetted_area * bh.drag_coefficient \
        / (config.dry_mass + bh.added_mass_x)
    assert early_slope > body_only


@pytest.mark.parametrize("coupling", ["paper", "full"])
def test_swimming_in_a_uniform_current_is_still_water_carried_along(coupling):
    """Galilean check: the robot swimming in a uniform current u_c, started moving with the
    water, is the same run in still water plus u_c t in position (exact in the continuous
    model, where every fluid force reads the velocity relative to the water). Both runs take
    the same fixed RK4 steps (dt = 5e-4 s), so they differ only by the RK4 truncation of the
    frame change (O(dt^4) per unit time on velocities of 0.05 m/s) and round-off: 1e-9 m and
    1e-9 rad leave several decades of margin above what we see (about 1e-13) and far below
    a force that read the velocity over ground (millimetres within a second)."""
    still = get_config("paper").with_overrides({
        "solver.method": "rk4", "run.duration": 5.5, "run.sample_rate": 20.0,
        "drive.mode": "turn-left", "options.coupling": coupling})
    uc = np.array([0.05 * math.cos(2.0), 0.05 * math.sin(2.0)])
    moving = still.with_overrides({"current.kind": "uniform", "current.speed": 0.05,
                                   "current.direction": 2.0})
    y0 = scenario.initial_state(still)
    a = simulate(still, y0=y0.copy())
    y1 = y0.copy()
    c, s = math.cos(y0[I_PSI]), math.sin(y0[I_PSI])
    y1[I_V_X] += c * uc[0] + s * uc[1]
    y1[I_V_Y] += -s * uc[0] + c * uc[1]
    b = simulate(moving, y0=y1)
    assert a.ok and b.ok
    t = a.time
    assert np.max(np.abs(b["X"] - uc[0] * t - a["X"])) < 1e-9
    assert np.max(np.abs(b["Y"] - uc[1] * t - a["Y"])) < 1e-9
    assert np.max(np.abs(b["psi"] - a["psi"])) < 1e-9
    for name in ("theta_L", "theta_R", "gamma_R1"):
        assert np.max(np.abs(b[name] - a[name])) < 1e-9, name


@pytest.mark.parametrize("kind", ["shear", "vortex"])
def test_drag_power_relative_to_the_water_never_positive(kind):
    """In a current each strip's and the body's drag power, measured with the velocity
    relative to the water, is never positive (the drag opposes that velocity); the lift is
    perpendicular to it and adds none."""
    config = get_config("paper").with_overrides({
        **FIELDS[kind], "run.duration": 6.0, "run.sample_rate": 20.0})
    result = simulate(config)
    assert result.ok, result.message
    for name in ("HL", "L1", "L2", "HR", "R1", "R2"):
        assert np.max(result[f"drag_power_{name}"]) <= 0.0, name  # -delta |v_n,r|^3
    # the lift's power is zero up to round-off (1e-15 of |F| |v_r|), as in still water
    assert np.max(result["drag_power_body"]) <= 1e-12
    assert np.min(result["drag_power_body"]) < 0.0


def test_current_sections_in_a_configuration_and_a_course(tmp_path):
    """``[current]`` in a configuration file and in a COURSE.toml both set ``config.current``
    (the course's over its preset); a configuration written back keeps it."""
    path = tmp_path / "config.toml"
    path.write_text('[current]\nkind = "jet"\nspeed = 0.07\nwidth = 0.3\n')
    config = load_toml(path)
    assert config.current == Current(kind="jet", speed=0.07, width=0.3)
    dump_toml(config, tmp_path / "again.toml")
    assert load_toml(tmp_path / "again.toml").current == config.current
    course = course_from_dict({
        "preset": "paper", "fin": "T2", "time_limit": 30.0,
        "waypoints": [[1.0, 0.0], [2.0, 0.0]], "controller": {"name": "alos"},
        "current": {"kind": "uniform", "speed": 0.05, "direction": 1.5}}, "COURSE.toml")
    assert course.config.current == Current(kind="uniform", speed=0.05, direction=1.5)
    assert course.config.drive == get_config("paper", "T2").drive
