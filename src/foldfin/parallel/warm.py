"""Compile foldfin's kernels into numba's on-disk cache ahead of use (``foldfin compile``).

numba compiles a kernel on its first call in a fresh install and caches it beside the sources
(``__pycache__/*.nbi``, ``*.nbc``); every later process loads it in well under a second. The
first calls cost minutes of one core on an empty cache: the planar simulator about 25 s, the
six-DOF body and slider about 30 s, the six-DOF robot about 90 s, the engines with bending
panels about 30 s planar and 65 s six-DOF (cold, one idle core). :data:`KERNEL_GROUPS` names
these groups; :func:`compile_group` compiles one in the calling process (each group is a
short run through the public entry points, so it compiles exactly what a run compiles), and
:func:`compile_groups` runs several, each in its own process, ``workers`` at a time. A group
already in the cache loads in a second or two, so compiling twice costs nothing.

The groups share no compiled code (each has its own kernels and its own copy of the
integration driver), so running them in parallel processes compiles nothing twice.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import IO

import numpy as np

from foldfin.config.params import Config
from foldfin.config.presets import get_config
from foldfin.model.flexible import engine, spatial
from foldfin.model.flexible.packing import n_nu, n_state, pack_flexible
from foldfin.model.scenario import initial_discrete
from foldfin.model.spatial import SliderBody, SpatialBody, slider_state, state
from foldfin.model.spatial.robot import Robot
from foldfin.parallel.pool import WARM_UP, check_workers, default_workers
from foldfin.simulation import simulate

KERNEL_GROUPS: dict[str, str] = {
    "robot": "the six-DOF robot (the fins on tilted shafts)",
    "flexible-3d": "bending panels on the six-DOF robot (DOPRI5 and ROS34PW2)",
    "flexible": "bending panels on the planar robot (DOPRI5 and ROS34PW2)",
    "body": "the six-DOF body and the sliding mass alone",
    "planar": "the planar simulator (rigid panels, the paper's model)",
}
"""The groups of compiled kernels, by name, with what each serves, longest compilation first
(so that the processes started in this order end close together)."""


@dataclass(frozen=True)
class Compiled:
    """One group's outcome: its ``name``, ``seconds`` of wall time (s), ``ok``, and the tail of
    its error output when it failed (``error``)."""

    name: str
    seconds: float
    ok: bool
    error: str = ""


def _short_run(overrides: dict[str, object]) -> Config:
    """T2 of the paper preset at 2 Hz for 2 s (three strokes, tens of milliseconds once
    compiled), with ``overrides``."""
    return get_config("paper", "T2").with_overrides(
        {"drive.frequency": 2.0, "run.duration": 2.0, **overrides})


def _flexible(six_dof: bool) -> Config:
    return _short_run({"panel.segments": 2, "panel.material": "TPU",
                       **({"body3d.dynamics": "six-dof"} if six_dof else {})})


def group_runs(name: str) -> list[Config]:
    """The runs of group ``name`` whose first calls compile its integration entry points
    (:func:`~foldfin.simulation.simulate` of each)."""
    check_groups([name])
    if name == "planar":
        return [Config().with_overrides(WARM_UP)]
    if name == "robot":
        return [_short_run({"body3d.dynamics": "six-dof"})]
    if name in ("flexible", "flexible-3d"):
        config = _flexible(six_dof=name == "flexible-3d")
        return [config, config.with_overrides({"solver.method": "ros34pw2"})]
    return []


def _body_kernels() -> None:
    config = Config().with_overrides({"body3d.slider_mass": 0.2})
    SpatialBody(config).rhs(0.0, state())
    SliderBody(config, command=0.01).rhs(0.0, slider_state(state(), 0.0))


def _robot_kernels() -> None:
    robot = Robot(_short_run({"body3d.dynamics": "six-dof"}))
    robot.rigid_terms(robot.start_state())


def _flexible_kernels(six_dof: bool) -> None:
    config = _flexible(six_dof)
    module = spatial if six_dof else engine
    size = spatial.n_nu(config) if six_dof else n_nu(config)
    P = spatial.pack_spatial_flexible(config) if six_dof else pack_flexible(config)
    y = spatial.start_state(config) if six_dof else np.zeros(n_state(config))
    D, W = initial_discrete(config), module.new_work(size)
    module.rhs(0.0, y, P, D, W, np.zeros(y.size))
    module.terms(0.0, y, P, D, W, np.zeros((size, size)), np.zeros(size))
    module.stiff_slots(P)


_KERNELS: dict[str, Callable[[], None]] = {
    "body": _body_kernels,
    "robot": _robot_kernels,
    "flexible": lambda: _flexible_kernels(six_dof=False),
    "flexible-3d": lambda: _flexible_kernels(six_dof=True),
}
"""The kernels of each group that no run calls from Python: the right-hand sides and the
mass-matrix terms the tests call directly, and the mass-matrix terms and the bending slots
that the failure message of an explicit run on bending panels calls too
(:func:`foldfin.simulation.bending_step_limit`)."""


def check_groups(names: Sequence[str]) -> list[str]:
    """``names`` as a list, each checked against :data:`KERNEL_GROUPS` (a ``ValueError`` names
    the first unknown one and the known ones)."""
    for name in names:
        if name not in KERNEL_GROUPS:
            raise ValueError(f"unknown kernel group {name!r}; the groups are "
                             f"{', '.join(KERNEL_GROUPS)}")
    return list(names)


def compile_group(name: str) -> None:
    """Compile (or load from the cache) the kernels of group ``name`` in this process."""
    for config in group_runs(name):
        simulate(config)
    _KERNELS.get(name, lambda: None)()


def group_command(name: str) -> list[str]:
    """The command line that compiles group ``name`` in a new process of this interpreter."""
    check_groups([name])
    return [sys.executable, "-c",
            f"from foldfin.parallel.warm import compile_group; compile_group({name!r})"]


def compile_groups(names: Sequence[str] | None = None, workers: int | None = None,
                   on_done: Callable[[Compiled], None] | None = None) -> list[Compiled]:
    """Compile the groups ``names`` (default: all of :data:`KERNEL_GROUPS`), each in its own
    process, at most ``workers`` at a time (default: the cores this process may use), and
    call ``on_done`` with each group's :class:`Compiled` as it ends. Returns them in the
    order of ``names``."""
    todo = check_groups(list(KERNEL_GROUPS) if names is None else names)
    workers = default_workers() if workers is None else check_workers(workers)
    waiting = list(todo)
    running: dict[str, tuple[subprocess.Popen, IO[str], float]] = {}
    done: dict[str, Compiled] = {}
    while waiting or running:
        while waiting and len(running) < workers:
            name = waiting.pop(0)
            log = tempfile.TemporaryFile(mode="w+")  # a pipe could fill and block it
            running[name] = (subprocess.Popen(group_command(name), stdout=subprocess.DEVNULL,
                                              stderr=log, text=True), log, time.monotonic())
        for name, (process, log, start) in list(running.items()):
            if process.poll() is None:
                continue
            log.seek(0)
            error = log.read()
            log.close()
            done[name] = Compiled(name, time.monotonic() - start, process.returncode == 0,
                                  "" if process.returncode == 0 else error[-2000:])
            del running[name]
            if on_done is not None:
                on_done(done[name])
        time.sleep(0.05)
    return [done[name] for name in todo]
