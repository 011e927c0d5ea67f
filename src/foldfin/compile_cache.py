"""numba's on-disk cache of foldfin's compiled functions, keyed on all of foldfin's compiled
sources, not only each function's own file.

numba stamps a cached function with its own source file alone, so a cached caller outlives an
edit of what it calls in another file: an integrator's entry point in ``simulation.py``
compiled with an engine's ``rhs`` in it, an engine with the force kernels it inlines. After
such an edit (a ``git pull`` on an editable install) the caller's cache still loads, with the
old callee compiled in, and a run's numbers are those of code that is no longer there.

:func:`install` (run by ``import foldfin``, before any function is compiled) puts a locator
first among numba's: for a function defined under foldfin's package, or under a directory
given to :func:`watch` (the test suite's own), it is numba's usual locator whose stamp also
holds :func:`sources_digest` of the package (the digest of every source file of foldfin that
mentions numba) and, outside the package, that of the function's watched directory. An edit
of any of those files makes every such cache stale, and the next call compiles afresh (what
``foldfin compile`` then does ahead); edits elsewhere (the command line, the docs) keep the
caches. Installing does not import numba: the locator is added when ``numba.core.caching``
is first imported, or at once if it already is.
"""

from __future__ import annotations

import hashlib
import importlib.abc
import importlib.machinery
import sys
from pathlib import Path
from types import ModuleType

PACKAGE = Path(__file__).resolve().parent
"""foldfin's package directory."""

_CACHING = "numba.core.caching"
_roots: list[Path] = [PACKAGE]
_digests: dict[Path, bytes] = {}


def sources_digest(root: Path = PACKAGE) -> bytes:
    """SHA-256 of the relative path and bytes of every ``.py`` file under ``root`` (foldfin's
    package by default) that mentions numba, in sorted order; read once per process."""
    if root not in _digests:
        h = hashlib.sha256()
        for path in sorted(root.rglob("*.py")):
            data = path.read_bytes()
            if b"numba" in data:
                h.update(path.relative_to(root).as_posix().encode() + b"\0")
                h.update(hashlib.sha256(data).digest())
        _digests[root] = h.digest()
    return _digests[root]


def watch(directory: str | Path) -> None:
    """Key the cached functions defined under ``directory`` on :func:`sources_digest` too
    (for code outside the package that compiles foldfin's functions into its own, such as
    the test suite's)."""
    root = Path(directory).resolve()
    if root not in _roots:
        _roots.append(root)


def watched(path: str | Path) -> Path | None:
    """The root (the package, or a directory given to :func:`watch`) under which a function
    defined in the file ``path`` lies, whose digest keys its cache; None if none."""
    try:
        resolved = Path(path).resolve()
    except OSError:
        return None
    for root in _roots:
        if root in resolved.parents:
            return root
    return None


def stamp_digests(root: Path) -> tuple[bytes, ...]:
    """What a cached function under ``root`` (:func:`watched`) is keyed on besides its own
    file: the package's :func:`sources_digest`, and its root's if that is not the package."""
    if root == PACKAGE:
        return (sources_digest(),)
    return sources_digest(), sources_digest(root)


def _add_locator(caching: ModuleType) -> None:
    """Put the digest-keyed locator first among ``caching``'s (once)."""
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # older numba
    classes = impl._locator_classes
    if any(getattr(cls, "foldfin_digest", False) for cls in classes):
        return
    bases = list(classes)
    stamped: dict[type, type] = {}

    def with_digest(base: type) -> type:
        if base not in stamped:
            def get_source_stamp(self):
                return (base.get_source_stamp(self), *stamp_digests(self.foldfin_root))

            stamped[base] = type(f"Digest{base.__name__}", (base,),
                                 {"get_source_stamp": get_source_stamp})
        return stamped[base]

    class DigestLocator:
        """numba's first accepting locator, its stamp with :func:`sources_digest`, for a
        :func:`watched` function; no locator otherwise (numba's own then apply)."""

        foldfin_digest = True

        @classmethod
        def from_function(cls, py_func, py_file):
            root = watched(py_file)
            if root is None:
                return None
            for base in bases:
                locator = with_digest(base).from_function(py_func, py_file)
                if locator is not None:
                    locator.foldfin_root = root
                    return locator
            return None

    classes.insert(0, DigestLocator)


class _AfterImport(importlib.abc.MetaPathFinder):
    """Adds the locator once ``numba.core.caching`` has been executed."""

    def find_spec(self, name, path, target=None):
        if name != _CACHING:
            return None
        sys.meta_path[:] = [finder for finder in sys.meta_path if finder is not self]
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        loader = spec.loader
        run = loader.exec_module

        def exec_module(module):
            run(module)
            _add_locator(module)

        loader.exec_module = exec_module
        return spec


def install() -> None:
    """Key foldfin's cached functions on :func:`sources_digest` (idempotent; numba not
    imported here)."""
    if _CACHING in sys.modules:
        _add_locator(sys.modules[_CACHING])
    elif not any(isinstance(finder, _AfterImport) for finder in sys.meta_path):
        sys.meta_path.insert(0, _AfterImport())


__all__ = ["PACKAGE", "install", "sources_digest", "stamp_digests", "watch", "watched"]
