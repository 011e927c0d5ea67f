"""The shared test settings of ``tests/conftest.py`` do what they say."""

import hashlib
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from schedule import HEAVIEST_FILES, order_for_workers


@pytest.mark.physics
def test_a_physics_test_raises_on_floating_point_errors():
    with pytest.raises(FloatingPointError):
        _ = np.float64(1.0) / np.float64(0.0)
    with pytest.raises(FloatingPointError):
        _ = np.sqrt(np.float64(-1.0))
    assert np.float64(1e-300) * np.float64(1e-300) == 0.0  # underflow is left alone


def test_other_tests_keep_numpys_defaults():
    assert np.geterr()["divide"] != "raise"


def test_rng_is_seeded_from_the_test_id(rng, request):
    seed = int.from_bytes(hashlib.sha256(request.node.nodeid.encode()).digest()[:8], "little")
    assert rng.random() == np.random.default_rng(seed).random()


def test_a_process_a_test_starts_writes_bytecode():
    # even where the suite was started with PYTHONDONTWRITEBYTECODE set (the development
    # machines set it), a process a test starts writes and reuses __pycache__
    assert "PYTHONDONTWRITEBYTECODE" not in os.environ
    proc = subprocess.run([sys.executable, "-c", "import sys; print(sys.dont_write_bytecode)"],
                          capture_output=True, text=True, timeout=60, check=True)
    assert proc.stdout.strip() == "False"


def test_the_heaviest_files_are_test_files_of_the_suite():
    root = Path(__file__).resolve().parents[1]
    assert len(set(HEAVIEST_FILES)) == len(HEAVIEST_FILES)
    assert [name for name in HEAVIEST_FILES if not (root / name).is_file()] == []


def test_the_workers_get_the_longest_files_first_and_the_waiting_files_last():
    # a short file, a waiting one, the second and first heaviest (the first one waiting), each
    # file's tests kept together and in their order
    names = ["tests/a/test_short.py::t1", "tests/a/test_short.py::t2",
             "tests/b/test_waits.py::t1", f"{HEAVIEST_FILES[1]}::t1",
             f"{HEAVIEST_FILES[0]}::t1", f"{HEAVIEST_FILES[0]}::t2",
             "tests/c/test_other.py::t1", "tests/b/test_waits.py::t2"]
    items = [SimpleNamespace(nodeid=name) for name in names]
    waiting = {"tests/b/test_waits.py::t2", f"{HEAVIEST_FILES[0]}::t2"}
    got = [item.nodeid for item in order_for_workers(items, lambda i: i.nodeid in waiting)]
    assert got == [f"{HEAVIEST_FILES[1]}::t1", "tests/a/test_short.py::t1",
                   "tests/a/test_short.py::t2", "tests/c/test_other.py::t1",
                   f"{HEAVIEST_FILES[0]}::t1", f"{HEAVIEST_FILES[0]}::t2",
                   "tests/b/test_waits.py::t1", "tests/b/test_waits.py::t2"]


def test_xdist_hands_out_the_files_in_collection_order(request):
    # xdist's default for loadfile sorts the files by their number of tests (read from the
    # settings: a worker's own options say dist "no")
    addopts = request.config.getini("addopts")
    assert "--no-loadscope-reorder" in addopts
    assert addopts[addopts.index("--dist") + 1] == "loadfile"
