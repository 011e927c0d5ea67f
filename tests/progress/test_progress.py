"""The one progress reporter: what it draws, and that it draws nothing off a terminal."""

import io

from rich.console import Console

from foldfin.progress import Progress


def terminal() -> tuple[Console, io.StringIO]:
    out = io.StringIO()
    return Console(file=out, force_terminal=True, width=160, color_system=None), out


def test_a_sweep_bar_shows_done_failed_rate_and_time_left():
    console, out = terminal()
    with Progress("sweep (2 done before)", 4, failed=True, rate="runs/s",
                  console=console, transient=False) as bar:
        bar.update(advance=1)
        bar.update(advance=1, failed=True)
    text = out.getvalue()
    for word in ("2 done before", "2/4", "failed 1", "runs/s", "left"):
        assert word in text, (word, text)
    assert (bar.done, bar.n_failed) == (2, 1)


def test_a_time_bar_shows_seconds_of_the_total():
    console, out = terminal()
    with Progress("simulating", 20.0, unit="s", console=console, transient=False) as bar:
        bar.update(12.0)
    assert "12.0/20.0 s" in out.getvalue()


def test_an_open_ended_count_and_a_new_description():
    console, out = terminal()
    with Progress("stage 1", None, unit="simulations", console=console,
                  transient=False) as bar:
        bar.update(advance=3, description="stage 2")
    text = out.getvalue()
    assert "stage 2" in text and "3 simulations" in text


def test_nothing_is_drawn_off_a_terminal_disabled_or_with_no_work():
    for kwargs in ({"console": Console(file=io.StringIO(), force_terminal=False)},
                   {"enabled": False}, {"total": 0}):
        out = io.StringIO()
        kwargs.setdefault("console", Console(file=out, force_terminal=True))
        kwargs.setdefault("total", 4)
        with Progress("x", **kwargs) as bar:
            bar.update(advance=1)
            bar(2, 4)
        assert not bar.active and out.getvalue() == ""
        assert bar.done == 2  # the count is kept even when nothing is drawn
