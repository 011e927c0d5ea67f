"""The run stepper: :class:`foldfin.simulation.Stepper` advanced piece by piece is one
unsplit integration, and the compiled model it calls (:func:`integrate_model`, named
:class:`~foldfin.integrators.Tolerances` in and :class:`~foldfin.integrators.Integration`
out) is loaded from numba's cache by a new process, not compiled again."""

import json

import numpy as np
from numba_compiles import run_counting

from foldfin.config.presets import get_config
from foldfin.model.scenario import break_times, sample_times
from foldfin.simulation import Stepper, simulate

SHORT = {"run.duration": 6.0, "run.sample_rate": 50.0}


def test_pieces_on_break_times_are_one_integration():
    config = get_config("paper", "T2").with_overrides(SHORT)
    breaks, t_out = break_times(config), sample_times(config)[1:]
    whole = Stepper(config)
    Y, D, n = whole.advance(config.run.duration, breaks, t_out)
    assert n == t_out.size and whole.time() == config.run.duration
    split = Stepper(config)
    rows, t0 = [], 0.0
    for t1 in (breaks[0], breaks[3], breaks[4], config.run.duration):  # T_r, 2T, 2T + T_r
        inside = (t_out > t0) & (t_out <= t1)
        Y_piece, _, m = split.advance(t1, breaks[(breaks > t0) & (breaks <= t1)], t_out[inside])
        rows.append(Y_piece[:m])
        t0 = t1
    assert np.array_equal(np.concatenate(rows), Y)  # no tolerance: the same steps
    assert np.array_equal(split.y, whole.y) and np.array_equal(split.D, whole.D)
    assert split.h == whole.h and split.stats == whole.stats and split.status == 0


_SECOND_PROCESS = """
import json, sys
from numba_compiles import count_compilations
compiled = count_compilations()
from foldfin.config.presets import get_config
from foldfin.simulation import integrate_model, simulate
result = simulate(get_config("paper", "T2").with_overrides(json.loads(sys.argv[1])))
st = integrate_model.stats
print(json.dumps({"hits": sum(st.cache_hits.values()), "misses": sum(st.cache_misses.values()),
                  "compiled": len(compiled), "v_x": float(result["v_x"][-1])}))
"""


def test_a_new_process_loads_the_model_from_the_cache():
    want = simulate(get_config("paper", "T2").with_overrides(SHORT))  # compiled or loaded here
    got = run_counting(_SECOND_PROCESS, json.dumps(SHORT))
    # the model, with its named tolerances and result, is loaded: nothing is compiled
    assert (got["hits"], got["misses"], got["compiled"]) == (1, 0, 0), got
    assert got["v_x"] == float(want["v_x"][-1])
