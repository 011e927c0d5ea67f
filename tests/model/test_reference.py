"""The numpy reference's own helpers."""

import numpy as np

from foldfin.model.reference import cross


def test_cross_equals_numpys_bitwise(rng):
    # the reference's results must not move when its cross product is the hand-written one:
    # the same six products and three differences as numpy.cross, so equal to the last bit
    # (random vectors over twelve decades, signs mixed, and the unit axes)
    a = rng.normal(size=(200, 3)) * 10.0 ** rng.uniform(-6, 6, size=(200, 1))
    b = rng.normal(size=(200, 3)) * 10.0 ** rng.uniform(-6, 6, size=(200, 1))
    for x, y in zip(np.vstack([a, np.eye(3)]), np.vstack([b, np.eye(3)[[1, 2, 0]]])):
        np.testing.assert_array_equal(cross(x, y), np.cross(x, y))
    np.testing.assert_array_equal(cross(np.eye(3)[0], np.eye(3)[1]), [0.0, 0.0, 1.0])
