"""What every ``foldfin`` command shares: error conventions, the library seam, options.

Conventions of every command: bad input (unknown key, invalid value, malformed TOML, unknown
preset, fin or mode, a run too short to reach a steady cycle, a usage error) exits with status
:data:`EXIT_USAGE` (2) and one line ``error: ...`` on stderr, before anything runs; a run that
fails numerically writes its outputs, reports its status and exits with :data:`EXIT_FAILED`
(1); a warning is one line ``warning: ...`` on stderr (:func:`show_warning`). The commands
hold no physics: they build a :class:`~foldfin.config.Config`, call the library and write
what it returns.

The seam: commands reach the library only through :func:`simulate`, :func:`analyse`,
:func:`check_duration`, :func:`metric_units` and :func:`plot_run` here, looked up at call time,
so tests replace them once (``monkeypatch.setattr(foldfin.cli.common, "simulate", fake)``) for
every command. They import lazily, so that ``foldfin --version`` stays fast.
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import typer
from typer.core import TyperGroup

from foldfin.config.files import build_config, parse_set, parse_value
from foldfin.config.params import Config
from foldfin.formats.paths import PathError, claim_output_folder, output_folder
from foldfin.formats.schema import is_finite_number
from foldfin.formats.text import shown

# Click's exception base class, whether typer vendors click (typer._click) or depends on it.
_ClickException: type[Exception] = next(
    c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException")
_UsageError: type[Exception] = next(
    c for c in typer.BadParameter.__mro__ if c.__name__ == "UsageError")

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


def show_warning(message: Warning | str, category: type[Warning], filename: str,
                 lineno: int, file: Any = None, line: str | None = None) -> None:
    """:data:`warnings.showwarning` for the commands: one line ``warning: ...`` on stderr
    (``file`` when given), with neither the source file's path nor its code. A warning of
    foldfin's own says only its message; another's (numpy's, a library's) starts with its
    category's name, ``warning: RuntimeWarning: overflow encountered in exp``."""
    del filename, lineno, line  # where the warning was raised is no news to the user
    text = one_line(str(message))
    if not category.__module__.startswith("foldfin"):
        text = f"{category.__name__}: {text}"
    stream = sys.stderr if file is None else file
    stream.write(f"warning: {text}\n")
    stream.flush()


@contextmanager
def one_line_warnings() -> Iterator[None]:
    """Within the block, every warning printed is one line ``warning: ...``
    (:func:`show_warning`); the filters (which warnings show, and how often) are left as
    they are, and the previous formatter comes back after the block."""
    previous = warnings.showwarning
    warnings.showwarning = show_warning
    try:
        yield
    finally:
        warnings.showwarning = previous


def os_message(exc: OSError) -> str:
    """``FILE: reason`` of an OSError (its text when it names no file)."""
    if exc.filename is not None and exc.strerror:
        return f"{shown(str(exc.filename), 200, quoted=False)}: {exc.strerror}"
    return shown(str(exc), 300, quoted=False)


def _command_of(group: Any, args: list[str]) -> tuple[Any, list[str]]:
    """The subcommand ``args`` names and the tokens after its name (``(None, [])`` if none)."""
    for i, token in enumerate(args):
        if token == "--":
            break
        if not token.startswith("-"):
            return group.commands.get(token), args[i + 1:]
    return None, []


def check_argv(group: Any, args: list[str]) -> None:
    """Refuse, before click parses them, what click would take silently: an option given
    twice (click keeps the last value), ``--set`` naming one key twice with different
    values, and an empty string as the value of an option or as an argument.

    Generic over every command: the options come from the command's own parameters, so a
    new command is covered without a line here. Only ``multiple`` options (``--set``) may
    repeat. Raises click's UsageError (one line, exit 2).
    """
    command, tokens = _command_of(group, args)
    if command is None or "-h" in tokens or "--help" in tokens:
        return
    options: dict[str, Any] = {}
    for param in command.params:
        if getattr(param, "param_type_name", "") == "option":
            for name in (*param.opts, *param.secondary_opts):
                options[name] = param
    arguments = [p for p in command.params if getattr(p, "param_type_name", "") == "argument"]
    seen: dict[str, tuple[str, str | None]] = {}  # param name -> (option as given, value)
    set_values: dict[str, tuple[str, Any]] = {}  # --set key -> (raw item, parsed value)
    i, positional_only = 0, False
    while i < len(tokens):
        token = tokens[i]
        i += 1
        if positional_only or token == "--" or not token.startswith("--"):
            if token == "--" and not positional_only:
                positional_only = True
                continue
            if not token.strip():
                what = (arguments[0].metavar or arguments[0].name.upper()
                        if len(arguments) == 1 else "argument")
                raise _usage_error(f"{what}: empty value; give a path")
            continue
        name, eq, inline = token.partition("=")
        param = options.get(name)
        if param is None:
            continue  # click answers an unknown option itself
        takes_value = not (param.is_flag or param.count)
        value: str | None = None
        if takes_value:
            if eq:
                value = inline
            elif i < len(tokens):
                value = tokens[i]
                i += 1
            else:
                continue  # click answers a missing value itself
            if not value.strip():
                raise _usage_error(f"{name}: empty value; give a value or leave the option out")
        if param.multiple:
            if name == "--set" and value is not None:
                key, sep, raw = value.partition("=")
                key = key.strip()
                if sep and key:
                    parsed = parse_value(raw)
                    if key in set_values and set_values[key][1] != parsed:
                        raise _usage_error(
                            f"--set {shown(set_values[key][0])} and --set {shown(value)} "
                            f"name one key with different values; give it once")
                    set_values.setdefault(key, (value, parsed))
            continue
        if param.name in seen:
            first, first_value = seen[param.name]
            both = (f" ({shown(first_value, quoted=False)}, then {shown(value, quoted=False)})"
                    if takes_value and first_value is not None else "")
            again = name if name == first else f"{first} and {name}"
            raise _usage_error(f"{again} given twice{both}; give it once")
        seen[param.name] = (name, value)


def _usage_error(message: str) -> Exception:
    return _UsageError(one_line(message))


class Group(TyperGroup):
    """Typer group whose usage errors print one ``error: ...`` line and exit with 2, and
    whose commands print each warning as one ``warning: ...`` line
    (:func:`one_line_warnings`).

    Before click parses a command line, :func:`check_argv` refuses an option given twice,
    conflicting ``--set`` items and empty values."""

    def main(self, args: Any = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True,
             **extra: Any) -> Any:
        args = list(sys.argv[1:] if args is None else args)
        if not standalone_mode:
            check_argv(self, args)
            with one_line_warnings():
                return super().main(args, prog_name, complete_var, standalone_mode=False,
                                    **extra)
        try:
            check_argv(self, args)
            with one_line_warnings():
                rv = super().main(args, prog_name, complete_var, standalone_mode=False,
                                  **extra)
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
    """Units of the metrics, a six-degree-of-freedom run's depth metrics too, ``{name: unit}``
    (empty if unavailable)."""
    try:
        from foldfin.metrics import DEPTH_METRIC_UNITS, METRIC_UNITS
    except ImportError:
        return {}
    return {**METRIC_UNITS, **DEPTH_METRIC_UNITS}


def plot_run(result: Any, path: Path, **kwargs: Any) -> Any:
    """Draw ``result`` into the PNG ``path`` (see :func:`foldfin.views.plots.plot_run`)."""
    from foldfin.views.plots import plot_run as _plot_run

    return _plot_run(result, path, **kwargs)


def run_simulation(config: Config, show_progress: bool) -> Any:
    """:func:`simulate` with a progress bar (simulated seconds, time left) when
    ``show_progress`` and stderr is a terminal: none in logs, pipes and ``--json``."""
    return simulate(config, progress=show_progress)


def positive_number(text: str, option: str, unit: str = "") -> float:
    """The number > 0 that option ``option`` was given as ``text`` (``--speedup 2``,
    ``--duration 1e3``), as a float; anything else, an integer no float holds included,
    raises ValueError ``option: must be a number > 0 (unit), got 'text'``."""
    value = parse_value(text)
    if not is_finite_number(value) or not value > 0:
        unit = f" ({unit})" if unit else ""
        raise ValueError(f"{option}: must be a number > 0{unit}, got {shown(text)}")
    return float(value)


def fail(message: str) -> typer.Exit:
    """Print ``error: message`` and return the exit (status 2) to raise: bad input."""
    error(message)
    return typer.Exit(EXIT_USAGE)


def check_out(out: Path | None, option: str = "--out") -> None:
    """Refuse (exit 2, one line) an output folder foldfin may not write into: a path that is
    not a folder, a non-empty folder without foldfin's marker, a folder holding a symbolic
    link (:func:`foldfin.formats.paths.output_folder`). Nothing is written."""
    if out is None:
        return
    try:
        output_folder(out, option=option)
    except PathError as exc:
        raise fail(str(exc)) from None


def claim_out(out: Path, command: str, option: str = "--out") -> Path:
    """Create the output folder ``out`` with its marker naming ``command`` (checked again:
    it may have changed since :func:`check_out`); a refusal exits 2 with one line."""
    try:
        return claim_output_folder(out, command, option=option)
    except PathError as exc:
        raise fail(str(exc)) from None


def check_output_file(path: Path, option: str = "--out") -> None:
    """Refuse (exit 2) an output file that is a symbolic link or exists and is not a
    regular file: foldfin writes neither through a link nor onto a device or a pipe."""
    if path.is_symlink():
        raise fail(f"{option}: {path} is a symbolic link; foldfin does not write through links")
    if path.exists() and not path.is_file():
        raise fail(f"{option}: {path} exists and is not a regular file")


def config_from_options(config_file: Path | None, preset: str | None, fin: str | None,
                        mode: str | None, frequency: str | None, duration: str | None,
                        set_items: list[str] | None) -> tuple[Config, str | None, str | None]:
    """The configuration of the shared simulate options, in their documented order: the
    ``--config`` file, then ``--preset``/``--fin``, then ``--mode``/``--frequency``/
    ``--duration``, then every ``--set``; checked to reach a steady cycle. A flag and a
    ``--set`` of the same field with different values are refused (the same value is
    allowed).

    Returns ``(config, preset, fin)``; raises ValueError or OSError on bad input.
    """
    options = {"drive.mode": mode, "drive.frequency": frequency, "run.duration": duration}
    flags = {key: value if key == "drive.mode" else parse_value(value)
             for key, value in options.items() if value is not None}
    overrides = parse_set(set_items)
    for key, value in flags.items():  # a flag and a --set of one field must agree
        if key in overrides and overrides[key] != value:
            flag = "--" + key.split(".")[1]
            raise ValueError(f"{flag} {shown(options[key], quoted=False)} and --set "
                             f"{key}={shown(overrides[key], quoted=False)} set one field to "
                             "different values; give one of them")
    config, used_preset, used_fin = build_config(config_file, preset=preset, fin=fin)
    config = config.with_overrides(flags)
    config = config.with_overrides(overrides)
    check_duration(config)
    return config, used_preset, used_fin


@contextmanager
def reading_input() -> Iterator[None]:
    """The block reads and checks a command's input (a study file, a record folder): a
    ValueError (what is wrong, naming the file and field) or an OSError (an unreadable file)
    ends the command with one line ``error: ...`` and exit status 2; nothing is written."""
    try:
        yield
    except ValueError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:
        raise fail(os_message(exc)) from None


@contextmanager
def writing_outputs() -> Iterator[None]:
    """The block writes a command's outputs: an OSError, or a link or pipe that appeared since
    the output folder was checked (PathError), ends the command with one line
    ``error: cannot write outputs: ...`` and exit status :data:`EXIT_FAILED`."""
    try:
        yield
    except PathError as exc:
        error(f"cannot write outputs: {exc}")
        raise typer.Exit(EXIT_FAILED) from None
    except OSError as exc:
        error(f"cannot write outputs: {os_message(exc)}")
        raise typer.Exit(EXIT_FAILED) from None
