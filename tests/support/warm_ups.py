"""The kernel groups the test suite's background warm-ups compile (``tests/conftest.py``).

Named here rather than taken from :data:`foldfin.parallel.warm.KERNEL_GROUPS`, so that
conftest imports no engine; ``tests/parallel/test_warm.py`` holds the two to each other.
"""

from __future__ import annotations

WARM_UP_GROUPS = ("planar", "body", "robot", "flexible", "flexible-3d")
"""The groups the background warm-up compiles, in this order (the planar simulator, which
every test waits for, first)."""

SPATIAL_WARM_UPS = ("body", "robot")
"""The six-DOF groups, which :func:`spatial_kernels_compiled` waits for."""

FLEXIBLE_WARM_UPS = ("flexible", "flexible-3d")
"""The bending-panel groups, which :func:`flexible_kernels_compiled` waits for."""
