"""What every ``foldfin`` command shares: error conventions, the library seam, options.

Conventions of every command: bad input (unknown key, invalid value, malformed TOML, unknown
preset, fin or mode, a run too short to reach a steady cycle, a usage error) exits with status
:data:`EXIT_USAGE` (2) and one line ``error: ...`` on stderr, before anything runs; a run that
fails numerically writes its outputs, reports its status and exits with :data:`EXIT_FAILED`
(1). The commands hold no physics: they build a :class:`~foldfin.config.Config`, call the
library and write what it returns.

The seam: commands reach the library only through :func:`simulate`, :func:`analyse`,
:func:`check_duration`, :func:`metric_units` and :func:`plot_run` here, looked up at call time,
so tests replace them once (``monkeypatch.setattr(foldfin.cli.common, "simulate", fake)``) for
every command. They import lazily, so that ``foldfin --version`` stays fast.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import typer
from typer.core import TyperGroup

from foldfin.config.files import build_config, parse_set, parse_value
from foldfin.config.params import Config
from foldfin.formats.text import shown

# Click's exception base class, whether typer vendors click (typer._click) or depends on it.
_ClickException: type[Exception] = next(
    c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException")

EXIT_FAILED = 1
"""Exit status of a run that failed numerically."""
EXIT_USAGE = 2
"""Exit status of bad input."""


# --------------------------------------------------------------------------- error handling

def one_line(message: str) -> str:
    """``message`` on one line: runs of whitespace (newlines included) become one space."""
    return " ".join(str(message).split())


def error(message: str) -> None:
    """Print ``error: message`` as one line on stderr."""
    sys.stderr.write(f"error: {one_line(message)}\n")
    sys.stderr.flush()


def os_message(exc: OSError) -> str:
    """``FILE: reason`` of an OSError (its text when it names no file)."""
    if exc.filename is not None and exc.strerror:
        return f"{shown(str(exc.filename), 200, quoted=False)}: {exc.strerror}"
    return shown(str(exc), 300, quoted=False)


class Group(TyperGroup):
    """Typer group whose usage errors print one ``error: ...`` line and exit with 2."""

    def main(self, args: Any = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True,
             **extra: Any) -> Any:
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except _ClickException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":  # bare `foldfin`: show the help
                exc.show()
                sys.exit(exc.exit_code)
            error(exc.format_message())
            sys.exit(exc.exit_code)
        except typer.Abort:
            error("aborted")
            sys.exit(EXIT_FAILED)
        sys.exit(rv if isinstance(rv, int) and not isinstance(rv, bool) else 0)


# --------------------------------------------------------------------------- the seam
# Thin, lazily importing wrappers: `foldfin --version` / `presets` stay fast, and tests
# replace these module attributes with fakes.

def check_duration(config: Config) -> None:
    """Raise ValueError when ``config.run.duration`` cannot reach a steady cycle, or the run
    would need more memory than it may (see :func:`foldfin.model.scenario.check_run`)."""
    from foldfin.model.scenario import check_run

    check_run(config)


def simulate(config: Config, *, progress: bool = False) -> Any:
    """Run the simulation of ``config`` (see :func:`foldfin.simulation.simulate`)."""
    from foldfin.simulation import simulate as _simulate

    return _simulate(config, progress=progress)


def analyse(result: Any) -> Any:
    """Metrics of ``result`` (see :func:`foldfin.metrics.analyse`)."""
    from foldfin.metrics import analyse as _analyse

    return _analyse(result)


def metric_units() -> dict[str, str]:
    """Units of the metrics, ``{name: unit}`` (empty if unavailable)."""
    try:
        from foldfin.metrics import METRIC_UNITS
    except ImportError:
        return {}
    return dict(METRIC_UNITS)


def plot_run(result: Any, path: Path, **kwargs: Any) -> Any:
    """Draw ``result`` into the PNG ``path`` (see :func:`foldfin.views.plots.plot_run`)."""
    from foldfin.views.plots import plot_run as _plot_run

    return _plot_run(result, path, **kwargs)


def run_simulation(config: Config, show_progress: bool) -> Any:
    """:func:`simulate` with a progress bar (simulated seconds, time left) when
    ``show_progress`` and stderr is a terminal: none in logs, pipes and ``--json``."""
    return simulate(config, progress=show_progress)


def fail(message: str) -> typer.Exit:
    """Print ``error: message`` and return the exit (status 2) to raise: bad input."""
    error(message)
    return typer.Exit(EXIT_USAGE)


def config_from_options(config_file: Path | None, preset: str | None, fin: str | None,
                        mode: str | None, frequency: str | None, duration: str | None,
                        set_items: list[str] | None) -> tuple[Config, str | None, str | None]:
    """The configuration of the shared simulate options, in their documented order: the
    ``--config`` file, then ``--preset``/``--fin``, then ``--mode``/``--frequency``/
    ``--duration``, then every ``--set``; checked to reach a steady cycle.

    Returns ``(config, preset, fin)``; raises ValueError or OSError on bad input.
    """
    config, used_preset, used_fin = build_config(config_file, preset=preset, fin=fin)
    options = {"drive.mode": mode, "drive.frequency": frequency, "run.duration": duration}
    config = config.with_overrides({key: value if key == "drive.mode" else parse_value(value)
                                    for key, value in options.items() if value is not None})
    config = config.with_overrides(parse_set(set_items))
    check_duration(config)
    return config, used_preset, used_fin
