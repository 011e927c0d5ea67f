"""The numpy references share no force law with the engines they check.

If :mod:`foldfin.model.reference` used the engine's kernels (or its parameter vector, its
scenario or its inertias), a bug in any of them would sit on both sides of every
engine-vs-reference test (``test_generated.py``, ``test_conformance.py``) and pass. The same
holds for the six-DOF references (:mod:`foldfin.model.spatial.reference`,
:mod:`foldfin.model.spatial.robot_reference`) and the compiled body and robot. The check is
on the source (``ast``), over every import statement, module level or not.
"""

import ast
from pathlib import Path

import foldfin.model

REFERENCE_FILES = ("reference.py", "reference_forces.py")

FORBIDDEN = ("foldfin.model.kernels", "foldfin.model.engine", "foldfin.model.packing",
             "foldfin.model.scenario", "foldfin.model.inertia", "foldfin.model._generated_eom")
"""Modules of the engine under test: the reference must derive what they compute itself."""

SPATIAL_FILES = ("reference.py", "robot_reference.py")
SPATIAL_FORBIDDEN = FORBIDDEN + tuple(f"foldfin.model.spatial.{name}" for name in (
    "kinematics", "kinetics", "rigid_body", "damping", "restoring", "slider", "tank", "robot",
    "derivation", "generated_fins")) + ("numba",)
"""The compiled six-DOF body and robot, their derivation and generated code, and numba."""
PLAIN_PYTHON = {"foldfin.model.spatial.added_mass": {"lamb_k_factors"}}
"""Names the references may take from a module that also holds compiled code: plain Python
(Lamb's k-factors, checked against Lamb's table on their own)."""


def imported_modules(path: Path, package: str = "foldfin.model") -> set[str]:
    """Every module (and ``module.name``) the file at ``path``, in ``package``, imports."""
    tree = ast.parse(path.read_text(), filename=str(path))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            parts = package.split(".")
            base = ".".join(parts[:len(parts) - node.level + 1]) if node.level else ""
            module = ".".join(x for x in (base, node.module) if x)
            found.add(module)
            # "from foldfin.model import kernels" imports the sub-module kernels
            found.update(f"{module}.{alias.name}" for alias in node.names)
    return found


def forbidden_imports(modules: set[str], forbidden: tuple[str, ...]) -> list[str]:
    """The imports of ``modules`` that reach a ``forbidden`` module, or a name of a
    :data:`PLAIN_PYTHON` module other than its plain ones."""
    bad = []
    for m in sorted(modules):
        parent, _, name = m.rpartition(".")
        if parent in PLAIN_PYTHON:
            if name not in PLAIN_PYTHON[parent]:
                bad.append(m)
        elif any(m == f or m.startswith(f + ".") for f in forbidden):
            bad.append(m)
    return bad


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


def test_the_spatial_references_import_nothing_compiled():
    folder = Path(foldfin.model.__file__).parent / "spatial"
    for name in SPATIAL_FILES:
        modules = imported_modules(folder / name, "foldfin.model.spatial")
        bad = forbidden_imports(modules, SPATIAL_FORBIDDEN)
        assert not bad, f"spatial/{name} imports the compiled {bad}"
        assert "py_func" not in (folder / name).read_text(), name


def test_the_spatial_check_sees_a_compiled_import(tmp_path):
    f = tmp_path / "bad.py"
    f.write_text("from .kinetics import body_rhs\n"
                 "from foldfin.model.spatial.added_mass import added_mass_matrix\n"
                 "from numba import njit\n")
    modules = imported_modules(f, "foldfin.model.spatial")
    assert "foldfin.model.spatial.kinetics" in modules
    assert forbidden_imports(modules, SPATIAL_FORBIDDEN) == [
        "foldfin.model.spatial.added_mass.added_mass_matrix", "foldfin.model.spatial.kinetics",
        "foldfin.model.spatial.kinetics.body_rhs", "numba", "numba.njit"]
