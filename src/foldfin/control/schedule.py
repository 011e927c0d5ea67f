"""Heading-loop gains scheduled over fin type and stroke frequency (gain scheduling: Fossen,
*Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., Wiley 2021, ch. 15;
the table searched with the model by ``scripts/heading_schedule.py``, docs/control.md,
"The heading loop across the range").

:data:`GAIN_TABLE` holds ``kp`` (1/rad), ``ki`` (1/(rad s)) and ``kd`` (s/rad) of
:class:`foldfin.control.controllers.HeadingPID` with ``filter = "stroke-mean"`` for each fin
at a few stroke frequencies (Hz); :func:`scheduled_gains` interpolates linearly in frequency
between them and holds the end values outside; :data:`RATE_TABLE` holds the near gain
``kp`` (1/s) and the prediction time ``kd`` (s) of the rate law (``controller.law =
"rate"``, :mod:`foldfin.control.rate_law`). A course chooses them with
``controller.schedule = "auto"`` (:func:`scheduled_controller`); its own
``[controller.gains]`` win.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from foldfin.config.params import Config
from foldfin.formats.schema import fail

__all__ = ["GAIN_TABLE", "RATE_TABLE", "SCHEDULED", "SCHEDULES", "scheduled_controller",
           "scheduled_gains"]

SCHEDULES = ("none", "auto")
"""A course's ``controller.schedule``: its gains only (``"none"``), or the scheduled gains of
its fin and frequency under its own (``"auto"``, heading-pid only)."""

SCHEDULED = ("kp", "ki", "kd")
"""The gains the table schedules (units in :data:`foldfin.control.controllers.GAIN_UNITS`)."""

GAIN_TABLE: dict[str, tuple[tuple[float, float, float, float], ...]] = {
    # fin: (frequency Hz, kp 1/rad, ki 1/(rad s), kd s/rad), by increasing frequency
    "T1": ((0.5, 0.45, 0.0, 0.1), (0.75, 0.45, 0.0, 0.0), (1.25, 0.55, 0.0, 0.2)),
    "T2": ((0.5, 0.45, 0.0, 0.1), (0.75, 0.3, 0.0, 0.0), (1.25, 0.45, 0.0, 0.1)),
    "T3": ((0.5, 0.45, 0.0, 0.1), (0.75, 0.3, 0.0, 0.0), (1.25, 0.45, 0.0, 0.1)),
    "T4": ((0.5, 0.5, 0.0, 0.2), (0.75, 0.3, 0.0, 0.2), (1.25, 0.35, 0.0, 0.0)),
}
"""Fin -> rows (frequency Hz, kp, ki, kd) by increasing frequency."""

RATE_TABLE: dict[str, tuple[tuple[float, float, float, float], ...]] = {
    # fin: (frequency Hz, kp 1/s, ki (unused), kd s), by increasing frequency
    "T1": ((0.5, 0.15, 0.0, 1.0), (0.75, 0.2, 0.0, 0.4), (1.25, 0.35, 0.0, 0.4)),
    "T2": ((0.5, 0.2, 0.0, 0.6), (0.75, 0.2, 0.0, 0.367), (1.25, 0.3, 0.0, 0.4)),
    "T3": ((0.5, 0.25, 0.0, 0.5), (0.75, 0.2, 0.0, 0.367), (1.25, 0.35, 0.0, 0.4)),
    "T4": ((0.5, 0.2, 0.0, 0.6), (0.75, 0.4, 0.0, 1.0), (1.25, 0.4, 0.0, 0.4)),
}
"""The rate law's rows, as :data:`GAIN_TABLE`'s: fin -> (frequency Hz, near gain kp 1/s,
ki unused, prediction time kd s)."""


def scheduled_gains(fin: str, frequency: float, law: str = "pid") -> dict[str, float]:
    """The scheduled ``kp``, ``ki``, ``kd`` of ``fin`` at the stroke ``frequency`` (Hz) for
    the heading ``law`` (:data:`GAIN_TABLE` for ``"pid"``, :data:`RATE_TABLE` for
    ``"rate"``): linear in frequency between the table's rows, the end row's beyond them.
    ValueError naming the fin when the table has none."""
    table = RATE_TABLE if law == "rate" else GAIN_TABLE
    if fin not in table:
        raise ValueError(f"controller.schedule: no scheduled gains for fin {fin!r}; the table "
                         f"has {', '.join(table)}")
    rows = table[fin]
    if frequency <= rows[0][0]:
        return dict(zip(SCHEDULED, rows[0][1:]))
    for low, high in zip(rows, rows[1:]):
        if frequency <= high[0]:
            w = (frequency - low[0]) / (high[0] - low[0])
            return {k: a + w * (b - a) for k, a, b in zip(SCHEDULED, low[1:], high[1:])}
    return dict(zip(SCHEDULED, rows[-1][1:]))


def scheduled_controller(controller: Mapping[str, Any], fin: str, config: Config,
                         where: str) -> dict[str, Any]:
    """A course's ``[controller]`` table (parsed) as the controller is made from it: as given
    with ``schedule = "none"`` (the default); with ``"auto"``, its ``gains`` over the
    scheduled gains of ``fin`` for its ``law`` at ``config.drive.frequency`` (Hz), and,
    where it gives none, the timing the table was searched with: ``apply = "stroke"`` and
    ``control_period`` the stroke period (s), one decision per stroke. A one-line ValueError
    ``where: controller.schedule: ...`` for a controller other than heading-pid or a fin
    without scheduled gains."""
    table = dict(controller)
    if table.get("schedule", "none") == "none":
        return table
    if table["name"] != "heading-pid":
        raise fail(where, "controller.schedule", f"\"auto\" schedules the heading-pid loop's "
                   f"gains, not {table['name']}'s")
    try:
        scheduled = scheduled_gains(fin, config.drive.frequency, table.get("law", "pid"))
    except ValueError as exc:
        raise fail(where, "controller.schedule", str(exc).split(": ", 1)[1]) from None
    table["gains"] = {**scheduled, **table.get("gains", {})}
    table.setdefault("apply", "stroke")
    table.setdefault("control_period", config.drive.period)
    return table
