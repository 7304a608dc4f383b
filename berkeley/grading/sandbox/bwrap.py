"""A bubblewrap sandbox per student: what ``berkeley grade`` runs a submission in.

:class:`Jail` starts ``bwrap`` (Debian's ``bubblewrap``, the sandbox Flatpak uses) with

- new PID, network, IPC and UTS namespaces (and a user namespace when not root): the
  student's code sees no process outside, cannot signal the grader, has no network,
  and every process it starts dies with the sandbox (``--die-with-parent``);
- a read-only view of the system (``/usr``, ``/etc``), of the Python installation and
  of the installed :mod:`berkeley` package only: no other submission, no
  ``exercises/source/`` or solutions, no output file of the grader;
- a private, size-limited tmpfs ``/tmp`` holding a copy of that student's folder
  (``/tmp/submission``), and a process limit (:data:`~.zygote.MAX_PROCESSES`).

Inside, a zygote (:mod:`.zygote`) forks one child per notebook run; the child writes
its messages and output to descriptors the grader created and reads itself.
:func:`status` says whether bubblewrap can run here; when it cannot, ``berkeley
grade`` falls back to child processes of its own (:mod:`.parent`) and says so.
"""

from __future__ import annotations

import contextlib
import functools
import itertools
import os
import pickle
import select
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from ..._package import PACKAGE_DIR, import_root
from .protocol import Job, Limits
from .zygote import HEADER, RECORD, SCRATCH

SCRATCH_MB = 256  # the sandbox's tmpfs
MAX_FILE_BYTES = 16 << 20  # a larger file of the student's folder is not copied
MAX_FOLDER_BYTES = 128 << 20
FIRST_UID = 1_000_000  # sandboxes started as root run as users from here on
START_TIMEOUT = 120.0  # seconds for a sandbox to start and import what notebooks import


class JailError(RuntimeError):
    """A sandbox that could not start, or stopped answering; the message says why."""


@functools.lru_cache(maxsize=1)
def status() -> tuple[bool, str]:
    """(whether bubblewrap can make its namespaces here, and if not why not)."""
    if not sys.platform.startswith("linux"):
        return False, f"bubblewrap needs Linux (this is {sys.platform})"
    if shutil.which("bwrap") is None:
        return False, "bwrap is not installed (Debian: apt-get install bubblewrap)"
    # the sandbox's own binds, and its Python: a Python this user cannot reach through
    # them (one under a home of mode 0700) fails here, not in the first sandbox
    trial = ["bwrap", *_namespaces(), *_read_only(), "--proc", "/proc", "--dev", "/dev"]
    trial += ["--", sys.executable, "-s", "-c", "pass"]
    try:
        done = subprocess.run(trial, capture_output=True, timeout=30, check=False)
    except (OSError, subprocess.SubprocessError) as exc:
        return False, f"bwrap could not run: {exc}"
    if done.returncode != 0:
        why = done.stderr.decode("utf-8", "replace").strip().splitlines()
        return False, f"bwrap cannot make its namespaces here ({why[-1] if why else 'no reason'})"
    return True, ""


def _namespaces() -> list[str]:
    args = ["--die-with-parent", "--new-session", "--unshare-pid", "--unshare-net"]
    args += ["--unshare-ipc", "--unshare-uts", "--unshare-cgroup-try"]
    if os.getuid() != 0:  # a user namespace, and none further inside
        args += ["--unshare-user", "--disable-userns"]
    else:  # real root: capabilities dropped, but for becoming a user of its own (zygote)
        args += ["--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID"]
    return args


def _read_only() -> list[str]:
    """The binds of the system, the Python installation and the package."""
    args: list[str] = []
    for top in ("usr", "etc"):
        args += ["--ro-bind", f"/{top}", f"/{top}"]
    for top in ("bin", "sbin", "lib", "lib32", "lib64"):
        path = Path("/") / top
        if path.is_symlink():
            args += ["--symlink", os.readlink(path), str(path)]
        elif path.is_dir():
            args += ["--ro-bind", str(path), str(path)]
    prefixes = {sys.prefix, sys.base_prefix, sys.exec_prefix, sys.base_exec_prefix}
    prefixes.add(str(Path(sys.executable).resolve().parents[1]))
    binds = sorted(p for p in prefixes if not p.startswith(("/usr/", "/etc/")))
    made: set[Path] = set()
    for target in [*binds, str(PACKAGE_DIR)]:
        # the folders above a bind, readable by the sandbox's user (bwrap would copy
        # their modes: /root is 0700)
        for above in reversed(Path(target).parents[:-1]):
            if above not in made:
                args += ["--perms", "0755", "--dir", str(above)]
                made.add(above)
        args += ["--ro-bind", target, target]
    return args


def command(fd: int) -> list[str]:
    """The ``bwrap`` command line that starts the zygote, talking on descriptor ``fd``."""
    env = {
        "PYTHONPATH": str(import_root()),
        "HOME": "/tmp",
        "MPLCONFIGDIR": "/tmp/.matplotlib",
        "MPLBACKEND": "Agg",
        "PATH": "/usr/local/bin:/usr/bin:/bin",
        "PYTHONDONTWRITEBYTECODE": "1",
        "OMP_NUM_THREADS": "1",
        "OPENBLAS_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
    }
    # the scratch first: a Python or a package that lives under /tmp (a CI clone, a
    # venv made there) is then bound read-only on top of it, not hidden by it
    args = ["bwrap", *_namespaces()]
    args += ["--perms", "1777", "--size", str(SCRATCH_MB << 20), "--tmpfs", "/tmp"]
    args += [*_read_only(), "--proc", "/proc", "--dev", "/dev"]
    args += ["--chdir", "/tmp", "--clearenv"]
    for name, value in env.items():
        args += ["--setenv", name, value]
    code = "import sys; from berkeley.grading.sandbox.zygote import serve; serve(int(sys.argv[1]))"
    return [*args, "--", sys.executable, "-s", "-c", code, str(fd)]


def folder_files(folder: Path) -> dict[str, bytes]:
    """The student's files by their path under ``/tmp``, within the copy's limits."""
    files, total = {}, 0
    top = folder.resolve()
    for path in sorted(folder.rglob("*")):
        # no symbolic link: it could point the grader at a file outside the folder
        if not path.is_file() or path.is_symlink() or not path.resolve().is_relative_to(top):
            continue
        size = path.stat().st_size
        if size > MAX_FILE_BYTES or total + size > MAX_FOLDER_BYTES:
            continue
        files[str(Path(SCRATCH.name) / path.relative_to(folder))] = path.read_bytes()
        total += size
    return files


def _matplotlib_cache() -> dict[str, bytes]:
    """Matplotlib's font list, so that each sandbox need not build it again."""
    try:
        import matplotlib

        cache = Path(matplotlib.get_cachedir())
        return {f".matplotlib/{p.name}": p.read_bytes() for p in cache.glob("fontlist-*.json")}
    except Exception:
        return {}


_STARTED = itertools.count()


def _sandbox_uid() -> int:
    """A user id for a sandbox started as root: none other running has it at once.

    A process runs one sandbox at a time, or a few: its PID and a counter make the id.
    """
    return FIRST_UID + (os.getpid() % 100_000) * 16 + next(_STARTED) % 16


class Jail:
    """One student's sandbox; :meth:`run` starts a child in it (see the module's docstring).

    The sandbox starts on first use and again after it was killed; :meth:`close` ends it.
    """

    def __init__(self, folder: Path | str) -> None:
        self.folder = Path(folder)
        self.process: subprocess.Popen[bytes] | None = None
        self.sock: socket.socket | None = None
        self.token = 0
        self.exits: dict[int, int] = {}
        self.buffer = b""

    def inside(self, path: Path | str) -> str:
        """Where ``path``, a file of the student's folder, is inside the sandbox."""
        return str(SCRATCH / Path(path).relative_to(self.folder))

    # -- the sandbox ---------------------------------------------------------------------

    def _start(self) -> None:
        ours, theirs = socket.socketpair()
        errors = tempfile.TemporaryFile()
        try:
            self.process = subprocess.Popen(
                command(theirs.fileno()),
                pass_fds=[theirs.fileno()],
                stdin=subprocess.DEVNULL,
                stdout=errors,
                stderr=errors,
                start_new_session=True,
            )
        finally:
            theirs.close()
        self.sock, self.exits, self.buffer = ours, {}, b""
        files = {**_matplotlib_cache(), **folder_files(self.folder)}
        self._send({"files": files, "uid": _sandbox_uid()})
        record = self._record(time.monotonic() + START_TIMEOUT)
        if record is None or record[0] != b"REDY":
            errors.seek(0)
            why = errors.read(2000).decode("utf-8", "replace").strip()
            self.close()
            raise JailError(f"the sandbox did not start ({why or 'no message'})")

    def alive(self) -> bool:
        return self.process is not None and self.process.poll() is None

    def close(self) -> None:
        """Kill the sandbox and everything in it."""
        if self.process is not None:
            with contextlib.suppress(OSError):
                os.killpg(self.process.pid, signal.SIGKILL)
            with contextlib.suppress(OSError, subprocess.SubprocessError):
                self.process.kill()
                self.process.wait(5.0)
        if self.sock is not None:
            self.sock.close()
        self.process, self.sock = None, None

    def __enter__(self) -> Jail:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- talking to the zygote -----------------------------------------------------------

    def _send(self, request: Any, fds: tuple[int, ...] = ()) -> None:
        assert self.sock is not None
        data = pickle.dumps(request, protocol=5)
        self.sock.settimeout(30.0)  # a full socket: the zygote stopped reading
        try:
            socket.send_fds(self.sock, [HEADER.pack(len(data))], list(fds))
            self.sock.sendall(data)
        except OSError as exc:
            self.close()
            raise JailError(f"the sandbox stopped answering ({exc})") from None

    def _record(self, deadline: float) -> tuple[bytes, int, int] | None:
        """The zygote's next record, or None at the deadline or when it ended."""
        while len(self.buffer) < RECORD.size:
            remaining = deadline - time.monotonic()
            if self.sock is None or remaining <= 0:
                return None
            if not select.select([self.sock], [], [], remaining)[0]:
                return None
            try:
                chunk = self.sock.recv(RECORD.size * 16)
            except OSError:
                chunk = b""
            if not chunk:
                self.close()
                return None
            self.buffer += chunk
        record, self.buffer = self.buffer[: RECORD.size], self.buffer[RECORD.size :]
        tag, token, code = RECORD.unpack(record)
        if tag not in (b"REDY", b"EXIT"):
            self.close()  # not what a zygote sends: it is not trusted any more
            return None
        return tag, token, code

    def run(self, job: Job, limits: Limits, first: int, messages: int, output: int) -> Jailed:
        """Start a child on ``job`` from case ``first``, writing to the two descriptors."""
        if not self.alive():
            self.close()
            self._start()
        self.token += 1
        self._send(("run", self.token, job, limits, first), (messages, output))
        return Jailed(self, self.token)

    def exit_code(self, token: int, timeout: float) -> int | None:
        """The exit code of the child ``token``, waiting up to ``timeout`` seconds."""
        deadline = time.monotonic() + timeout
        while token not in self.exits:
            record = self._record(deadline)
            if record is None:
                return None
            if record[0] == b"EXIT":
                self.exits[record[1]] = record[2]
        return self.exits[token]

    def kill(self, token: int) -> None:
        """Kill the child ``token`` (and what it started); the whole sandbox if need be."""
        if token in self.exits or not self.alive():
            return
        try:
            self._send(("kill", token))
        except JailError:
            return
        if self.exit_code(token, 2.0) is None:  # the zygote is stopped, or gone
            self.close()


class Jailed:
    """A child in a :class:`Jail`, as the parent's reading of it needs it."""

    pid = None
    sentinel = None

    def __init__(self, jail: Jail, token: int) -> None:
        self.jail, self.token = jail, token
        self.exitcode: int | None = None

    def join(self, timeout: float) -> None:
        if self.exitcode is None:
            self.exitcode = self.jail.exit_code(self.token, timeout)

    def kill(self) -> None:
        self.jail.kill(self.token)
