"""The scenario of a run: its initial state, the drive's break times and the sampling.

* :func:`initial_state`, :func:`initial_discrete` -- the state ``y`` and discrete state ``D``
  at t = 0 (slots of :mod:`foldfin.model.layout`);
* :func:`stroke_breaks`, :data:`STROKE_TOLERANCE` -- the stroke clock: where the torque
  waveform kinks (the integrators land on them), and when a time is on a stroke boundary;
  :func:`break_times` -- the stroke breaks of a whole run;
* :func:`sample_times`, :func:`check_duration`, :data:`MIN_CYCLES` -- the output time axis
  and the shortest admissible run;
* :func:`check_run` -- every check of a run before it allocates anything: the duration, the
  steps a fixed step implies (:func:`check_steps`), and the memory its arrays would need
  (:func:`run_memory`, :func:`memory_limit`);
* :func:`reference_angles` -- the hinge reference angles of Eq. 17.
"""

from __future__ import annotations

import math
import os
import re

import numpy as np

from foldfin.config.params import Config
from foldfin.formats.text import shown
from foldfin.model.layout import (
    D_ERR_L,
    D_ERR_R,
    D_NEXT_CYCLE,
    FIN_STRIDE,
    I_GAMMA_L1,
    I_MOD_INT_L,
    I_MOD_INT_R,
    I_THETA_L,
    I_THETA_R,
    I_V_X,
    INTERNAL,
    N_DISCRETE,
    N_NU,
    N_OUT,
    N_STATE,
    OUTPUT_TABLE,
    STATE_TABLE,
)
from foldfin.model.packing import SOFT_SIDE_SIGNS, SOFT_SIGNS

MIN_CYCLES = 4
"""A run must cover at least this many stroke cycles to reach and measure a steady cycle."""

STROKE_TOLERANCE = 1e-9
"""The one tolerance of the stroke clock (dimensionless, a fraction of a period): a time
within ``STROKE_TOLERANCE`` periods of a whole number of periods counts as on that boundary.
It absorbs the round-off of times summed or multiplied from a period (``k T``, an epoch plus
``k T``, a control period added up), which is some 1e-16 of a period per operation, and stays
far below any interval the run resolves (a step, a sample). The engine's cycle end, the
plant's stroke boundaries, the count of cycles in a piece or of control periods in a run,
and the metrics' cycle edges all use it."""

SAMPLE_COUNT_SLACK = 1e-9
"""Added to ``duration * sample_rate`` before flooring, so that a duration that is a whole
number of sample intervals up to round-off keeps its last sample (dimensionless)."""


def reference_angles(config: Config) -> tuple[float, float]:
    """(theta_L^ref, theta_R^ref) in rad (Eq. 17): -theta_ref and +theta_ref."""
    return -config.drive.theta_ref, config.drive.theta_ref


def initial_state(config: Config) -> np.ndarray:
    """State at t = 0 (``layout.N_STATE``, SI units): at rest (but for ``run.initial_surge``,
    m/s), psi = 0, fins at their reference angles, panels at their rest angles, at the start of
    a recovery stroke."""
    y = np.zeros(N_STATE)
    th_l, th_r = reference_angles(config)
    y[I_THETA_L] = th_l
    y[I_THETA_R] = th_r
    sign = SOFT_SIDE_SIGNS[config.options.soft_side]
    for fin in range(2):
        for k in range(2):
            y[I_GAMMA_L1 + FIN_STRIDE * fin + k] = (sign * SOFT_SIGNS[fin, k]
                                                    * config.joint.rest_angle)
    y[I_V_X] = config.run.initial_surge
    y[I_MOD_INT_L] = 0.0
    y[I_MOD_INT_R] = 0.0
    return y


def initial_discrete(config: Config) -> np.ndarray:
    """Discrete state D at t = 0 (``layout.DISCRETE_TABLE``): no direction error over a
    previous cycle (rad), the first cycle boundary at one period (s)."""
    D = np.zeros(N_DISCRETE)
    D[D_ERR_L] = 0.0
    D[D_ERR_R] = 0.0
    D[D_NEXT_CYCLE] = config.drive.period
    return D


def stroke_breaks(period: float, t_rec_left: float, t_rec_right: float, epoch: float,
                  t0: float, t1: float) -> np.ndarray:
    """The stroke's break times (s) in (t0, t1], sorted, each once: every cycle start
    ``epoch + k period`` (k = 0, 1, ...) and each fin's power-stroke start, the recovery time
    ``t_rec_left`` or ``t_rec_right`` (s) after it. The torque waveform kinks there, the
    integrators land on them exactly, and the cycle-averaged modulation updates at cycle
    starts. ``period`` (s) > 0; the epoch (s) is when the current stroke timing started."""
    k_first = max(0, math.floor((t0 - epoch) / period) - 1)
    k_last = math.ceil((t1 - epoch) / period) + 1
    starts = np.arange(k_first, k_last + 1) * period + epoch
    times = np.unique(np.concatenate([starts, starts + t_rec_left, starts + t_rec_right]))
    return times[(times > t0) & (times <= t1)]


def break_times(config: Config) -> np.ndarray:
    """The :func:`stroke_breaks` of the run of ``config`` (s): both fins recover for
    ``drive.recovery_time``, from t = 0, in (0, run.duration]."""
    d = config.drive
    return stroke_breaks(d.period, d.recovery_time, d.recovery_time, 0.0, 0.0,
                         config.run.duration)


def sample_times(config: Config) -> np.ndarray:
    """Output times 0, 1/sample_rate, ... up to ``run.duration`` (s)."""
    n = int(math.floor(config.run.duration * config.run.sample_rate + SAMPLE_COUNT_SLACK)) + 1
    return np.arange(n) / config.run.sample_rate


# --------------------------------------------------------------------------- sizes

MEMORY_ENV = "FOLDFIN_MAX_RUN_MEMORY"
"""Environment variable that sets the memory limit of one run (:func:`memory_limit`): bytes,
or a number with a unit, ``"500MB"``, ``"8GiB"``, ``"2.5 GB"``."""

DEFAULT_MEMORY_CAP = 8 * 2**30
"""The default limit of one run never exceeds this, bytes (8 GiB): a run that needs more is
some 10 million samples (e.g. 14 h simulated at 200 Hz), far past any study of the paper, and
more is almost surely a mistyped duration, rate or frequency."""

_BYTES = 8  # every array of a run is float64
_RECORDED = sum(slot.kind != INTERNAL for slot in STATE_TABLE + OUTPUT_TABLE)
FLOATS_PER_SAMPLE = (
    2                         # the sample times, and the Result's copy of them
    + 2 * (N_STATE + N_DISCRETE)  # the run's series, and the integrator's series of a chunk
    + N_NU + N_OUT            # the evaluation of every sample (accelerations, outputs)
    + _RECORDED)              # the Result's copies of its channels
"""float64 values that a run holds per output sample at its peak (see
:func:`foldfin.simulation.simulate`): an upper bound, as a chunk's series is counted whole."""
FLOATS_PER_CYCLE = 12
"""float64 values that :func:`break_times` holds per stroke cycle at its peak: the cycle
starts (1), the concatenation of the starts and the two fins' power-stroke starts (3),
``np.unique``'s sorted copy and its result (3 + 3), and the masks (1 byte each) and chunk
selections of the run, rounded up."""
_UNITS = {"": 1, "b": 1, "kb": 10**3, "mb": 10**6, "gb": 10**9, "tb": 10**12,
          "kib": 2**10, "mib": 2**20, "gib": 2**30, "tib": 2**40}


def sample_count(config: Config) -> float:
    """Number of output samples of the run (as :func:`sample_times` makes them); a float, so
    that a count too large for any array is still a number (possibly ``inf``)."""
    product = config.run.duration * config.run.sample_rate
    return math.floor(product + SAMPLE_COUNT_SLACK) + 1.0 if math.isfinite(product) else math.inf


def cycle_count(config: Config) -> float:
    """Number of stroke cycles that :func:`break_times` builds, the one at t = 0 and one
    spare after the run included (a float, possibly ``inf``)."""
    cycles = config.run.duration * config.drive.frequency
    return math.ceil(cycles) + 2.0 if math.isfinite(cycles) else math.inf


def run_memory(config: Config) -> tuple[float, float]:
    """``(sample bytes, break-time bytes)``: the memory, bytes, that the run of ``config``
    would need for its output samples and for its break times, estimated from the
    configuration alone (nothing is allocated)."""
    return (sample_count(config) * FLOATS_PER_SAMPLE * _BYTES,
            cycle_count(config) * FLOATS_PER_CYCLE * _BYTES)


def parse_size(text: str) -> int:
    """Bytes of a size: ``"1000"``, ``"500MB"``, ``"8GiB"``, ``"2.5 gb"`` (1 kB = 1000 B,
    1 KiB = 1024 B); ValueError if it is not one, or not a finite number >= 1."""
    match = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([A-Za-z]*)\s*", text)
    unit = match.group(2).lower() if match else ""
    if match is None or unit not in _UNITS \
            or not 1 <= float(match.group(1)) * _UNITS[unit] < math.inf:
        raise ValueError(f"{MEMORY_ENV}: expected a size in bytes >= 1 such as 500MB or 8GiB, "
                         f"got {shown(text)}")
    return int(float(match.group(1)) * _UNITS[unit])


def physical_memory() -> int | None:
    """Bytes of physical memory of this machine, or None where the system does not say."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):  # no sysconf (Windows), or no such name
        return None


def memory_limit() -> int:
    """The most memory, bytes, that one run may need: :data:`MEMORY_ENV` when set, else half
    the machine's physical memory, at most :data:`DEFAULT_MEMORY_CAP`.

    Half the *physical* memory, not the memory free at the moment: the limit of a machine
    must not change from one call to the next, so that a sweep valid when defined is valid
    when it runs; half, to leave room for the interpreter, the compiled code and the metrics
    computed from the result. Runs of a parallel sweep each get this limit; a machine that
    runs many long ones at once sets a lower one.
    """
    text = os.environ.get(MEMORY_ENV, "").strip()
    if text:
        return parse_size(text)
    physical = physical_memory()
    return DEFAULT_MEMORY_CAP if physical is None else min(physical // 2, DEFAULT_MEMORY_CAP)


def format_bytes(n: float) -> str:
    """``n`` bytes for a message: ``"149 GiB"``, ``"3.2 MiB"``, ``"inf B"``."""
    if not math.isfinite(n):
        return "inf B"
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} B"


MAX_FIXED_STEPS = 10**9
"""The most steps a fixed-step run may imply (``run.duration / solver.dt``). A step of the
compiled RK4 takes some 5 to 30 microseconds, so 1e9 steps take hours to a day; the default
step (5e-4 s) reaches it only after 5e5 s (six days) simulated. A smaller ``dt`` is almost
surely a typing mistake, and one below ``duration * 2**-52`` does not even advance the clock."""


def fixed_step_count(config: Config) -> float:
    """Steps the fixed step ``solver.dt`` takes over ``run.duration`` at least (the breaks of
    the stroke add some), a float (possibly ``inf``); 0 for an adaptive method."""
    if not config.solver.fixed_step:
        return 0.0
    return math.ceil(config.run.duration / config.solver.dt) \
        if math.isfinite(config.run.duration / config.solver.dt) else math.inf


def check_steps(config: Config) -> None:
    """Raise ValueError when the fixed step of ``config`` implies more steps than the run may
    take: more than ``solver.max_steps`` (the run would fail unfinished, after all that
    work) or than :data:`MAX_FIXED_STEPS` (hours to a day of stepping)."""
    steps = fixed_step_count(config)
    s = config.solver
    if steps <= min(s.max_steps, MAX_FIXED_STEPS):
        return
    bound, fix = ((f"solver.max_steps = {s.max_steps}", "solver.dt or solver.max_steps")
                  if s.max_steps < MAX_FIXED_STEPS else
                  (f"{MAX_FIXED_STEPS:.0e}, the most a fixed-step run may take", "solver.dt"))
    raise ValueError(f"solver.dt: a fixed step of {s.dt!r} s over run.duration "
                     f"{config.run.duration!r} s is {steps:.3g} steps, more than {bound}; "
                     f"raise {fix}, or use solver.method = \"dopri5\"")


def check_size(config: Config, *, max_bytes: int | None = None) -> None:
    """Raise ValueError, with the figure, when the run of ``config`` would take more steps
    than it may (:func:`check_steps`), or need more memory than ``max_bytes`` (default
    :func:`memory_limit`) for its samples or its break times; nothing is allocated."""
    check_steps(config)
    limit = memory_limit() if max_bytes is None else max_bytes
    samples, breaks = run_memory(config)
    if samples + breaks <= limit:
        return
    need = format_bytes(samples + breaks)
    tail = f"; the limit is {format_bytes(limit)} (set {MEMORY_ENV} to change it)"
    if samples >= breaks:
        raise ValueError(
            f"run: would need {need} of output for {sample_count(config):.3g} samples "
            f"({config.run.duration!r} s at {config.run.sample_rate!r} Hz); lower "
            f"run.sample_rate or run.duration{tail}")
    raise ValueError(
        f"run: would need {need} for the break times of "
        f"{cycle_count(config):.3g} stroke cycles ({config.run.duration!r} s at "
        f"{config.drive.frequency!r} Hz); lower drive.frequency or run.duration{tail}")


def check_run(config: Config, *, max_bytes: int | None = None) -> None:
    """Every check of the run of ``config`` before anything is allocated or integrated:
    :func:`check_duration` (long enough to reach a steady cycle), then :func:`check_size`
    (small enough to fit ``max_bytes``, default :func:`memory_limit`). Raises ValueError
    with a one-line message naming the fields to change."""
    check_duration(config)
    check_size(config, max_bytes=max_bytes)


def check_duration(config: Config) -> None:
    """Raise ValueError when ``run.duration`` (s) cannot reach and measure a steady cycle."""
    need = MIN_CYCLES * config.drive.period
    if config.run.duration < need:
        raise ValueError(
            f"run.duration: {config.run.duration!r} s is too short to reach a steady cycle at "
            f"{config.drive.frequency!r} Hz: at least {MIN_CYCLES} stroke cycles "
            f"({need:.3g} s) are needed")
