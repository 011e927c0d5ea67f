"""The fit methods: validated strategy objects, their starting points, FIT.toml's names."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
import pytest

from foldfin.identification.fit import FitParameter, fit_parameters
from foldfin.identification.fit_methods import (
    MAX_EVALUATIONS,
    METHODS,
    DifferentialEvolution,
    Local,
    Multistart,
)
from foldfin.identification.spec import method_from


@pytest.mark.parametrize(("make", "field", "value"), [
    (lambda v: Multistart(starts=v), "multistart.starts", 0),
    (lambda v: Multistart(refine=v), "multistart.refine", 1.5),
    (lambda v: Multistart(starts=v), "multistart.starts", True),
    (lambda v: DifferentialEvolution(popsize=v), "de.popsize", -2),
    (lambda v: DifferentialEvolution(maxiter=v), "de.maxiter", "8")])
def test_a_method_refuses_a_bad_value_naming_the_field(make, field, value):
    with pytest.raises(ValueError) as info:
        make(value)
    text = str(info.value)
    assert "\n" not in text and text.startswith(f"{field}: must be an integer >= 1, got "), text


@dataclass
class _Bowl:
    """Residuals ``u`` (cost ``|u|^2 / 2``) with unit scale; counts what it evaluates."""

    scale: np.ndarray
    seen: list = field(default_factory=list)

    def batch(self, us):
        self.seen += [np.asarray(u, dtype=np.float64) for u in us]
        return [np.asarray(u, dtype=np.float64) for u in us]

    def cost(self, u):
        return 0.5 * float(np.asarray(u) @ np.asarray(u))


FREE = [FitParameter("body_hydro.lift_coefficient", 1.0, -2.0, 2.0),
        FitParameter("body_hydro.moment_coefficient", 0.5, -1.0, 3.0)]
BOUNDS = (np.array([-2.0, -1.0]), np.array([2.0, 3.0]))


def test_multistart_refines_the_best_points_of_the_sample_and_the_start():
    bowl = _Bowl(np.ones(2))
    u0 = np.array([1.0, 0.5])
    said = []
    points = Multistart(starts=16, refine=3).starting_points(
        bowl, FREE, u0, BOUNDS, bowl.cost(u0), seed=4, describe=said.append)
    assert len(bowl.seen) == 16 and said == ["16 global starts"]
    assert all(BOUNDS[0][j] <= u[j] <= BOUNDS[1][j] for u in bowl.seen for j in range(2))
    # the three returned are the three lowest of the sample and the start, best first
    costs = sorted(bowl.cost(u) for u in [u0, *bowl.seen])
    assert [bowl.cost(u) for u in points] == costs[:3]


def test_local_starts_from_the_initial_point_alone():
    bowl = _Bowl(np.ones(2))
    u0 = np.array([1.0, 0.5])
    points = Local().starting_points(bowl, FREE, u0, BOUNDS, 0.625, seed=0,
                                     describe=lambda _t: None)
    assert len(points) == 1 and points[0] is u0 and bowl.seen == []


def test_fit_toml_names_build_the_methods():
    assert set(METHODS) == {"multistart", "de", "local"}
    assert method_from({}) == Multistart(starts=8, refine=1)
    assert method_from({"method": "multistart", "starts": 3, "refine": 2}) == Multistart(3, 2)
    assert method_from({"method": "de", "de_popsize": 3}) == DifferentialEvolution(3, 8)
    assert method_from({"method": "local"}) == Local()


@pytest.mark.parametrize("chosen", sorted(METHODS))
def test_an_option_of_another_method_is_refused_naming_it_and_its_method(chosen):
    # every key of every other method, the default method (multistart) included
    others = [(cls.name, key) for cls in METHODS.values() if cls.name != chosen
              for key in cls.stage_keys]
    assert others
    for owner, key in others:
        for stage in ({"method": chosen, key: 3},) + (({key: 3},) if chosen == "multistart"
                                                      else ()):
            with pytest.raises(ValueError) as info:
                method_from(stage)
            assert str(info.value).startswith(f"{key}: an option of method '{owner}', not "
                                              f"of method '{chosen}'"), info.value
    for key in METHODS[chosen].stage_keys:
        method_from({"method": chosen, key: 3})  # its own options pass


def test_a_global_method_needs_finite_bounds_and_a_method_object():
    unbounded = [FitParameter("body_hydro.lift_coefficient", 1.0, 0.5, math.inf)]
    for method in (Multistart(), DifferentialEvolution()):
        with pytest.raises(ValueError, match=f"method '{method.name}' needs finite lower"):
            fit_parameters(None, unbounded, method=method)
    with pytest.raises(ValueError, match="method: must be Multistart, DifferentialEvolution"):
        fit_parameters(None, unbounded, method="de")


@pytest.mark.parametrize(("make", "field", "n_free"), [
    (lambda: Multistart(starts=MAX_EVALUATIONS + 1), "multistart.starts", 1),
    (lambda: Multistart(starts=10**9), "multistart.starts", 1),
    (lambda: DifferentialEvolution(popsize=10**6), "de.popsize", 1),
    (lambda: DifferentialEvolution(popsize=2, maxiter=10**6), "de.maxiter", 1),
    # 6000 -> 8192 x (8 + 1) = 73,728 passes for one free parameter; 12000 -> 16384 for two
    # free gives 147,456, which does not
    (lambda: DifferentialEvolution(popsize=6000).check_cost(2), "de.popsize", 2)])
def test_a_global_search_too_large_to_run_is_refused_before_any_point(make, field, n_free):
    with pytest.raises(ValueError) as info:
        make()
    text = str(info.value)
    assert "\n" not in text and text.startswith(f"{field}: ") and "at most 100,000" in text, text


def test_the_cost_bound_counts_every_point_a_method_evaluates():
    assert Multistart(starts=MAX_EVALUATIONS).evaluations(5) == MAX_EVALUATIONS
    assert DifferentialEvolution(popsize=5, maxiter=8).evaluations(3) == 16 * 9
    assert DifferentialEvolution(popsize=1, maxiter=2).evaluations(1) == 8 * 3
    assert Local().evaluations(7) == 0
    DifferentialEvolution(popsize=6000).check_cost(1)  # 73,728: under the bound
    for popsize, maxiter in ((2, 1), (3, 2)):
        bowl = _Bowl(np.ones(2))
        de = DifferentialEvolution(popsize=popsize, maxiter=maxiter)
        de.starting_points(bowl, FREE, np.array([1.0, 0.5]), BOUNDS, 0.625, seed=0,
                           describe=lambda _t: None)
        # at most the bound's count, and more than the generations before the last: the
        # count is scipy's own, not a loose upper bound
        assert maxiter * de.evaluations(2) / (maxiter + 1) < len(bowl.seen) <= de.evaluations(2)


def test_a_fit_toml_stage_too_large_is_refused_naming_its_key(tmp_path):
    from foldfin.identification.spec import load_fit_spec

    params = ('[stage.parameters]\n"fin_hydro.drag_coefficient" = { initial = 1.6, lower = 0.4, '
              'upper = 4.0 }\n"joint.k_soft" = { initial = 3e-4, lower = 1e-4, upper = 1e-3 }\n')
    for head, key in (('starts = 1000000000\n', "starts"),
                      ('method = "de"\nde_popsize = 6000\n', "de_popsize")):
        path = tmp_path / "FIT.toml"
        path.write_text(f'[[stage]]\nname = "a"\n{head}{params}')
        with pytest.raises(ValueError) as info:
            load_fit_spec(path)
        text = str(info.value)
        assert "\n" not in text and f"stage[1].{key}: " in text and "100,000" in text, text


@pytest.mark.parametrize("cores", [1, 4])
def test_fit_workers_is_bounded_where_it_is_read_as_workers_is(cores, tmp_path, monkeypatch):
    from foldfin.identification.spec import load_fit_spec
    from foldfin.parallel import pool

    monkeypatch.setattr(os, "sched_getaffinity", lambda _pid: set(range(cores)), raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: cores)
    bound = pool.max_workers()
    path = tmp_path / "FIT.toml"
    stage = ('[[stage]]\nname = "a"\nmethod = "local"\n[stage.parameters]\n'
             '"joint.k_soft" = { initial = 3e-4, lower = 1e-4, upper = 1e-3 }\n')
    for workers in (0, 1, bound):
        path.write_text(f"[fit]\nworkers = {workers}\n{stage}")
        assert load_fit_spec(path).fit["workers"] == workers
    for workers in (bound + 1, 100_000):
        path.write_text(f"[fit]\nworkers = {workers}\n{stage}")
        with pytest.raises(ValueError) as info:
            load_fit_spec(path)
        text = str(info.value)
        assert text.startswith(f"{path}: fit.workers: {workers} processes, more than the "
                               f"{bound} this process may run"), text
        assert "\n" not in text
