"""The code passes ruff's lint and is formatted as ruff formats it (``[tool.ruff]`` in
pyproject.toml), and the library passes mypy (``[tool.mypy]``: it ships ``py.typed``), so
the README's one test command covers the style and the types too.

Independent facts used: ruff's and mypy's own verdicts (their exit status and report).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from paths import ROOT


def _tool(name: str, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run ``name`` from this Python's environment (``pip install -e '.[test]'`` brings it)."""
    beside = Path(sys.executable).with_name(name)
    tool = str(beside) if beside.is_file() else shutil.which(name)
    if tool is None:
        pytest.fail(f"{name} is not installed (pip install -e '.[test]')")
    return subprocess.run([tool, *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def _ruff(*args: str) -> subprocess.CompletedProcess:
    return _tool("ruff", *args)


def test_ruff_check_finds_nothing() -> None:
    done = _ruff("check", "--no-cache", "--output-format", "concise", ".")
    assert done.returncode == 0, done.stdout + done.stderr


def test_ruff_format_would_change_nothing() -> None:
    done = _ruff("format", "--no-cache", "--check", ".")
    assert done.returncode == 0, done.stdout + done.stderr


def test_mypy_finds_nothing_in_the_library() -> None:
    # what it checks and how: pyproject.toml's [tool.mypy]; its cache is .mypy_cache/
    # (git-ignored): about 20 s cold, under 1 s warm
    done = _tool("mypy", timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
