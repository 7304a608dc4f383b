"""Rebuild ChiMerge's compiled loop in place (``berkeley/_chimerge_kernel.c``).

    python scripts/build_chimerge_kernel.py

``pip install -e .`` (and ``pip install .``) already builds it, as the optional
extension that ``pyproject.toml`` declares (``[tool.setuptools] ext-modules``). This
script is for a checkout used without reinstalling: one put first on ``PYTHONPATH``
beside another install, or after an edit of the C file. It builds the extension declared
in ``pyproject.toml``, so the two never differ. Needs a C compiler (GCC or Clang) and
the Python headers; without the compiled loop ChiMerge runs its Python loop with the
same results (``berkeley/_chimerge_engine.py``), several times slower on 1e5
continuous values (``benchmarks/bench_chimerge.py``).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from setuptools import Distribution, Extension

try:
    import tomllib
except ImportError:  # Python 3.10: pytest's own dependency
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]


def declared_extensions() -> list[Extension]:
    """The extensions of ``pyproject.toml``'s ``[tool.setuptools] ext-modules``, required:
    here a failed build is an error, not a skip."""
    config: dict[str, Any] = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))
    declared = config["tool"]["setuptools"]["ext-modules"]
    options = ({k.replace("-", "_"): v for k, v in module.items()} for module in declared)
    return [Extension(**{**kw, "optional": False}) for kw in options]


def main() -> None:
    os.chdir(ROOT)
    dist = Distribution({"name": "berkeley", "ext_modules": declared_extensions()})
    command = dist.get_command_obj("build_ext")
    command.inplace = True
    command.ensure_finalized()
    command.run()
    print("built", *(command.get_ext_fullpath(ext.name) for ext in dist.ext_modules))


if __name__ == "__main__":
    main()
