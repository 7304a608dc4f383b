"""Inside a bubblewrap sandbox: one student's folder, and a fresh child per notebook run.

:class:`~.bwrap.Jail` starts ``python -c "...serve(FD)"`` inside ``bwrap``; ``FD`` is a
Unix socket to the grader. The zygote here

1. receives the student's files and writes them into the sandbox's scratch tmpfs;
2. drops to a user of its own (given by the grader) if it started as root, so that the
   process limit counts its processes only, then limits the number of processes,
   imports what the notebooks import, and says it is ready;
3. for each job the grader sends (with the two file descriptors the child writes to:
   its messages and its output), forks a child that runs
   :func:`~.child.child_main` as a child of the checking process would; when the child
   ends it kills every process left in the sandbox and reports the child's exit code.

The grader reads the child's messages from its own pipe, never through this process;
what the zygote sends back is one fixed-size record per event, read strictly.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import select
import signal
import socket
import struct
import sys
from pathlib import Path
from typing import Any

SCRATCH = Path("/tmp/submission")  # the copy of the student's folder, inside the sandbox
RECORD = struct.Struct("!4sqi")  # (tag, token, exit code): b"REDY" or b"EXIT"
HEADER = struct.Struct("!I")  # the length of a pickled request
NOBODY = 65534
MAX_PROCESSES = 64  # processes (and threads) in the sandbox
_WARM_UP = ("numpy", "cv2", "matplotlib.pyplot", "berkeley.grading", "berkeley.chimerge",
            "berkeley.config", "berkeley.paper", "berkeley.qlearning")  # fmt: skip


def receive(sock: socket.socket) -> tuple[Any, list[int]]:
    """One request from the grader: (the unpickled request, the descriptors sent with it)."""
    head, fds, _, _ = socket.recv_fds(sock, HEADER.size, 4)
    if not head:
        raise EOFError
    while len(head) < HEADER.size:
        more = sock.recv(HEADER.size - len(head))
        if not more:
            raise EOFError
        head += more
    (size,) = HEADER.unpack(head)
    data = bytearray()
    while len(data) < size:
        chunk = sock.recv(min(size - len(data), 1 << 20))
        if not chunk:
            raise EOFError
        data += chunk
    return pickle.loads(bytes(data)), list(fds)  # the grader's own request


def serve(fd: int) -> None:
    """The zygote's loop (see the module's docstring); ends when the grader goes."""
    sock = socket.socket(fileno=fd)
    try:
        request, _ = receive(sock)
        _drop_privileges(request.get("uid", NOBODY))
        _write_files(request["files"])
        _limit_processes()
        _warm_up(request.get("warm_up", _WARM_UP))
        sock.sendall(RECORD.pack(b"REDY", 0, 0))
        _loop(sock)
    except EOFError:
        pass
    except BaseException:  # the sandbox's own failure: its error goes to the grader
        import traceback

        traceback.print_exc()
    finally:
        _kill_all()
        os._exit(0)


def _loop(sock: socket.socket) -> None:
    children: dict[int, int] = {}  # pid -> token
    while True:
        ready, _, _ = select.select([sock], [], [], 0.02 if children else None)
        if ready:
            request, fds = receive(sock)
            if request[0] == "run":
                _, token, job, limits, first = request
                children[_fork(sock, job, limits, first, fds)] = token
            elif request[0] == "kill":
                for pid, token in children.items():
                    if token == request[1]:
                        _kill(pid)
            for descriptor in fds:
                os.close(descriptor)
        _reap(sock, children)


def _fork(sock: socket.socket, job: Any, limits: Any, first: int, fds: list[int]) -> int:
    zygote = os.getpid()
    pid = os.fork()
    if pid == 0:  # the child: the grader's descriptors, nothing of the zygote's
        try:
            from multiprocessing.connection import Connection

            from .child import child_main

            sock.close()
            message_fd, out_fd = fds
            connection = Connection(message_fd, readable=False)
            child_main(job, connection, out_fd, limits, first, own_namespaces=False, parent=zygote)
        finally:
            os._exit(70)
    return pid


def _reap(sock: socket.socket, children: dict[int, int]) -> None:
    while children:
        try:
            pid, status = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        token = children.pop(pid, None)
        if token is not None:
            _kill_all()  # what the child started, setsid or not, goes with it
            sock.sendall(RECORD.pack(b"EXIT", token, os.waitstatus_to_exitcode(status)))


def _kill(pid: int) -> None:
    for target in (-pid, pid):
        with contextlib.suppress(OSError):
            os.kill(target, signal.SIGKILL)


def _kill_all() -> None:
    """Kill every process of the sandbox this one may signal, but itself (and pid 1)."""
    with contextlib.suppress(OSError):
        os.kill(-1, signal.SIGKILL)


def _drop_privileges(uid: int) -> None:
    """Become ``uid`` (a user no other sandbox has at the same time) if started as root.

    The process limit counts the processes of a user: a sandbox of its own user keeps
    one student's fork bomb from starving another's sandbox.
    """
    if os.getuid() != 0:
        return
    os.setgroups([])
    os.setgid(uid)
    os.setuid(uid)


def _limit_processes() -> None:
    import resource

    with contextlib.suppress(ValueError, OSError):
        resource.setrlimit(resource.RLIMIT_NPROC, (MAX_PROCESSES, MAX_PROCESSES))


def _write_files(files: dict[str, bytes]) -> None:
    for relative, data in files.items():
        path = Path("/tmp") / relative
        if ".." in Path(relative).parts:
            continue
        with contextlib.suppress(OSError):
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)


def _warm_up(modules: tuple[str, ...]) -> None:
    import importlib

    os.environ.setdefault("MPLBACKEND", "Agg")
    for name in modules:
        with contextlib.suppress(Exception):
            importlib.import_module(name)


if __name__ == "__main__":  # pragma: no cover - started by bwrap
    serve(int(sys.argv[1]))
