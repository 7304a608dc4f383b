"""Where this package lies, and the one folder outside it that it ever names.

The package reads only files inside its own folder (its data, its compiled kernels);
the tools take the folders they work on as arguments (``berkeley book --book DIR``,
``berkeley exercises --source DIR``) and never look for a checkout around the package.

The folder above the package is named once, here, and only as a child process's
``PYTHONPATH`` entry, so that the child (a notebook's kernel in the book build, the
grader's sandbox) imports this same berkeley: a checkout, a ``pip install --target``
folder or site-packages. Nothing is read from it. ``tests/test_package_paths.py``
checks that no other module climbs out of the package from its ``__file__``.
"""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent  # berkeley/


def import_root() -> Path:
    """The folder this package is imported from (``sys.path``'s entry for it)."""
    return PACKAGE_DIR.parent
