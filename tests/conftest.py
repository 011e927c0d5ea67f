"""Shared test settings: a seeded random generator, and floating-point errors as exceptions
in the physics tests.

* ``rng``: a ``numpy.random.Generator`` seeded from the test's own name, so every test draws
  the same numbers on every run and machine (a failure reproduces), and no two tests share a
  stream (adding a test does not change the others' draws).
* Tests marked ``physics`` (every test of the modules in :data:`PHYSICS_MODULES`, and any test
  marked by hand) run under ``numpy.errstate(all="raise", under="ignore")``: an overflow, a
  division by zero or an invalid operation in numpy code (the reference engine, the metrics)
  fails the test where it happens instead of passing a NaN along. Underflow is left alone:
  gradual underflow to a subnormal loses nothing a test could see, and scipy's solvers cause
  it on purpose (``nextafter(0.0)`` for their minimum step). Compiled (numba) code does not raise
  floating-point errors; its results are checked for finiteness by the tests themselves.
* With workers (``-n 2``), the controlling process compiles the simulator into numba's on-disk
  cache in a background process (the kernel groups of :mod:`foldfin.parallel.warm`, what
  ``foldfin compile`` compiles ahead; cached, each loads in seconds) while the workers collect,
  and each worker waits for it before its first test: the compilation (about 30 s of one
  core on an empty cache) happens once, beside the collection, instead of once per worker.
  The same process then loads (or compiles) the six-DOF and bending-panel groups in turn;
  the tests that use the fixtures ``spatial_kernels_compiled`` or
  ``flexible_kernels_compiled`` wait for those, and their files run last (the others run
  meanwhile).
* The files go to the workers longest first (:mod:`schedule`), so that a run ends on short
  files, not on one long file a single worker runs alone.
* The processes the tests start write and reuse bytecode (``PYTHONDONTWRITEBYTECODE`` is
  taken out of the tests' environment), so that each does not compile foldfin's sources again.
* The synthetic videos (``swim_video``, ``blob_video``, ``decay_video``) are session fixtures of
  ``tests/support/video_fixtures.py``, for the video tests and the video commands' tests alike.
"""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
from schedule import order_for_workers
from video_fixtures import blob_video, decay_video, swim_video  # noqa: F401 (fixtures)
from warm_ups import FLEXIBLE_WARM_UPS, SPATIAL_WARM_UPS, WARM_UP_GROUPS

from foldfin.compile_cache import watch

# the tests' own cached kernels compile foldfin's into them: keyed on foldfin's sources too
watch(Path(__file__).resolve().parent)

PHYSICS_MODULES = {"test_physics", "test_kernels", "test_conformance", "test_generated",
                   "test_convergence", "test_integrators", "test_metrics"}
"""Test modules whose every test runs with floating-point errors raised."""


WARM_UP_DONE = "FOLDFIN_TEST_WARM_UP_DONE"
"""Environment variable naming the stem of the files the background warm-ups touch when they
end (``<stem>.<group>``)."""

_WARM_UP = """import sys
from pathlib import Path
from foldfin.parallel.warm import compile_group
for group in sys.argv[2:]:
    try:
        compile_group(group)
    finally:
        Path(sys.argv[1] + "." + group).touch()
"""
"""The background warm-up: compiles the kernel groups ``argv[2:]`` one after the other
(:mod:`foldfin.parallel.warm`, what ``foldfin compile`` runs), or loads them from the cache,
touching ``argv[1].<group>`` as each ends. One process for all: after ``foldfin compile``
each group only loads, and one interpreter's imports serve the five."""

WAITING_FIXTURES = ("spatial_kernels_compiled", "flexible_kernels_compiled")
"""The fixtures that wait for a background warm-up (their tests are collected last)."""

_warm_up_key = pytest.StashKey[list[subprocess.Popen]]()


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers",
                            "physics: floating-point errors raise (numpy errstate)")
    if hasattr(config, "workerinput") or not config.getoption("numprocesses", None):
        return  # a worker, or no workers: nothing to share
    done = Path(tempfile.mkdtemp(prefix="foldfin-warm-up-")) / "done"
    os.environ[WARM_UP_DONE] = str(done)  # the workers, started after this, inherit it
    config.stash[_warm_up_key] = [
        subprocess.Popen([sys.executable, "-c", _WARM_UP, str(done), *WARM_UP_GROUPS],
                         stdout=subprocess.DEVNULL)]


def pytest_unconfigure(config: pytest.Config) -> None:
    processes = config.stash.get(_warm_up_key, None)
    if processes is not None:
        for process in processes:
            process.kill()  # a no-op once it has ended
            process.wait()
        done = Path(os.environ.pop(WARM_UP_DONE))
        for group in WARM_UP_GROUPS:
            Path(f"{done}.{group}").unlink(missing_ok=True)
        done.parent.rmdir()


def _wait_for(groups: tuple[str, ...]) -> None:
    """In a worker, wait (at most 600 s each: a cold compile on a loaded machine takes
    minutes) for the background warm-ups of ``groups`` to end; without workers, nothing."""
    done = os.environ.get(WARM_UP_DONE)
    for group in groups if done is not None else ():
        deadline = time.monotonic() + 600
        while not os.path.exists(f"{done}.{group}") and time.monotonic() < deadline:
            time.sleep(0.1)


@pytest.fixture(scope="session")
def spatial_kernels_compiled():
    """In a worker, wait for the background warm-ups to have compiled the six-DOF body's and
    the robot's kernels too, so that no worker
    compiles them a second time (about 100 s of one core on an empty cache)."""
    _wait_for(SPATIAL_WARM_UPS)
    yield


@pytest.fixture(scope="session")
def flexible_kernels_compiled():
    """In a worker, wait for the background warm-ups to have compiled the engines with bending
    panels (planar and six-DOF), so that two workers do not compile
    them at the same time (about 60 s and 110 s of one core on an empty cache)."""
    _wait_for(FLEXIBLE_WARM_UPS)
    yield


@pytest.fixture(scope="session", autouse=True)
def _subprocesses_keep_bytecode():
    """The processes the tests start (commands, benchmarks, process pools) write and reuse
    foldfin's compiled bytecode (``__pycache__``, ignored by git), even where the environment
    sets ``PYTHONDONTWRITEBYTECODE``: each would otherwise compile the package's sources
    again (about 0.25 s of CPU a process)."""
    value = os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
    yield
    if value is not None:
        os.environ["PYTHONDONTWRITEBYTECODE"] = value


@pytest.fixture(scope="session", autouse=True)
def _compiled_simulator_shared():
    """In a worker, wait for the background warm-up of the planar simulator to end."""
    _wait_for(("planar",))
    yield


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if item.module is not None and item.module.__name__.rsplit(".", 1)[-1] in PHYSICS_MODULES:
            item.add_marker(pytest.mark.physics)
    # the files whose tests wait for a background warm-up run last, so that the workers run
    # the others while the warm-ups load, and the longest files first in each part (the order
    # changes no test: each draws from its own seeded generator)
    def waits(item):
        return any(name in getattr(item, "fixturenames", ()) for name in WAITING_FIXTURES)
    items[:] = order_for_workers(items, waits)


@pytest.fixture(autouse=True)
def _floating_point_errors_raise(request: pytest.FixtureRequest):
    if request.node.get_closest_marker("physics") is None:
        yield
        return
    with np.errstate(all="raise", under="ignore"):
        yield


@pytest.fixture
def rng(request: pytest.FixtureRequest) -> np.random.Generator:
    """A generator seeded from the test's node id (stable across runs and machines)."""
    seed = int.from_bytes(hashlib.sha256(request.node.nodeid.encode()).digest()[:8], "little")
    return np.random.default_rng(seed)


@pytest.fixture
def no_hang():
    """Fail, rather than hang, when something opens a FIFO for reading (60 s: far above any
    test that does not block, and short enough that a blocked test fails the run)."""
    def alarm(signum, frame):
        raise TimeoutError("blocked: a FIFO was opened")
    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(60)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)
