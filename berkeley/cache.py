"""A small on-disk cache for datasets: keyed by every parameter, written atomically.

A cache entry is one ``.npz`` file named by the SHA-256 of the parameters that shaped it
(canonical JSON, so key order does not matter). It is written to a temporary file in the
same folder and then moved into place with :func:`os.replace`, which is atomic: an
interrupted run leaves either the old entry or none, never half a file. A file that does
not load (truncated by a crash of some other tool, say) counts as a miss and is rebuilt.

The folder is ``$BERKELEY_CACHE`` if set, else ``~/.cache/berkeley``.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

FORMAT_VERSION = 1  # bump when what is stored changes meaning


def cache_dir() -> Path:
    """The cache folder (created on first write, not here)."""
    return Path(os.environ.get("BERKELEY_CACHE", Path.home() / ".cache" / "berkeley"))


def cache_key(params: dict[str, Any]) -> str:
    """SHA-256 of the parameters as canonical JSON, plus the format version."""
    text = json.dumps({"format": FORMAT_VERSION, **params}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def load(
    kind: str, params: dict[str, Any], folder: Path | None = None
) -> dict[str, np.ndarray] | None:
    """The arrays stored for ``params``, or None if there is no valid entry."""
    path = _path(kind, params, folder)
    if not path.exists():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            return {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile):
        return None


def save(
    kind: str, params: dict[str, Any], arrays: dict[str, np.ndarray], folder: Path | None = None
) -> Path:
    """Store ``arrays`` for ``params`` atomically; return the entry's path."""
    path = _path(kind, params, folder)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            np.savez(handle, **arrays)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _path(kind: str, params: dict[str, Any], folder: Path | None) -> Path:
    return (folder or cache_dir()) / f"{kind}-{cache_key(params)}.npz"
