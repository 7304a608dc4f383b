"""Two build rules that ``pyproject.toml`` cannot state; everything else is declared there.

- A wheel in which no compiled kernel was built (no C compiler, no Python headers) is a
  pure-Python wheel and is tagged as one (``py3-none-any``), not for this platform.
- Every build starts from an empty build folder (a temporary one, removed afterwards),
  so a ``pip install .`` never packs what an earlier build left in ``build/``: a module
  since deleted, or a kernel compiled from an older C file.

``berkeley info`` says which kernels an install has (``berkeley._build_info``).
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile

from setuptools import setup
from setuptools.command.bdist_wheel import bdist_wheel
from setuptools.command.build import build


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
        super().run_command(command)
        if command == "build":  # before the files are laid out and the wheel is named
            outputs = self.get_finalized_command("build_ext").get_outputs()
            self.root_is_pure = not any(os.path.exists(path) for path in outputs)


setup(cmdclass={"build": FreshBuild, "bdist_wheel": TaggedWheel})
