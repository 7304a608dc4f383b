"""The compiled kernels in the tests: a missing kernel fails where it could be built.

``pip install -e .`` builds every kernel ``pyproject.toml`` declares where a C compiler
and the Python headers are. A test of a kernel therefore skips only where none could be
built, and fails where one could have been, so a broken build is never a quiet skip.
"""

from __future__ import annotations

import os
import shutil
import sysconfig
from pathlib import Path
from typing import Any

import pytest
from paths import ROOT

try:
    import tomllib
except ImportError:  # Python 3.10: pytest's own dependency
    import tomli as tomllib


def c_compiler() -> str | None:
    """The C compiler setuptools would build a kernel with, if it and the Python headers
    are here; else None."""
    command = (os.environ.get("CC") or sysconfig.get_config_var("CC") or "").split()
    headers = Path(sysconfig.get_paths()["include"], "Python.h")
    found = shutil.which(command[0]) if command else None
    return found if found and headers.is_file() else None


def require_kernel(kernel: Any, what: str) -> None:
    """Skip where ``what`` (a kernel, None if not built) cannot be built; fail where it could."""
    if kernel is not None:
        return
    compiler = c_compiler()
    if compiler is None:
        pytest.skip(f"no C compiler or no Python headers: {what} cannot be built")
    pytest.fail(
        f"{what} is not built, though a C compiler ({compiler}) and the Python headers are "
        "here: pip install -e . builds it (python scripts/build_kernels.py for a checkout "
        "on PYTHONPATH)"
    )


def assert_declared(name: str, source: str, fused_ok: bool = False) -> None:
    """A kernel is an optional extension of ``pyproject.toml``; one whose floating-point
    sums must round as Python's is compiled without fused multiply-adds (one rounds once
    where Python rounds twice: no bit may differ)."""
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))
    modules = declared["tool"]["berkeley"]["kernels"]
    (entry,) = [m for m in modules if m["name"] == name]
    assert entry["sources"] == [source]
    assert entry["optional"] is True
    assert fused_ok or "-ffp-contract=off" in entry["extra-compile-args"]
