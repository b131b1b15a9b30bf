"""Atomic file writes (temp file, fsync, rename, fsync of the directory): all or nothing."""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from pathlib import Path


def write_bytes_atomic(path: Path, data: bytes, like: os.stat_result | None = None) -> None:
    """Replace `path` with `data` so that a crash or power loss leaves the old or the new file.

    With `like` (a stat of the file being replaced), the new file gets its mode, owner and
    group before it takes the old one's place; a PermissionError (an owner this process may
    not give away) leaves the old file untouched.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            if like is not None:
                _take_owner_and_mode(handle.fileno(), like)
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temp)
        raise
    directory = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(directory)
    finally:
        os.close(directory)


def _take_owner_and_mode(fd: int, like: os.stat_result) -> None:
    now = os.fstat(fd)
    if (now.st_uid, now.st_gid) != (like.st_uid, like.st_gid):
        os.fchown(fd, like.st_uid, like.st_gid)
    os.fchmod(fd, stat.S_IMODE(like.st_mode))


def write_text_atomic(path: Path, text: str) -> None:
    """`write_bytes_atomic` for UTF-8 text."""
    write_bytes_atomic(path, text.encode("utf-8"))


def rewrite_text_in_place(path: Path, text: str) -> None:
    """Replace an existing file's text atomically, keeping its mode, owner and group.

    A symlink is followed: its target gets the new text and the link stays.
    """
    target = path.resolve()
    write_bytes_atomic(target, text.encode("utf-8"), like=target.stat())
