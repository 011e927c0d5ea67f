"""The robot in closed loop: the compiled engine advanced control period by control period.

:class:`Plant` is the physics side of a closed loop (dm_control's "Physics"): it advances the
:class:`foldfin.simulation.Stepper` of :func:`foldfin.simulate` (the state ``y``, the
discrete state ``D``, the step proposal ``h``, the step attempts used and the guards), takes
an :class:`~foldfin.model.command.Actuation` at control instants and integrates to the next
one. Pieces end at control instants and, when a change waits for it, at the next stroke
boundary; the break times of each piece are the stroke's own
(:func:`foldfin.model.scenario.stroke_breaks` from the start of the current stroke epoch),
so that a plant never commanded, advanced to break times only, takes bitwise the steps of
:func:`foldfin.simulate` (``tests/control/test_closed_loop.py``), and a plant that blows up
fails with the message :func:`foldfin.simulate` gives.

A plant may record samples on the run's output grid (:func:`foldfin.model.scenario.sample_times`)
and measure them with the parameter vector in effect (:meth:`Plant.result`): the channels of
:func:`foldfin.simulation.measure` (:func:`~foldfin.simulation.measure_flexible` with bending
panels, ``panel.segments`` > 1) and the actuation channels of
:data:`foldfin.model.layout.ACTUATION_TABLE`.

With ``body3d.dynamics = "six-dof"`` the plant is the six-degree-of-freedom robot
(:mod:`foldfin.model.spatial.robot`): its observation adds depth, attitude and the vertical
velocities, :meth:`Plant.set_depth_commands` sets the shafts' directional angles and the
slider's position (their servos follow), and its record has the robot's channels
(:func:`foldfin.simulation.measure_robot`) and those commands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foldfin.config.params import Config
from foldfin.model import engine
from foldfin.model.command import APPLY, MAX_AMPLITUDE, Actuation
from foldfin.model.layout import (
    ACTUATION_NAMES,
    D_NEXT_CYCLE,
    I_OMEGA_Z,
    I_PSI,
    I_V_X,
    I_V_Y,
    I_X,
    I_Y,
    K_NU,
    K_QUATERNION,
    K_SLIDER,
    K_X,
)
from foldfin.model.packing import (
    MODE_CODES,
    P_AMPLITUDE_L,
    P_AMPLITUDE_R,
    P_PERIOD,
    P_T_RECOVERY,
    P_T_RECOVERY_R,
    set_actuation,
)
from foldfin.model.scenario import STROKE_TOLERANCE, stroke_breaks
from foldfin.model.spatial import robot
from foldfin.model.spatial.kinematics import euler_angles
from foldfin.result import Result
from foldfin.simulation import (
    Stepper,
    channel_units,
    flexible,
    measure,
    measure_flexible,
    measure_robot,
    spatial,
)
from foldfin.version import __version__

__all__ = ["Observation", "Plant"]

_NO_TIMES = np.zeros(0)


@dataclass(frozen=True)
class Observation:
    """What a controller sees at a control instant: the body's pose and velocities."""

    t: float
    """Time, s."""
    x: float
    """X: inertial x of the body origin, m."""
    y: float
    """Y: inertial y of the body origin, m."""
    psi: float
    """Heading, rad, counter-clockwise from the x axis, not wrapped (it counts turns)."""
    v_x: float
    """Surge velocity, body frame, m/s."""
    v_y: float
    """Sway velocity, body frame, m/s."""
    omega_z: float
    """Yaw rate, rad/s (positive: turning left)."""
    depth: float = 0.0
    """Depth of the body origin below the surface, m (six-DOF robot; 0 in the plane)."""
    roll: float = 0.0
    """Roll angle phi, rad (zyx Euler angles; six-DOF robot)."""
    pitch: float = 0.0
    """Pitch angle theta, rad (zyx; positive puts the nose down; six-DOF robot)."""
    v_z: float = 0.0
    """Heave velocity w, body frame, m/s (six-DOF robot)."""
    omega_x: float = 0.0
    """Roll rate p, rad/s (six-DOF robot)."""
    omega_y: float = 0.0
    """Pitch rate q, rad/s (six-DOF robot)."""
    slider: float = 0.0
    """Slider position x_s, m (six-DOF robot)."""


DEPTH_COMMANDS = ("tilt_cmd_L", "tilt_cmd_R", "slider_cmd")
"""The six-DOF robot's commands a closed-loop record carries after the actuation channels:
the shafts' directional angles (rad) and the slider's position (m) commanded."""
DEPTH_COMMAND_UNITS = {"tilt_cmd_L": "rad", "tilt_cmd_R": "rad", "slider_cmd": "m"}


class Plant:
    """The compiled engine of ``config`` advanced piece by piece under a settable drive.

    ``record``: keep the samples of the run's output grid (``run.sample_rate``) for
    :meth:`result`. The run's ``run.duration`` is not used: the caller decides how far to
    advance (:meth:`advance`); :meth:`reset` may start from another state. The integration
    state is the :class:`~foldfin.simulation.Stepper`'s (``stepper``); ``t``, ``y``, ``P``,
    ``D``, ``h``, ``stats`` and ``status`` read it."""

    def __init__(self, config: Config, *, record: bool = False):
        self.config = config
        self.record = record
        self._rate = config.run.sample_rate
        self.reset()

    # --- state -------------------------------------------------------------------------
    def reset(self, y0: np.ndarray | None = None) -> None:
        """Back to t = 0: the configuration's drive, initial state (or ``y0``, SI units) and
        discrete state, the integrator's first-step heuristic, nothing recorded. ``y0`` has
        the length of the model's state table (:func:`foldfin.simulation.state_table`:
        ``layout.N_STATE`` in the plane, then the bending angles and rates of bending
        panels)."""
        self.stepper = Stepper(self.config, y0)
        self.spatial = spatial(self.config)
        self.flexible = flexible(self.config)
        self._psi = 0.0  # the six-DOF heading, unwrapped from observation to observation
        self._drive = Actuation.of(self.config)  # the timing and mode in effect; amplitudes in P
        self.pending: Actuation | None = None
        self.epoch = 0.0
        """Start of the current stroke epoch (s): the stroke cycles count from it."""
        self.message = f"integrated to t = {0.0:.6g} s"
        self._pieces: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                 tuple[float, ...]]] = []
        self._next_sample = 0

    @property
    def t(self) -> float:
        """The time reached (s)."""
        return self.stepper.t

    def time(self) -> float:
        """The time reached (s), dm_control's ``Physics.time()``."""
        return self.stepper.t

    @property
    def y(self) -> np.ndarray:
        """The state (:func:`foldfin.simulation.state_table`, SI units)."""
        return self.stepper.y

    @property
    def P(self) -> np.ndarray:
        """The parameter vector of the drive in effect (:mod:`foldfin.model.packing`)."""
        return self.stepper.P

    @property
    def D(self) -> np.ndarray:
        """The discrete state (``layout.DISCRETE_TABLE``)."""
        return self.stepper.D

    @property
    def h(self) -> float:
        """The integrator's step proposal (s; 0 before the first adaptive step)."""
        return self.stepper.h

    @property
    def stats(self) -> dict:
        """The solver statistics of the run so far (step attempts, right-hand sides)."""
        return self.stepper.stats

    @property
    def status(self) -> int:
        """0, or the driver's failure code (``foldfin.integrators.STATUS_TEXT``)."""
        return self.stepper.status

    @property
    def ok(self) -> bool:
        """Whether the integration has not failed."""
        return self.status == 0

    def observe(self) -> Observation:
        """The :class:`Observation` at the current time."""
        y = self.y
        if not self.spatial:
            return Observation(self.t, float(y[I_X]), float(y[I_Y]), float(y[I_PSI]),
                               float(y[I_V_X]), float(y[I_V_Y]), float(y[I_OMEGA_Z]))
        roll, pitch, yaw = euler_angles(np.ascontiguousarray(y[K_QUATERNION:K_QUATERNION + 4]))
        self._psi += (yaw - self._psi + math.pi) % (2.0 * math.pi) - math.pi
        nu = y[K_NU:K_NU + 6]
        return Observation(self.t, float(y[K_X]), float(y[K_X + 1]), float(self._psi),
                           float(nu[0]), float(nu[1]), float(nu[5]), float(-y[K_X + 2]),
                           float(roll), float(pitch), float(nu[2]), float(nu[3]),
                           float(nu[4]), float(y[K_SLIDER]))

    def set_depth_commands(self, tilt_left: float, tilt_right: float, slider: float) -> None:
        """Command the six-DOF robot's shafts to the directional angles ``tilt_left``,
        ``tilt_right`` (rad) and its slider to ``slider`` (m from its centre), from now on;
        their servos follow (``body3d.tilt_*``, ``slider_*``: they clip to the limit and the
        travel). ValueError on a planar plant or a value that is not finite."""
        if not self.spatial:
            raise ValueError("set_depth_commands: the plant is planar (body3d.dynamics = "
                             "'planar'); the directional angles and the slider need 'six-dof'")
        for name, value in (("tilt_left", tilt_left), ("tilt_right", tilt_right),
                            ("slider", slider)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise ValueError(f"set_depth_commands: {name}: expected a finite number, got "
                                 f"{value!r}")
        self.P[robot.R_TILT_CMD_L] = tilt_left
        self.P[robot.R_TILT_CMD_R] = tilt_right
        self.P[robot.R_SLIDER_CMD] = slider

    @property
    def depth_commands(self) -> tuple[float, float, float]:
        """The commands in effect: (tilt_left rad, tilt_right rad, slider m)."""
        if not self.spatial:
            return (0.0, 0.0, 0.0)
        P = self.P
        return (float(P[robot.R_TILT_CMD_L]), float(P[robot.R_TILT_CMD_R]),
                float(P[robot.R_SLIDER_CMD]))

    # --- actuation ---------------------------------------------------------------------
    @property
    def actuation(self) -> Actuation:
        """The actuation in effect (the amplitudes as the parameter vector holds them)."""
        a_l, a_r = float(self.P[P_AMPLITUDE_L]), float(self.P[P_AMPLITUDE_R])
        if (a_l, a_r) == (self._drive.amplitude_l, self._drive.amplitude_r):
            return self._drive
        return self._drive.replace(amplitude_l=a_l, amplitude_r=a_r)

    def command(self, actuation: Actuation, apply: str = "immediate") -> None:
        """Set the drive to ``actuation``: its amplitudes now (``apply = "immediate"``) or
        at the next stroke boundary (``"stroke"``); its stroke timing and mode at the next
        stroke boundary whatever ``apply`` says (:mod:`foldfin.model.command`). On a
        boundary (at t = 0, or at the end of a stroke) "the next" is now."""
        if apply not in APPLY:
            raise ValueError(f"apply: expected one of {', '.join(APPLY)}, got {apply!r}")
        same_timing = actuation.timing() == self._drive.timing()
        if apply == "immediate":
            self.set_amplitudes(actuation.amplitude_l, actuation.amplitude_r)
            self.pending = None if same_timing else actuation
        else:
            self.pending = None if actuation == self.actuation else actuation
        if self.pending is not None and self.on_boundary():
            self._apply_pending()  # a stroke starts now: no need to wait for the next

    def set_amplitudes(self, left: float, right: float) -> None:
        """Set both fins' amplitudes at once, keeping the timing: the fast path of
        :meth:`command` (ValueError outside [0, MAX_AMPLITUDE], dimensionless)."""
        if not (0.0 <= left <= MAX_AMPLITUDE and 0.0 <= right <= MAX_AMPLITUDE):
            raise ValueError(f"actuation.amplitude_l, amplitude_r: expected numbers in "
                             f"[0, {MAX_AMPLITUDE:g}], got {left!r}, {right!r}")
        self.P[P_AMPLITUDE_L] = left
        self.P[P_AMPLITUDE_R] = right

    def on_boundary(self) -> bool:
        """Whether the current time is a stroke boundary (t = 0 is one)."""
        cycles = (self.t - self.epoch) / self.P[P_PERIOD]
        return abs(cycles - round(cycles)) <= STROKE_TOLERANCE

    def next_boundary(self) -> float:
        """The first stroke boundary (cycle start, s) after the current time."""
        period = self.P[P_PERIOD]
        k = math.floor((self.t - self.epoch) / period + STROKE_TOLERANCE) + 1
        return self.epoch + k * period

    def _apply_pending(self) -> None:
        """At a stroke boundary (the current time): the waiting change takes effect; a new
        timing starts a new stroke epoch there."""
        new = self.pending
        self.pending = None
        if new.timing() != self._drive.timing():
            # the finished cycle's modulation update, if round-off left the boundary's break
            # just after this instant (it acts once per boundary: a no-op when it has acted)
            (robot.on_break if self.spatial else engine.on_break)(self.t, self.y, self.P,
                                                                  self.D)
            self.epoch = self.t
            set_actuation(self.P, self.config, new, self.epoch)
            self.D[D_NEXT_CYCLE] = self.t + self.P[P_PERIOD]
        else:
            self.P[P_AMPLITUDE_L] = new.amplitude_l
            self.P[P_AMPLITUDE_R] = new.amplitude_r
        self._drive = new

    def breaks(self, t0: float, t1: float) -> np.ndarray:
        """The break times in (t0, t1] of the current epoch (s): the
        :func:`foldfin.model.scenario.stroke_breaks` of the drive in effect."""
        P = self.P
        return stroke_breaks(float(P[P_PERIOD]), float(P[P_T_RECOVERY]),
                             float(P[P_T_RECOVERY_R]), self.epoch, t0, t1)

    # --- integration -------------------------------------------------------------------
    def advance(self, t_target: float) -> bool:
        """Integrate to ``t_target`` (s), applying a waiting change at the stroke boundary it
        waits for; returns :attr:`ok`. A failed plant stays where it failed."""
        while self.ok and self.t < t_target:
            t1 = t_target
            boundary = False
            if self.pending is not None:
                tb = self.next_boundary()
                if tb <= t_target:
                    t1, boundary = tb, True
            self._piece(t1)
            if self.ok and boundary:
                self._apply_pending()
        return self.ok

    def _piece(self, t1: float) -> None:
        stepper = self.stepper
        if self.record and not self._pieces and self._next_sample == 0:
            self._store(np.zeros(1), self.y[None, :].copy(), self.D[None, :].copy())
            self._next_sample = 1
        seg_out = self._sample_times(t1) if self.record else _NO_TIMES
        Y, Dser, n = stepper.advance(t1, self.breaks(stepper.t, t1), seg_out)
        if self.record and n:
            self._store(seg_out[:n], Y[:n], Dser[:n])
        if stepper.status != 0:
            self.message = stepper.failure_message(self._recorded_states())
            return
        self.message = f"integrated to t = {t1:.6g} s"

    def _recorded_states(self) -> np.ndarray:
        """Every state recorded so far, one row per sample (none without ``record``)."""
        if not self._pieces:
            return np.zeros((0, self.y.size))
        return np.concatenate([Y for _, Y, _, _, _ in self._pieces])

    def _sample_times(self, t1: float) -> np.ndarray:
        """The output-grid times in (t, t1]: k / sample_rate, as sample_times makes them."""
        k0 = self._next_sample
        times = np.arange(k0, math.floor(t1 * self._rate) + 2) / self._rate
        times = times[times <= t1]
        self._next_sample = k0 + times.size
        return times

    def _store(self, t, Y, Dser) -> None:
        a = self.actuation
        values = (a.amplitude_l, a.amplitude_r, a.eps_t_l, a.eps_t_r, a.eps_p_l, a.eps_p_r,
                  a.frequency, float(MODE_CODES[a.mode]))
        if self.spatial:
            values = values + self.depth_commands
        self._pieces.append((t, Y, Dser, self.P.copy(), values))

    # --- the record --------------------------------------------------------------------
    def result(self, meta: dict | None = None) -> Result:
        """The recorded samples as a :class:`~foldfin.result.Result`: the channels of
        :func:`foldfin.simulation.measure` under the parameter vector in effect at each
        sample, then the actuation channels (``layout.ACTUATION_TABLE``)."""
        if not self.record:
            raise ValueError("Plant.result: the plant was made with record=False")
        parts = []
        names = ACTUATION_NAMES + (DEPTH_COMMANDS if self.spatial else ())
        for t, Y, Dser, P, values in self._pieces:
            if self.spatial:
                channels = measure_robot(t, Y, Dser, P, self.config)
            elif self.flexible:
                channels = measure_flexible(t, Y, Dser, self.config, P)
            else:
                channels = measure(t, Y, Dser, P)
            for name, value in zip(names, values):
                channels[name] = np.full(t.size, value)
            parts.append((t, channels))
        t = np.concatenate([p[0] for p in parts]) if parts else np.zeros(0)
        names = list(parts[0][1]) if parts else []
        channels = {name: np.concatenate([p[1][name] for p in parts]) for name in names}
        units = {**channel_units(self.config), **DEPTH_COMMAND_UNITS}
        return Result(t, channels, units={name: units[name] for name in channels},
                      status="success" if self.ok else "failed", message=self.message,
                      stats=dict(self.stats), config=self.config,
                      meta={"foldfin_version": __version__, "engine": "compiled",
                            **(meta or {})})

