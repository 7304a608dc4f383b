"""The optional compiled ChiMerge loop; everything else is in pyproject.toml.

``berkeley/_chimerge_kernel.c`` is built when a C compiler (GCC or Clang) is there. It
is optional: without it, or if it fails to build, ChiMerge runs its Python loop, with
the same results.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "berkeley._chimerge_kernel",
            sources=["berkeley/_chimerge_kernel.c"],
            extra_compile_args=["-O2"],
            optional=True,
        )
    ]
)
