"""The golden runs of `tests/simulation/test_goldens.py` and how their numbers are fingerprinted.

Each run's fingerprint is exact: the SHA-256 of the float64 bytes of every channel (so a
change in the last bit of any sample of any channel shows, and names the channel), and every
metric as ``float.hex``. The quick reproduction's runs table is fingerprinted column by
column, wall times left out (they measure the machine, not the model).
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np

GOLDEN_FILE = Path(__file__).resolve().parents[1] / "goldens" / "goldens.json"

CASES: dict[str, tuple[str, str, dict]] = {
    # name: (preset, fin, overrides)
    "paper_T2_straight_0.75Hz": ("paper", "T2", {}),
    "paper_T2_turn-left_servo": ("paper", "T2", {"drive.mode": "turn-left",
                                                 "options.passive_fin": "servo"}),
    "literal_T2_straight": ("literal", "T2", {}),
    "paper_T1_straight": ("paper", "T1", {}),
    "paper_T3_straight": ("paper", "T3", {}),
    "paper_T4_straight": ("paper", "T4", {}),
}


def _digest(values: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(values, dtype=np.float64).tobytes()).hexdigest()


def _hex(value) -> str | None:
    if value is None:
        return None
    if isinstance(value, (bool, str)) or not isinstance(value, (int, float)):
        return str(value)
    value = float(value)
    return value.hex() if math.isfinite(value) or math.isinf(value) else "nan"


def run_case(name: str, progress=False) -> dict:
    """Fingerprint of golden run ``name``: channel digests, metric hex floats, status."""
    from foldfin import analyse, get_config, simulate

    preset, fin, overrides = CASES[name]
    config = get_config(preset, fin).with_overrides(overrides)
    result = simulate(config, progress=progress)
    channels = {"time": _digest(result.time)}
    channels.update({ch: _digest(result[ch]) for ch in result.names})
    metrics = {k: _hex(v) for k, v in analyse(result).to_dict().items() if k != "message"}
    return {"status": result.status, "n_samples": int(result.time.size), "channels": channels,
            "metrics": metrics}


def quick_runs_table(store_dir: Path | None = None) -> dict:
    """Fingerprint of the runs table of ``foldfin reproduce --quick`` (one worker); with
    ``store_dir``, of the study resumed from the runs stored there (as ``reproduce`` keeps them
    in its ``out/store``)."""
    from foldfin import QUICK, run_study

    runs = run_study(QUICK, "paper", workers=1, store_dir=store_dir).runs
    out = {}
    for column in runs.columns:
        if column == "wall_s":
            continue
        values = runs[column]
        if values.dtype.kind == "f":
            out[column] = _digest(values.to_numpy())
        else:
            out[column] = [str(v) for v in values.tolist()]
    return out


def compute_goldens() -> dict:
    return {"runs": {name: run_case(name) for name in CASES},
            "reproduce_quick_runs": quick_runs_table()}
