"""Configuration: what a run is, validated before anything runs.

* :mod:`~foldfin.config.params` -- one frozen dataclass per subsystem (body, fins, joints,
  drive, solver, run, the model's reading options, the water current), each field with its
  paper symbol, SI unit and source; :class:`Config` nests them;
* :mod:`~foldfin.config.presets` -- the ``paper`` and ``literal`` presets and the fin types
  T1-T4 of Table I;
* :mod:`~foldfin.config.files` -- a configuration from a preset plus a TOML file, the file of
  a configuration, ``--set KEY=VALUE`` overrides;
* :mod:`~foldfin.config.provenance` -- the fields a preset or a fin type owns, and the guess
  of which preset and fin a configuration came from.

Layer 1: imports only :mod:`foldfin.formats`.
"""

from foldfin.config.files import build_config as build_config
from foldfin.config.files import dump_toml as dump_toml
from foldfin.config.files import load_toml as load_toml
from foldfin.config.params import Config as Config
from foldfin.config.presets import FIN_FIELDS as FIN_FIELDS
from foldfin.config.presets import FIN_TYPES as FIN_TYPES
from foldfin.config.presets import PRESETS as PRESETS
from foldfin.config.presets import get_config as get_config
from foldfin.config.provenance import flatten as flatten
from foldfin.config.provenance import guess_preset_and_fin as guess_preset_and_fin

__all__ = ["FIN_FIELDS", "FIN_TYPES", "PRESETS", "Config", "build_config", "dump_toml",
           "flatten", "get_config", "guess_preset_and_fin", "load_toml"]
