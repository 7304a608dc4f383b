"""A small on-disk cache for datasets: keyed by every parameter, written atomically.

A cache entry is one ``.npz`` file named by the SHA-256 of the parameters that shaped it
(canonical JSON, so key order does not matter). It is written to a temporary file in the
same folder and then moved into place with :func:`os.replace`, which is atomic: an
interrupted run leaves either the old entry or none, never half a file. New files get
the usual permissions (``0o666`` less the umask), like any file the user creates.

The cache never costs a result:

- an entry that does not load (truncated by a crash of some other tool, say), or that
  its reader rejects (an array missing, the wrong shapes: :func:`load`'s ``parse``),
  counts as a miss; it is rebuilt and overwritten;
- a cache that cannot be written (a read-only folder, a file where the folder should
  be, a full disk) gives a :class:`CacheWarning`, and the run goes on uncached;
- a temporary file that a killed write left behind is removed by a later :func:`save`
  into the same folder once it is :data:`ORPHAN_AGE_S` old.

The folder is ``$BERKELEY_CACHE`` if set, else ``~/.cache/berkeley``.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import time
import warnings
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, overload

import numpy as np

FORMAT_VERSION = 1  # bump when what is stored changes meaning
# A temporary file older than this was left by a write that was killed (a write takes
# well under a second): the next save into the folder removes it.
ORPHAN_AGE_S = 15 * 60

T = TypeVar("T")


class CacheWarning(UserWarning):
    """The cache could not be written; the result was computed and returned all the same."""


def cache_dir() -> Path:
    """The cache folder (created on first write, not here)."""
    return Path(os.environ.get("BERKELEY_CACHE", Path.home() / ".cache" / "berkeley"))


def cache_key(params: dict[str, Any]) -> str:
    """SHA-256 of the parameters as canonical JSON, plus the format version."""
    text = json.dumps({"format": FORMAT_VERSION, **params}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


@overload
def load(
    kind: str, params: dict[str, Any], folder: Path | None = None, *, parse: None = None
) -> dict[str, np.ndarray] | None: ...
@overload
def load(
    kind: str,
    params: dict[str, Any],
    folder: Path | None = None,
    *,
    parse: Callable[[dict[str, np.ndarray]], T],
) -> T | None: ...
def load(
    kind: str,
    params: dict[str, Any],
    folder: Path | None = None,
    *,
    parse: Callable[[dict[str, np.ndarray]], T] | None = None,
) -> dict[str, np.ndarray] | T | None:
    """The entry stored for ``params``, or None if there is no valid one.

    Parameters
    ----------
    kind : str
        What is stored, e.g. ``"experiment"``: the first part of the file's name.
    params : dict
        Every parameter that shaped the entry (its key).
    folder : pathlib.Path or None
        The cache folder; :func:`cache_dir` if None.
    parse : callable or None
        Turns the stored arrays into the caller's object and raises ``ValueError`` (or
        ``KeyError``) on arrays it cannot use; such an entry is a miss.

    Returns
    -------
    dict of str to numpy.ndarray, what ``parse`` returns, or None
        None on a miss.
    """
    path = _path(kind, params, folder)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile):
        return None  # absent, unreadable or not an npz file
    if parse is None:
        return arrays
    try:
        return parse(arrays)
    except (ValueError, KeyError):
        return None


def save(
    kind: str, params: dict[str, Any], arrays: dict[str, np.ndarray], folder: Path | None = None
) -> Path | None:
    """Store ``arrays`` for ``params`` atomically; return the entry's path.

    If the cache cannot be written, warn (:class:`CacheWarning`) and return None.
    """
    path = _path(kind, params, folder)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        _remove_orphans(path.parent)
        _write_atomically(path, arrays)
    except OSError as err:
        warnings.warn(
            f"berkeley: the cache entry {path} could not be written ({err}); the result is "
            "returned but not cached. Set BERKELEY_CACHE to a writable folder to cache it.",
            CacheWarning,
            stacklevel=2,
        )
        return None
    return path


def _write_atomically(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Write to a new temporary file beside ``path``, then move it into place."""
    tmp = path.parent / f".{path.stem}.{os.getpid()}.{secrets.token_hex(4)}.tmp"
    # os.open applies the umask to 0o666, as for any new file (mkstemp would give 0o600)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    fd = os.open(tmp, flags, 0o666)
    try:
        with os.fdopen(fd, "wb") as handle:
            np.savez(handle, allow_pickle=False, **arrays)  # as it is read back
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _remove_orphans(folder: Path) -> None:
    """Delete temporary files of killed writes: older than :data:`ORPHAN_AGE_S`."""
    cutoff = time.time() - ORPHAN_AGE_S
    for tmp in folder.glob(".*.tmp"):
        try:
            if tmp.stat().st_mtime < cutoff:
                tmp.unlink()
        except OSError:  # another process removed it first, or it is not ours to remove
            pass


def _path(kind: str, params: dict[str, Any], folder: Path | None) -> Path:
    return (folder or cache_dir()) / f"{kind}-{cache_key(params)}.npz"
