"""Rebuild the compiled kernels in place: every extension ``pyproject.toml`` declares.

    python scripts/build_kernels.py

The kernels are ChiMerge's merge loop (``berkeley/_chimerge_kernel.c``), the two
cameras' frames (``berkeley/cameras/_pinhole_kernel.c``, ``_panorama_kernel.c``) and the
label image's feature sums (``berkeley/_features_kernel.c``).
``pip install -e .`` (and ``pip install .``) already builds them, as the optional
extensions that ``pyproject.toml`` declares (``[tool.berkeley] kernels``). This
script is for a checkout used without reinstalling: one put first on ``PYTHONPATH``
beside another install, or after an edit of a C file. It builds the extensions declared
in ``pyproject.toml``, so the two never differ. Needs a C compiler (GCC or Clang) and
the Python headers. Without a kernel the library runs its Python path, with the same
results bit for bit and more slowly (``benchmarks/bench_chimerge.py``,
``bench_camera.py``, ``bench_world.py`` print both).

It rebuilds a kernel whenever its C file's content differs from the one it was built
from (``berkeley/_kernel_build.py``: the digest each kernel carries), whatever the
files' modification times say; ``--force`` rebuilds every kernel. The objects are
compiled in a temporary folder, removed afterwards: the checkout gets the kernels
(``berkeley/**/*.so``, git-ignored) and nothing else, no ``build/``.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from setuptools import Distribution, Extension

try:
    import tomllib
except ImportError:  # Python 3.10: pytest's own dependency
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]


def _hashed_build_ext() -> type:
    """:class:`berkeley._kernel_build.HashedBuildExt` of this checkout, loaded by path."""
    spec = importlib.util.spec_from_file_location(
        "_kernel_build", ROOT / "berkeley" / "_kernel_build.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.HashedBuildExt


def declared_extensions() -> list[Extension]:
    """The extensions of ``pyproject.toml``'s ``[tool.berkeley] kernels``, required:
    here a failed build is an error, not a skip."""
    config: dict[str, Any] = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))
    declared = config["tool"]["berkeley"]["kernels"]
    options = ({k.replace("-", "_"): v for k, v in module.items()} for module in declared)
    return [Extension(**{**kw, "optional": False}) for kw in options]


def main(argv: list[str] | None = None) -> None:
    os.chdir(ROOT)
    dist = Distribution(
        {
            "name": "berkeley",
            "ext_modules": declared_extensions(),
            "cmdclass": {"build_ext": _hashed_build_ext()},
        }
    )
    command = dist.get_command_obj("build_ext")
    command.inplace = True
    command.force = "--force" in (sys.argv[1:] if argv is None else argv)
    with tempfile.TemporaryDirectory(prefix="berkeley-kernels-") as temporary:
        command.build_temp = command.build_lib = temporary
        command.ensure_finalized()
        command.run()
    print("built", *(command.get_ext_fullpath(ext.name) for ext in dist.ext_modules))


if __name__ == "__main__":
    main()
