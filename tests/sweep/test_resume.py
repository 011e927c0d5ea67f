"""A sweep killed with SIGKILL at a random moment, then resumed, loses nothing, computes no
recorded point twice, and ends bitwise equal to an uninterrupted sweep.

The sweep runs in a subprocess (its own session, so that its worker processes can be found
and cleaned up) on a pool of two workers. One kill lands after the store holds k results,
k drawn at random; the other after a random delay that may fall before the store exists,
while it is being created, or mid-run. The seed is printed on failure.
"""

from __future__ import annotations

import os
import random
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from bitwise import bits

from foldfin.sweep import Sweep, SweepStore, run_sweep

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGKILL") or sys.platform != "linux",
                                reason="needs SIGKILL and Linux process groups")

SWEEP_TOML = """
name = "resume"

[fixed]
run.duration = 8.0

[grid]
fin = ["T1", "T2", "T3", "T4"]
drive.frequency = [1.0, 1.25, 1.5, 2.0]
"""

SCRIPT = ("import sys; from foldfin.sweep import run_sweep; "
          "run_sweep(sys.argv[1], sys.argv[2], workers=2, progress=False)")


def count_rows(store: Path) -> int:
    if not store.exists():
        return 0
    try:
        with sqlite3.connect(f"file:{store}?mode=ro", uri=True, timeout=1.0) as conn:
            return conn.execute("SELECT count(*) FROM results").fetchone()[0]
    except sqlite3.Error:  # not created yet, or being created
        return 0


def alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - a zombie leader
        return True
    return True


def kill_sweep(definition: Path, store: Path, *, rows: int | None, delay: float) -> int:
    """Start the sweep in a subprocess; SIGKILL it once the store has ``rows`` results (or
    after ``delay`` s); return the number of results the store then holds.

    Should the sweep finish before the delay is up (a fast machine), the store is deleted
    and it is tried again with half the delay.
    """
    for _ in range(6):
        k = _kill_once(definition, store, rows=rows, delay=delay)
        if k is not None:
            return k
        for path in store.parent.glob(store.name + "*"):
            path.unlink()
        delay /= 2
    raise AssertionError("the sweep always ended before it could be killed")


def _kill_once(definition: Path, store: Path, *, rows: int | None, delay: float) -> int | None:
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT, str(definition), str(store)],
                            start_new_session=True, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        start = time.monotonic()
        while time.monotonic() < deadline and proc.poll() is None:
            if rows is not None and count_rows(store) >= rows:
                break
            if rows is None and time.monotonic() - start >= delay:
                break
            time.sleep(0.002)
        if proc.poll() is not None:
            assert rows is None and proc.returncode == 0, proc.communicate()
            return None
        proc.send_signal(signal.SIGKILL)  # the sweep process only, not its workers
        proc.wait()
        # its workers notice the orphaning and exit by themselves
        gone_by = time.monotonic() + 15
        while alive(proc.pid) and time.monotonic() < gone_by:
            time.sleep(0.05)
        assert not alive(proc.pid), "worker processes outlived the killed sweep"
    finally:
        if alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return count_rows(store)




@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted sweep, in this process."""
    path = tmp_path_factory.mktemp("reference") / "sweep.toml"
    path.write_text(SWEEP_TOML)
    return run_sweep(path, None, workers=1, progress=False)


@pytest.mark.parametrize("how", ["after-k-rows", "after-random-delay"])
def test_sigkill_then_resume_loses_nothing_and_computes_nothing_twice(tmp_path, reference,
                                                                      how):
    seed = random.randrange(2**32)
    rng = random.Random(seed)
    definition = tmp_path / "sweep.toml"
    definition.write_text(SWEEP_TOML)
    store = tmp_path / "sweep.sqlite"
    n = len(reference.sweep)
    if how == "after-k-rows":
        k = kill_sweep(definition, store, rows=rng.randint(1, n - 4), delay=0.0)
    else:
        k = kill_sweep(definition, store, rows=None, delay=rng.uniform(0.0, 2.5))
    assert 0 <= k <= n, (seed, k)

    resumed = run_sweep(definition, store, workers=2, progress=False)
    info = (f"seed {seed}: killed with {k} of {n} points stored")
    assert resumed.n_skipped == k and resumed.n_computed == n - k, info
    with SweepStore(store, resumed.sweep) as db:
        log = db.log()
        resume_run = resumed.stats["run_id"]
        keys = [key for _, key, _ in log]
        # every point recorded exactly once over both invocations, the resumed run
        # computing exactly the points that were missing
        assert sorted(keys) == sorted(p.key for p in resumed.sweep.points), info
        assert len([r for r in log if r[0] == resume_run]) == n - k, info
        count = db.conn.execute("SELECT count(*), count(DISTINCT key) FROM results").fetchone()
        assert count == (n, n), info
    # bitwise equal to the uninterrupted sweep
    assert list(resumed.table.columns) == list(reference.table.columns)
    assert bits(resumed.table) == bits(reference.table), info
    assert (resumed.table["attempts"] == 1).all(), info
    # and a third run computes nothing
    assert run_sweep(definition, store, workers=2, progress=False).n_computed == 0


def test_same_results_in_two_runs(reference):
    again = run_sweep(Sweep.from_dict(reference.sweep.to_dict()), None, workers=2,
                      progress=False)
    assert bits(again.table) == bits(reference.table)


def test_a_store_written_before_the_house_move_stays_readable_and_resumable(tmp_path):
    # tests/sweep/data/store_0.1.0_a325358.sqlite was written by foldfin at a325358 (before
    # the sub-package move and the run_status/run_message columns). It must still load, give
    # bitwise the numbers this foldfin computes, and resume with nothing to compute.
    import shutil
    import sqlite3
    from pathlib import Path

    from bitwise import bits

    from foldfin.sweep import load_results

    old = Path(__file__).with_name("data") / "store_0.1.0_a325358.sqlite"
    store = tmp_path / "old.sqlite"
    shutil.copy(old, store)
    sweep = Sweep(grid={"drive.frequency": [1.5, 2.0]},
                  fixed={"run.duration": 4.0, "run.sample_rate": 50.0})
    loaded = load_results(store).table
    fresh = run_sweep(sweep, tmp_path / "new.sqlite", workers=1, progress=False).table
    # metrics added since (issue 9's peak torque and hinge clearance) were never measured
    # in it: they read as NaN, never as a number it does not hold
    added = ["peak_torque_n_m", "min_clearance_deg", "min_clearance_m"]
    assert loaded[added].isna().all().all() and fresh[added].notna().all().all()
    metrics = [c for c in fresh.columns if c not in ("wall_s", "attempts", *added)]
    assert bits(loaded[metrics]) == bits(fresh[metrics])
    resumed = run_sweep(sweep, store, workers=1, progress=False)
    assert resumed.n_computed == 0 and resumed.n_skipped == 2
    with sqlite3.connect(store) as conn:
        columns = {row[1] for row in conn.execute("PRAGMA table_info(results)")}
    assert {"run_status", "run_message"} <= columns
