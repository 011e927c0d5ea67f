"""foldfin: simulate, identify and design robotic fish with rowing, folding pectoral fins.

The public API, one import away (``docs/architecture.md`` maps each name to its sub-package)::

    from foldfin import get_config, simulate, analyse

    config = get_config("paper", "T2").with_overrides({"drive.frequency": 1.0})
    result = simulate(config)              # a labelled Result: channels with units, status
    metrics = analyse(result)              # speed, radius, power, COT, efficiencies, St ...

Names are imported on first use (PEP 562), so that ``import foldfin`` and ``foldfin
--version`` stay fast and do not load numba; type checkers see the imports below.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from foldfin.compile_cache import install as _install_compile_cache
from foldfin.version import __version__ as __version__

_install_compile_cache()  # before anything compiles: caches keyed on all compiled sources

_EXPORTS: dict[str, str] = {
    # configuration: what a run is
    "Config": "foldfin.config",
    "get_config": "foldfin.config",
    "FIN_TYPES": "foldfin.config",
    "PRESETS": "foldfin.config",
    "load_toml": "foldfin.config",
    "dump_toml": "foldfin.config",
    # one run
    "simulate": "foldfin.simulation",
    "Result": "foldfin.result",
    "analyse": "foldfin.metrics",
    "Metrics": "foldfin.metrics",
    # many runs
    "Sweep": "foldfin.sweep",
    "run_sweep": "foldfin.sweep",
    "load_results": "foldfin.sweep",
    # the paper's studies
    "reproduce": "foldfin.studies",
    "run_study": "foldfin.studies",
    "Plan": "foldfin.studies",
    "QUICK": "foldfin.studies",
    "FULL": "foldfin.studies",
    # fitting the model to a tank
    "identify": "foldfin.identification",
    # closed loop
    "load_course": "foldfin.control",
    "run_course": "foldfin.control",
}
__all__ = ["__version__", *sorted(_EXPORTS)]

if TYPE_CHECKING:  # pragma: no cover - what the lazy table resolves to
    from foldfin.config import FIN_TYPES as FIN_TYPES
    from foldfin.config import PRESETS as PRESETS
    from foldfin.config import Config as Config
    from foldfin.config import dump_toml as dump_toml
    from foldfin.config import get_config as get_config
    from foldfin.config import load_toml as load_toml
    from foldfin.control import load_course as load_course
    from foldfin.control import run_course as run_course
    from foldfin.identification import identify as identify
    from foldfin.metrics import Metrics as Metrics
    from foldfin.metrics import analyse as analyse
    from foldfin.result import Result as Result
    from foldfin.simulation import simulate as simulate
    from foldfin.studies import FULL as FULL
    from foldfin.studies import QUICK as QUICK
    from foldfin.studies import Plan as Plan
    from foldfin.studies import reproduce as reproduce
    from foldfin.studies import run_study as run_study
    from foldfin.sweep import Sweep as Sweep
    from foldfin.sweep import load_results as load_results
    from foldfin.sweep import run_sweep as run_sweep


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562)."""
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'foldfin' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
