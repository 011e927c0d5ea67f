"""The store of evaluations keyed by configuration, and the resumable evaluation of a batch."""

import sqlite3

import pytest

from foldfin.config.presets import get_config
from foldfin.sweep.evaluations import EvaluationStore, config_key, evaluate
from foldfin.sweep.task import run_point

DEFINITION = {"problem": "test", "variables": ["drive.frequency"]}


def configs(*frequencies):
    base = get_config("paper", "T2").with_overrides({"run.duration": 6.0})
    return [base.with_overrides({"drive.frequency": f}).to_dict() for f in frequencies]


def test_config_key_is_the_identity_of_a_configuration():
    a, b = configs(1.5, 2.0)
    assert config_key(a) == config_key(configs(1.5)[0])
    assert config_key(a) != config_key(b)
    nudged = configs(1.5 + 1e-15)[0]  # one ulp-scale change is another configuration
    assert config_key(nudged) != config_key(a)


def test_a_batch_is_computed_once_and_replayed_bitwise(tmp_path):
    path = tmp_path / "design.sqlite"
    batch = configs(1.5, 2.0, 1.5)  # a repeated configuration is run once
    with EvaluationStore(path, DEFINITION, "h1") as store:
        run = store.begin_run(workers=1)
        first = evaluate(batch, store, run)
        assert [row[2] for row in store.log(run)] == ["ok", "ok"]
    assert first[0] == first[2]
    # the outcome equals the task's own (metrics bitwise through the REAL columns)
    direct = run_point(batch[1])
    assert first[1]["metrics"] == direct["metrics"] and first[1]["status"] == direct["status"]
    with EvaluationStore(path, DEFINITION, "h1") as store:
        run = store.begin_run(workers=1)
        again = evaluate(batch + configs(1.75), store, run)
        assert len(store.log(run)) == 1  # only the new configuration was computed
    assert again[:3] == first


def test_a_store_of_another_problem_or_kind_is_refused_and_left_alone(tmp_path):
    path = tmp_path / "design.sqlite"
    with EvaluationStore(path, DEFINITION, "h1") as store:
        evaluate(configs(2.0), store, store.begin_run(workers=1))
    before = path.read_bytes()
    with pytest.raises(ValueError, match="written by a different design problem"):
        EvaluationStore(path, DEFINITION, "h2")
    with pytest.raises(ValueError, match="a design store, not a sensitivity store"):
        EvaluationStore(path, DEFINITION, "h1", kind="sensitivity")
    assert path.read_bytes() == before


def test_a_foreign_sqlite_file_is_refused_unchanged(tmp_path):
    path = tmp_path / "other.sqlite"
    conn = sqlite3.connect(path)
    conn.execute("CREATE TABLE t (x)")
    conn.commit()
    conn.close()
    before = path.read_bytes()
    with pytest.raises(ValueError, match="not a foldfin design store"):
        EvaluationStore(path, DEFINITION, "h1")
    assert path.read_bytes() == before  # not switched to WAL: its header is untouched


def test_a_second_writer_is_answered_at_once(tmp_path):
    path = tmp_path / "design.sqlite"
    with EvaluationStore(path, DEFINITION, "h1", exclusive=True):
        with pytest.raises(ValueError, match="another design study is running"):
            EvaluationStore(path, DEFINITION, "h1", exclusive=True)


def test_the_outcomes_do_not_depend_on_the_worker_count(tmp_path):
    batch = configs(1.5, 2.0, 1.75)
    with EvaluationStore(None, DEFINITION, "h1") as one, \
            EvaluationStore(None, DEFINITION, "h1") as two:
        serial = evaluate(batch, one, one.begin_run(workers=1), workers=1)
        pooled = evaluate(batch, two, two.begin_run(workers=2), workers=2)
    strip = [{k: v for k, v in o.items() if k not in ("wall_s", "worker")} for o in serial]
    assert strip == [{k: v for k, v in o.items() if k not in ("wall_s", "worker")}
                     for o in pooled]


def test_batches_on_one_shared_pool_run_on_the_same_workers_and_give_the_same_outcomes():
    from foldfin.sweep.evaluations import shared_pool

    first, second = configs(1.5, 2.0, 1.75), configs(1.25, 1.6)
    with EvaluationStore(None, DEFINITION, "h1") as alone:
        run_id = alone.begin_run(workers=1)
        serial = evaluate(first + second, alone, run_id, workers=1)
    with EvaluationStore(None, DEFINITION, "h1") as store, shared_pool(2) as pool:
        run_id = store.begin_run(workers=2)
        a = evaluate(first, store, run_id, workers=2, pool=pool)
        b = evaluate(second, store, run_id, workers=2, pool=pool)
        # the pool outlives each batch: the second batch ran on the very processes of the
        # first (a pool per batch would start, and warm up, new ones each time)
        import os

        workers = {o["worker"].rpartition(":")[2] for o in a + b}
        assert len(workers) <= 2
        pid = str(pool.submit(os.getpid).result())  # still open after both batches
        if len(workers) == 2:  # both processes served: a later task runs on one of them
            assert pid in workers
    strip = [{k: v for k, v in o.items() if k not in ("wall_s", "worker")}
             for o in serial]
    assert strip == [{k: v for k, v in o.items() if k not in ("wall_s", "worker")}
                     for o in a + b]
    # one worker or a Dask scheduler needs no pool
    with shared_pool(1) as none_one, shared_pool(4, scheduler="tcp://x:1") as none_dask:
        assert none_one is None and none_dask is None


def test_a_store_written_without_the_depth_columns_resumes_its_planar_runs(tmp_path):
    from foldfin.sweep.sqlite import DEPTH_COLUMNS

    path = tmp_path / "design.sqlite"
    with EvaluationStore(path, DEFINITION, "h1") as store:
        first = evaluate(configs(2.0), store, store.begin_run(workers=1))
    conn = sqlite3.connect(path)  # the store as it was written before it had them
    for name in DEPTH_COLUMNS:
        conn.execute(f'ALTER TABLE evaluations DROP COLUMN "{name}"')
    conn.commit()
    conn.close()
    with EvaluationStore(path, DEFINITION, "h1") as store:
        run = store.begin_run(workers=1)
        again = evaluate(configs(2.0, 1.75), store, run)
        assert len(store.log(run)) == 1  # the new configuration recorded without them
    assert again[0] == first[0]
    assert not set(DEPTH_COLUMNS) & set(again[1]["metrics"])
    assert again[1]["metrics"] == run_point(configs(1.75)[0])["metrics"]
