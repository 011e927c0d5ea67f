"""Derive the equations of motion symbolically and write the generated modules:
src/foldfin/model/_generated_eom.py (the planar fins) and
src/foldfin/model/spatial/generated_fins.py (the fins in six degrees of freedom).

Usage: python scripts/derive_eom.py [planar|spatial]   (needs sympy: pip install -e ".[derive]")
"""

import pathlib
import sys
import time

from foldfin.model import derivation
from foldfin.model.spatial import derivation as spatial_derivation

TARGETS = {"planar": ("_generated_eom.py", derivation.generate_module),
           "spatial": ("spatial/generated_fins.py", spatial_derivation.generate_module)}

if __name__ == "__main__":
    root = pathlib.Path(__file__).resolve().parents[1] / "src" / "foldfin" / "model"
    for name in sys.argv[1:] or list(TARGETS):
        start = time.perf_counter()
        path, generate = TARGETS[name]
        target = root / path
        target.write_text(generate())
        print(f"wrote {target} in {time.perf_counter() - start:.1f} s")
