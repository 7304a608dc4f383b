"""The build of the compiled kernels: each carries the SHA-256 of the C file it was built from.

``pyproject.toml`` names :class:`HashedBuildExt` as its ``build_ext`` (so ``pip install``
uses it) and ``scripts/build_kernels.py`` runs it in place. It

- passes ``BERKELEY_SOURCE_SHA256`` (the hex SHA-256 of the extension's sources, in
  order) to the compiler, which each kernel exposes as its ``SOURCE_SHA256``, so the
  library can refuse a kernel built from another source (:mod:`berkeley._kernels`);
- rebuilds an extension whenever its built file does not hold that digest, by content,
  not by modification times (whole seconds on some file systems: an edit within the
  second of the last build would keep a stale kernel).

It imports nothing of ``berkeley`` (setuptools loads it by path, before the package's own
dependencies are installed); :func:`berkeley._kernels.source_digest` is the same digest.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable
from pathlib import Path

from setuptools import Extension
from setuptools.command.build_ext import build_ext

MACRO = "BERKELEY_SOURCE_SHA256"


def sources_digest(sources: Iterable[str | os.PathLike[str]]) -> str:
    """The hex SHA-256 of the files ``sources``, read as bytes, one after another."""
    digest = hashlib.sha256()
    for source in sources:
        digest.update(Path(source).read_bytes())
    return digest.hexdigest()


def holds_digest(built: Path, digest: str) -> bool:
    """Whether the built extension ``built`` carries ``digest`` (its embedded string)."""
    return built.is_file() and digest.encode() in built.read_bytes()


class HashedBuildExt(build_ext):
    """``build_ext`` that embeds each extension's source digest and rebuilds by content."""

    def build_extension(self, ext: Extension) -> None:
        digest = sources_digest(ext.sources)
        ext.define_macros = [
            *(m for m in ext.define_macros if m[0] != MACRO),
            (MACRO, f'"{digest}"'),
        ]
        built = Path(self.get_ext_fullpath(ext.name))
        if not self.force and holds_digest(built, digest):
            print(f"{ext.name}: built from today's source, kept")
            return
        # the digest differs: compile whatever the mtimes of the sources and objects say
        force, self.force, self.compiler.force = self.force, True, True
        try:
            super().build_extension(ext)
        finally:
            self.force = self.compiler.force = force
