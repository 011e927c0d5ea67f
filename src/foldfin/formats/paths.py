"""Where foldfin may write and what it may read: the one owner of output folders and inputs.

Outputs. :func:`output_folder` accepts as ``--out`` a folder that is missing, empty, or a
foldfin output folder (it holds the marker file :data:`MARKER`, written with the first output
and naming the command); it refuses any other non-empty folder, a path that is not a folder,
and a folder holding a symbolic link (foldfin never writes through a link out of its
folder). :func:`claim_output_folder` creates the folder and writes the marker.
:func:`write_bytes_atomic` and :func:`write_text_atomic` write a file through a temporary file
in the same folder, fsync and :func:`os.replace`, so that an interrupted write leaves the old
file or none, never a partial one; they refuse a path that is a symbolic link.

Inputs. :func:`regular_input` refuses, with one line naming the path, a missing file, a
directory, a device, a FIFO or a socket, before anything opens it (a FIFO opened for reading
would block), and returns the path. A message never echoes the content of the file.

Names. :func:`file_name` is the one check of a name that becomes a file name in an output
folder (a record's experiment, a design's stem): one path component, so that no name writes
outside the folder.

Every refusal is a :class:`PathError` (a ValueError) with a one-line message.

Layer 0: imports nothing from foldfin.
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["MARKER", "MAX_NAME_BYTES", "NAME_ROOM", "PathError", "atomic_path",
           "claim_output_folder", "default_file_mode", "file_name", "output_folder",
           "regular_input", "write_bytes_atomic", "write_text_atomic"]

MARKER = ".foldfin-output"
"""File name of the marker of a foldfin output folder (it names the command that wrote it)."""

MAX_NAME_BYTES = 255
"""The longest file name a file system holds, bytes (of UTF-8): :func:`file_name`'s bound, less
the room its caller keeps for what it appends."""
NAME_ROOM = 32
"""Bytes a name given by a user leaves for what a writer appends to it (the longest:
``_load_deflection.parquet``, 24)."""


class PathError(ValueError):
    """A path foldfin refuses to write or read; the message is one line naming the path."""


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a pipe (FIFO)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    return "not a regular file"


def _is_own(name: str, own: tuple[str, ...]) -> bool:
    return any(name.startswith(o) for o in own)


def _odd_entry(folder: Path, own: tuple[str, ...]) -> tuple[Path, str] | None:
    """The first entry inside ``folder`` (recursively, links not followed) that is neither a
    folder nor a regular file (a symbolic link, a pipe, a device, a socket) and what it is;
    the top-level entries in ``own`` left out."""
    for root, dirs, files in os.walk(folder, followlinks=False):
        top = Path(root) == folder
        for name in sorted(dirs + files):
            if top and _is_own(name, own):
                continue
            mode = os.lstat(os.path.join(root, name)).st_mode
            if not (stat.S_ISDIR(mode) or stat.S_ISREG(mode)):
                return Path(root) / name, _kind(mode)
        if top:
            dirs[:] = [d for d in dirs if not _is_own(d, own)]
    return None


def output_folder(path: str | Path, *, option: str = "--out", own: tuple[str, ...] = ()) -> Path:
    """Check that foldfin may write into the folder ``path``; return it (nothing is written).

    Accepted: a missing folder, an empty one, or one holding :data:`MARKER`. Refused
    (PathError): a path that exists and is not a folder, a non-empty folder without the
    marker (files foldfin did not write), a folder that holds a symbolic link, a pipe, a
    device or a socket (anywhere in its tree).

    ``own``: top-level names (prefixes) that the calling command recognises and checks
    itself (the sweep's store ``sweep.sqlite`` and its journal files): one of them marks the
    folder as a foldfin output (one written before the marker existed), and they are left
    out of the search for links, the command's own check answering for them.
    """
    path = Path(path)
    if not os.path.lexists(path):
        return path
    if not path.is_dir():
        raise PathError(f"{option}: {path} exists and is not a directory")
    entries = [p.name for p in path.iterdir()]
    ours = (path / MARKER).is_file() or any(_is_own(n, own) for n in entries)
    if entries and not ours:
        raise PathError(f"{option}: {path} is a non-empty folder that is not a foldfin output "
                        f"(no {MARKER}); give a new or empty folder")
    odd = _odd_entry(path, own)
    if odd is not None and odd[1] == "a symbolic link":
        raise PathError(f"{option}: {odd[0]} is a symbolic link; foldfin does not write "
                        "through links (remove it or give another folder)")
    if odd is not None:
        raise PathError(f"{option}: {odd[0]} is {odd[1]}, not a file foldfin wrote (remove "
                        "it or give another folder)")
    return path


def claim_output_folder(path: str | Path, command: str, *, option: str = "--out",
                        own: tuple[str, ...] = ()) -> Path:
    """Check ``path`` with :func:`output_folder`, create it and write its marker naming
    ``command``; return it."""
    path = output_folder(path, option=option, own=own)
    path.mkdir(parents=True, exist_ok=True)
    marker = path / MARKER
    if not marker.exists():
        write_text_atomic(marker, f"foldfin output folder written by: foldfin {command}\n")
    return path


def _check_target(path: Path) -> None:
    if path.is_symlink():
        raise PathError(f"{path}: is a symbolic link; foldfin does not write through links")
    if path.exists() and not path.is_file():
        raise PathError(f"{path}: exists and is {_kind(path.stat().st_mode)}")


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in its folder, fsync and rename.

    A symbolic link at ``path`` or a path that exists and is not a regular file is refused
    (PathError); an interrupted write leaves the previous file (or none) and no temporary.
    """
    path = Path(path)
    with atomic_path(path) as tmp, open(tmp, "wb") as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())
    return path


def default_file_mode() -> int:
    """The permissions a plain ``open(path, "w")`` would give a new file: ``0o666`` less the
    process's umask (``tempfile.mkstemp`` makes ``0o600``, which would keep every output from
    the user's group)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path next to ``path`` for a library that writes a file itself (netCDF, an
    animation): renamed onto ``path`` when the block ends, removed if it raises. A symbolic
    link or a non-regular file at ``path`` is refused (PathError)."""
    path = Path(path)
    _check_target(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    try:
        os.fchmod(fd, default_file_mode())
    finally:
        os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def write_text_atomic(path: str | Path, text: str, *, encoding: str = "utf-8") -> Path:
    """:func:`write_bytes_atomic` of ``text`` encoded (UTF-8 by default)."""
    return write_bytes_atomic(path, text.encode(encoding))


def regular_input(path: str | Path, kind: str = "file") -> Path:
    """``path`` if it is a regular file (a link to one is followed); else PathError naming it
    and what it is: missing, a directory, a device, a pipe, a socket. ``kind`` names the
    file in the message ("data file", "sidecar", ...). Nothing is opened, so a FIFO cannot
    block."""
    path = Path(path)
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise PathError(f"{path}: {kind} not found") from None
    except OSError as exc:
        raise PathError(f"{path}: cannot read the {kind}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(mode):
        raise PathError(f"{path}: the {kind} is {_kind(mode)}, not a regular file")
    return path


def file_name(name: str, what: str, *, room: int = NAME_ROOM) -> str:
    """``name`` if it can be a file name inside an output folder, with ``room`` bytes left for
    what its writer appends: not empty, not ``.`` or ``..``, no ``/`` or ``\\`` (a path on any
    system), no NUL or other control character, no leading or trailing space, at most
    :data:`MAX_NAME_BYTES` less ``room`` bytes of UTF-8; else PathError naming ``what`` (the
    field it came from) and the name."""
    bad = None
    most = MAX_NAME_BYTES - room
    if not isinstance(name, str) or not name.strip():
        bad = "an empty name"
    elif name in (".", ".."):
        bad = "a folder, not a name"
    elif "/" in name or "\\" in name:
        bad = "a path, not one name"
    elif any(ord(c) < 32 or ord(c) == 127 for c in name):
        bad = "a control character"
    elif name != name.strip():
        bad = "a leading or trailing space"
    elif len(name.encode("utf-8")) > most:
        bad = f"{len(name.encode('utf-8'))} bytes, at most {most}"
    if bad is not None:
        shown_name = name if len(name) <= 60 else name[:57] + "..."
        raise PathError(f"{what}: expected one file name (no '/', '..' or control "
                        f"characters), got {shown_name!r} ({bad})")
    return name
