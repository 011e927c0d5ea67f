"""Aligning records: resampling and a record's clock offset against a reference."""

from __future__ import annotations

import numpy as np

from foldfin.identification.align import estimate_offset, refine_offset, resample, resample_record
from foldfin.identification.record_format import write_record
from foldfin.identification.record_load import load_record

# --------------------------------------------------------------------------- resampling, offsets

def test_resample_record(tmp_path):
    t = np.arange(200) / 100.0
    sidecar = {"experiment": "run1", "sample_rate_hz": 100.0,
               "time": {"column": "t", "unit": "s", "align": "none"},
               "columns": {"t": "s", "theta_R": "counts"},
               "conditions": {"fin": "A", "mode": "turn-left", "frequency_hz": 1.0}}
    rec = load_record(write_record(tmp_path, "run1_encoder", "encoder",
                                   {"t": t, "theta_R": np.arange(200)}, sidecar))
    half = resample_record(rec, 50.0)
    assert half.time.size == 100 and half.sample_rate_hz == 50.0
    np.testing.assert_allclose(half["theta_R"], rec["theta_R"][::2], atol=1e-12)
    assert np.isnan(resample([0, 1], [0, 1], [2.0])[0])


def _hinge_like(t):
    """At rest before 0, then an oscillation whose amplitude builds up (like a hinge)."""
    tp = np.maximum(t, 0.0)
    return 1.5 + 0.8 * (1 - np.exp(-tp / 0.7)) * np.sin(2 * np.pi * 1.25 * tp) \
        + 0.2 * (1 - np.exp(-tp))


def test_time_offset_alignment_recovers_a_known_offset():
    rng = np.random.default_rng(3)
    t_ref = np.arange(0.0, 12.0, 1 / 200)
    y_ref = _hinge_like(t_ref)
    true_offset = 0.6437  # record clock - drive clock, s
    t_rec = np.arange(0.0, 12.0, 1 / 100)
    step = 2 * np.pi / 2024
    y_rec = np.floor(_hinge_like(t_rec - true_offset) / step) * step + step / 2  # encoder
    y_rec = y_rec + rng.normal(0.0, 1e-4, t_rec.size)
    est = estimate_offset(t_rec, y_rec, t_ref, y_ref, bounds=(-1.0, 2.0))
    # the record is sampled every 10 ms; the sub-sample estimate must be far better than
    # that: quantisation (0.9 mrad rms) on a signal moving ~5 rad/s gives ~0.1 ms per sample
    # and thousands of samples; 1 ms is a generous bound
    assert abs(est - true_offset) < 1e-3
    # refinement from a start a few samples off converges to the same place
    assert abs(refine_offset(t_rec, y_rec, t_ref, y_ref, true_offset + 0.03) - est) < 2e-4
