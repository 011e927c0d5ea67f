"""``--scheduler`` where nothing listens: refused within seconds, before any file is written.

The connect timeout is :data:`foldfin.sweep.dask_run.CONNECT_TIMEOUT_S` (dask's own default
is 30 s); ``foldfin sweep`` connects during its checks, so an unreachable scheduler leaves
``--out`` as it was.
"""

from __future__ import annotations

import socket
import textwrap
import time

import pytest
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli
from foldfin.cli.sweep import register
from foldfin.sweep import dask_run

pytest.importorskip("distributed")
register(cli.app)  # idempotent


@pytest.fixture
def silent_address() -> str:
    """A local TCP address where nothing listens (a port just bound and released)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    return f"tcp://127.0.0.1:{port}"


def test_the_connect_timeout_is_a_few_seconds():
    assert 0 < dask_run.CONNECT_TIMEOUT_S <= 10


def test_connecting_where_nothing_listens_gives_up_after_the_timeout(silent_address,
                                                                     monkeypatch):
    # connect honours CONNECT_TIMEOUT_S, whatever it is (its default's bound is the test
    # above): 1 s here, so the check does not wait the default's 5 s
    monkeypatch.setattr(dask_run, "CONNECT_TIMEOUT_S", 1.0)
    started = time.monotonic()
    with pytest.raises(OSError, match=f"--scheduler {silent_address}: cannot connect"):
        dask_run.connect(silent_address)
    # the timeout, plus dask's start and stop of its client on a loaded 2-core machine
    assert time.monotonic() - started < dask_run.CONNECT_TIMEOUT_S + 10


def test_sweep_refuses_an_unreachable_scheduler_before_writing(tmp_path, silent_address,
                                                               monkeypatch):
    monkeypatch.setattr(dask_run, "CONNECT_TIMEOUT_S", 1.0)
    sweep_file = tmp_path / "s.toml"
    sweep_file.write_text(textwrap.dedent("""
        name = "dask"
        [fixed]
        run.duration = 4.0
        [grid]
        drive.frequency = [1.5, 2.0]
        """))
    out = tmp_path / "out"
    started = time.monotonic()
    result = CliRunner().invoke(cli.app, ["sweep", str(sweep_file), "--out", str(out),
                                          "--scheduler", silent_address], prog_name="foldfin")
    assert_refused(result, f"--scheduler {silent_address}", "within 1 s")
    assert time.monotonic() - started < 1.0 + 10  # as above
    assert not out.exists()
