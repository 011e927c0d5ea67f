"""Physics checks of the assembled model: analytic limits, conservation, symmetry, dissipation."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from foldfin.config.presets import get_config
from foldfin.model import engine, layout, packing, scenario
from foldfin.model.inertia import part_inertias
from foldfin.model.layout import N_STATE
from foldfin.model.reference import ReferenceModel
from foldfin.simulation import simulate

FLUID_OFF = {"fin_hydro.inertia_coefficient": 0.0, "fin_hydro.drag_coefficient": 0.0,
             "body_hydro.drag_coefficient": 0.0, "body_hydro.lift_coefficient": 0.0,
             "body_hydro.moment_coefficient": 0.0}
DAMPING_OFF = {"joint.damping": 0.0, "actuator.damping": 0.0}
TORQUE_OFF = {"drive.mean_amplitude": 0.0}


def state_at(result, i):
    """The full state vector (``layout.STATE_NAMES`` order; the result stores its channels in
    another order) at sample ``i``, modulation integrals 0."""
    return np.array([result[n][i] if n in result.names else 0.0 for n in layout.STATE_NAMES])


def rest_state(config):
    y = scenario.initial_state(config)
    y[9] = 0.0
    return y


# --- Morison strips by hand -------------------------------------------------------------------

@pytest.mark.parametrize("v", [0.2, -0.13])
def test_plate_in_steady_flow_matches_hand_drag(v):
    """Fins at their reference angles (plates across the flow), body in steady surge: each strip
    feels 1/2 C_d rho d v|v| (Eq. 1), so the fins' x force is -C_d rho v|v| (2 A_panel + b_H
    (L_0 + L)) for both fins together. Gauss-Legendre is exact for the linear chord."""
    c = get_config("literal").with_overrides({"fin_hydro.inertia_coefficient": 0.0})
    y = rest_state(c)
    y[9] = v
    nudot, out = np.zeros(9), np.zeros(layout.N_OUT)
    engine.evaluate(0.0, y, packing.pack(c), scenario.initial_discrete(c), engine.new_work(),
                    nudot, out)
    cd, rho = c.fin_hydro.drag_coefficient, c.fluid.density
    area = 2 * c.panel.area + c.hinge.width * c.hinge_length
    expected = -cd * rho * v * abs(v) * area
    thrust_x = out[layout.OUTPUT_NAMES.index("thrust_x")]
    assert thrust_x == pytest.approx(expected, rel=1e-12)  # same sums, round-off only
    # drag power of one panel: -1/2 C_d rho |v|^3 A_panel
    p_r1 = out[layout.OUTPUT_NAMES.index("drag_power_R1")]
    assert p_r1 == pytest.approx(-0.5 * cd * rho * abs(v) ** 3 * c.panel.area, rel=1e-12)


@pytest.mark.parametrize("n_gauss", [3, 4, 8])
def test_morison_moment_lever_arms(n_gauss):
    """A right fin turning at theta_dot in still water, panels open: the shaft moment (Eq. 4)
    and the panel moments (Eq. 3) by hand. Integrands are polynomials of degree <= 4 in l,
    integrated exactly by >= 3 Gauss points."""
    c = get_config("literal").with_overrides({"fin_hydro.inertia_coefficient": 0.0,
                                             "fin_hydro.quadrature_points": n_gauss})
    y = rest_state(c)
    w = 2.0
    y[15] = w
    M, f = np.zeros((9, 9)), np.zeros(9)
    qf = y[layout.I_Q_FIN:layout.I_NU]
    engine.morison_pass(y, packing.pack(c), np.sin(qf), np.cos(qf), M, f,
                        engine.new_work()[engine.WORK_STRIPS], False)
    cd, rho, l0, span, bh = (c.fin_hydro.drag_coefficient, c.fluid.density, c.hinge.root_offset,
                             c.panel.span, c.hinge.width)
    q = 0.5 * cd * rho * w * abs(w)
    panel_arm = quad(lambda s: c.panel.chord(s) * (l0 + s) ** 3, 0, span)[0]
    shaft = -q * (bh * (l0 + span) ** 4 / 4 + 2 * panel_arm)
    fold = quad(lambda s: c.panel.chord(s) ** 2 / 2 * (l0 + s) ** 2, 0, span)[0]
    assert f[6] == pytest.approx(shaft, rel=1e-12)
    # panel 1 (above) is pushed towards -n_H, i.e. towards positive gamma_R1 (its soft side)
    assert f[7] == pytest.approx(q * fold, rel=1e-12)
    assert f[8] == pytest.approx(-q * fold, rel=1e-12)
    # the paper's coupling applies the fin force at the shaft: at theta_R = 90 deg the hinge
    # normal is +x, so the body's surge force is minus the total strip force (Eq. 13)
    surge = -q * (bh * (l0 + span) ** 3 / 3
                  + 2 * quad(lambda s: c.panel.chord(s) * (l0 + s) ** 2, 0, span)[0])
    assert f[0] == pytest.approx(surge, rel=1e-12)
    assert np.all(f[3:6] == 0.0)  # the left fin is untouched


# --- free decay of one joint ----------------------------------------------------------------

def damped(omega, zeta, x0, v0, t):
    """Solution of x'' + 2 zeta omega x' + omega^2 x = 0."""
    wd = omega * math.sqrt(1 - zeta**2)
    a = zeta * omega
    return np.exp(-a * t) * (x0 * np.cos(wd * t) + (v0 + a * x0) / wd * np.sin(wd * t))


def test_free_decay_of_a_folding_joint_soft_then_stiff_side():
    """The left hinge locked, body made immovable, fluid and gravity off: panel L1 is a damped
    oscillator J g'' + b_f g' + k g = 0 with J = I_span + m_F c_d^2 about the joint line, with
    k = k_f on its soft side (gamma < 0 for L1) and k_b after it swings through zero."""
    over = {**FLUID_OFF, **TORQUE_OFF, "fluid.gravity": 0.0, "body.mass": 1e9,
            "body.inertia_z": 1e9, "drive.mode": "turn-left", "options.passive_fin": "locked",
            "drive.frequency": 10.0, "run.duration": 0.8, "run.sample_rate": 4000.0,
            "solver.rtol": 1e-11, "solver.atol": 1e-13}
    c = get_config("literal").with_overrides(over)
    y0 = rest_state(c)
    g0 = -0.2
    y0[4] = g0
    r = simulate(c, y0=y0)
    assert r.ok, r.message
    j = part_inertias(c)["panel"][0] + c.panel.mass * c.panel.centroid_chord ** 2
    kf, kb, b = c.joint.k_soft, c.joint.k_stiff, c.joint.damping
    wf, zf = math.sqrt(kf / j), b / (2 * math.sqrt(kf * j))
    wb, zb = math.sqrt(kb / j), b / (2 * math.sqrt(kb * j))
    wdf = wf * math.sqrt(1 - zf**2)
    t_cross = (math.pi - math.atan(wdf / (zf * wf))) / wdf
    t = r.time
    g = r["gamma_L1"]
    soft = t < t_cross
    assert np.all(g[soft] <= 0.0)
    # integrator tolerance 1e-11 -> global error ~1e-9 rad; 1e-7 of the 0.2 rad amplitude
    np.testing.assert_allclose(g[soft], damped(wf, zf, g0, 0.0, t[soft]), atol=2e-8)
    v_cross = float(np.gradient(damped(wf, zf, g0, 0.0, np.array([t_cross - 1e-7, t_cross,
                                                                   t_cross + 1e-7])),
                                1e-7)[1])
    half = math.pi / (wb * math.sqrt(1 - zb**2))
    stiff = (t > t_cross) & (t < t_cross + half)
    assert np.all(g[stiff] >= 0.0)
    np.testing.assert_allclose(g[stiff], damped(wb, zb, 0.0, v_cross, t[stiff] - t_cross),
                               atol=2e-7)  # + the finite-difference error of v_cross (~1e-8)
    # the stiff side swings back much sooner and much less far: k_b >> k_f
    assert g[stiff].max() < 0.25 * abs(g0)


# --- conservation ---------------------------------------------------------------------------

def moving_state(config, rng):
    y = rest_state(config)
    y[9:12] = [0.05, 0.02, 0.3]
    y[12:18] = rng.normal(size=6) * 2.0
    y[4:6] = [-0.1, 0.15]
    y[7:9] = [0.2, -0.05]
    return y


@pytest.mark.parametrize("coupling", ["full", "paper"])
def test_energy_conserved_without_fluid_damping_and_torque(coupling):
    """Conservative system: kinetic + joint + weight-buoyancy energy is constant. With the
    paper's coupling the body does not feel the fins, so the check starts the body at rest
    (it then stays at rest and the fins alone conserve energy)."""
    over = {**FLUID_OFF, **DAMPING_OFF, **TORQUE_OFF, "options.coupling": coupling,
            "drive.frequency": 4.0, "run.duration": 2.0, "run.sample_rate": 50.0,
            "solver.rtol": 1e-12, "solver.atol": 1e-14}
    c = get_config("literal").with_overrides(over)
    y0 = moving_state(c, np.random.default_rng(0))
    if coupling == "paper":
        y0[9:12] = 0.0
    r = simulate(c, y0=y0)
    assert r.ok, r.message
    ref = ReferenceModel(c)
    states = np.column_stack([r[n] for n in
                              ("X", "Y", "psi", "theta_L", "gamma_L1", "gamma_L2", "theta_R",
                               "gamma_R1", "gamma_R2", "v_x", "v_y", "omega_z", "theta_L_dot",
                               "gamma_L1_dot", "gamma_L2_dot", "theta_R_dot", "gamma_R1_dot",
                               "gamma_R2_dot")])
    energies = np.array([sum(ref.energy(np.concatenate([s, [0.0, 0.0]]))) for s in states])
    kinetic0 = ref.energy(np.concatenate([states[0], [0.0, 0.0]]))[0]
    assert kinetic0 > 0
    # the joints' stiffness switch makes the force only C^0 in gamma's derivative; DOPRI5 at
    # rtol 1e-12 still holds energy to ~1e-10 relative: the bar is 1e-8
    assert np.max(np.abs(energies - energies[0])) <= 1e-8 * abs(energies[0])


def test_momentum_conserved_fully_coupled():
    """Fully coupled multibody, no fluid drag (body added mass kept, it is in the kinetic
    energy): motor torques, joints and damping are internal, so the inertial linear momentum
    and the angular momentum about the origin are constant."""
    over = {**FLUID_OFF, "options.coupling": "full", "run.duration": 6.0,
            "run.sample_rate": 20.0, "solver.rtol": 1e-11, "solver.atol": 1e-13}
    c = get_config("literal").with_overrides(over)
    y0 = moving_state(c, np.random.default_rng(1))
    r = simulate(c, y0=y0)
    assert r.ok, r.message
    ref = ReferenceModel(c)
    names = ["X", "Y", "psi", "theta_L", "gamma_L1", "gamma_L2", "theta_R", "gamma_R1",
             "gamma_R2", "v_x", "v_y", "omega_z", "theta_L_dot", "gamma_L1_dot", "gamma_L2_dot",
             "theta_R_dot", "gamma_R1_dot", "gamma_R2_dot"]
    states = np.column_stack([r[n] for n in names])
    mom = np.array([ref.momentum(np.concatenate([s, [0, 0]])) for s in states])
    scale = c.dry_mass * 0.1  # kg m/s: the momentum scale of a 0.1 m/s swimmer
    drift = np.max(np.abs(mom - mom[0]), axis=0)
    # tolerance 1e-11 on states of order 1 -> momentum error ~1e-9 of its scale
    assert np.all(drift[:2] <= 1e-8 * scale)
    assert drift[2] <= 1e-8 * scale * c.body.length
    # and it is not trivially constant: the body does move
    assert np.ptp(r["v_x"]) > 1e-3


def test_paper_coupling_does_not_conserve_momentum():
    """The paper's coupling (body sees fin fluid forces and motor torques only) is not a closed
    multibody: with fluid off the body feels nothing (straight mode: the mirrored motor
    reactions cancel), so it stays exactly at rest while the fins beat, and the system's
    momentum is the beating fins' own, which swings with them; the fully coupled robot recoils
    instead, keeping it constant (test_momentum_conserved_fully_coupled)."""
    over = {**FLUID_OFF, "options.coupling": "paper", "run.duration": 6.0,
            "run.sample_rate": 20.0}
    c = get_config("literal").with_overrides(over)
    r = simulate(c)
    assert r.ok, r.message
    for name in ("X", "Y", "psi", "v_x", "v_y", "omega_z"):
        # tau_L + tau_R = 0 to round-off (1e-18 N m) each step; accumulated over ~1e4 steps
        # on J_b + J_z = 9e-3 kg m^2 that is ~1e-12 rad/s (measured 1.7e-12)
        assert np.max(np.abs(r[name])) <= 1e-10, name
    ref = ReferenceModel(c)
    mom = np.array([ref.momentum(state_at(r, i)) for i in range(r.time.size)])
    # the fins' momentum: 4 panels and 2 bars (0.018 kg) spun up by the undamped drive (no
    # fluid) to several m/s; it must swing by at least 0.018 kg x 0.1 m/s (measured 0.067)
    fins_mass = 4 * c.panel.mass + 2 * c.hinge.mass
    assert np.ptp(mom[:, 0]) > fins_mass * 0.1
    full = simulate(c.with_overrides({"options.coupling": "full"}))
    # the fully coupled body recoils: by at least the same momentum over its 1.06 kg
    assert np.ptp(full["v_x"]) > fins_mass * 0.1 / c.dry_mass  # measured 0.059 m/s


# --- dissipation ----------------------------------------------------------------------------

@pytest.mark.parametrize("mode", ["straight", "turn-left"])
@pytest.mark.parametrize("preset", ["literal", "paper"])
def test_drag_power_never_positive(preset, mode):
    c = get_config(preset).with_overrides({"drive.mode": mode, "run.duration": 8.0})
    r = simulate(c)
    assert r.ok
    for part in ("HL", "L1", "L2", "HR", "R1", "R2"):
        assert np.all(r[f"drag_power_{part}"] <= 0.0), part  # each term is -delta |v_n|^3
    body = r["drag_power_body"]
    # drag and yaw moment are strictly dissipative; the lift is perpendicular to the
    # velocity, so its power is zero up to round-off (1e-15 of |F| |v|)
    assert np.all(body <= 1e-12)
    assert np.min(body) < 0


def test_printed_body_drag_can_feed_energy_in():
    """Eq. 12 as printed (-f_D sin a, -f_D cos a) puts no drag on pure surge and can do positive
    work: the reason the default reads the drag as opposing the velocity."""
    from foldfin.model.kernels.body_hydro import body_fluid_forces
    fx, fy, _ = body_fluid_forces(0.2, 0.0, 0.0, 1000.0, 0.0722, 0.0175, 0.0, 0.0, True)
    assert fx == 0.0
    fx, fy, _ = body_fluid_forces(0.2, -0.05, 0.0, 1000.0, 0.0722, 0.0175, 0.0, 0.0, True)
    assert fx * 0.2 + fy * -0.05 > 0
    fx, fy, _ = body_fluid_forces(0.2, -0.05, 0.0, 1000.0, 0.0722, 0.0175, 0.0, 0.0, False)
    assert fx * 0.2 + fy * -0.05 < 0


# --- symmetry -------------------------------------------------------------------------------

@pytest.mark.parametrize("preset", ["literal", "paper"])
def test_mirrored_fins_swim_straight(preset):
    r = simulate(get_config(preset))
    assert r.ok
    # exact mirror arithmetic except for the order of a few sums: round-off of 1e-16 per step
    # over ~5e3 steps stays far below 1e-10
    assert np.max(np.abs(r["psi"])) < 1e-10
    assert np.max(np.abs(r["Y"])) < 1e-10
    np.testing.assert_allclose(r["theta_L"], -r["theta_R"], atol=1e-10)
    np.testing.assert_allclose(r["gamma_L1"], -r["gamma_R1"], atol=1e-10)
    assert np.mean(r["v_x"][r.time > 10]) > 0.05  # and it does swim


@pytest.mark.parametrize("preset", ["literal", "paper"])
def test_left_turn_mirrors_right_turn(preset):
    """Fixed steps, so both runs take the same step sequence: an adaptive controller would pick
    steps from error norms that differ in round-off and leave tolerance-sized differences. The
    left and right fins run through different generated code, so agreement is to round-off."""
    fixed = {"solver.method": "rk4", "solver.dt": 1e-3}
    left = simulate(get_config(preset).with_overrides({**fixed, "drive.mode": "turn-left"}))
    right = simulate(get_config(preset).with_overrides({**fixed, "drive.mode": "turn-right"}))
    assert left.ok and right.ok
    scale = np.max(np.abs(left["X"]))
    np.testing.assert_allclose(left["X"], right["X"], atol=1e-9 * scale)
    np.testing.assert_allclose(left["Y"], -right["Y"], atol=1e-9 * scale)
    np.testing.assert_allclose(left["psi"], -right["psi"], atol=1e-9)
    np.testing.assert_allclose(left["theta_R"], -right["theta_L"], atol=1e-9)
    assert left["psi"][-1] > 1.0  # turn-left turns counter-clockwise (positive psi)


# --- readings of the paper -------------------------------------------------------------------

def test_printed_modulation_sign_runs_away_stabilising_settles():
    """Eq. 17 as printed increases the torque in the direction the fin already drifted."""
    printed = simulate(get_config("literal").with_overrides(
        {"options.modulation_sign": "printed"}))
    stable = simulate(get_config("literal"))
    assert np.max(np.abs(printed["theta_R"] - math.pi / 2)) > 2 * math.pi  # spins round
    assert np.max(np.abs(stable["theta_R"] - math.pi / 2)) < math.pi


def test_locked_passive_fin_stays_at_reference():
    r = simulate(get_config("literal").with_overrides(
        {"drive.mode": "turn-left", "options.passive_fin": "locked", "run.duration": 6.0}))
    assert np.all(r["theta_L"] == -math.pi / 2)
    assert np.all(r["theta_L_dot"] == 0.0)
    # held by a constraint torque: the one the reference solves for at the same states (its
    # own equations, the locked column trick); both solve a 9x9 system, round-off amplified
    # by its condition (~1e5): 1e-9 of the largest torque
    c = get_config("literal").with_overrides(
        {"drive.mode": "turn-left", "options.passive_fin": "locked", "run.duration": 6.0})
    ref = ReferenceModel(c)
    scale = np.max(np.abs(r["tau_L"]))
    assert scale > 1e-3  # N m: the water's load on a held fin is of the drive's order
    for i in range(0, r.time.size, r.time.size // 20):
        tau_l = ref.accelerations(r.time[i], state_at(r, i))[1]
        assert abs(r["tau_L"][i] - tau_l) <= 1e-9 * scale, (r.time[i], r["tau_L"][i], tau_l)


def test_hinge_stops_keep_fin_out_of_the_body():
    c = get_config("literal").with_overrides({"options.hinge_stops": "spring-damper",
                                             "drive.frequency": 0.5})
    free = simulate(get_config("literal").with_overrides({"drive.frequency": 0.5}))
    r = simulate(c)
    margin = c.actuator.stop_margin
    assert free["theta_R"].min() < 0.0  # without stops the fin swings into the body
    # a stiff stop (0.5 N m/rad against ~0.02 N m of torque) lets it in by < 0.1 rad
    assert r["theta_R"].min() > margin - 0.1


def test_y0_validation():
    with pytest.raises(ValueError, match="y0"):
        simulate(get_config("literal"), y0=np.full(N_STATE, np.nan))


def test_cycle_averaged_modulation_uses_last_cycles_mean_error():
    """With modulation_error = "cycle-average", the torque in cycle n is modulated by the mean
    of theta_R - theta_ref over cycle n-1 (Eq. 17 with the text's "average direction error").
    Recover that error from the torque channel and compare with the samples' cycle mean."""
    from foldfin.metrics import cycle_means
    from foldfin.model.kernels.actuation import stroke_torque

    c = get_config("literal").with_overrides({"options.modulation_error": "cycle-average",
                                             "options.hinge_stops": "spring-damper",
                                             "run.duration": 8.0, "run.sample_rate": 400.0})
    r = simulate(c)
    d = c.drive
    tau = np.array([stroke_torque(t, d.period, d.recovery_time, d.power_time, d.recovery_peak,
                                  d.power_peak) for t in r.time])
    _, mean_err = cycle_means(r.time, r["theta_R"] - d.theta_ref, d.period)
    for n in range(1, len(mean_err)):
        phase = r.time - n * d.period
        sel = (phase > 0.1 * d.period) & (phase < 0.4 * d.period)  # inside the recovery stroke
        err = -(r["tau_R"][sel] / tau[sel] - 1) / d.k_delta
        # the run's integral is exact to the solver tolerance; the trapezoid mean of 400 Hz
        # samples is within ~1e-5 rad of it
        np.testing.assert_allclose(err, mean_err[n - 1], atol=2e-4)
    assert np.ptp(mean_err) > 0.01  # the error does change from cycle to cycle


@pytest.mark.parametrize("soft_side", ["recovery-trailing", "power-trailing"])
def test_panels_fold_on_the_soft_side_stroke(soft_side):
    """Recovery-trailing: the right upper panel folds far (gamma_R1 > 0) in the recovery stroke
    and the stiff side holds it nearly open in the power stroke; power-trailing: the reverse."""
    c = get_config("literal").with_overrides({"options.soft_side": soft_side})
    r = simulate(c)
    d = c.drive
    steady = r.time > 8
    phase = np.mod(r.time, d.period)
    late_recovery = steady & (phase > 0.5 * d.recovery_time) & (phase < d.recovery_time)
    late_power = steady & (phase > d.recovery_time + 0.5 * d.power_time)
    g = np.degrees(r["gamma_R1"])
    if soft_side == "recovery-trailing":
        assert g[late_recovery].max() > 45 and g[late_power].min() > -25
    else:
        assert g[late_power].min() < -45 and g[late_recovery].max() < 25
