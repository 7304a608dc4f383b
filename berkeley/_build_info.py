"""What this install of berkeley is: its version, its compiled kernels, its sandbox.

``pip install`` builds the compiled kernels where it finds a C compiler and the Python
headers, and goes on without them where it does not (optional extensions), silently
unless run with ``-v``. :func:`kernels` says which ones this Python loads;
``berkeley info`` prints it with the versions and whether the grader's bubblewrap
sandbox runs here, and the report of ``berkeley reproduce`` records it
(``results.json``, ``"kernels"``).
"""

from __future__ import annotations

import importlib
import importlib.metadata
import platform
import re
import sys

from berkeley import __version__

# Every compiled kernel, with the Python path it stands in for (same results, bit for
# bit; slower). The names are the extensions of pyproject.toml (tests/test_packaging.py).
KERNELS: dict[str, str] = {
    "berkeley._chimerge_kernel": "ChiMerge's merges (berkeley._chimerge_engine)",
    "berkeley._features_kernel": "the label image's feature sums (berkeley.features)",
    "berkeley.cameras._pinhole_kernel": "the pinhole camera's frames",
    "berkeley.cameras._panorama_kernel": "the panorama camera's frames",
}


def kernels() -> dict[str, bool]:
    """Return, for each compiled kernel of :data:`KERNELS`, whether this Python loads it.

    Examples
    --------
    >>> sorted(kernels()) == sorted(KERNELS)
    True
    """
    return {name: _loads(name) for name in KERNELS}


def _loads(module: str) -> bool:
    try:
        importlib.import_module(module)
    except ImportError:
        return False
    return True


def dependency_versions() -> dict[str, str]:
    """Return the installed version of each runtime dependency berkeley declares.

    Read from the installed package's metadata; empty where berkeley runs from a
    checkout that was never installed. A missing dependency reads ``"missing"``.
    """
    try:
        required = importlib.metadata.requires("berkeley") or []
    except importlib.metadata.PackageNotFoundError:
        return {}
    names = [
        re.split(r"[^A-Za-z0-9._-]", r, maxsplit=1)[0] for r in required if "extra ==" not in r
    ]
    return {name: _version(name) for name in names}


def _version(distribution: str) -> str:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return "missing"


def info_lines() -> list[str]:
    """The lines ``berkeley info`` prints: versions, kernels, sandbox."""
    import berkeley
    from berkeley.grading.sandbox.bwrap import status

    lines = [
        f"berkeley {__version__} ({berkeley.__path__[0]})",
        f"Python {platform.python_version()} ({platform.python_implementation()}, "
        f"{sys.platform}, {sys.executable})",
    ]
    versions = dependency_versions()
    if versions:
        lines.append("dependencies: " + ", ".join(f"{n} {v}" for n, v in versions.items()))
    else:
        lines.append("dependencies: unknown (berkeley is not installed, only on the path)")
    loaded = kernels()
    lines.append(f"compiled kernels: {sum(loaded.values())} of {len(loaded)} loaded")
    for name, ok in loaded.items():
        how = "compiled" if ok else "not built: the Python path (same results, slower)"
        lines.append(f"  {name:34} {how}; {KERNELS[name]}")
    ok, why = status()
    lines.append(
        "sandbox: bubblewrap works here (berkeley grade isolates each student)"
        if ok
        else f"sandbox: bubblewrap cannot run here ({why}): berkeley grade uses child processes"
    )
    return lines
