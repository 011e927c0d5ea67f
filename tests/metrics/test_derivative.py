"""The gap-aware Savitzky-Golay derivative of :mod:`foldfin.metrics.signals`."""

from __future__ import annotations

import numpy as np
import pytest

from foldfin.metrics import savgol_derivative, savgol_window

DT = 1.0 / 30.0


def _cubic(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return 0.2 - 0.5 * t + 0.8 * t ** 2 - 0.3 * t ** 3, -0.5 + 1.6 * t - 0.9 * t ** 2


def test_exact_on_a_polynomial_of_the_filters_order():
    t = np.arange(90) * DT
    y, dy = _cubic(t)
    d = savgol_derivative(y, DT, 9, 3)
    # a cubic is its own least-squares cubic: only round-off is left, a few 1e-14 of the
    # derivative's scale (about 1) through the filter's coefficients of order 1 / DT
    np.testing.assert_allclose(d, dy, rtol=0, atol=1e-11)
    # one order lower the fit is biased: the test can tell a wrong order
    assert np.max(np.abs(savgol_derivative(y, DT, 9, 2) - dy)) > 1e-4


def test_a_gap_is_nan_and_does_not_leak_into_its_neighbours():
    t = np.arange(120) * DT
    y, dy = _cubic(t)
    y[50:53] = np.nan
    d = savgol_derivative(y, DT, 9, 3)
    assert np.all(np.isnan(d[50:53]))
    # each side is differentiated on its own: still exact up to the gap's edge (tolerance as
    # above); a filter smoothing across the gap would give NaN or a bias within half a window
    np.testing.assert_allclose(d[:50], dy[:50], rtol=0, atol=1e-11)
    np.testing.assert_allclose(d[53:], dy[53:], rtol=0, atol=1e-11)


def test_a_validity_mask_is_a_gap_too_and_a_value_in_it_is_not_read():
    t = np.arange(120) * DT
    y, dy = _cubic(t)
    valid = np.ones(y.size, dtype=bool)
    valid[60:62] = False
    y[60:62] = 1e6  # a wild value the mask says is no sample
    d = savgol_derivative(y, DT, 9, 3, valid=valid)
    assert np.all(np.isnan(d[60:62]))
    np.testing.assert_allclose(d[~np.isnan(d)], dy[~np.isnan(d)], rtol=0, atol=1e-11)


def test_a_segment_shorter_than_the_window_is_left_nan():
    y = np.arange(40, dtype=np.float64)
    y[10] = np.nan  # segments 0-9 (10 samples), 11-39 (29)
    y[16] = np.nan  # 11-15: 5 samples, shorter than the window of 9
    d = savgol_derivative(y, 1.0, 9, 2)
    assert np.all(np.isnan(d[11:16]))
    np.testing.assert_allclose(d[:10], 1.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(d[17:], 1.0, rtol=0, atol=1e-12)


def test_the_same_as_scipy_on_a_series_without_a_gap():
    from scipy.signal import savgol_filter

    y = np.sin(np.arange(200) * 0.07) + 0.01 * np.random.default_rng(3).standard_normal(200)
    # bitwise: the tracked records and the report's v_x are this call
    assert np.array_equal(savgol_derivative(y, DT, 11, 2),
                          savgol_filter(y, 11, 2, deriv=1, delta=DT))


def test_window_in_seconds():
    assert savgol_window(0.3, 30.0, 2) == 9
    assert savgol_window(0.3, 20.0, 2) == 7  # 6 samples -> the next odd number
    assert savgol_window(0.01, 30.0, 3) == 5  # at least order + 2, odd


@pytest.mark.parametrize(("args", "field"), [
    ((np.zeros(20), DT, 8, 2), "window"),
    ((np.zeros(20), DT, 3, 3), "window"),
    ((np.zeros(20), 0.0, 9, 2), "dt"),
    ((np.zeros(20), DT, 9, 0), "order"),
    ((np.zeros((4, 5)), DT, 3, 1), "y"),
])
def test_bad_input_is_refused_naming_the_field(args, field):
    with pytest.raises(ValueError, match=f"^{field}: "):
        savgol_derivative(*args)
    with pytest.raises(ValueError, match="^valid: "):
        savgol_derivative(np.zeros(20), DT, 9, 2, valid=np.ones(19, dtype=bool))
    with pytest.raises(ValueError, match="^window_s: "):
        savgol_window(0.0, 30.0, 2)
