"""The bending panel's bench fit (``identification.bending``): the tip load against
Euler-Bernoulli, the fit's scalings against the model, E t^3 and eta recovered from exact
records, a wrong station refused by the numbers, and Table I untouched by bending records."""

from __future__ import annotations

import math

import numpy as np
import pytest

from foldfin.config import Config
from foldfin.identification.bench import bench_table
from foldfin.identification.bending import BenchPanel, bending_table, static_shape
from foldfin.identification.record_format import write_record
from foldfin.identification.record_load import load_records
from foldfin.model.flexible.beam import clamped_panel, first_frequency, free_decay
from foldfin.model.flexible.segments import Outline, bending_stiffness, segments
from tests.support import euler_bernoulli as eb

SILICONE = {"panel.material": "silicone", "panel.segments": 4}


def _conditions(config: Config) -> dict:
    p = config.panel
    return {"fin": "flex", "panel_span_m": p.span, "panel_root_chord_m": p.root_chord,
            "panel_tip_chord_m": p.tip_chord, "panel_thickness_m": p.thickness,
            "panel_density_kg_m3": p.density, "panel_segments": p.segments}


@pytest.mark.parametrize("n", [3, 4, 6])
def test_a_tip_load_bends_a_rectangle_as_euler_bernoulli(n):
    # F L^3 / (3 E I), E I = E t^3 b / 12: the chain's Gauss joints integrate the unit-load
    # integral (L - s)^2 exactly from two joints on, so to round-off
    panel = BenchPanel(span=0.08, root_chord=0.04, tip_chord=0.04, thickness=1e-3,
                       density=1100.0, segments=n)
    exact = 0.04**3 / (3 * 0.08 / 12)  # per newton at E t^3 = 1 N m
    assert panel.compliance(0.04, 0.04) == pytest.approx(exact, rel=1e-12)


def test_the_tapered_compliance_converges_to_a_finite_element_beam():
    outline = Outline(0.08, 0.01, 0.04)
    k, _, _ = eb.matrices(0.04, outline.width, 1 / 12, 1.0, 400)
    unit = np.zeros(k.shape[0])
    unit[-2] = 1.0
    reference = float(np.linalg.solve(k, unit)[-2])
    panel = BenchPanel(0.08, 0.01, 0.04, 1.24e-3, 1100.0, segments=12)
    # 12 segments are within 0.12 % of 400 Hermite elements (8: 0.06 %; 4: 1.3 %)
    assert panel.compliance(0.04, 0.04) == pytest.approx(reference, rel=5e-3)


def test_the_fit_scales_as_the_model():
    config = Config().with_overrides(SILICONE)
    panel = BenchPanel.from_conditions(_conditions(config))
    et3 = 12 * bending_stiffness(config)
    # omega_1 = omega_unit sqrt(E t^3) and w = F c / (E t^3) at the model's own panel: the
    # chain's springs are E t^3 times the unit ones, its masses independent of E
    assert panel.unit_frequency() * math.sqrt(et3) == pytest.approx(first_frequency(config),
                                                                    rel=1e-12)
    seg = segments(config)
    tip = clamped_panel(seg).tip_deflection(static_shape(seg, 2e-3, seg.edges[-1]))
    assert 2e-3 * panel.compliance(0.04, 0.04) / et3 == pytest.approx(tip, rel=1e-12)


def _exact_records(folder, config, *, tip_station=None, clock=1.0):
    """A load-deflection and a free-decay record of ``config``'s panel, exact deflections
    (the decay's time column ``clock`` times the true time)."""
    seg = segments(config)
    panel = clamped_panel(seg)
    d = float(seg.edges[-1])
    tip, mid = d - 1e-3, d / 2
    conditions = {**_conditions(config), "tip_station_m": tip if tip_station is None
                  else tip_station, "mid_station_m": mid}
    forces = np.linspace(-1.5e-3, 1.5e-3, 7)
    beta = np.array([static_shape(seg, f, d) for f in forces])
    write_record(folder, "flex_load_deflection", "load_deflection",
                 {"tip": panel.point_deflection(beta, tip) * 1e3,
                  "mid": panel.point_deflection(beta, mid) * 1e3, "force": forces * 1e3},
                 {"columns": {"tip": "mm", "mid": "mm", "force": "mN"},
                  "conditions": conditions})
    t = np.arange(300) / 240.0
    beta = free_decay(seg, t, 0.003)
    write_record(folder, "flex_free_decay", "free_decay",
                 {"t": t * clock, "tip": panel.point_deflection(beta, tip) * 1e3,
                  "mid": panel.point_deflection(beta, mid) * 1e3},
                 {"sample_rate_hz": 240.0 / clock, "time": {"column": "t", "unit": "s"},
                  "columns": {"t": "s", "tip": "mm", "mid": "mm"}, "conditions": conditions})
    return load_records(folder)


def test_exact_records_give_the_panels_et3_and_eta(tmp_path):
    config = Config().with_overrides(SILICONE)
    (row,) = bending_table(_exact_records(tmp_path, config))
    et3 = 12 * bending_stiffness(config)
    # static: the model's own compliance, exact to the CSV's digits
    assert row.et3_static == pytest.approx(et3, rel=1e-5)
    assert row.shape_ratio == pytest.approx(1.0, abs=1e-5)
    # the decay: the ring-down fit from a quarter period after the release, the higher modes
    # all but gone (measured: -1.3e-4 on omega^2, -2e-4 on eta); 1e-3 is a sixth of what
    # taking the damped for the natural frequency costs (zeta^2 = 0.6 %)
    assert row.et3_dynamic == pytest.approx(et3, rel=1e-3)
    assert row.loss_factor == pytest.approx(config.panel.loss_factor, rel=1e-3)
    assert row.youngs_modulus == pytest.approx(config.panel.youngs_modulus, rel=1e-3)
    assert row.bending_stiffness == pytest.approx(bending_stiffness(config), rel=1e-3)
    assert row.n_load_points == 7 and row.n_decay_records == 1
    assert row.notes == ()


def test_a_decay_that_disagrees_with_the_static_stiffness_is_noted(tmp_path):
    # a clock 4 % slow reads the frequency 4 % low, E t^3 8 % low: beyond the 5 % a row
    # lets pass (the synthetic bench's tracking errs by ~1 %)
    config = Config().with_overrides(SILICONE)
    (row,) = bending_table(_exact_records(tmp_path, config, clock=1.04))
    assert row.et3_dynamic / row.et3_static - 1 == pytest.approx(1 / 1.04**2 - 1, abs=1e-3)
    # (-7.54 % from the clock; the ring-down's own error, 1e-5 with the true clock, leaves
    # the rounding of the note at -7.5 %)
    assert len(row.notes) == 1 and "differs from the static one by -7.5 %" in row.notes[0]


def test_a_wrong_tip_station_moves_the_static_stiffness(tmp_path):
    # the records read as taken at the free edge instead of 1 mm inside it: the compliance
    # there is 5 % larger (the last segment's slope over 1 mm of a 40 mm chord), far beyond
    # the exact records' 1e-5
    config = Config().with_overrides(SILICONE)
    (row,) = bending_table(_exact_records(tmp_path, config, tip_station=0.04))
    assert row.et3_static / (12 * bending_stiffness(config)) - 1 > 0.03


def test_table_i_leaves_the_bending_records_alone(tmp_path):
    from importlib import resources

    bench = resources.files("foldfin.data") / "example_tank" / "bench"
    joints = bench_table(str(bench))
    records = load_records(str(bench)) + _exact_records(tmp_path, Config().with_overrides(
        SILICONE))
    assert [r.to_dict() for r in bench_table(records)] == [r.to_dict() for r in joints]
    assert [r.fin for r in bending_table(records)] == ["flex"]


@pytest.mark.parametrize(("value", "line"), [
    (1, "conditions.panel_segments: must be from 2 to 12, got 1"),
    (4.5, "conditions.panel_segments: expected an integer, got 4.5"),
])
def test_a_record_of_a_panel_the_fit_cannot_model_is_refused(tmp_path, value, line):
    from foldfin.identification.record_format import RecordError

    config = Config().with_overrides(SILICONE)
    records = _exact_records(tmp_path, config)
    records[0].conditions.extra["panel_segments"] = value
    with pytest.raises(RecordError, match=line.replace(".", "\\.")):
        bending_table(records)


def test_the_ring_down_fit_needs_no_samples_near_the_peaks():
    from foldfin.identification.bending import fit_ringdown

    # 5 samples a cycle, a hold before the release, noise of 1 % of the amplitude: the
    # frequency and decay rate of the analytic sinusoid to 0.1 % and 1 % (their standard
    # errors are 0.01 % and 0.3 % here)
    rng = np.random.default_rng(0)
    t = np.arange(400) / 240.0
    omega, sigma = 2 * math.pi * 48.0, 6.0
    tau = np.maximum(t - 0.05, 0.0)
    x = 0.2 + np.exp(-sigma * tau) * np.cos(omega * tau) + rng.normal(0.0, 0.01, t.size)
    fit = fit_ringdown(t, x)
    assert fit.damped_frequency == pytest.approx(omega, rel=1e-3)
    assert fit.decay_rate == pytest.approx(sigma, rel=1e-2)
    assert fit.log_decrement == pytest.approx(2 * math.pi * sigma / omega, rel=1e-2)
    # an overdamped return crosses its rest value once, into the noise: no ringing
    creep = np.exp(-3 * t) + rng.normal(0.0, 0.01, t.size)
    with pytest.raises(ValueError, match="cycle\\(s\\) of oscillation after the release"):
        fit_ringdown(t, creep)
    with pytest.raises(ValueError, match="never returns through its rest value"):
        fit_ringdown(t, (t == t[-1]).astype(float))  # its only excursion: the last sample
