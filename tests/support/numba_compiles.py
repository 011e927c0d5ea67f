"""Count what numba compiles in a process, and run a script in a fresh process that reports it.

A test that proves a compiled function is loaded from numba's on-disk cache runs a script in a
new process (:func:`run_counting`); the script calls :func:`count_compilations` before it
imports anything jitted and prints, as its last line, one JSON object that includes
``len(compiled)``: every call of numba's ``compiler.compile_extra`` in that process, so a
cache hit that still compiles a helper shows.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any


def count_compilations() -> list[int]:
    """Patch numba's compiler so that every compilation appends to the returned list."""
    from numba.core import compiler

    compiled: list[int] = []
    compile_extra = compiler.compile_extra

    def counted(*args: Any, **kwargs: Any) -> Any:
        compiled.append(1)
        return compile_extra(*args, **kwargs)

    compiler.compile_extra = counted
    return compiled


def run_counting(script: str, *args: str) -> dict[str, Any]:
    """Run ``script`` (Python source) in a new interpreter with numba's JIT and cache on (no
    ``NUMBA_DISABLE_JIT``, the default cache folder) and this module importable; return the
    JSON object of its last line of output."""
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_DISABLE_JIT",
                                                            "NUMBA_CACHE_DIR")}
    env["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).parent), *sys.path])
    proc = subprocess.run([sys.executable, "-c", script, *args], capture_output=True,
                          text=True, env=env, timeout=600, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "Cannot cache" not in proc.stderr, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])
