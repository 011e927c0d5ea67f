"""The tank's surface and floor as limits of the spheroidal hull (foldfin.model.spatial.tank).

The hull's vertical half-extent comes from its support function; here it is checked against
the highest of 20000 points on the rotated spheroid's surface, and the report of a run that
rises into the surface and one that sinks to the floor against the times worked by hand.
"""

import math

import numpy as np
import pytest

from foldfin.config.params import Config
from foldfin.model.spatial.kinematics import quaternion_from_euler, rotation
from foldfin.model.spatial.tank import half_height, tank_limits

pytestmark = pytest.mark.usefixtures("spatial_kernels_compiled")

A, B = Config().body.semi_axis_a, Config().body.semi_axis_b


def test_half_height_is_the_highest_point_of_the_rotated_hull():
    rng = np.random.default_rng(3)
    points = rng.normal(size=(20000, 3))
    points /= np.linalg.norm(points, axis=1)[:, None]
    surface = points * np.array([A, B, B])
    for _ in range(10):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        highest = (surface @ rotation(q).T)[:, 2].max()
        h = half_height(q, A, B)[0]
        # 20000 points leave the sampled maximum below the true one by at most ~1e-3 of a
        assert highest <= h * (1 + 1e-12)
        assert highest == pytest.approx(h, rel=2e-3)


def test_level_and_upright_extents():
    level = half_height(quaternion_from_euler(0.3, 0.0, 1.0), A, B)[0]
    nose_down = half_height(quaternion_from_euler(0.0, math.pi / 2, 0.4), A, B)[0]
    assert level == pytest.approx(B, rel=1e-14) and nose_down == pytest.approx(A, rel=1e-14)


def test_a_run_reports_when_the_hull_meets_the_surface_and_the_floor():
    config = Config().with_overrides({"body3d.tank_depth": 0.5})
    times = np.linspace(0, 1, 101)
    level = np.tile([1.0, 0.0, 0.0, 0.0], (101, 1))
    rising = -0.2 + 0.25 * times  # the top (z + b) reaches 0 at t = (0.2 - b)/0.25
    report = tank_limits(config, times, rising, level)
    assert report.met and math.isnan(report.floor_time)
    assert report.surface_time == pytest.approx(math.ceil((0.2 - B) / 0.25 * 100) / 100)
    assert report.surface_clearance == pytest.approx(0.2 - 0.25 - B)
    assert report.floor_clearance == pytest.approx(0.5 - 0.2 - B)
    sinking = -0.2 - 0.3 * times  # the bottom (z - b) reaches -0.5 at t = (0.3 - b)/0.3
    report = tank_limits(config, times, sinking, level)
    assert math.isnan(report.surface_time)
    assert report.floor_time == pytest.approx(math.ceil((0.3 - B) / 0.3 * 100) / 100)
    clear = tank_limits(config, times, np.full(101, -0.25), level)
    assert not clear.met

