"""The compiled kernels, loaded only where they were built from today's C source.

Each kernel is optional: without it the library runs its Python path, with the same
numbers bit for bit (their tests). A kernel whose ``SOURCE_SHA256`` (embedded by the
build, :mod:`berkeley._kernel_build`) is not the digest of its C file as it is now was
built from another source: it is not loaded, and a :class:`KernelWarning` says how to
rebuild it.
"""

from __future__ import annotations

import hashlib
import importlib
import warnings
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parent


class KernelWarning(UserWarning):
    """A compiled kernel was built from another C source: the Python path runs instead."""


def source_digest(path: Path) -> str:
    """The hex SHA-256 of the C file ``path`` (as :func:`_kernel_build.sources_digest`)."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def load(name: str, source: Path | None = None) -> ModuleType | None:
    """The kernel ``berkeley.<name>`` if it is built from its C file as it is now, else None.

    ``source`` is its C file (default: beside the module, ``<name>.c``); where it is
    missing there is nothing to compare with and the kernel is trusted.
    """
    try:
        module = importlib.import_module(f"berkeley.{name}")
    except ImportError:
        return None
    source = ROOT.joinpath(*name.split(".")).with_suffix(".c") if source is None else source
    if source.is_file() and getattr(module, "SOURCE_SHA256", "") != source_digest(source):
        warnings.warn(
            f"berkeley.{name} was built from another {source.name} than today's: the Python "
            "path runs instead (same results, slower); rebuild it with "
            "python scripts/build_kernels.py (or pip install -e .)",
            KernelWarning,
            stacklevel=2,
        )
        return None
    return module
