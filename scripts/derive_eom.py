"""Derive the equations of motion symbolically and write src/foldfin/model/_generated_eom.py.

Usage: python scripts/derive_eom.py   (needs sympy: pip install -e ".[derive]")
"""

import pathlib
import time

from foldfin.model.derivation import generate_module

if __name__ == "__main__":
    start = time.perf_counter()
    root = pathlib.Path(__file__).resolve().parents[1]
    target = root / "src" / "foldfin" / "model" / "_generated_eom.py"
    target.write_text(generate_module())
    print(f"wrote {target} in {time.perf_counter() - start:.1f} s")
