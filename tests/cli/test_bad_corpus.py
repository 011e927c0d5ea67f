"""The corpus of bad files (``tests/data/bad/``, issue 8) through the real command line.

Each case of ``cases.toml`` is a file (or a records folder) with one mistake of a kind users
make: a quoted number, a list for a number, a scalar for a list, a word for a count, an
unknown key, a missing one, a unit that cannot be right, a grid too large. Each runs as a
subprocess, the whole path from ``python -m foldfin.cli`` down, and must exit 2 with one
line ``error: FILE: ...`` holding each expected text, with no traceback, leaving an existing
output folder (a foldfin output holding an earlier file) byte-identical.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

BAD = Path(__file__).resolve().parents[1] / "data" / "bad"
CASES = tomllib.loads((BAD / "cases.toml").read_text())


def _source(name: str) -> Path:
    folder = BAD / name
    return folder if folder.is_dir() else BAD / f"{name}.toml"


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def test_every_file_of_the_corpus_has_a_case_and_every_case_a_file():
    names = {p.stem for p in BAD.glob("*.toml") if p.name != "cases.toml"}
    names |= {p.name for p in BAD.iterdir() if p.is_dir()}
    assert names == set(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_bad_file_is_refused_in_one_line_and_nothing_is_written(tmp_path, name):
    case = CASES[name]
    source = _source(name)
    target = tmp_path / source.name
    if source.is_dir():
        shutil.copytree(source, target)
    else:
        shutil.copy(source, target)
    out = tmp_path / "out"
    out.mkdir()
    (out / ".foldfin-output").write_text("foldfin\n")
    (out / "earlier.csv").write_text("a,b\n1,2\n")
    before = _snapshot(out)
    args = [a.replace("{file}", str(target)).replace("{out}", str(out)) for a in case["run"]]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path), "COLUMNS": "200"}
    proc = subprocess.run([sys.executable, "-m", "foldfin.cli", *args], capture_output=True,
                          text=True, timeout=120, env=env, cwd=tmp_path)
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr[-2000:]
    assert lines[0].startswith(f"error: {target}"), lines[0]
    for text in case["expect"]:
        assert text in lines[0], (text, lines[0])
    assert "Traceback" not in proc.stderr + proc.stdout
    assert _snapshot(out) == before
    # the input itself is never touched either
    assert _snapshot(target) == _snapshot(source) if source.is_dir() else \
        target.read_bytes() == source.read_bytes()
