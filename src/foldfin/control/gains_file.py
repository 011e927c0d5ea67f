"""A gains file (``tuned.toml``): a controller's name and gains, as ``foldfin tune`` writes
them and a course reads them (``[controller] gains_file = "tuned.toml"`` in COURSE.toml,
relative to the course file; docs/control.md, "Tuning and margins"); the depth loop's
(``controller = "depth"``, ``tuned_depth.toml``) a course reads with ``[depth] gains_file``.

Format::

    controller = "heading-pid"  # or "depth": the depth loop's gains

    [gains]
    kp = 0.9                    # units: foldfin.control.controllers.GAIN_UNITS
    kd = 0.4                    # (the depth loop's: foldfin.control.depth.DEPTH_GAIN_UNITS)
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from foldfin.control.controllers import CONTROLLERS, GAIN_UNITS
from foldfin.control.depth import DEPTH_GAIN_UNITS
from foldfin.formats.paths import write_text_atomic
from foldfin.formats.schema import Number, Table, Text, fail, validate
from foldfin.formats.toml import dumps, read_toml

__all__ = ["DEPTH_LOOP", "GAINS_FILE", "course_gains", "read_gains", "write_gains"]

DEPTH_LOOP = "depth"
"""The name a gains file of the depth loop (:mod:`foldfin.control.depth`) gives as its
controller."""

GAINS_FILE = Table({
    "controller": Text(choices=(*CONTROLLERS, DEPTH_LOOP)),
    "gains": Table(extra=Number(low=0.0), what="a table of gain = value"),
}, required=("controller", "gains"))
"""Every key of a gains file, typed."""


def read_gains(path: str | Path, controller: str, where: str, field: str) -> dict[str, float]:
    """The gains of the gains file ``path`` for the controller ``controller``; a missing or
    bad file, or one written for another controller, is refused in one line
    ``where: field: ...`` (``where`` the course file, ``field`` its key)."""
    try:
        document = read_toml(path)
    except (OSError, ValueError) as exc:
        raise fail(where, field, f"cannot read the gains file {path}: {exc}") from None
    doc = validate(GAINS_FILE, document, str(path))
    if doc["controller"] != controller:
        raise fail(where, field, f"{path} holds gains of {doc['controller']}, not of "
                   f"{controller}")
    return dict(doc["gains"])


def course_gains(controller: Mapping[str, Any], where: str, folder: Path | None,
                 section: str = "controller") -> dict[str, float]:
    """The gains of a course's ``[controller]`` table's ``gains_file`` (a path relative to
    ``folder``, the course file's), or none without one; with ``section = "depth"``, of its
    ``[depth]`` table's (a gains file of :data:`DEPTH_LOOP`)."""
    if "gains_file" not in controller:
        return {}
    path = Path(controller["gains_file"])
    if folder is not None and not path.is_absolute():
        path = folder / path
    name = DEPTH_LOOP if section == "depth" else controller["name"]
    return read_gains(path, name, where, f"{section}.gains_file")


def write_gains(path: str | Path, controller: str, gains: Mapping[str, float],
                header: str | None = None) -> Path:
    """Write ``gains`` of ``controller`` (or of the depth loop, :data:`DEPTH_LOOP`) as a gains
    file at ``path`` (atomically); each gain as a repr-exact double, so that a course reading
    it runs bitwise these gains."""
    if controller not in (*CONTROLLERS, DEPTH_LOOP):
        raise ValueError(f"controller: expected one of {', '.join(CONTROLLERS)}, "
                         f"{DEPTH_LOOP}, got {controller!r}")
    table = DEPTH_GAIN_UNITS if controller == DEPTH_LOOP else GAIN_UNITS
    units = ", ".join(f"{k} {table[k]}" for k in gains)
    note = f"units: {units}" if units else None
    text = dumps({"controller": controller, "gains": {k: float(v) for k, v in gains.items()}},
                 header="\n".join(h for h in (header, note) if h) or None)
    return write_text_atomic(path, text)
