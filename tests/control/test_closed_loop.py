"""The closed loop's physics: open loop through it is bitwise simulate, the settable drive
reaches the engine and the reference alike, and changes take effect when declared."""

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.control import OpenLoop, Plant, closed_loop
from foldfin.model import engine, packing
from foldfin.model.command import Actuation
from foldfin.model.reference import ReferenceModel
from foldfin.simulation import simulate

SHORT = {"run.duration": 6.0, "run.sample_rate": 50.0}  # > 4 strokes at 0.75 Hz (5.33 s)


@pytest.mark.parametrize("strokes", [1, 2])
def test_open_loop_through_the_closed_loop_is_bitwise_simulate(strokes):
    config = get_config("paper", "T2").with_overrides(SHORT)
    want = simulate(config)
    plant = Plant(config, record=True)
    controller = OpenLoop(config, control_period=strokes * config.drive.period)
    assert closed_loop(plant, controller, config.run.duration) == "timed-out"
    got = plant.result()
    assert np.array_equal(got.time, want.time)
    for name in want.names:  # no tolerance: the same steps, the same numbers
        assert np.array_equal(got[name], want[name]), name
    for key in ("n_steps", "n_rejected", "n_rhs"):
        assert got.stats[key] == want.stats[key], key
    assert np.all(got["amplitude_L"] == 1.0) and np.all(got["frequency"] == 0.75)


def test_the_configurations_actuation_writes_exactly_pack():
    for fin in ("T1", "T4"):
        config = get_config("paper", fin).with_overrides(
            {"drive.eps_t": 0.6, "drive.eps_p": 2.5, "drive.mode": "turn-right"})
        P = packing.pack(config)
        Q = P.copy()
        Q[:] = np.nan
        Q[:] = P
        packing.set_actuation(Q, config, Actuation.of(config), 0.0)
        assert np.array_equal(P, Q)


def test_the_engine_and_the_reference_read_the_same_set_drive():
    # an uneven per-fin stroke, amplitudes, a new frequency and mode, a shifted epoch: the
    # compiled rhs and the numpy reference (written independently) agree at random states
    config = get_config("literal").with_overrides({"options.modulation_error": "instantaneous"})
    rng = np.random.default_rng(10)
    W = engine.new_work()
    for mode in ("straight", "turn-left"):
        act = Actuation(amplitude_l=0.3, amplitude_r=1.4, eps_t_l=0.5, eps_t_r=1.7,
                        eps_p_l=2.0, eps_p_r=4.0, frequency=1.1, mode=mode)
        ref = ReferenceModel(config, act, stroke_start=0.37)
        P = packing.pack(config)
        packing.set_actuation(P, config, act, 0.37)
        for _ in range(6):
            y = ref.y0 + rng.normal(size=20) * 0.3
            D = np.array([0.0, 0.0, 1.0])
            t = rng.uniform(0.4, 5.0)
            out = np.empty(20)
            engine.rhs(t, y, P, D, W, out)
            want = ref.rhs(t, y, D)
            # the same tolerance as tests/model/test_generated.py (a 9x9 solve of condition
            # up to ~1e5): round-off amplified by it stays below 1e-9 of the largest rate
            assert np.max(np.abs(out - want)) <= 1e-9 * np.max(np.abs(want))
            tau = engine.drive_torques(t, y, P, D)
            ref_tau = ref.torques(t, y, D)
            assert np.allclose(tau, ref_tau, rtol=1e-12, atol=1e-15)


def test_an_amplitude_of_zero_removes_that_fins_torque():
    config = get_config("paper", "T2")
    P = packing.pack(config)
    packing.set_actuation(P, config, Actuation.of(config).replace(amplitude_l=0.0), 0.0)
    y = ReferenceModel(config).y0
    D = np.array([0.0, 0.0, config.drive.period])
    tau_l, tau_r, _, _ = engine.drive_torques(0.3, y, P, D)
    assert tau_l == 0.0 and tau_r > 0.0  # t = 0.3 s is in the recovery stroke: tau > 0


def _switch_time(result, name):
    values = result[name]
    changed = np.flatnonzero(values != values[0])
    return result.time[changed[0]] if changed.size else None


def test_timing_changes_wait_for_the_stroke_boundary_and_amplitudes_do_not():
    config = get_config("paper", "T2").with_overrides({"run.sample_rate": 100.0})
    T = config.drive.period
    plant = Plant(config, record=True)
    plant.advance(0.5)
    new = Actuation.of(config).replace(amplitude_l=0.5, frequency=1.0)
    plant.command(new, "immediate")
    plant.advance(3.0)
    plant.command(new.replace(amplitude_r=0.25), "stroke")
    plant.advance(6.0)
    r = plant.result()
    # a switch shows at the first sample after it: within one sample interval (0.01 s)
    assert _switch_time(r, "amplitude_L") == pytest.approx(0.51)  # at once, at 0.5 s
    assert T < _switch_time(r, "frequency") <= T + 0.01  # the boundary at 1.333 s
    # then strokes of 1 s from 1.333 s: the next boundary after 3 s is 3.333 s
    assert T + 2.0 < _switch_time(r, "amplitude_R") <= T + 2.01
    assert plant.epoch == pytest.approx(T)
    assert r.ok


def test_a_drive_set_at_the_start_is_bitwise_the_configuration_that_has_it():
    # t = 0 is a stroke boundary: a new frequency, stroke ratios and mode take effect at once,
    # and the run is the one of the configuration with those values (the per-fin slots of
    # set_actuation hold exactly what pack writes)
    base = get_config("paper", "T2").with_overrides(SHORT)
    other = base.with_overrides({"drive.frequency": 1.0, "drive.eps_t": 0.7,
                                 "drive.eps_p": 2.5, "drive.mode": "turn-left"})
    want = simulate(other)
    plant = Plant(base, record=True)
    plant.command(Actuation.of(other), "stroke")
    assert plant.pending is None and plant.epoch == 0.0
    plant.advance(other.run.duration)
    got = plant.result()
    for name in want.names:
        assert np.array_equal(got[name], want[name]), name
    assert np.all(got["mode"] == packing.MODE_TURN_LEFT) and np.all(got["eps_T_R"] == 0.7)
