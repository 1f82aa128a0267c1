"""The folder where railvib keeps what it computed for later runs, and how files get there.

Two kinds of results are kept, each only where recomputing it gives the same numbers bit for
bit: the nodes of the moving loads' k_G tables (:mod:`railvib.ground.table_cache`) and the
critical speeds of track-ground systems (:mod:`railvib.track.critical_speed`). Every file is
named by a key hashing all its content depends on, so a file is either the right one or
not used.

Where: ``$RAILVIB_CACHE_DIR``, else ``$XDG_CACHE_HOME/railvib``, else ``~/.cache/railvib``;
``RAILVIB_CACHE_DIR=off`` (or empty) disables the cache.

How a file is written (:func:`write_atomically`): under a temporary name unique to its writer
in the same folder, then renamed over the final name (``os.replace``, atomic within one
file system). Concurrent writers (the processes of a study, the threads of one process,
processes of the same id on other hosts sharing the folder) never make a reader see half a
file; the last writer's file wins.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path
from typing import IO, Callable, Optional


def directory() -> Optional[Path]:
    """The cache folder, or None if disabled (``RAILVIB_CACHE_DIR=off`` or empty)."""
    value = os.environ.get("RAILVIB_CACHE_DIR")
    if value is not None:
        return None if value.strip().lower() in ("", "off", "0", "none") else Path(value).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "railvib"


def key(*parts: str) -> str:
    """A file key: the SHA-256 of the parts (one a line), 24 hex digits."""
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:24]


def write_atomically(path: Path, write: Callable[[IO[bytes]], None]) -> None:
    """Create or replace ``path`` with what ``write(stream)`` writes, atomically (module text).
    The folder is made if missing; OSError if it cannot be written (nothing is left behind)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as stream:
            write(stream)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
