"""numba's cache keyed on foldfin's compiled sources (:mod:`foldfin.compile_cache`).

numba stamps a cached function with its own file only: a cached caller keeps the old callee
compiled into it after the callee's file changes. In fresh interpreters, on two modules of a
temporary directory (a caller and the callee it compiles in): unwatched, the edited callee
still returns its old value through the cached caller (numba's behaviour, the reason for the
module); watched, the caller is compiled afresh and returns the new one, and an unchanged
tree loads from the cache. The package's own functions are keyed on the package's digest,
which every numba-bearing file enters and the others do not; installing imports no numba.
"""

import subprocess
import sys
import textwrap
from pathlib import Path

from foldfin import compile_cache

CALLEE = "from numba import njit\n\n\n@njit(cache=True)\ndef value():\n    return {}\n"
CALLER = textwrap.dedent("""\
    from numba import njit

    from callee import value


    @njit(cache=True)
    def call():
        return value()
    """)
RUN = textwrap.dedent("""\
    import sys
    sys.path.insert(0, sys.argv[1])
    from foldfin import compile_cache
    if sys.argv[2] == "watch":
        compile_cache.watch(sys.argv[1])
    import caller
    print(caller.call(), caller.call.stats.cache_hits)
    """)


def run(tree: Path, mode: str) -> tuple[float, list]:
    out = subprocess.run([sys.executable, "-c", RUN, str(tree), mode], check=True,
                         capture_output=True, text=True).stdout.split()
    return float(out[0]), out[1:]


def test_an_edited_callee_reaches_a_watched_cached_caller(tmp_path):
    for mode in ("plain", "watch"):
        tree = tmp_path / mode
        tree.mkdir()
        (tree / "caller.py").write_text(CALLER)
        (tree / "callee.py").write_text(CALLEE.format("1.0"))
        assert run(tree, mode)[0] == 1.0
        loaded = run(tree, mode)  # unchanged: the cache serves it
        assert loaded[0] == 1.0 and loaded[1] != ["[]"]
        (tree / "callee.py").write_text(CALLEE.format("2.0") + "\n")  # another size too
        expected = 2.0 if mode == "watch" else 1.0  # plain: numba's stale caller
        assert run(tree, mode)[0] == expected


def test_the_package_digest_follows_its_compiled_sources(tmp_path, monkeypatch):
    tree = tmp_path / "pkg"
    (tree / "sub").mkdir(parents=True)
    (tree / "kernel.py").write_text("import numba\n")
    (tree / "sub" / "cli.py").write_text("print('no compiled code')\n")
    monkeypatch.setattr(compile_cache, "_digests", {})
    first = compile_cache.sources_digest(tree)
    (tree / "sub" / "cli.py").write_text("print('still none')\n")
    monkeypatch.setattr(compile_cache, "_digests", {})
    assert compile_cache.sources_digest(tree) == first  # not a compiled source
    (tree / "kernel.py").write_text("import numba  # edited\n")
    monkeypatch.setattr(compile_cache, "_digests", {})
    assert compile_cache.sources_digest(tree) != first


def test_foldfin_functions_are_watched_and_the_rest_are_not(tmp_path):
    engine = compile_cache.PACKAGE / "model" / "flexible" / "engine.py"
    assert compile_cache.watched(engine) == compile_cache.PACKAGE
    assert compile_cache.stamp_digests(compile_cache.PACKAGE) == (
        compile_cache.sources_digest(),)
    assert compile_cache.watched(tmp_path / "elsewhere.py") is None
    # the suite's conftest watches the tests: their stamps add the tests' own digest
    here = Path(__file__).resolve().parent
    assert compile_cache.watched(here / "model" / "test_flexible_engine.py") == here
    assert len(compile_cache.stamp_digests(here)) == 2


def test_import_foldfin_leaves_numba_unimported():
    code = "import sys, foldfin; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True).stdout.strip()
    assert out == "False"
