"""Figures to bytes and files: the one place that selects matplotlib's Agg backend, a
figure's PNG bytes, and a figure saved atomically.

Both outputs are reproducible: the PNG leaves out matplotlib's ``Software`` text (its
version), the SVG its date, and SVG ids come from a fixed salt, so the same figure drawn
twice gives the same bytes.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

from foldfin.formats.paths import atomic_path

__all__ = ["png_bytes", "pyplot", "save_figure"]

_METADATA = {"png": {"Software": None}, "svg": {"Date": None}}
"""What each format leaves out so that its bytes do not depend on the version or the day."""


def pyplot() -> ModuleType:
    """``matplotlib.pyplot`` on the Agg backend (figures render without a display); matplotlib
    is imported when first asked for."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def png_bytes(fig: Any, dpi: float) -> bytes:
    """The PNG of ``fig`` at ``dpi`` dots per inch, cropped to what is drawn
    (``bbox_inches="tight"``), without metadata; the figure is closed."""
    plt = pyplot()
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight",
                    metadata=_METADATA["png"])
    finally:
        plt.close(fig)
    return buf.getvalue()


def save_figure(fig: Any, paths: Path | Sequence[Path], dpi: float) -> list[Path]:
    """Write ``fig`` to each of ``paths`` (``.png`` at ``dpi`` dots per inch, or ``.svg``)
    atomically: each file appears whole once all are written; if writing raises, none is
    written and no partial file is left. Never through a symbolic link. The figure is
    closed. Returns the paths."""
    plt = pyplot()
    paths = [Path(paths)] if isinstance(paths, (str, Path)) else [Path(p) for p in paths]
    for path in paths:
        if path.suffix not in (".png", ".svg"):
            raise ValueError(f"save_figure: path: expected a .png or .svg file, got {path}")
    try:
        with plt.rc_context({"svg.hashsalt": "foldfin"}), contextlib.ExitStack() as stack:
            for path in paths:
                tmp = stack.enter_context(atomic_path(path))
                fmt = path.suffix[1:]
                resolution = {"dpi": dpi} if fmt == "png" else {}
                fig.savefig(tmp, format=fmt, metadata=_METADATA[fmt], **resolution)
    finally:
        plt.close(fig)
    return paths
