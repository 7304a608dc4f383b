"""Build ChiMerge's optional compiled loop in place (``berkeley/_chimerge_kernel.c``).

    python scripts/build_chimerge_kernel.py

Needs a C compiler (GCC or Clang) and the Python headers. Without the compiled loop,
ChiMerge runs its Python loop with the same results (``berkeley/_chimerge_engine.py``),
about 4.8 times slower on 1e5 continuous values (``benchmarks/bench_chimerge.py``).
The installed package never needs it: a plain ``pip install -e .`` builds nothing.
"""

from __future__ import annotations

import os
from pathlib import Path

from setuptools import Distribution, Extension

ROOT = Path(__file__).resolve().parents[1]
KERNEL = Extension(
    "berkeley._chimerge_kernel",
    sources=["berkeley/_chimerge_kernel.c"],
    extra_compile_args=["-O2"],
)


def main() -> None:
    os.chdir(ROOT)
    dist = Distribution({"name": "berkeley", "ext_modules": [KERNEL]})
    command = dist.get_command_obj("build_ext")
    command.inplace = True
    command.ensure_finalized()
    command.run()
    print("built", *command.get_outputs())


if __name__ == "__main__":
    main()
