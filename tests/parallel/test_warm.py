"""``foldfin compile`` and :mod:`foldfin.parallel.warm`: every kernel group is a run of its
engine, the groups run in their own processes at most ``workers`` at a time, a failure is
reported by group, and the command refuses an unknown group by name."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import warm_ups
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli
from foldfin.parallel import warm


def _fake_commands(monkeypatch, log: Path, seconds: float = 0.4, fail: str = "") -> None:
    """Replace each group's process by one that logs its start and end times to ``log``
    (and exits with ``boom`` for the group ``fail``)."""
    def command(name: str) -> list[str]:
        code = (f"import time, sys; f = open({str(log)!r}, 'a'); "
                f"f.write('start %r\\n' % time.monotonic()); f.flush(); "
                f"time.sleep({seconds}); f.write('end %r\\n' % time.monotonic()); f.close(); "
                + (f"sys.exit('boom in {name}')" if name == fail else "None"))
        return [sys.executable, "-c", code]
    monkeypatch.setattr(warm, "group_command", command)


def _most_at_once(log: Path) -> int:
    events = sorted((float(t), kind) for kind, t in
                    (line.split() for line in log.read_text().splitlines()))
    running = most = 0
    for _, kind in events:
        running += 1 if kind == "start" else -1
        most = max(most, running)
    return most


@pytest.mark.parametrize("workers", [1, 2])
def test_the_groups_run_in_their_own_processes_at_most_workers_at_a_time(
        monkeypatch, tmp_path, workers):
    log = tmp_path / "log"
    _fake_commands(monkeypatch, log)
    seen: list[str] = []
    outcomes = warm.compile_groups(["robot", "flexible", "body", "planar"], workers=workers,
                                   on_done=lambda o: seen.append(o.name))
    assert [o.name for o in outcomes] == ["robot", "flexible", "body", "planar"]
    assert sorted(seen) == sorted(o.name for o in outcomes) and all(o.ok for o in outcomes)
    # each fake sleeps 0.4 s, far longer than starting the next one takes (the loop polls every
    # 0.05 s), so with two workers two run at once, and with one never two
    assert _most_at_once(log) == workers
    assert all(o.seconds >= 0.4 for o in outcomes)


def test_a_failing_group_is_reported_with_its_error_and_the_others_still_run(
        monkeypatch, tmp_path):
    _fake_commands(monkeypatch, tmp_path / "log", seconds=0.0, fail="body")
    outcomes = {o.name: o for o in warm.compile_groups(["body", "planar"], workers=1)}
    assert not outcomes["body"].ok and "boom in body" in outcomes["body"].error
    assert outcomes["planar"].ok and outcomes["planar"].error == ""
    result = CliRunner().invoke(cli.app, ["compile", "body", "planar", "--workers", "1"])
    line = assert_refused(result, "kernel group 'body' failed to compile", "boom in body",
                          code=1)
    assert line.endswith("boom in body")


def test_an_unknown_group_or_no_worker_is_refused_by_name():
    with pytest.raises(ValueError, match="'wing'.*robot, flexible-3d, flexible, body, planar"):
        warm.check_groups(["planar", "wing"])
    assert_refused(CliRunner().invoke(cli.app, ["compile", "wing"]), "'wing'", "planar",
                   quiet_stdout=True)
    with pytest.raises(ValueError, match="workers: expected an integer >= 1, got 0"):
        warm.compile_groups(["planar"], workers=0)
    assert_refused(CliRunner().invoke(cli.app, ["compile", "--workers", "0"]), "--workers",
                   "0", quiet_stdout=True)
    assert_refused(CliRunner().invoke(cli.app, ["compile", "--workers", "999"]), "--workers",
                   "999", quiet_stdout=True)


def test_every_group_runs_its_own_engine():
    def kind(config):
        return (config.body3d.dynamics, config.panel.segments > 1, config.solver.method)
    assert [kind(c) for c in warm.group_runs("planar")] == [("planar", False, "dopri5")]
    assert [kind(c) for c in warm.group_runs("robot")] == [("six-dof", False, "dopri5")]
    assert warm.group_runs("body") == []  # its kernels are called directly
    # bending panels: both of their integrators, DOPRI5 and the W-method
    for name, dynamics in (("flexible", "planar"), ("flexible-3d", "six-dof")):
        assert [kind(c) for c in warm.group_runs(name)] == [
            (dynamics, True, "dopri5"), (dynamics, True, "ros34pw2")], name
    with pytest.raises(ValueError, match="'wing'"):
        warm.group_runs("wing")


def test_the_command_compiles_a_group_in_a_new_process_and_reports_its_time():
    # the suite's own warm-up has cached the planar simulator, so this loads it (seconds)
    out = subprocess.run([sys.executable, "-m", "foldfin.cli", "compile", "planar", "--json"],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    figures = json.loads(out.stdout.strip().splitlines()[-1])
    assert list(figures) == ["planar"] and figures["planar"] > 0


def test_the_suite_warms_up_every_group():
    # the background warm-ups name the groups themselves (conftest imports no engine); a
    # group added to the package and not to them would compile inside some test instead
    assert sorted(warm_ups.WARM_UP_GROUPS) == sorted(warm.KERNEL_GROUPS)
    assert set(warm_ups.SPATIAL_WARM_UPS + warm_ups.FLEXIBLE_WARM_UPS) < set(warm.KERNEL_GROUPS)
