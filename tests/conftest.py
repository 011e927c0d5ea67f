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
"""

from __future__ import annotations

import hashlib
import signal

import numpy as np
import pytest

PHYSICS_MODULES = {"test_physics", "test_kernels", "test_conformance", "test_generated",
                   "test_convergence", "test_integrators", "test_metrics"}
"""Test modules whose every test runs with floating-point errors raised."""


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers",
                            "physics: floating-point errors raise (numpy errstate)")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if item.module is not None and item.module.__name__.rsplit(".", 1)[-1] in PHYSICS_MODULES:
            item.add_marker(pytest.mark.physics)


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
