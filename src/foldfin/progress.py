"""The one progress reporter of foldfin: a rich bar on a terminal, nothing elsewhere.

Every long job reports through :class:`Progress`: a simulation (seconds simulated), a sweep
(points done, failed, runs per second), a reproduction (runs done, then the figures), a fit
(simulations run, per stage). It never changes what is computed: a job calls
:meth:`Progress.update` with what it has done, and that is all the bar sees.

The bar is drawn on stderr only when ``enabled`` and stderr is a terminal, so logs, pipes,
``--json`` and CI get no control characters; otherwise every call is a no-op. ``rich`` is
imported only when a bar is drawn.

Layer 0: imports nothing from foldfin.
"""

from __future__ import annotations

from typing import Any, Self

__all__ = ["Progress"]


class Progress:
    """A progress bar (a context manager): ``label``, a bar, ``done/total`` and timings.

    Parameters
    ----------
    label:
        What is counted, shown first ("simulating", "sweep (3 done before)").
    total:
        The amount of work in ``unit``, or None when it is not known (a spinner and a count).
    unit:
        Shown after the count: ``"s"`` prints ``12.0/20.0 s``; ``""`` prints ``12/20``.
    enabled:
        False: draw nothing (and import nothing).
    transient:
        Remove the bar when it closes.
    failed:
        Show a count of failed items (sweeps).
    rate:
        The unit of a rate column ("runs/s"), or "" for none (sweeps show runs per second).
    console:
        A ``rich.console.Console`` to draw on (tests); default: one on stderr.
    """

    def __init__(self, label: str, total: float | None = None, *, unit: str = "",
                 enabled: bool = True, transient: bool = True, failed: bool = False,
                 rate: str = "", console: Any = None) -> None:
        self.label, self.total, self.unit = label, total, unit
        self.done: float = 0
        self.n_failed = 0
        self._bar: Any = None
        self._task: Any = None
        if not enabled or total == 0:
            return
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            SpinnerColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )
        from rich.progress import Progress as RichProgress

        console = console or Console(stderr=True)
        if not console.is_terminal:
            return
        columns: list[Any] = [TextColumn("{task.description}")]
        if total is None:
            columns += [SpinnerColumn(), TextColumn("{task.completed:.0f}" + _suffix(unit))]
        elif unit:
            columns += [BarColumn(), TextColumn("{task.completed:.1f}/{task.total:.1f} " + unit)]
        else:
            columns += [BarColumn(), MofNCompleteColumn()]
        if failed:
            columns.append(TextColumn("failed {task.fields[failed]}"))
        if rate:
            columns.append(TextColumn("{task.fields[rate]} " + rate))
        columns.append(TimeElapsedColumn())
        if total is not None:
            columns += [TextColumn("left"), TimeRemainingColumn()]
        self._bar = RichProgress(*columns, console=console, transient=transient)
        self._task = self._bar.add_task(label, total=total, failed=0, rate="-")

    @property
    def active(self) -> bool:
        """Whether a bar is drawn."""
        return self._bar is not None

    def update(self, completed: float | None = None, *, advance: float = 0,
               total: float | None = None, description: str | None = None,
               failed: bool = False) -> None:
        """Record progress: ``completed`` (absolute) or ``advance`` (relative), in ``unit``;
        ``failed`` counts one failed item; ``total`` and ``description`` replace the old ones.
        """
        if completed is not None:
            self.done = completed
        self.done += advance
        self.n_failed += bool(failed)
        if total is not None:
            self.total = total
        if self._bar is None:
            return
        elapsed = self._bar.tasks[0].elapsed or 0.0
        rate = f"{self.done / elapsed:.1f}" if elapsed > 0 else "-"
        fields: dict[str, Any] = {"completed": self.done, "failed": self.n_failed, "rate": rate}
        if total is not None:
            fields["total"] = total
        if description is not None:
            fields["description"] = description
        self._bar.update(self._task, **fields)

    def __call__(self, done: float, total: float | None = None) -> None:
        """``on_done(done, total)`` callback form of :meth:`update`."""
        self.update(done, total=total)

    def __enter__(self) -> Self:
        if self._bar is not None:
            self._bar.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.stop()


def _suffix(unit: str) -> str:
    return f" {unit}" if unit else ""
