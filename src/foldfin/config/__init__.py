"""Configuration: what a run is, validated before anything runs.

* :mod:`~foldfin.config.params` -- one frozen dataclass per subsystem (body, fins, joints,
  drive, solver, run, the model's reading options), each field with its paper symbol, SI unit
  and source; :class:`Config` nests them;
* :mod:`~foldfin.config.presets` -- the ``paper`` and ``literal`` presets and the fin types
  T1-T4 of Table I;
* :mod:`~foldfin.config.files` -- configurations as TOML files and ``--set KEY=VALUE``
  overrides.

Layer 1: imports only :mod:`foldfin.formats`.
"""

from foldfin.config.files import build_config as build_config
from foldfin.config.files import dump_toml as dump_toml
from foldfin.config.files import load_toml as load_toml
from foldfin.config.params import Config as Config
from foldfin.config.presets import FIN_TYPES as FIN_TYPES
from foldfin.config.presets import PRESETS as PRESETS
from foldfin.config.presets import get_config as get_config

__all__ = ["FIN_TYPES", "PRESETS", "Config", "build_config", "dump_toml", "get_config",
           "load_toml"]
