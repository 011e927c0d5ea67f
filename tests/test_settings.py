"""The shared test settings of ``tests/conftest.py`` do what they say."""

import hashlib

import numpy as np
import pytest


@pytest.mark.physics
def test_a_physics_test_raises_on_floating_point_errors():
    with pytest.raises(FloatingPointError):
        _ = np.float64(1.0) / np.float64(0.0)
    with pytest.raises(FloatingPointError):
        _ = np.sqrt(np.float64(-1.0))
    assert np.float64(1e-300) * np.float64(1e-300) == 0.0  # underflow is left alone


def test_other_tests_keep_numpys_defaults():
    assert np.geterr()["divide"] != "raise"


def test_rng_is_seeded_from_the_test_id(rng, request):
    seed = int.from_bytes(hashlib.sha256(request.node.nodeid.encode()).digest()[:8], "little")
    assert rng.random() == np.random.default_rng(seed).random()
