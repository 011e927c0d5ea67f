"""Behaviour the mutation campaign found untested in ``identification/``."""

from __future__ import annotations

import numpy as np
import pytest
from test_record_load import encoder_sidecar

from foldfin.formats import toml
from foldfin.identification.fit_stats import covariance_from_jacobian
from foldfin.identification.record_load import RecordError, load_record
from foldfin.identification.swim import track_summary, track_summary_se


def test_a_record_without_any_channel_of_a_group_names_every_alternative(tmp_path):
    # an encoder record needs theta_R or theta_L: one with neither (only a column it
    # ignores) says both names
    t = np.arange(50) / 100.0
    (tmp_path / "bad.csv").write_text("t,junk\n" + "".join(f"{x},1\n" for x in t))
    side = {**encoder_sidecar(), "columns": {"t": "s"}, "ignore": ["junk"]}
    del side["sensor_settings"]
    (tmp_path / "bad.toml").write_text(toml.dumps({"kind": "encoder", "data": "bad.csv",
                                                   **side}))
    with pytest.raises(RecordError) as exc:
        load_record(tmp_path / "bad.toml")
    assert "columns: a encoder record needs one of theta_R, theta_L" in str(exc.value)


def test_the_radius_standard_error_of_a_whole_circle_is_sigma_over_root_n():
    # N points evenly over two whole turns of a circle centred off the origin (both
    # coordinates non-zero): J^T J of the geometric fit is diag(N/2, N/2, N), so the radius'
    # standard error is sigma / sqrt(N) wherever the circle lies
    n, sigma, radius = 200, 1e-3, 0.4
    t = np.arange(n) * (20.0 / n)
    phi = 2 * np.pi * 2 * np.arange(n) / n
    for centre in ((1.5, 0.8), (-0.7, 2.1)):
        x, y = centre[0] + radius * np.cos(phi), centre[1] + radius * np.sin(phi)
        summary = track_summary(t, x, y, turning=True)
        se_r, _ = track_summary_se(t, x, y, summary, sigma)
        # rel 1e-6: the fitted centre's round-off moves the unit vectors by ~1e-12; a
        # centre's y read with the wrong sign moves the result by 1.5 %
        assert se_r == pytest.approx(sigma / np.sqrt(n), rel=1e-6)


def test_a_correlated_series_inflates_its_variance_and_a_scalar_group_does_not():
    # 40 residuals +1 then 40 at -1, the same in a series group and a scalar group: the
    # series' lag-one autocorrelation is 37 / 40 (39 neighbour products, one of them -1),
    # its variance inflation (1 + rho) / (1 - rho); a scalar group has none
    r = np.repeat([1.0, -1.0], 20)
    resid = np.concatenate([r, r])
    labels = ["track"] * 40 + ["drop"] * 40
    jac = np.column_stack([np.ones(80), np.r_[np.ones(40), np.zeros(40)]])
    _, var, table = covariance_from_jacobian(jac, resid, labels,
                                             {"track": "series", "drop": "scalar"})
    rho = 37 / 40
    # rel 1e-12: a few sums of +-1 and one division
    assert table["track"]["inflation"] == pytest.approx((1 + rho) / (1 - rho), rel=1e-12)
    assert table["drop"]["inflation"] == 1.0
    assert var[0] == pytest.approx(table["track"]["sigma"] ** 2 * (1 + rho) / (1 - rho),
                                   rel=1e-12)
