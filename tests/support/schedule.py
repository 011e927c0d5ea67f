"""The order in which the workers get the test files (``tests/conftest.py``).

With ``--dist loadfile`` every file is one unit of work, handed out in collection order
(``--no-loadscope-reorder``: xdist's default order, most tests first, put the few long files
last, where one of them runs alone at the end). The longest files go first, so that the end
of a run is the many short files, which the two workers share out evenly.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol

HEAVIEST_FILES = (
    "tests/benchmarks/test_quick.py",
    "tests/integrators/test_rosenbrock.py",
    "tests/studies/test_reproduce.py",
    "tests/model/test_flexible_solve.py",
    "tests/integrators/test_integrators.py",
    "tests/sweep/test_resume.py",
    "tests/model/test_spatial_robot.py",
    "tests/model/test_flexible_stiff.py",
    "tests/model/test_spatial_robot_reference.py",
    "tests/design/test_optimize.py",
    "tests/identification/test_fit.py",
    "tests/control/test_codesign.py",
    "tests/video/test_footage.py",
    "tests/model/test_generated.py",
    "tests/identification/test_example_tank.py",
    "tests/model/test_flexible_engine.py",
    "tests/simulation/test_flexible_turning.py",
    "tests/cli/test_cli.py",
    "tests/sweep/test_run.py",
    "tests/test_input_schemas.py",
    "tests/parallel/test_warm.py",
    "tests/sweep/test_dask.py",
)
"""The files of the default suite that take longest, longest first: 6.5-31 s of CPU each,
measured as CI runs them (a junit report; ``foldfin compile`` first, the tests' own
integrator entry points of ``tests/integrators/`` not yet cached: they compile inside their
files). A file not listed is short and keeps its place."""


class Item(Protocol):
    nodeid: str


def file_of(item: Item) -> str:
    """The test file of ``item``, as its node id names it (``tests/x/test_y.py``)."""
    return item.nodeid.split("::", 1)[0]


def order_for_workers(items: Sequence[Item], waits: Callable[[Item], bool]) -> list[Item]:
    """``items`` with every file's tests kept together and in their order: first the files
    none of whose tests ``waits`` (for a background warm-up), then the others (so that the
    workers run the first while the warm-ups load); in each part the files of
    :data:`HEAVIEST_FILES` first, longest first, then the rest in collection order."""
    waiting = {file_of(item) for item in items if waits(item)}
    rank = {name: i for i, name in enumerate(HEAVIEST_FILES)}
    return sorted(items, key=lambda item: (file_of(item) in waiting,
                                           rank.get(file_of(item), len(rank))))
