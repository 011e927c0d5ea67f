"""Run a configuration: integrate the model and return a labelled :class:`~foldfin.result.Result`.

>>> from foldfin.config.presets import get_config
>>> from foldfin.simulation import simulate
>>> result = simulate(get_config("paper", "T2"))            # doctest: +SKIP
>>> result["v_x"][-1]                                       # doctest: +SKIP

Engines: ``"compiled"`` (numba right-hand side and integrators, the default) and
``"reference"`` (the numpy reference of :mod:`foldfin.model.reference` on
``scipy.integrate.solve_ivp``, for checks and benchmarks).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable

import numpy as np
from numba import njit

from foldfin.config.params import Config
from foldfin.integrators import (
    ROSENBROCKS,
    STATUS_TEXT,
    TABLEAUS,
    Tolerances,
    integrate_explicit,
    integrate_implicit,
    method_of,
)
from foldfin.integrators.driver import (
    STATUS_MAX_STEPS,
    STATUS_NONFINITE,
    STATUS_OUT_OF_BOUNDS,
    STATUS_STEP_COLLAPSE,
)
from foldfin.integrators.stability import step_limit
from foldfin.model import engine
from foldfin.model.flexible import engine as flexible_engine
from foldfin.model.flexible import spatial as spatial_flexible
from foldfin.model.flexible.modes import check_span
from foldfin.model.flexible.packing import (
    flexible_state_table,
    n_bending,
    n_nu,
    n_state,
    pack_flexible,
)
from foldfin.model.flexible.spectrum import bending_eigenvalues
from foldfin.model.layout import (
    DOT_OFFSET,
    I_GAMMA_L1,
    I_GAMMA_L2,
    I_GAMMA_R1,
    I_GAMMA_R2,
    I_OMEGA_Z,
    I_Q_FIN,
    I_V_X,
    I_V_Y,
    INTERNAL,
    K_NU,
    K_Q_FIN,
    K_QUATERNION,
    K_Z,
    N_NU,
    N_OUT,
    N_Q_FIN,
    N_SPATIAL_NU,
    N_SPATIAL_OUT,
    N_SPATIAL_STATE,
    N_STATE,
    OUTPUT_TABLE,
    SPATIAL_OUTPUT_TABLE,
    SPATIAL_STATE_TABLE,
    SPATIAL_UNITS,
    STATE_TABLE,
    UNITS,
)
from foldfin.model.packing import P_PERIOD, pack
from foldfin.model.reference import ReferenceModel
from foldfin.model.scenario import (
    STROKE_TOLERANCE,
    break_times,
    check_run,
    initial_discrete,
    initial_state,
    sample_times,
)
from foldfin.model.spatial import robot
from foldfin.model.spatial.tank import TankLimits, tank_limits
from foldfin.progress import Progress
from foldfin.result import Result
from foldfin.version import __version__


@njit(cache=True, nogil=True)
def integrate_model(method, t0, t_end, y0, P, D, W, breaks, t_out, h_init, tol, y_max):
    """One piece of a run of the model: :func:`foldfin.integrators.integrate_explicit` of the
    compiled engine's ``rhs`` and ``on_break`` with the explicit
    :class:`~foldfin.integrators.Method` ``method`` (the other arguments those of
    :func:`foldfin.integrators.integrate`, ``tol`` a :class:`~foldfin.integrators.Tolerances`;
    returns an :class:`~foldfin.integrators.Integration`). Pieces resumed from the returned
    ``y``, ``D`` and ``h_next`` take exactly the steps of one unsplit integration when they end
    on break times (what :class:`Stepper` relies on). Releases the GIL (``nogil``): threads
    may integrate several runs at once."""
    return integrate_explicit(engine.rhs, engine.on_break, method, t0, t_end, y0, P, D, W,
                              breaks, t_out, h_init, tol, y_max)


@njit(cache=True, nogil=True)
def integrate_robot(method, t0, t_end, y0, P, D, W, breaks, t_out, h_init, tol, y_max):
    """:func:`integrate_model` of the six-degree-of-freedom robot
    (:mod:`foldfin.model.spatial.robot`)."""
    return integrate_explicit(robot.rhs, robot.on_break, method, t0, t_end, y0, P, D, W,
                              breaks, t_out, h_init, tol, y_max)


@njit(cache=True, nogil=True)
def integrate_flexible(method, t0, t_end, y0, P, D, W, breaks, t_out, h_init, tol, y_max):
    """:func:`integrate_model` of the robot with bending panels
    (:mod:`foldfin.model.flexible.engine`)."""
    return integrate_explicit(flexible_engine.rhs, engine.on_break, method, t0, t_end, y0, P,
                              D, W, breaks, t_out, h_init, tol, y_max)


@njit(cache=True, nogil=True)
def integrate_spatial_flexible(method, t0, t_end, y0, P, D, W, breaks, t_out, h_init, tol,
                               y_max):
    """:func:`integrate_model` of the six-degree-of-freedom robot with bending panels
    (:mod:`foldfin.model.flexible.spatial`)."""
    return integrate_explicit(spatial_flexible.rhs, robot.on_break, method, t0, t_end, y0, P,
                              D, W, breaks, t_out, h_init, tol, y_max)


@njit(cache=True, nogil=True)
def integrate_flexible_w(method, t0, t_end, y0, P, D, W, breaks, t_out, h_init, tol, y_max):
    """:func:`integrate_flexible` with the Rosenbrock-W :class:`~foldfin.integrators.Method`
    ``method`` on the bending springs (``stiff_terms``;
    :func:`foldfin.integrators.integrate_implicit`)."""
    vel, pos = flexible_engine.stiff_slots(P)
    return integrate_implicit(flexible_engine.rhs, engine.on_break, flexible_engine.stiff_terms,
                              method, t0, t_end, y0, P, D, W, breaks, t_out, h_init, tol, y_max,
                              vel, pos)


@njit(cache=True, nogil=True)
def integrate_spatial_flexible_w(method, t0, t_end, y0, P, D, W, breaks, t_out, h_init, tol,
                                 y_max):
    """:func:`integrate_spatial_flexible` with the Rosenbrock-W method (as
    :func:`integrate_flexible_w`)."""
    vel, pos = spatial_flexible.stiff_slots(P)
    return integrate_implicit(spatial_flexible.rhs, robot.on_break,
                              spatial_flexible.stiff_terms, method, t0, t_end, y0, P, D, W,
                              breaks, t_out, h_init, tol, y_max, vel, pos)


@njit(cache=True)
def _evaluate_spatial_flexible_series(t, Y, P, Dser, W, nudot, outputs):
    for k in range(t.size):
        spatial_flexible.evaluate(t[k], Y[k], P, Dser[k], W, nudot[k], outputs[k])


@njit(cache=True)
def _evaluate_flexible_series(t, Y, P, Dser, W, nudot, outputs):
    for k in range(t.size):
        flexible_engine.evaluate(t[k], Y[k], P, Dser[k], W, nudot[k], outputs[k])


@njit(cache=True)
def _evaluate_robot_series(t, Y, P, Dser, W, nudot, outputs):
    for k in range(t.size):
        robot.evaluate(t[k], Y[k], P, Dser[k], W, nudot[k], outputs[k])


@njit(cache=True)
def _evaluate_series(t, Y, P, Dser, W, nudot, outputs):
    for i in range(t.size):
        engine.evaluate(t[i], Y[i], P, Dser[i], W, nudot[i], outputs[i])


def simulate(config: Config, *, progress: bool | Callable[[float, float], None] = False,
             engine_name: str = "compiled", chunks: int | None = None,
             y0: np.ndarray | None = None) -> Result:
    """Integrate ``config`` from t = 0 to ``run.duration`` and measure every channel.

    ``progress``: True shows the progress bar (:class:`foldfin.progress.Progress`, on a
    terminal only); a callable receives
    ``(t_done, t_total)`` in s. The compiled engine integrates in at most ``chunks`` pieces
    that end on break times (:func:`chunk_ends`; by default one per stroke cycle) and reports
    progress after each; whether or not progress is shown, and for any ``chunks``, the numbers
    and solver statistics are bitwise the same as those of one unsplit integration. ``y0``
    (``layout.N_STATE``, SI units) replaces :func:`foldfin.model.scenario.initial_state`.

    Runs that blow up end early with ``status == "failed"`` and a message naming the time, the
    channel, the value and the likely cause (``docs/errors.md``, "Runs that blow up"): a
    non-finite state; a speed, rate or panel angle beyond ``solver.max_speed``,
    ``max_rate``, ``max_angle`` (checked by the driver after every accepted step); an adaptive
    step below ``solver.min_step_per_period`` of the stroke period (a collapse); more than
    ``solver.max_steps_per_cycle`` step attempts per stroke cycle of a piece (stiffness); the
    wall-clock limit ``solver.max_wall_time`` (checked between pieces). None of them changes a
    step of a run it does not end.

    Before anything is allocated, :func:`foldfin.model.scenario.check_run` refuses (ValueError)
    a run too short to reach a steady cycle, or one whose arrays would need more memory than
    :func:`foldfin.model.scenario.memory_limit` (its count of this function's arrays).
    """
    check_run(config)
    if y0 is not None:
        y0 = check_state(y0, config)
    if flexible(config) and engine_name == "reference":
        raise ValueError("engine_name: the robot with bending panels (panel.segments > 1) "
                         "has no reference engine in simulate (its checks are in "
                         "tests/model/test_flexible_*.py), got 'reference'")
    if spatial(config) and engine_name == "reference":
        raise ValueError("engine_name: the six-degree-of-freedom robot has no reference "
                         "engine in simulate (use foldfin.model.spatial's references), got "
                         "'reference'")
    if engine_name not in ("compiled", "reference"):
        raise ValueError(f"engine_name: must be 'compiled' or 'reference', got {engine_name!r}")
    t_out = sample_times(config)
    start = time.perf_counter()
    if engine_name == "reference":
        Y, Dser, n_out, status, t_fail, i_fail, stats = _run_reference(config, t_out, y0)
    else:
        Y, Dser, n_out, status, t_fail, i_fail, stats = _run_compiled(config, t_out, progress,
                                                                      chunks, y0)
    wall = time.perf_counter() - start
    stats["wall_s"] = wall
    t = t_out[:n_out]
    Y, Dser = Y[:n_out], Dser[:n_out]
    if spatial(config):
        P = (spatial_flexible.pack_spatial_flexible(config) if flexible(config)
             else robot.pack_robot(config))
        channels = measure_robot(t, Y, Dser, P, config)
    elif flexible(config):
        channels = measure_flexible(t, Y, Dser, config)
    else:
        channels = measure(t, Y, Dser, pack(config))
    known = channel_units(config)
    units = {name: known[name] for name in channels}
    message = "integrated to t = %.6g s" % (t[-1] if n_out else 0.0)
    result_status = "success"
    guard = stats.pop("guard_message", None)
    meta = {"foldfin_version": __version__, "engine": engine_name}
    if spatial(config) and n_out:
        limits = tank_limits(config, t, Y[:, K_Z], Y[:, K_QUATERNION:K_QUATERNION + 4])
        meta["tank"] = dataclasses.asdict(limits)
        message += tank_report(limits)
    if status != 0:
        result_status = "failed"
        message = failure_message(status, t_fail, i_fail, Y, guard,
                                  [slot.name for slot in state_table(config)])
    return Result(t, channels, units=units, status=result_status, message=message,
                  stats=stats, config=config, meta=meta)


def measure(t: np.ndarray, Y: np.ndarray, Dser: np.ndarray, P: np.ndarray
            ) -> dict[str, np.ndarray]:
    """The recorded channels (``layout.RECORDED``, SI units) of samples at times ``t`` (s)
    with states ``Y`` and discrete states ``Dser`` (one row per sample) under the parameter
    vector ``P``: the recorded state slots and the outputs of
    :func:`foldfin.model.engine.evaluate`."""
    n_out = t.size
    nudot = np.zeros((n_out, N_NU))
    outputs = np.zeros((n_out, N_OUT))
    if n_out:
        _evaluate_series(t, np.ascontiguousarray(Y), P, np.ascontiguousarray(Dser),
                         engine.new_work(), nudot, outputs)
    channels = {slot.name: Y[:, i] for i, slot in enumerate(STATE_TABLE)
                if slot.kind != INTERNAL}
    channels.update({slot.name: outputs[:, i] for i, slot in enumerate(OUTPUT_TABLE)
                     if slot.kind != INTERNAL})
    return channels


def tank_report(limits: TankLimits) -> str:
    """What a six-DOF run's message adds when its hull met the tank's surface or floor (the
    run goes on: the tank is reported, not modelled as a wall)."""
    parts = [f"the hull broke the surface at t = {limits.surface_time:.6g} s"
             if not math.isnan(limits.surface_time) else "",
             f"the hull met the floor at t = {limits.floor_time:.6g} s"
             if not math.isnan(limits.floor_time) else ""]
    text = " and ".join(p for p in parts if p)
    return f"; {text} (body3d.tank_depth; not a wall)" if text else ""


def measure_flexible(t: np.ndarray, Y: np.ndarray, Dser: np.ndarray, config: Config,
                     P: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """The recorded channels of a run with bending panels (SI units): the recorded state slots
    of :func:`foldfin.model.flexible.packing.flexible_state_table` (the planar ones and the
    bending angles and rates) and the planar outputs, under the parameter vector ``P``
    (the configuration's :func:`~foldfin.model.flexible.packing.pack_flexible` if None)."""
    n_out = t.size
    nudot = np.zeros((n_out, n_nu(config)))
    outputs = np.zeros((n_out, N_OUT))
    if n_out:
        _evaluate_flexible_series(t, np.ascontiguousarray(Y),
                                  pack_flexible(config) if P is None else P,
                                  np.ascontiguousarray(Dser),
                                  flexible_engine.new_work(n_nu(config)), nudot, outputs)
    channels = {slot.name: Y[:, i] for i, slot in enumerate(flexible_state_table(config))
                if slot.kind != INTERNAL}
    channels.update({slot.name: outputs[:, i] for i, slot in enumerate(OUTPUT_TABLE)
                     if slot.kind != INTERNAL})
    return channels


def flexible(config: Config) -> bool:
    """Whether ``config`` runs bending panels (``panel.segments`` > 1)."""
    return config.panel.segments > 1


def channel_units(config: Config) -> dict[str, str]:
    """The unit of every state and output channel of the model ``config`` runs."""
    units = {**UNITS, **SPATIAL_UNITS} if spatial(config) else dict(UNITS)
    units.update({slot.name: slot.unit for slot in state_table(config)})
    return units


def spatial(config: Config) -> bool:
    """Whether ``config`` runs the six-degree-of-freedom robot (``body3d.dynamics``)."""
    return config.body3d.dynamics == "six-dof"


def state_table(config: Config):
    """The state table of the model ``config`` runs (planar, with bending panels, or
    six-DOF)."""
    if spatial(config):
        return (spatial_flexible.spatial_flexible_state_table(config) if flexible(config)
                else SPATIAL_STATE_TABLE)
    return flexible_state_table(config) if flexible(config) else STATE_TABLE


def measure_robot(t: np.ndarray, Y: np.ndarray, Dser: np.ndarray, P: np.ndarray,
                  config: Config | None = None) -> dict[str, np.ndarray]:
    """The recorded channels of a six-degree-of-freedom run (SI units): the recorded state
    slots of its state table (``layout.SPATIAL_STATE_TABLE``, with bending panels their
    angles and rates after it), the outputs of :func:`foldfin.model.spatial.robot.evaluate`
    (or :func:`foldfin.model.flexible.spatial.evaluate`), and the heading ``psi`` (the zyx yaw
    of the quaternion, unwrapped over the samples, rad) and yaw rate under the planar
    names. ``P``: the parameter vector the run had (its commands); ``config``: the run's
    configuration (None: rigid panels)."""
    n_out = t.size
    outputs = np.zeros((n_out, N_SPATIAL_OUT))
    Yc, Dc = np.ascontiguousarray(Y), np.ascontiguousarray(Dser)
    bending = config is not None and flexible(config)
    if n_out and bending:
        n = spatial_flexible.n_nu(config)
        _evaluate_spatial_flexible_series(t, Yc, P, Dc, spatial_flexible.new_work(n),
                                          np.zeros((n_out, n)), outputs)
    elif n_out:
        _evaluate_robot_series(t, Yc, P, Dc, robot.new_work(),
                               np.zeros((n_out, N_SPATIAL_NU)), outputs)
    q = Y[:, K_QUATERNION:K_QUATERNION + 4]
    yaw = np.arctan2(2.0 * (q[:, 0] * q[:, 3] + q[:, 1] * q[:, 2]),
                     1.0 - 2.0 * (q[:, 2] ** 2 + q[:, 3] ** 2))
    table = state_table(config) if bending else SPATIAL_STATE_TABLE
    channels = {slot.name: Y[:, i] for i, slot in enumerate(table) if slot.kind != INTERNAL}
    channels["psi"] = np.unwrap(yaw)
    channels.update({slot.name: outputs[:, i] for i, slot in enumerate(SPATIAL_OUTPUT_TABLE)
                     if slot.kind != INTERNAL})
    return channels


DIVERGED = "the run diverged (a torque, mass or stiffness far from the robot's?)"
"""The likely cause named by a failure of a bound or a non-finite state."""
STIFF = ("the equations are stiff (a joint stiffness far above the robot's, or a tiny mass or "
         "inertia without added mass?)")
"""The likely cause named by a collapsed step or too many steps per stroke cycle."""


def stop_entry_cause(config: Config, names: list[str], y: np.ndarray) -> str | None:
    """The cause of a collapsed step at the state ``y`` when a fin is meeting a hinge stop
    there (``options.hinge_stops = "spring-damper"``, a nonzero ``actuator.stop_damping``
    acting from the edge, ``actuator.stop_damping_depth = 0``, the fin moving into the stop
    and its angle within ten floor-sized steps of the stop's edge, ``10 |theta'| h_floor``,
    :func:`step_floor`; a collapse stops within a few of them): the
    stop's damping makes the fin's torque jump by ``stop_damping |theta'|`` (N m) at the
    edge, and an error-controlled step across a jump of an acceleration must keep ``h`` times
    that jump within the tolerance. The edges are those of
    :func:`foldfin.model.engine.hinge_drive`: ``[-pi + m, -m]`` for the left fin, ``[m, pi - m]``
    for the right, ``m`` = ``actuator.stop_margin``. None otherwise."""
    a = config.actuator
    if (config.options.hinge_stops != "spring-damper" or a.stop_damping == 0.0
            or a.stop_damping_depth > 0.0):
        return None
    m = a.stop_margin
    reach = 10.0 * step_floor(config)
    for fin, edges in (("L", (-math.pi + m, -m)), ("R", (m, math.pi - m))):
        if f"theta_{fin}" not in names or f"theta_{fin}_dot" not in names:
            continue
        theta = float(y[names.index(f"theta_{fin}")])
        rate = float(y[names.index(f"theta_{fin}_dot")])
        for edge, into in zip(edges, (-1.0, 1.0)):  # the lower stop is entered downwards
            if into * rate > 0.0 and abs(theta - edge) <= reach * abs(rate):
                return (f"fin {fin} is meeting its hinge stop (theta_{fin} = "
                        f"{math.degrees(theta):.4f} deg, the stop's edge at "
                        f"{math.degrees(edge):.4f} deg, theta_{fin}_dot = {rate:.3g} rad/s), "
                        f"where the stop's damping makes its torque jump by "
                        f"actuator.stop_damping |theta_{fin}_dot| = "
                        f"{a.stop_damping * abs(rate):.3g} N m; a step across the jump must "
                        f"keep h times the accelerations' jump within the tolerance: set "
                        f"actuator.stop_damping_depth (1e-3 rad, say) so that the damping "
                        f"builds up over the first penetration, lower "
                        f"solver.min_step_per_period (and solver.min_step), or set "
                        f"actuator.stop_damping = 0 where the stop's damping does not matter")
    return None


@dataclasses.dataclass(frozen=True)
class StepLimit:
    """An explicit method's stability limit on the bending panels' modes at one state
    (:func:`bending_step_limit`)."""

    method: str
    """The explicit method (``solver.method``) whose stability region sets the limit."""
    h_max: float
    """The largest step (s) under which every mode of the bending springs and dampers stays
    bounded: ``min r*(arg lambda) / |lambda|`` over the modes
    (:func:`foldfin.integrators.stability.step_limit`)."""
    eigenvalue: complex
    """The mode that sets it, ``lambda`` (rad/s): ``-zeta omega + i omega sqrt(1 - zeta^2)``
    for a mode of natural frequency ``omega`` and damping ratio ``zeta``."""

    @property
    def frequency(self) -> float:
        """``omega = |lambda|`` (rad/s) of the mode that sets the limit."""
        return abs(self.eigenvalue)

    @property
    def damping_ratio(self) -> float:
        """``zeta = -Re lambda / |lambda|`` of that mode (dimensionless)."""
        return -self.eigenvalue.real / abs(self.eigenvalue)

    def describe(self) -> str:
        """The mode and the limit in words, with their units."""
        lam = self.eigenvalue
        return (f"the bending panels' fastest mode here, lambda = {lam.real:.4g} "
                f"{'+-' if lam.imag else '+'} {abs(lam.imag):.4g}i rad/s (omega = "
                f"{self.frequency:.4g} rad/s, damping ratio {self.damping_ratio:.3g}), allows "
                f"{self.method} steps of at most {self.h_max:.3g} s")


def bending_step_limit(config: Config, y: np.ndarray | None = None, t: float = 0.0
                       ) -> StepLimit:
    """The stability limit of ``solver.method`` (an explicit method) on the bending panels'
    modes at the state ``y`` (SI; the run's start by default) and time ``t`` (s): the modes of
    the panels' springs and dampers on the robot's mass matrix, fluid added mass included
    (:func:`foldfin.model.flexible.spectrum.bending_eigenvalues`), each allowing steps up to
    its ray's stability radius over its ``|lambda|``. A fixed step ``solver.dt`` above
    ``h_max`` makes the run diverge; an adaptive explicit run whose modes limit it steps near
    ``h_max`` whatever its tolerance. ValueError for rigid panels, an implicit method (its
    steps are not bounded by the springs) or a bad ``y``."""
    if not flexible(config):
        raise ValueError(f"panel.segments: rigid panels have no bending modes (needs > 1), got "
                         f"{config.panel.segments}")
    if config.solver.method not in TABLEAUS:
        raise ValueError(f"solver.method: {config.solver.method!r} is linearly implicit on the "
                         f"bending springs, which bound none of its steps; the stability limit "
                         f"is an explicit method's (one of {sorted(TABLEAUS)})")
    stepper = Stepper(config, y)
    limit = _bending_limit(config, t, stepper.y, stepper.P, stepper.D, stepper.W)
    if limit is None:
        raise ValueError(f"y: no bending mode bounds the step at t = {t:g} s")
    return limit


def _bending_limit(config, t, y, P, D, W) -> StepLimit | None:
    """:func:`bending_step_limit` at a stepper's arrays (None: no finite limit there)."""
    if not (flexible(config) and config.solver.method in TABLEAUS and np.all(np.isfinite(y))):
        return None
    try:
        eigenvalues = bending_eigenvalues(config, t, y, P, D, W)
    except np.linalg.LinAlgError:
        return None
    h_max, lam = step_limit(TABLEAUS[config.solver.method], eigenvalues)
    return StepLimit(config.solver.method, float(h_max), complex(lam)) if math.isfinite(h_max) \
        else None


def _bending_cause(config: Config, limit: StepLimit) -> str:
    """The likely cause of a failed run whose steps the bending modes bound, with the cures."""
    modes = config.panel.modes
    fewer = ("keep fewer bending modes (panel.modes = 1 keeps each panel's lowest)" if modes != 1
             else "model the panels rigid (panel.segments = 1)")
    implicit = ("solver.method = 'ros34pw2'" + (" with panel.modes = 0" if modes else "")
                + " (linearly implicit on the bending springs: they bound none of its steps)")
    if config.solver.fixed_step:
        return (f"solver.dt = {config.solver.dt:g} s is above the stability limit: "
                f"{limit.describe()}; lower solver.dt below it, {fewer}, or set {implicit}")
    return (f"{limit.method}'s steps are held at its stability limit: {limit.describe()}; set "
            f"{implicit}, {fewer}, or raise solver.max_steps_per_cycle")


def state_bounds(config: Config) -> tuple[np.ndarray, dict[int, str]]:
    """The bounds ``y_max`` (``layout.N_STATE``) of ``|y|`` that the driver checks after every
    accepted step, and the ``solver`` field that sets each bounded component: v_x, v_y
    (``max_speed``, m/s); omega_z and every hinge and panel rate (``max_rate``, rad/s); every
    panel angle gamma (``max_angle``, rad). The other components are unbounded (inf)."""
    s = config.solver
    nb4 = 4 * n_bending(config)  # bending angles and rates, after the rigid robot's state
    if spatial(config):  # the same bounds on the six-DOF robot's velocities and angles
        y_max = np.full(N_SPATIAL_STATE + 2 * nb4, np.inf)
        field = {}
        for i in range(N_SPATIAL_STATE, N_SPATIAL_STATE + nb4):
            y_max[i], field[i] = s.max_angle, "max_angle"
            y_max[i + nb4], field[i + nb4] = s.max_rate, "max_rate"
        for i in range(K_NU, K_NU + 3):
            y_max[i], field[i] = s.max_speed, "max_speed"
        for i in range(K_NU + 3, K_NU + N_SPATIAL_NU):
            y_max[i], field[i] = s.max_rate, "max_rate"
        for fin in range(2):
            for k in (1, 2):
                i = K_Q_FIN + 3 * fin + k
                y_max[i], field[i] = s.max_angle, "max_angle"
        return y_max, field
    y_max = np.full(n_state(config), np.inf)
    field = {}
    for i in range(N_STATE, N_STATE + nb4):
        y_max[i], field[i] = s.max_angle, "max_angle"
        y_max[i + nb4], field[i + nb4] = s.max_rate, "max_rate"
    for i in (I_V_X, I_V_Y):
        y_max[i], field[i] = s.max_speed, "max_speed"
    for i in (I_OMEGA_Z, *range(I_Q_FIN + DOT_OFFSET, I_Q_FIN + DOT_OFFSET + N_Q_FIN)):
        y_max[i], field[i] = s.max_rate, "max_rate"
    for i in (I_GAMMA_L1, I_GAMMA_L2, I_GAMMA_R1, I_GAMMA_R2):
        y_max[i], field[i] = s.max_angle, "max_angle"
    return y_max, field


def step_floor(config: Config) -> float:
    """The smallest adaptive step (s) before a run counts as a collapsed one:
    ``max(solver.min_step, solver.min_step_per_period / drive.frequency)``."""
    s = config.solver
    return max(s.min_step, s.min_step_per_period * config.drive.period)


def check_state(y0, config: Config | None = None) -> np.ndarray:
    """``y0`` as a new float64 state vector (SI units) of the model ``config`` runs
    (``layout.N_STATE``, ``N_SPATIAL_STATE`` for the six-DOF robot, or the flexible robot's
    :func:`~foldfin.model.flexible.packing.n_state`); ValueError unless it
    has that many values, all finite, and, under ``panel.modes`` > 0, its bending angles and
    rates lie in the kept modes' span (:func:`foldfin.model.flexible.modes.check_span`)."""
    n = N_STATE if config is None else len(state_table(config))
    y = np.array(y0, dtype=np.float64)
    if y.shape != (n,) or not np.all(np.isfinite(y)):
        raise ValueError(f"y0: expected {n} finite values, got {y0!r}")
    if config is not None and flexible(config):
        check_span(config, y, N_SPATIAL_STATE if spatial(config) else N_STATE)
    return y


def failure_message(status: int, t_fail: float, i_fail: int, Y: np.ndarray,
                    guard: str | None, names: list[str] | None = None) -> str:
    """The message of a run that failed with driver ``status`` at ``t_fail`` (s) in state
    component ``i_fail``: the ``guard``'s message where a guard ended it (the bound, the
    step floor or the budget that stopped it: :func:`_guard_message`), else the driver's
    words with the time, the channel and its last finite value among the samples ``Y``
    (rows of states; ``names`` their channels, by default the planar or the six-DOF
    robot's table by the states' length); a non-finite state adds the likely cause."""
    message = guard or _failure_message(status, t_fail, i_fail, Y, names)
    if status == STATUS_NONFINITE:
        message += f": {DIVERGED}"
    return message


def _failure_message(status: int, t_fail: float, i_fail: int, Y: np.ndarray,
                     names: list[str] | None) -> str:
    text = STATUS_TEXT.get(status, f"solver status {status}")
    if names is None:
        names = [slot.name for slot in (SPATIAL_STATE_TABLE if Y.shape[-1] == N_SPATIAL_STATE
                                        else STATE_TABLE)]
    if not 0 <= i_fail < len(names):
        return f"{text} at t = {t_fail:.6g} s"
    rows = np.flatnonzero(np.isfinite(Y[:, i_fail])) if len(Y) else []
    last = f", last finite sample {Y[rows[-1], i_fail]:.6g}" if len(rows) else ""
    return f"{text} at t = {t_fail:.6g} s in channel {names[i_fail]!r}{last}"


def chunk_ends(breaks: np.ndarray, t_end: float, chunks: int) -> np.ndarray:
    """End times (s) of at most ``chunks`` pieces of a run to ``t_end`` with break times
    ``breaks``: every piece but the last ends on a break, so that the pieces together take
    exactly the steps of one unsplit integration (see :func:`foldfin.integrators.integrate`).
    The last end is ``t_end``."""
    if isinstance(chunks, bool) or not isinstance(chunks, (int, np.integer)) or chunks < 1:
        raise ValueError(f"chunks: must be an integer >= 1, got {chunks!r}")
    inner = breaks[breaks < t_end]
    stride = max(1, math.ceil((inner.size + 1) / chunks))
    ends = inner[stride - 1::stride]
    return np.append(ends, t_end)


def _guard_message(config, status, t_fail, i_fail, y, piece, h, P, D, W):
    """The message of a run ended by a guard, naming time, channel, value and likely cause
    (None: the plain driver message of :func:`_failure_message` says it). The stroke period
    named is the one of the drive in effect, ``P[P_PERIOD]``."""
    s = config.solver
    T = float(P[P_PERIOD])
    names = [slot.name for slot in state_table(config)]
    units = channel_units(config)
    if status == STATUS_OUT_OF_BOUNDS:
        y_max, field = state_bounds(config)
        name = names[i_fail]
        unit = units[name]
        limit = (_bending_limit(config, t_fail, y, P, D, W)
                 if s.fixed_step and W is not None else None)
        cause = (_bending_cause(config, limit) if limit is not None and s.dt > limit.h_max
                 else DIVERGED)
        return (f"{name} = {y[i_fail]:.3g} {unit} exceeds solver.{field[i_fail]} = "
                f"{y_max[i_fail]:g} {unit} at t = {t_fail:.6g} s: {cause}")
    if status == STATUS_STEP_COLLAPSE:
        name = names[i_fail] if 0 <= i_fail < len(names) else "?"
        return (f"step size collapsed at t = {t_fail:.6g} s in channel {name!r} "
                f"({name} = {y[i_fail]:.3g} {units.get(name, '')}): the step fell below "
                f"{step_floor(config):.3g} s (solver.min_step = {s.min_step:g} s, "
                f"solver.min_step_per_period = {s.min_step_per_period:g} of T = {T:.4g} s): "
                f"{stop_entry_cause(config, names, y) or STIFF}")
    if piece is not None:  # the per-cycle budget of this piece ran out
        t0, t1, cap = piece
        name = _fastest_channel(config, t_fail, y, P, D, W)
        limit = _bending_limit(config, t_fail, y, P, D, W)
        # an explicit run held by a mode steps at 0.5-1 times its limit (the controller's
        # rejections above it); a step far below the limit is held by something else (the
        # tolerance, a stop), one far above it by no bending mode
        held = limit is not None and 0.25 * limit.h_max <= h <= 2.0 * limit.h_max
        cause = _bending_cause(config, limit) if held else STIFF
        return (f"more than solver.max_steps_per_cycle = {s.max_steps_per_cycle} step attempts "
                f"per stroke cycle ({cap} in the piece from t = {t0:.6g} s to {t1:.6g} s) "
                f"reached only t = {t_fail:.6g} s, with steps of h = {h:.3g} s = {h / T:.3g} T; "
                f"fastest channel {name!r} ({name} = {y[names.index(name)]:.3g} "
                f"{units[name]}): {cause}")
    return None


def _fastest_channel(config, t, y, P, D, W):
    """The state channel that changes fastest relative to the tolerance at (t, y): the one that
    limits a stiff run's step."""
    s = config.solver
    table = state_table(config)
    f = np.zeros(len(table))
    if spatial(config):
        rhs = spatial_flexible.rhs if flexible(config) else robot.rhs
    else:
        rhs = flexible_engine.rhs if flexible(config) else engine.rhs
    rhs(t, y, P, D, W, f)
    scaled = np.abs(f) / (s.atol + s.rtol * np.abs(y))
    scaled[[i for i, slot in enumerate(table) if slot.kind == INTERNAL]] = -1.0
    return table[int(np.nanargmax(scaled))].name if np.any(np.isfinite(scaled)) else "?"


class Stepper:
    """The compiled engine of ``config`` advanced piece by piece: the one stepper of
    :func:`simulate` and of :class:`foldfin.control.plant.Plant` (dm_control's
    ``Physics.step``).

    It holds the state ``y`` (``layout.N_STATE``, SI units, from
    :func:`foldfin.model.scenario.initial_state` or ``y0``), the parameter vector ``P``
    (:func:`foldfin.model.packing.pack`; a caller may set its drive slots between pieces),
    the discrete state ``D``, the right-hand side's work arrays ``W``, the step proposal
    ``h`` (s), the time reached (:meth:`time`, s), the solver statistics ``stats``, the
    method ``tableau`` (a :class:`~foldfin.integrators.Tableau`, or for ``solver.method =
    "ros34pw2"`` a :class:`~foldfin.integrators.Rosenbrock`, which only runs with bending
    panels) and its compiled value ``method`` (:class:`~foldfin.integrators.Method`),
    whether it is ``adaptive``, the state bounds ``y_max`` (:func:`state_bounds`) and the
    ``tolerances`` (``solver.rtol``, ``atol``, the step floor :func:`step_floor`,
    ``max_steps``).
    :meth:`advance` integrates one piece; pieces that end on break times take exactly the
    steps of one unsplit integration, bitwise.

    The guards: the driver checks the bounds after every step and the step floor; each
    adaptive piece may spend at most ``solver.max_steps_per_cycle`` attempts per stroke cycle
    it spans (the stiffness guard), and all pieces together ``solver.max_steps``. A guard
    only ends a run: a piece within them takes exactly its unguarded steps. A failed stepper
    keeps ``status``, ``t_fail``, ``i_fail`` and the guard's message, and stays where it
    failed."""

    def __init__(self, config: Config, y0: np.ndarray | None = None):
        s = config.solver
        self.config = config
        name = s.method
        w_method = name in ROSENBROCKS
        if w_method and not flexible(config):
            raise ValueError(f"solver.method: {name!r} needs bending panels (panel.segments "
                             f"> 1), got panel.segments = {config.panel.segments}")
        tab = ROSENBROCKS[name] if w_method else TABLEAUS[name]
        self.tableau = tab
        self.method = method_of(tab)
        adaptive = w_method or tab.adaptive
        self.adaptive = adaptive
        self.y_max = state_bounds(config)[0]
        self.tolerances = Tolerances(s.rtol, s.atol,
                                     step_floor(config) if adaptive else s.min_step,
                                     s.max_steps)
        if spatial(config) and flexible(config):
            self.P = spatial_flexible.pack_spatial_flexible(config)
            self.y = (spatial_flexible.start_state(config) if y0 is None
                      else check_state(y0, config))
            self.W = spatial_flexible.new_work(spatial_flexible.n_nu(config))
            self.integrate = integrate_spatial_flexible_w if w_method else \
                integrate_spatial_flexible
        elif spatial(config):
            self.P = robot.pack_robot(config)
            self.y = robot.start_state(config) if y0 is None else check_state(y0, config)
            self.W = robot.new_work()
            self.integrate = integrate_robot
        elif flexible(config):  # the planar start, every panel straight
            self.P = pack_flexible(config)
            self.y = (np.concatenate([initial_state(config), np.zeros(8 * n_bending(config))])
                      if y0 is None else check_state(y0, config))
            self.W = flexible_engine.new_work(n_nu(config))
            self.integrate = integrate_flexible_w if w_method else integrate_flexible
        else:
            self.P = pack(config)
            self.y = initial_state(config) if y0 is None else check_state(y0)
            self.W = engine.new_work()
            self.integrate = integrate_model
        self.D = initial_discrete(config)
        self.h = s.dt if not adaptive else 0.0  # 0: the driver's starting-step heuristic
        self.t = 0.0
        self.stats = {"n_steps": 0, "n_rejected": 0, "n_rhs": 0, "method": self.tableau.name}
        self.status, self.t_fail, self.i_fail = 0, math.nan, -1
        self.guard: str | None = None

    def time(self) -> float:
        """The time reached (s)."""
        return self.t

    def advance(self, t1: float, breaks: np.ndarray, t_out: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, int]:
        """Integrate from :meth:`time` to ``t1`` (s), landing on the sorted ``breaks`` in
        (t, t1] and sampling at the sorted ``t_out`` in (t, t1]: returns the states and
        discrete states at ``t_out`` and how many of them are valid (all, unless the piece
        failed)."""
        s = self.config.solver
        t0 = self.t
        budget = s.max_steps - self.stats["n_steps"] - self.stats["n_rejected"]
        cap = budget
        if self.adaptive:  # the stiffness guard: attempts per stroke cycle of this piece
            cycles = max(1, math.ceil((t1 - t0) / self.P[P_PERIOD] - STROKE_TOLERANCE))
            cap = min(budget, s.max_steps_per_cycle * cycles)
        out = self.integrate(self.method, t0, t1, self.y, self.P, self.D, self.W, breaks,
                             t_out, self.h, self.tolerances._replace(max_steps=cap), self.y_max)
        self.stats["n_steps"] += int(out.n_steps)
        self.stats["n_rejected"] += int(out.n_rejected)
        self.stats["n_rhs"] += int(out.n_rhs)
        self.y, self.D, self.h = out.y, out.D, out.h_next
        if out.status == 0:
            self.t = t1
        else:
            self.status, self.t_fail, self.i_fail = (int(out.status), float(out.t_fail),
                                                     int(out.i_fail))
            piece = (t0, t1, cap) if self.status == STATUS_MAX_STEPS and cap < budget else None
            self.guard = _guard_message(self.config, self.status, self.t_fail, self.i_fail,
                                        self.y, piece, float(self.h), self.P, self.D, self.W)
            self.t = self.t_fail if math.isfinite(self.t_fail) else t0
        return out.Y, out.D_out, int(out.n_out)

    def failure_message(self, Y: np.ndarray) -> str:
        """The :func:`failure_message` of the failed run, ``Y`` the states sampled so far."""
        return failure_message(self.status, self.t_fail, self.i_fail, Y, self.guard,
                               [slot.name for slot in state_table(self.config)])


def _run_compiled(config, t_out, progress, chunks, y0):
    """A :class:`Stepper` advanced piece by piece between :func:`chunk_ends`, reporting
    progress after each: with or without progress, and for any ``chunks``, the same steps
    (bitwise). Between pieces, a run past ``solver.max_wall_time`` ends."""
    s = config.solver
    stepper = Stepper(config, y0)
    breaks = break_times(config)
    t_end = config.run.duration
    if chunks is None:  # one piece per stroke cycle: the guards between pieces act each cycle
        chunks = max(1, math.ceil(t_end / config.drive.period))
    Y = np.full((t_out.size, stepper.y.size), np.nan)
    Dser = np.full((t_out.size, stepper.D.size), np.nan)
    Y[0], Dser[0] = stepper.y, stepper.D
    n_done = 1
    clock = time.perf_counter()
    stats = stepper.stats
    status, t_fail, i_fail = 0, math.nan, -1
    guard = None
    t0 = 0.0
    bar = Progress("simulating", t_end, unit="s", enabled=progress is True)
    report = progress if callable(progress) else lambda done, total: bar.update(done)
    with bar:
        for t1 in chunk_ends(breaks, t_end, chunks):
            seg_out = t_out[(t_out > t0) & (t_out <= t1)]
            seg_breaks = breaks[(breaks > t0) & (breaks <= t1)]
            Y_seg, D_seg, n = stepper.advance(t1, seg_breaks, seg_out)
            Y[n_done:n_done + n] = Y_seg[:n]
            Dser[n_done:n_done + n] = D_seg[:n]
            n_done += n
            if stepper.status != 0:
                status, t_fail, i_fail = stepper.status, stepper.t_fail, stepper.i_fail
                guard = stepper.guard
                break
            report(t1, t_end)
            t0 = t1
            wall = time.perf_counter() - clock
            if s.max_wall_time > 0 and wall > s.max_wall_time and t1 < t_end:
                status, t_fail, i_fail = STATUS_MAX_STEPS, t1, -1
                guard = (f"wall-clock limit solver.max_wall_time = {s.max_wall_time:g} s "
                         f"passed after {wall:.3g} s, at t = {t1:.6g} s of {t_end:g} s: the run "
                         f"is too slow ({stats['n_steps'] + stats['n_rejected']} step attempts; "
                         f"{STIFF.replace('the equations are', 'are the equations')})")
                break
    if guard is not None:
        stats["guard_message"] = guard
    return Y, Dser, n_done, int(status), float(t_fail), int(i_fail), stats


def _run_reference(config, t_out, y0):
    """The numpy reference right-hand side on scipy's solve_ivp, segment by segment between
    the drive's break times (where the cycle-averaged modulation updates). The bounds of
    :func:`state_bounds` are checked on each segment's samples and its end."""
    from scipy.integrate import solve_ivp

    model = ReferenceModel(config)
    s = config.solver
    method = "RK45"  # scipy's Dormand-Prince 5(4), whatever the compiled method
    y = model.y0.copy() if y0 is None else y0.copy()
    D = model.D0.copy()
    P = pack(config)
    edges = np.concatenate([[0.0], break_times(config)])
    if edges[-1] < config.run.duration:
        edges = np.append(edges, config.run.duration)
    Y = np.full((t_out.size, N_STATE), np.nan)
    Dser = np.full((t_out.size, D.size), np.nan)
    Y[0], Dser[0] = y, D
    stats = {"n_steps": 0, "n_rejected": 0, "n_rhs": 0, "method": f"solve_ivp {method}"}
    y_max, _ = state_bounds(config)
    for t0, t1 in zip(edges[:-1], edges[1:]):
        idx = np.flatnonzero((t_out > t0) & (t_out <= t1))
        t_eval = np.unique(np.append(t_out[idx], t1))
        sol = solve_ivp(lambda t, x: model.rhs(t, x, D), (t0, t1), y, method=method,
                        rtol=s.rtol, atol=s.atol, t_eval=t_eval)
        stats["n_rhs"] += int(sol.nfev)
        if sol.status != 0 or sol.t.size != t_eval.size or not np.all(np.isfinite(sol.y)):
            bad = np.flatnonzero(~np.all(np.isfinite(sol.y), axis=1)) if sol.y.size else []
            return Y, Dser, int(idx[0]) if idx.size else 1, 1, float(t0), \
                int(bad[0]) if len(bad) else 0, stats
        beyond = np.flatnonzero((np.abs(sol.y) > y_max[:, None]).any(axis=0))
        if beyond.size:  # the compiled engine's bounds, checked here on the samples
            j = int(beyond[0])
            i = int(np.flatnonzero(np.abs(sol.y[:, j]) > y_max)[0])
            keep = idx[t_out[idx] < sol.t[j]]
            Y[keep], Dser[keep] = sol.y.T[:keep.size], D
            n_ok = int(keep[-1]) + 1 if keep.size else (int(idx[0]) if idx.size else 1)
            stats["guard_message"] = _guard_message(config, STATUS_OUT_OF_BOUNDS,
                                                    float(sol.t[j]), i, sol.y[:, j], None,
                                                    math.nan, P, D, None)
            return Y, Dser, n_ok, STATUS_OUT_OF_BOUNDS, float(sol.t[j]), i, stats
        Y[idx] = sol.y.T[:idx.size]
        Dser[idx] = D
        y = sol.y[:, -1].copy()
        engine.on_break.py_func(t1, y, P, D)
        if idx.size and t_out[idx[-1]] == t1:  # right-continuous at a break, as the engine
            Y[idx[-1]], Dser[idx[-1]] = y, D
    return Y, Dser, t_out.size, 0, math.nan, -1, stats


__all__ = ["StepLimit", "Stepper", "bending_step_limit", "check_state", "chunk_ends",
           "failure_message", "integrate_model", "measure", "simulate", "state_bounds",
           "step_floor", "stop_entry_cause"]
