"""A gains file (``tuned.toml``): a controller's name and gains, as ``foldfin tune`` writes
them and a course reads them (``[controller] gains_file = "tuned.toml"`` in COURSE.toml,
relative to the course file; docs/control.md, "Tuning and margins").

Format::

    controller = "heading-pid"

    [gains]
    kp = 0.9                    # units: foldfin.control.controllers.GAIN_UNITS
    kd = 0.4
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from foldfin.control.controllers import CONTROLLERS, GAIN_UNITS
from foldfin.formats.paths import write_text_atomic
from foldfin.formats.schema import Number, Table, Text, fail, validate
from foldfin.formats.toml import dumps, read_toml

__all__ = ["GAINS_FILE", "course_gains", "read_gains", "write_gains"]

GAINS_FILE = Table({
    "controller": Text(choices=tuple(CONTROLLERS)),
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


def course_gains(controller: Mapping[str, Any], where: str, folder: Path | None
                 ) -> dict[str, float]:
    """The gains of a course's ``[controller]`` table's ``gains_file`` (a path relative to
    ``folder``, the course file's), or none without one."""
    if "gains_file" not in controller:
        return {}
    path = Path(controller["gains_file"])
    if folder is not None and not path.is_absolute():
        path = folder / path
    return read_gains(path, controller["name"], where, "controller.gains_file")


def write_gains(path: str | Path, controller: str, gains: Mapping[str, float],
                header: str | None = None) -> Path:
    """Write ``gains`` of ``controller`` as a gains file at ``path`` (atomically); each gain
    as a repr-exact double, so that a course reading it runs bitwise these gains."""
    if controller not in CONTROLLERS:
        raise ValueError(f"controller: expected one of {', '.join(CONTROLLERS)}, got "
                         f"{controller!r}")
    units = ", ".join(f"{k} {GAIN_UNITS[k]}" for k in gains)
    note = f"units: {units}" if units else None
    text = dumps({"controller": controller, "gains": {k: float(v) for k, v in gains.items()}},
                 header="\n".join(h for h in (header, note) if h) or None)
    return write_text_atomic(path, text)
