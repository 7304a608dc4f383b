"""A compiled kernel is loaded only if it was built from its C file as it is now.

Independent facts used: SHA-256 of the C files (hashlib), the build itself (setuptools
compiling a copy of a kernel's source in a temporary folder), and file modification
times set by hand to what they were, as a file system with whole-second times would.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import shutil
import sys
from pathlib import Path

import pytest
from kernels import ROOT, c_compiler, require_kernel

from berkeley import _kernel_build, _kernels

try:
    import tomllib
except ImportError:  # Python 3.10: pytest's own dependency
    import tomli as tomllib

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))
DECLARED = PYPROJECT["tool"]["berkeley"]["kernels"]


@pytest.mark.parametrize("entry", DECLARED, ids=[e["name"] for e in DECLARED])
def test_every_kernel_carries_the_digest_of_its_c_file(entry: dict) -> None:
    name = entry["name"].removeprefix("berkeley.")
    kernel = _kernels.load(name)
    require_kernel(kernel, entry["name"])
    (source,) = entry["sources"]
    assert kernel.SOURCE_SHA256 == hashlib.sha256((ROOT / source).read_bytes()).hexdigest()


def test_a_kernel_built_from_another_source_is_refused_with_a_warning(tmp_path: Path) -> None:
    require_kernel(_kernels.load("_features_kernel"), "berkeley._features_kernel")
    edited = tmp_path / "_features_kernel.c"
    edited.write_bytes((ROOT / "berkeley" / "_features_kernel.c").read_bytes() + b"\n/* */\n")
    with pytest.warns(_kernels.KernelWarning, match="build_kernels.py"):
        assert _kernels.load("_features_kernel", edited) is None


def test_a_kernel_without_its_c_file_is_trusted_and_a_missing_one_is_none(
    tmp_path: Path,
) -> None:
    assert _kernels.load("no_such_kernel") is None
    kernel = _kernels.load("_features_kernel", tmp_path / "absent.c")
    require_kernel(kernel, "berkeley._features_kernel")


def test_pip_install_builds_with_the_hashed_build_ext() -> None:
    setup_py = (ROOT / "setup.py").read_text("utf-8")  # setup.py gives it to setuptools
    assert '"build_ext": _hashed_build_ext()' in setup_py
    assert 'HERE / "berkeley" / "_kernel_build.py"' in setup_py
    # setuptools loads it by path, before the package's dependencies: it imports no berkeley
    spec = importlib.util.spec_from_file_location("alone", ROOT / "berkeley/_kernel_build.py")
    module = importlib.util.module_from_spec(spec)
    before = set(sys.modules)
    spec.loader.exec_module(module)
    assert not {m for m in set(sys.modules) - before if m.startswith("berkeley")}


def _build(folder: Path) -> Path:
    """Build a copy of the features kernel in ``folder`` with the hashed build_ext."""
    from setuptools import Distribution, Extension

    ext = Extension("copy_kernel", [str(folder / "copy_kernel.c")], extra_compile_args=["-O0"])
    dist = Distribution({"name": "copy", "ext_modules": [ext]})
    dist.cmdclass["build_ext"] = _kernel_build.HashedBuildExt
    command = dist.get_command_obj("build_ext")
    command.build_lib, command.build_temp = str(folder / "lib"), str(folder / "tmp")
    command.ensure_finalized()
    command.run()
    return Path(command.get_ext_fullpath("copy_kernel"))


def test_an_edit_within_the_same_second_is_rebuilt(tmp_path: Path) -> None:
    if c_compiler() is None:
        pytest.skip("no C compiler or no Python headers")
    source = tmp_path / "copy_kernel.c"
    text = (ROOT / "berkeley" / "_features_kernel.c").read_bytes()
    source.write_bytes(text.replace(b"PyInit__features_kernel", b"PyInit_copy_kernel"))
    built = _build(tmp_path)
    digest = _kernel_build.sources_digest([str(source)])
    assert _kernel_build.holds_digest(built, digest)
    stamp = built.stat().st_mtime_ns
    assert _build(tmp_path) == built and built.stat().st_mtime_ns == stamp  # unchanged: kept

    times = (source.stat().st_atime, source.stat().st_mtime)
    source.write_bytes(source.read_bytes() + b"\n/* edited in the same second */\n")
    os.utime(source, times)  # the source's mtime as before, older than the built file
    os.utime(built, (times[0] + 1, times[1] + 1))
    _build(tmp_path)
    edited = _kernel_build.sources_digest([str(source)])
    assert edited != digest
    assert _kernel_build.holds_digest(built, edited) and not _kernel_build.holds_digest(
        built, digest
    )
    shutil.rmtree(tmp_path / "tmp")
