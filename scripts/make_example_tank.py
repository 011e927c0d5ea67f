"""Write the example tank dataset shipped in src/foldfin/data/example_tank/.

Synthetic experiments from the simulator with a known parameter set that differs from the
presets (foldfin.identification.synthetic.TRUTH), with realistic sensor defects: encoder
quantisation (2024 pulses/rev), an unknown logger offset, IMU noise and bias, a 30 fps camera
with pixel noise and an LED, noisy bench and drop tests. Seeded: rerunning it rewrites the
same files (tests/identification/test_example_tank.py checks that).

Usage: python scripts/make_example_tank.py [--out DIR] [--seed N]
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

from foldfin.identification.synthetic import make_example_tank

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "src" / "foldfin" / "data" / "example_tank"
SEED = 2024


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--seed", type=int, default=SEED)
    args = parser.parse_args()
    if args.out.exists():
        shutil.rmtree(args.out)
    fit = make_example_tank(args.out, seed=args.seed)
    files = sorted(p for p in args.out.rglob("*") if p.is_file())
    size = sum(p.stat().st_size for p in files)
    print(f"wrote {len(files)} files, {size / 1024:.0f} KiB, into {args.out}; run: "
          f"foldfin identify {fit}")


if __name__ == "__main__":
    main()
