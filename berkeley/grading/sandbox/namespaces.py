"""The forked child in namespaces of its own, where Linux allows it (a notebook's check).

:func:`enter` is the first thing a forked child does. Where unprivileged user
namespaces exist, it makes new user, PID, mount, network and IPC namespaces, and
forks twice: a process that is PID 1 of the new PID namespace, with a ``/proc`` of that
namespace only, and under it the worker, which returns from :func:`enter` and runs the
learner's code with no capabilities. The learner's code then

- sees no process outside (``os.getppid()`` is 1; the kernel's PID is nowhere), so it
  can neither signal nor stop the notebook's kernel, nor write its memory through
  ``/proc/<pid>/mem``;
- has no network, and sees the installed :mod:`berkeley` package read-only (it cannot
  patch the checker for the next run);
- takes everything it starts with it: when the worker's process group is killed from
  outside, PID 1 goes too, and the kernel kills every process left in the namespace;
  each of the three processes dies with its parent (``PR_SET_PDEATHSIG``, checked
  against the race), so a kernel that is killed takes the whole check with it.

The forked child itself waits outside and ends as the worker ended (its exit code or
its signal), which is what the parent reads. Where the namespaces cannot be made
(another platform, or user namespaces switched off), :func:`enter` returns at once and
the child runs as before: in its own process group, as the same user.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import select
import signal
import sys

CLONE_NEWNS, CLONE_NEWIPC, CLONE_NEWUSER = 0x00020000, 0x08000000, 0x10000000
CLONE_NEWPID, CLONE_NEWNET = 0x20000000, 0x40000000
MS_REC, MS_PRIVATE, MS_NOSUID, MS_NODEV, MS_NOEXEC = 0x4000, 1 << 18, 2, 4, 8
MS_RDONLY, MS_REMOUNT, MS_BIND = 1, 32, 4096
PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PR_SET_PDEATHSIG, PR_SET_NO_NEW_PRIVS, PR_CAPBSET_DROP = 1, 38, 24
_SIGNALLED = 128  # PID 1 ends with 128 + the signal that ended the worker


def available() -> tuple[bool, str]:
    """(whether :func:`enter` can make its namespaces here, and if not why not).

    Tried in a forked child, which makes them and ends: nothing of this process changes.
    """
    if not sys.platform.startswith("linux"):
        return False, f"namespaces need Linux (this is {sys.platform})"
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        flags = CLONE_NEWUSER | CLONE_NEWPID | CLONE_NEWNS | CLONE_NEWNET | CLONE_NEWIPC
        os._exit(0 if ctypes.CDLL(None, use_errno=True).unshare(flags) == 0 else 1)
    _, status = os.waitpid(pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        return False, "unshare(CLONE_NEWUSER | CLONE_NEWPID | ...) is refused here"
    return True, ""


def enter() -> bool:
    """Enter new namespaces (see the module's docstring); whether it was done.

    Returns in the worker only; the processes around it end when it ends.
    """
    if not sys.platform.startswith("linux"):
        return False
    libc = ctypes.CDLL(None, use_errno=True)
    uid, gid, parent = os.getuid(), os.getgid(), os.getppid()
    flags = CLONE_NEWUSER | CLONE_NEWPID | CLONE_NEWNS | CLONE_NEWNET | CLONE_NEWIPC
    if libc.unshare(flags) != 0:
        return False
    # a new user namespace is a change of credentials, which clears the parent-death
    # signal: set it again, and end now if the parent went in between
    _die_with_parent(libc, parent)
    try:
        _map_ids(uid, gid)
    except OSError:
        return False  # the new namespaces hold only this process: nothing leaked
    first = _fork_dying_with_parent(libc)
    if first:
        _mirror(first)  # outside: end as the namespace's PID 1 ended
    _mount_proc(libc)
    worker = _fork_dying_with_parent(libc)
    if worker:
        _reap(worker)  # PID 1: wait for the worker, then take the namespace down
    _drop_capabilities(libc)
    _die_with_parent(libc, 1)  # dropping capabilities cleared it too; the parent is PID 1
    return True


def _die_with_parent(libc: ctypes.CDLL, parent: int) -> None:
    """``PR_SET_PDEATHSIG`` to SIGKILL; end at once if the parent is no longer ``parent``."""
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:
        os._exit(0)


def _fork_dying_with_parent(libc: ctypes.CDLL) -> int:
    """``os.fork()``, the child set to die with its parent (``PR_SET_PDEATHSIG``).

    Against the race (a parent that ends before the signal is set never sends it), the
    parent holds the write end of a pipe while it lives; the child, once the signal is
    set, ends at once if that pipe is already closed (a PID namespace's PID 1 cannot ask
    ``getppid()``: its parent is outside).
    """
    reader, writer = os.pipe()
    pid = os.fork()
    if pid:
        os.close(reader)  # the writer stays open in the parent until it ends
        return pid
    os.close(writer)
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    gone = select.select([reader], [], [], 0)[0]  # readable: end of file, the parent is gone
    os.close(reader)
    if gone:
        os._exit(0)
    return 0


def _map_ids(uid: int, gid: int) -> None:
    with open("/proc/self/setgroups", "w") as file:
        file.write("deny")
    with open("/proc/self/uid_map", "w") as file:
        file.write(f"{uid} {uid} 1")
    with open("/proc/self/gid_map", "w") as file:
        file.write(f"{gid} {gid} 1")


def _mount_proc(libc: ctypes.CDLL) -> None:
    """A /proc of the new PID namespace; without it, an empty one (never the old)."""
    libc.mount(b"none", b"/", None, MS_REC | MS_PRIVATE, None)
    flags = MS_NOSUID | MS_NODEV | MS_NOEXEC
    if libc.mount(b"proc", b"/proc", b"proc", flags, None) != 0:
        libc.mount(b"tmpfs", b"/proc", b"tmpfs", flags, b"size=4k")
    package = PACKAGE_DIR.encode()
    if libc.mount(package, package, None, MS_BIND | MS_REC, None) == 0:
        libc.mount(None, package, None, MS_REMOUNT | MS_BIND | MS_RDONLY, None)


def _drop_capabilities(libc: ctypes.CDLL) -> None:
    """No capabilities in the namespace: the worker cannot unmount the new /proc."""
    libc.prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0)
    for cap in range(64):
        libc.prctl(PR_CAPBSET_DROP, cap, 0, 0, 0)
    header = (ctypes.c_uint32 * 2)(0x20080522, 0)  # _LINUX_CAPABILITY_VERSION_3
    data = (ctypes.c_uint32 * 6)()
    libc.capset(header, data)


def _reap(worker: int) -> None:
    """PID 1 of the namespace: wait for the worker; end with its code (or 128 + signal)."""
    code = 1
    with contextlib.suppress(ChildProcessError):
        while True:
            pid, status = os.waitpid(-1, 0)
            if pid == worker:
                code = os.waitstatus_to_exitcode(status)
                break
    os._exit(_SIGNALLED - code if code < 0 else min(code, _SIGNALLED - 1))


def _mirror(first: int) -> None:
    """Outside the namespace: end as its PID 1 says the worker ended."""
    try:
        _, status = os.waitpid(first, 0)
        code = os.waitstatus_to_exitcode(status)
    except ChildProcessError:
        code = 1
    if code > _SIGNALLED:  # the worker was killed by signal code - 128: be killed so too
        _die_by(code - _SIGNALLED)
    if code < 0:  # PID 1 itself was killed (from outside): so was the worker
        _die_by(-code)
    os._exit(code if 0 <= code < _SIGNALLED else 1)


def _die_by(number: int) -> None:
    with contextlib.suppress(OSError, ValueError):  # SIGKILL and SIGSTOP have no handler
        signal.signal(number, signal.SIG_DFL)
    with contextlib.suppress(OSError, ValueError):
        os.kill(os.getpid(), number)
