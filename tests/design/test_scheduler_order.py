"""``foldfin optimize`` and ``foldfin sensitivity`` with ``--scheduler`` where nothing
listens: refused within seconds, before ``--out`` is claimed or created (as ``foldfin
sweep`` is, ``tests/sweep/test_dask_connect.py``)."""

from __future__ import annotations

import socket
import time

import pytest
from refusals import assert_refused
from test_optimize import DESIGN
from test_sensitivity import MORRIS
from typer.testing import CliRunner

from foldfin import cli
from foldfin.formats import toml
from foldfin.formats.paths import MARKER
from foldfin.sweep import dask_run

pytest.importorskip("distributed")

TIMEOUT_S = 1.0
"""The connect timeout the tests set: the check does not wait the default's 5 s."""
SLACK_S = 10.0
"""dask's start and stop of its client on a loaded 2-core machine, beside the timeout."""


@pytest.fixture
def silent_address() -> str:
    """A local TCP address where nothing listens (a port just bound and released)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    return f"tcp://127.0.0.1:{port}"


def _study(command: str, tmp_path):
    path = tmp_path / f"{command}.toml"
    path.write_text(DESIGN if command == "optimize" else toml.dumps(MORRIS))
    return path


@pytest.mark.parametrize("command", ["optimize", "sensitivity"])
def test_an_unreachable_scheduler_is_refused_before_out_is_created(command, tmp_path,
                                                                  silent_address,
                                                                  monkeypatch):
    monkeypatch.setattr(dask_run, "CONNECT_TIMEOUT_S", TIMEOUT_S)
    out = tmp_path / "out"
    started = time.monotonic()
    result = CliRunner().invoke(cli.app, [command, str(_study(command, tmp_path)), "--out",
                                          str(out), "--scheduler", silent_address],
                                prog_name="foldfin")
    assert_refused(result, f"--scheduler {silent_address}: cannot connect", "within 1 s")
    assert time.monotonic() - started < TIMEOUT_S + SLACK_S
    assert not out.exists()


@pytest.mark.parametrize("command", ["optimize", "sensitivity"])
def test_an_unreachable_scheduler_leaves_an_existing_out_byte_identical(command, tmp_path,
                                                                       silent_address,
                                                                       monkeypatch):
    monkeypatch.setattr(dask_run, "CONNECT_TIMEOUT_S", TIMEOUT_S)
    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_bytes(b"foldfin\n")  # an earlier foldfin output, claimable
    (out / "notes.txt").write_bytes(b"an earlier file\n")
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    result = CliRunner().invoke(cli.app, [command, str(_study(command, tmp_path)), "--out",
                                          str(out), "--scheduler", silent_address],
                                prog_name="foldfin")
    assert_refused(result, f"--scheduler {silent_address}: cannot connect")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
