"""``berkeley gradescope --zip PATH``: Gradescope's autograder zip, in one command.

Gradescope builds an autograder's image from a zip whose top holds ``setup.sh`` (run
once, as root, when the image is built) and ``run_autograder`` (run for each
submission); the zip's files land in ``/autograder/source``. The zip written here holds
the course's two scripts (``exercises/gradescope/`` of the checkout) and a copy of the
project as ``berkeley/`` (``pyproject.toml``, ``README.md``, ``LICENSE`` and the package's
sources, no compiled or cached files), which ``setup.sh`` installs with pip. The
checkout is given (``--source DIR``): nothing here looks for one.
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

from .outputs import write_atomically

SCRIPTS = ("setup.sh", "run_autograder")
PROJECT_FILES = ("pyproject.toml", "README.md", "LICENSE")
LEFT_OUT = ("__pycache__", ".pytest_cache", ".ipynb_checkpoints")
LEFT_OUT_SUFFIXES = (".pyc", ".so", ".pyd")
EXECUTABLE = 0o100755 << 16  # a zip entry's Unix mode: a regular file, rwxr-xr-x


def zip_members(source: Path) -> dict[str, Path]:
    """What the zip holds: its name for each file of the checkout ``source``."""
    source = Path(source)
    missing = [
        str(p)
        for p in [*(source / "exercises" / "gradescope" / s for s in SCRIPTS), source / "berkeley"]
        + [source / name for name in PROJECT_FILES]
        if not p.exists()
    ]
    if missing:
        raise ValueError(f"source must be the project's checkout; it has no {', '.join(missing)}")
    members = {name: source / "exercises" / "gradescope" / name for name in SCRIPTS}
    members.update({f"berkeley/{name}": source / name for name in PROJECT_FILES})
    for path in sorted((source / "berkeley").rglob("*")):
        parts = path.relative_to(source).parts
        if (
            path.is_file()
            and not set(parts) & set(LEFT_OUT)
            and path.suffix not in LEFT_OUT_SUFFIXES
        ):
            members["berkeley/" + "/".join(parts)] = path
    return members


def write_zip(source: Path | str, path: Path | str) -> Path:
    """Write the autograder zip of the checkout ``source`` to ``path`` (atomically)."""
    members = zip_members(Path(source))
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, file in members.items():
            info = zipfile.ZipInfo(name, date_time=(2001, 6, 1, 0, 0, 0))
            info.external_attr = EXECUTABLE if name in SCRIPTS else 0o100644 << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, file.read_bytes())
    return write_atomically(path, buffer.getvalue())
