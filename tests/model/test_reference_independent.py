"""The numpy reference shares no force law with the engine it checks.

If :mod:`foldfin.model.reference` used the engine's kernels (or its parameter vector, its
scenario or its inertias), a bug in any of them would sit on both sides of every
engine-vs-reference test (``test_generated.py``, ``test_conformance.py``) and pass. The check is
on the source (``ast``), over every import statement, module level or not.
"""

import ast
from pathlib import Path

import foldfin.model

REFERENCE_FILES = ("reference.py", "reference_forces.py")

FORBIDDEN = ("foldfin.model.kernels", "foldfin.model.engine", "foldfin.model.packing",
             "foldfin.model.scenario", "foldfin.model.inertia", "foldfin.model._generated_eom")
"""Modules of the engine under test: the reference must derive what they compute itself."""


def imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = "foldfin.model" if node.level else ""
            module = ".".join(x for x in (base, node.module) if x)
            found.add(module)
            # "from foldfin.model import kernels" imports the sub-module kernels
            found.update(f"{module}.{alias.name}" for alias in node.names)
    return found


def test_reference_imports_nothing_of_the_engine():
    folder = Path(foldfin.model.__file__).parent
    for name in REFERENCE_FILES:
        modules = imported_modules(folder / name)
        bad = sorted(m for m in modules if any(m == f or m.startswith(f + ".")
                                               for f in FORBIDDEN))
        assert not bad, f"{name} imports the engine's {bad}"
        # nor reaches a compiled kernel's plain-Python body some other way
        assert "py_func" not in (folder / name).read_text(), name


def test_the_check_sees_a_kernel_import(tmp_path):
    """The detector itself: the old form of the reference's import is caught."""
    f = tmp_path / "old.py"
    f.write_text("from foldfin.model.kernels import actuation, joints\n"
                 "from foldfin.model import engine\n")
    modules = imported_modules(f)
    assert "foldfin.model.kernels" in modules and "foldfin.model.engine" in modules
