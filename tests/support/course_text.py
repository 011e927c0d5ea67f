"""A COURSE.toml's text with the planned path's turns given instead of measured: the arcs'
radius a number in place of ``"auto"`` (a 30 s turning run) and no arc feedforward (a turn
curve of eight 30 s runs), for the tests whose property is not the turns (the waypoints'
forms, the depth task's JSON round trip): seconds less on the six-DOF robot."""

from __future__ import annotations

TURN_RADIUS_M = 0.5
"""m: about the ``"auto"`` radius of T2 at 0.75 Hz (1.5 x its ~0.33 m minimum)."""


def given_turns(text: str) -> str:
    """``text`` (a COURSE.toml with ``turn_radius_m = "auto"`` and ``preview_m`` in its
    ``[guidance]``) with the radius :data:`TURN_RADIUS_M` and ``feedforward = false``;
    ValueError if either line is missing."""
    auto, preview = 'turn_radius_m = "auto"', "preview_m = "
    if text.count(auto) != 1 or text.count(preview) != 1:
        raise ValueError(f"course text: expected one {auto!r} and one {preview!r} line")
    text = text.replace(auto, f"turn_radius_m = {TURN_RADIUS_M!r}")
    return text.replace(preview, "feedforward = false\n" + preview)
