"""``foldfin.parallel``: the process pool returns what a plain loop returns."""

from __future__ import annotations

from foldfin.config.presets import get_config
from foldfin.parallel import parallel_map
from foldfin.sweep import run_point


def test_parallel_map_matches_a_plain_loop():
    # 6 s: the shortest run that reaches a steady cycle at 0.75 Hz (four strokes, 5.33 s)
    configs = [get_config("paper", fin).with_overrides({"run.duration": 6.0}).to_dict()
               for fin in ("T1", "T2")]
    serial = parallel_map(run_point, configs, workers=1)
    parallel = parallel_map(run_point, configs, workers=2)
    assert [a["metrics"] for a in serial] != [serial[0]["metrics"]] * 2  # two different runs
    for a, b in zip(serial, parallel):
        assert a["metrics"] == b["metrics"]  # bitwise: the same numbers in every process
