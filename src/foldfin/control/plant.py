"""The robot in closed loop: the compiled engine advanced control period by control period.

:class:`Plant` is the physics side of a closed loop (dm_control's "Physics"): it holds the
integrator's state exactly as :func:`foldfin.simulate` carries it between pieces (the state
``y``, the discrete state ``D``, the step proposal ``h`` and the step attempts used), takes
an :class:`~foldfin.model.command.Actuation` at control instants and integrates to the next
one with :func:`foldfin.simulation.integrate_model`. Pieces end at control instants and, when a
change waits for it, at the next stroke boundary; the break times of each piece are the
stroke's own (cycle starts and each fin's power-stroke start, counted from the start of the
current stroke epoch), so that a plant never commanded, advanced to break times only,
takes bitwise the steps of :func:`foldfin.simulate` (``tests/control/test_closed_loop.py``).

A plant may record samples on the run's output grid (:func:`foldfin.model.scenario.sample_times`)
and measure them with the parameter vector in effect (:meth:`Plant.result`): the channels of
:func:`foldfin.simulation.measure` and the actuation channels of
:data:`foldfin.model.layout.ACTUATION_TABLE`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foldfin.config.params import Config
from foldfin.integrators import STATUS_TEXT, TABLEAUS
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
    N_STATE,
    STATE_NAMES,
    UNITS,
)
from foldfin.model.packing import (
    MODE_CODES,
    P_AMPLITUDE_L,
    P_AMPLITUDE_R,
    P_PERIOD,
    P_T_RECOVERY,
    P_T_RECOVERY_R,
    pack,
    set_actuation,
)
from foldfin.model.scenario import initial_discrete, initial_state
from foldfin.result import Result
from foldfin.simulation import integrate_model, measure, state_bounds, step_floor
from foldfin.version import __version__

__all__ = ["BOUNDARY_TOLERANCE", "Observation", "Plant"]

BOUNDARY_TOLERANCE = 1e-9
"""A time within this fraction of a stroke period of a stroke boundary is on it
(dimensionless): round-off of the sums of periods must not skip a boundary."""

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


class Plant:
    """The compiled engine of ``config`` advanced piece by piece under a settable drive.

    ``record``: keep the samples of the run's output grid (``run.sample_rate``) for
    :meth:`result`. The run's ``run.duration`` is not used: the caller decides how far to
    advance (:meth:`advance`); :meth:`reset` may start from another state."""

    def __init__(self, config: Config, *, record: bool = False):
        self.config = config
        self.record = record
        self.tableau = TABLEAUS[config.solver.method]
        self._y_max = state_bounds(config)[0]
        self._h_min = step_floor(config) if self.tableau.adaptive else config.solver.min_step
        self._work = engine.new_work()
        self._rate = config.run.sample_rate
        self.reset()

    # --- state -------------------------------------------------------------------------
    def reset(self, y0: np.ndarray | None = None) -> None:
        """Back to t = 0: the configuration's drive, initial state (or ``y0``,
        ``layout.N_STATE`` values in SI units) and discrete state, the integrator's first-step
        heuristic, nothing recorded."""
        config = self.config
        self.P = pack(config)
        self.y = initial_state(config) if y0 is None else np.array(y0, dtype=np.float64)
        if self.y.shape != (N_STATE,) or not np.all(np.isfinite(self.y)):
            raise ValueError(f"y0: expected {N_STATE} finite values, got {y0!r}")
        self.D = initial_discrete(config)
        self.t = 0.0
        self.h = config.solver.dt if not self.tableau.adaptive else 0.0
        self._drive = Actuation.of(config)  # the timing and mode in effect; amplitudes in P
        self.pending: Actuation | None = None
        self.epoch = 0.0
        """Start of the current stroke epoch (s): the stroke cycles count from it."""
        self.status = 0
        self.message = f"integrated to t = {0.0:.6g} s"
        self.stats = {"n_steps": 0, "n_rejected": 0, "n_rhs": 0, "method": self.tableau.name}
        self._pieces: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                 tuple[float, ...]]] = []
        self._next_sample = 0

    @property
    def ok(self) -> bool:
        """Whether the integration has not failed."""
        return self.status == 0

    def observe(self) -> Observation:
        """The :class:`Observation` at the current time."""
        y = self.y
        return Observation(self.t, float(y[I_X]), float(y[I_Y]), float(y[I_PSI]),
                           float(y[I_V_X]), float(y[I_V_Y]), float(y[I_OMEGA_Z]))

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
        return abs(cycles - round(cycles)) <= BOUNDARY_TOLERANCE

    def next_boundary(self) -> float:
        """The first stroke boundary (cycle start, s) after the current time."""
        period = self.P[P_PERIOD]
        k = math.floor((self.t - self.epoch) / period + BOUNDARY_TOLERANCE) + 1
        return self.epoch + k * period

    def _apply_pending(self) -> None:
        """At a stroke boundary (the current time): the waiting change takes effect; a new
        timing starts a new stroke epoch there."""
        new = self.pending
        self.pending = None
        if new.timing() != self._drive.timing():
            # the finished cycle's modulation update, if round-off left the boundary's break
            # just after this instant (it acts once per boundary: a no-op when it has acted)
            engine.on_break(self.t, self.y, self.P, self.D)
            self.epoch = self.t
            set_actuation(self.P, self.config, new, self.epoch)
            self.D[D_NEXT_CYCLE] = self.t + self.P[P_PERIOD]
        else:
            self.P[P_AMPLITUDE_L] = new.amplitude_l
            self.P[P_AMPLITUDE_R] = new.amplitude_r
        self._drive = new

    def breaks(self, t0: float, t1: float) -> np.ndarray:
        """The break times in (t0, t1] of the current epoch (s): every cycle start and each
        fin's power-stroke start, as :func:`foldfin.model.scenario.break_times` places them
        from t = 0 (bitwise the same times in the first epoch)."""
        P, e = self.P, self.epoch
        period = float(P[P_PERIOD])
        t_l, t_r = float(P[P_T_RECOVERY]), float(P[P_T_RECOVERY_R])
        times = set()
        for k in range(max(0, math.floor((t0 - e) / period) - 1),
                       math.ceil((t1 - e) / period) + 2):
            start = k * period + e
            for tb in (start, start + t_l, start + t_r):
                if t0 < tb <= t1:
                    times.add(tb)
        return np.array(sorted(times), dtype=np.float64) if times else _NO_TIMES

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
        s = self.config.solver
        tab = self.tableau
        t0 = self.t
        if self.record and not self._pieces and self._next_sample == 0:
            self._store(np.zeros(1), self.y[None, :].copy(), self.D[None, :].copy())
            self._next_sample = 1
        seg_out = self._sample_times(t1) if self.record else _NO_TIMES
        budget = s.max_steps - self.stats["n_steps"] - self.stats["n_rejected"]
        cap = budget
        if tab.adaptive:  # the stiffness guard of simulate: attempts per stroke cycle
            cycles = max(1, math.ceil((t1 - t0) / self.P[P_PERIOD] - 1e-9))
            cap = min(budget, s.max_steps_per_cycle * cycles)
        (Y, Dser, n, status, t_fail, i_fail, n_steps, n_rej, n_rhs, h, y,
         D) = integrate_model(tab.a, tab.b, tab.c, tab.e, tab.dense, tab.adaptive, t0, t1,
                              self.y, self.P, self.D, self._work, self.breaks(t0, t1),
                              seg_out, self.h, s.rtol, s.atol, self._h_min, cap, self._y_max)
        self.stats["n_steps"] += int(n_steps)
        self.stats["n_rejected"] += int(n_rej)
        self.stats["n_rhs"] += int(n_rhs)
        if self.record and n:
            self._store(seg_out[:n], Y[:n], Dser[:n])
        self.y, self.D, self.h = y, D, h
        if status != 0:
            self.status = int(status)
            where = (f" in channel {STATE_NAMES[int(i_fail)]!r}"
                     if 0 <= i_fail < N_STATE else "")
            self.message = (f"{STATUS_TEXT.get(int(status), 'solver status')} at "
                            f"t = {float(t_fail):.6g} s{where}")
            self.t = float(t_fail) if math.isfinite(t_fail) else t0
            return
        self.t = t1
        self.message = f"integrated to t = {t1:.6g} s"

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
        self._pieces.append((t, Y, Dser, self.P.copy(), values))

    # --- the record --------------------------------------------------------------------
    def result(self, meta: dict | None = None) -> Result:
        """The recorded samples as a :class:`~foldfin.result.Result`: the channels of
        :func:`foldfin.simulation.measure` under the parameter vector in effect at each
        sample, then the actuation channels (``layout.ACTUATION_TABLE``)."""
        if not self.record:
            raise ValueError("Plant.result: the plant was made with record=False")
        parts = []
        for t, Y, Dser, P, values in self._pieces:
            channels = measure(t, Y, Dser, P)
            for name, value in zip(ACTUATION_NAMES, values):
                channels[name] = np.full(t.size, value)
            parts.append((t, channels))
        t = np.concatenate([p[0] for p in parts]) if parts else np.zeros(0)
        names = list(parts[0][1]) if parts else []
        channels = {name: np.concatenate([p[1][name] for p in parts]) for name in names}
        return Result(t, channels, units={name: UNITS[name] for name in channels},
                      status="success" if self.ok else "failed", message=self.message,
                      stats=dict(self.stats), config=self.config,
                      meta={"foldfin_version": __version__, "engine": "compiled",
                            **(meta or {})})

