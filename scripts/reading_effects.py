"""Measure the effect of each reading of the paper (docs/model.md) on the literal preset.

Prints a Markdown table: for each option value, the straight speed at 0.75 Hz (T2) and the
turning radius at 0.75 Hz in turn-left mode, next to the literal preset's.

Usage: python scripts/reading_effects.py
"""

from __future__ import annotations

from foldfin import analyse, simulate
from foldfin.config.presets import literal

READINGS = [
    ("literal preset", {}),
    ("Eq. 17 sign: printed", {"options.modulation_sign": "printed"}),
    ("Eq. 17 error: cycle-average", {"options.modulation_error": "cycle-average"}),
    ("Eq. 12 drag: printed", {"options.body_drag": "printed"}),
    ("soft side: power-trailing", {"options.soft_side": "power-trailing"}),
    ("passive fin: locked", {"options.passive_fin": "locked"}),
    ("passive fin: servo (default gains)", {"options.passive_fin": "servo"}),
    ("hinge stops: spring-damper (10 deg)", {"options.hinge_stops": "spring-damper"}),
    ("inertia: Table II via A8", {"options.inertia": "table"}),
    ("coupling: full multibody", {"options.coupling": "full"}),
    ("b_M = 0", {"actuator.damping": 0.0}),
    ("joint rest angle 0.2 rad", {"joint.rest_angle": 0.2}),
]


def measure(over):
    config = literal("T2").with_overrides(over)
    straight = analyse(simulate(config))
    turning = analyse(simulate(config.with_overrides({"drive.mode": "turn-left"})))
    return straight, turning


def fmt(value, status):
    if status != "ok" or value is None:
        return f"({status})"
    return f"{value:.4f}"


def main():
    print("| reading | straight speed at 0.75 Hz (m/s) | turning radius at 0.75 Hz (m) |")
    print("|---|---|---|")
    for name, over in READINGS:
        s, t = measure(over)
        print(f"| {name} | {fmt(s.mean_speed_m_s, s.status)} | "
              f"{fmt(t.turning_radius_m, t.status)} |", flush=True)


if __name__ == "__main__":
    main()
