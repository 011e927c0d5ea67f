"""The layers of foldfin point one way (rules in ``tests/support/layers.py``, diagram in
``docs/architecture.md``), and the checker itself catches each kind of defect."""

from pathlib import Path

import pytest
from layers import LAYERS, violations

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"


def test_foldfin_keeps_every_import_rule():
    problems = violations(SRC)
    assert not problems, "\n".join(problems)


def test_every_unit_has_a_layer_and_a_line_in_the_architecture_doc():
    doc = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    units = {p.stem if p.is_file() else p.name for p in (SRC / "foldfin").iterdir()
             if (p.suffix == ".py" or (p.is_dir() and (p / "__init__.py").exists()))
             and p.name != "__init__.py"}
    assert units <= set(LAYERS), units - set(LAYERS)
    missing = [u for u in units if f"`{u}" not in doc]
    assert not missing, f"docs/architecture.md does not describe {missing}"


def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = tmp_path / "pkg" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    for folder in {p.parent for p in (tmp_path / "pkg").rglob("*.py")} | {tmp_path / "pkg"}:
        (folder / "__init__.py").touch()
    return tmp_path


LAYERS_OF_TOY = {"low": 0, "mid": 1, "mid_b": 1, "cli": 2}


@pytest.mark.parametrize(("files", "rule"), [
    # a lower layer importing a higher one
    ({"low/a.py": "from pkg.mid.b import f\n", "mid/b.py": "def f(): pass\n"}, "upward"),
    # two sibling packages of one layer
    ({"mid/b.py": "from pkg.mid_b.c import g\n", "mid_b/c.py": "def g(): pass\n"},
     "sibling"),
    # a private name taken from another module
    ({"mid/b.py": "from pkg.low.a import _helper\n", "low/a.py": "def _helper(): pass\n"},
     "private"),
    # a cycle hidden in a function-level import (cli may import lazily)
    ({"cli/x.py": "from pkg.cli.y import h\ndef f(): pass\n",
      "cli/y.py": "def h():\n    from pkg.cli.x import f\n"}, "cycle"),
    # a function-level import outside the cli
    ({"mid/b.py": "def f():\n    from pkg.low.a import g\n", "low/a.py": "def g(): pass\n"},
     "lazy"),
    # a sub-package nobody gave a layer
    ({"new/d.py": "x = 1\n"}, "layer"),
    # an upward import for type checkers only, and one in a method: statements nested in
    # statements count as the module's own
    ({"low/a.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                  "    from pkg.mid.b import f\n", "mid/b.py": "def f(): pass\n"}, "upward"),
    ({"mid/b.py": "class C:\n    def f(self):\n        try:\n"
                  "            from pkg.low.a import g\n        finally:\n            pass\n",
      "low/a.py": "def g(): pass\n"}, "lazy"),
])
def test_the_checker_catches_each_defect(tmp_path, files, rule):
    root = _package(tmp_path, files)
    problems = violations(root, LAYERS_OF_TOY, package="pkg")
    assert any(f": {rule}" in p or p.startswith(f"{rule}:") for p in problems), problems


def test_the_checker_passes_a_clean_toy(tmp_path):
    root = _package(tmp_path, {"low/a.py": "def g(): pass\n",
                               "mid/b.py": "from pkg.low.a import g\n",
                               "cli/x.py": "def f():\n    from pkg.mid.b import g\n"})
    assert violations(root, LAYERS_OF_TOY, package="pkg") == []
