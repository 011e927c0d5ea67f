"""Record the bitwise goldens that `tests/simulation/test_goldens.py` holds the code to.

The goldens pin every number foldfin computes for a handful of runs (the paper preset's T2
straight run at 0.75 Hz, a left turn with a servo-held passive fin, the literal preset, every
fin type, and the quick reproduction's runs table) as SHA-256 digests of the exact IEEE-754
bytes of every channel, plus every metric as a hexadecimal float. A refactor must leave them
unchanged.

Regenerate them ONLY when a change is meant to move the numbers (a physics or numerics change,
never a refactor), and say in the commit message which change and why:

    python scripts/record_goldens.py --why "Eq. 13: thrust sign of the lower panel fixed"

The reason is stored in the golden file beside the digests.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "support"))

from golden_cases import GOLDEN_FILE, compute_goldens  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--why", required=True, help="why the numbers are meant to change")
    args = parser.parse_args()
    data = compute_goldens()
    data["why"] = args.why
    GOLDEN_FILE.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    print(f"wrote {GOLDEN_FILE}")


if __name__ == "__main__":
    main()
