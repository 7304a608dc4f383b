"""A throw-away PostgreSQL server for tests: Debian's ``postgresql`` package, started
in a scratch folder on a Unix socket only (no TCP port), stopped afterwards.

PostgreSQL refuses to run as root; under root (CI) the server runs as the ``postgres``
user the Debian package creates.
"""

from __future__ import annotations

import contextlib
import glob
import os
import shutil
import subprocess
import tempfile
from collections.abc import Iterator
from pathlib import Path


def server_binaries() -> Path | None:
    """The folder with ``initdb`` and ``pg_ctl`` (Debian keeps them off the PATH)."""
    found = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"))
    if found:
        return Path(found[-1]).parent
    initdb = shutil.which("initdb")
    return Path(initdb).parent if initdb else None


def _as_server_user(command: list[str]) -> list[str]:
    if os.geteuid() != 0:
        return command
    return ["runuser", "-u", "postgres", "--", *command]


@contextlib.contextmanager
def local_postgres(database: str = "study") -> Iterator[str]:
    """Start a server with its data and socket in a scratch folder; yield a SQLAlchemy
    URL for ``database`` (psycopg2 driver); stop the server and remove the folder on exit.

    The folder is made by :func:`tempfile.mkdtemp` rather than pytest's ``tmp_path``,
    whose parents only root may enter, and the server user must.
    """
    bin_dir = server_binaries()
    if bin_dir is None:
        raise FileNotFoundError("PostgreSQL's initdb was not found (apt-get install postgresql)")
    folder = Path(tempfile.mkdtemp(prefix="berkeley-pg-"))
    folder.chmod(0o755)
    data, socket = folder / "data", folder / "socket"
    socket.mkdir()
    if os.geteuid() == 0:
        shutil.chown(folder, "postgres")
        shutil.chown(socket, "postgres")
    run = lambda *cmd: subprocess.run(  # noqa: E731
        _as_server_user(list(cmd)), check=True, capture_output=True, text=True, timeout=120
    )
    run(str(bin_dir / "initdb"), "-D", str(data), "-U", "postgres", "--auth=trust", "-E", "UTF8")
    options = f"-c listen_addresses='' -c unix_socket_directories={socket} -c fsync=off"
    run(str(bin_dir / "pg_ctl"), "-D", str(data), "-o", options, "-w", "-l",
        str(folder / "server.log"), "start")  # fmt: skip
    try:
        run(str(bin_dir / "createdb"), "-h", str(socket), "-U", "postgres", database)
        yield f"postgresql+psycopg2://postgres@/{database}?host={socket}"
    finally:
        run(str(bin_dir / "pg_ctl"), "-D", str(data), "-m", "immediate", "-w", "stop")
        shutil.rmtree(folder, ignore_errors=True)
