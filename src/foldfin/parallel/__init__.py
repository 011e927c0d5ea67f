"""One way to run many simulations in parallel: :mod:`~foldfin.parallel.pool`.

Layer 7: imports :mod:`foldfin.simulation` (to warm workers up) and the layers below.
"""

from foldfin.parallel.pool import WorkerDied as WorkerDied
from foldfin.parallel.pool import WorkerPool as WorkerPool
from foldfin.parallel.pool import check_workers as check_workers
from foldfin.parallel.pool import default_workers as default_workers
from foldfin.parallel.pool import imap_completed as imap_completed
from foldfin.parallel.pool import max_workers as max_workers
from foldfin.parallel.pool import parallel_map as parallel_map
from foldfin.parallel.pool import warm_up as warm_up

__all__ = ["WorkerDied", "WorkerPool", "check_workers", "default_workers", "imap_completed",
           "max_workers", "parallel_map", "warm_up"]
