"""What ``pyproject.toml`` cannot state for setuptools; everything else is declared there.

- The compiled kernels: the optional extensions of ``pyproject.toml``'s
  ``[tool.berkeley] kernels`` (setuptools' own ``ext-modules`` table is experimental).
- A wheel in which no compiled kernel was built (no C compiler, no Python headers) is a
  pure-Python wheel and is tagged as one (``py3-none-any``), not for this platform.
- Every build starts from an empty build folder (a temporary one, removed afterwards),
  so a ``pip install .`` never packs what an earlier build left in ``build/``: a module
  since deleted, or a kernel compiled from an older C file.

``berkeley info`` says which kernels an install has (``berkeley._build_info``).
"""

from __future__ import annotations

import atexit
import importlib.util
import os
import shutil
import tempfile
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.bdist_wheel import bdist_wheel
from setuptools.command.build import build

try:
    import tomllib
except ImportError:  # Python 3.10: pyproject.toml's build requirements bring tomli
    import tomli as tomllib

HERE = Path(__file__).resolve().parent


def _hashed_build_ext() -> type:
    """``berkeley/_kernel_build.py``'s ``build_ext`` (each kernel carries its C file's
    SHA-256), loaded by path: the package's own dependencies are not installed yet."""
    spec = importlib.util.spec_from_file_location(
        "_kernel_build", HERE / "berkeley" / "_kernel_build.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.HashedBuildExt


def kernels() -> list[Extension]:
    """The extensions of ``[tool.berkeley] kernels`` (keys spelt as in pyproject.toml)."""
    config = tomllib.loads((HERE / "pyproject.toml").read_text("utf-8"))
    declared = config["tool"]["berkeley"]["kernels"]
    return [Extension(**{k.replace("-", "_"): v for k, v in m.items()}) for m in declared]


class FreshBuild(build):
    """``build`` into a new temporary folder unless a build folder was asked for."""

    def finalize_options(self) -> None:
        if self.build_base == "build":  # setuptools' default, kept between builds
            self.build_base = tempfile.mkdtemp(prefix="berkeley-build-")
            atexit.register(shutil.rmtree, self.build_base, True)
        super().finalize_options()


class TaggedWheel(bdist_wheel):
    """A wheel tagged for this platform only when it holds a compiled kernel."""

    def run_command(self, command: str) -> None:
        if command == "install" and self.root_is_pure:  # the files at the wheel's top,
            install = self.distribution.get_command_obj("install")  # not in .data/platlib
            install.install_platlib = install.install_purelib
        super().run_command(command)
        if command == "build":  # before the files are laid out and the wheel is named
            outputs = self.get_finalized_command("build_ext").get_outputs()
            self.root_is_pure = not any(os.path.exists(path) for path in outputs)


setup(
    ext_modules=kernels(),
    cmdclass={"build": FreshBuild, "build_ext": _hashed_build_ext(), "bdist_wheel": TaggedWheel},
)
