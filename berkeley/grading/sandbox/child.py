"""The child process: cut off from its parent, then the learner's code on each case.

Before any learner code runs (but for a notebook's own fork hooks, which run before
anything here: the child is the learner's from its first instruction, so the parent
trusts none of its bytes, :mod:`.channel`), the child

- dies with its parent (``PR_SET_PDEATHSIG``, checked against the race: if the parent
  was already gone when it was set, the child ends at once), leads its own process
  group (so that killing it kills what it started), and may use
  :attr:`Limits.memory_mb` more address space than it started with;
- sends its stdout and stderr, Python's and the file descriptors', to a file of which
  the parent reads the first :attr:`Limits.output_bytes`;
- switches off the library's own answer to the exercise (:mod:`.blocking`); the
  reference answers the parent cached are forgotten at the fork (the registry's own
  ``os.register_at_fork`` hook, :func:`~berkeley.grading.registry.spec.forget_expected`).

Then it answers each case with messages (:mod:`.channel`), its answers as plain data
(:mod:`.plain`).
"""

from __future__ import annotations

import ctypes
import functools
import io
import linecache
import os
import random
import signal
import sys
import traceback
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .blocking import block
from .channel import ChannelError, encode
from .namespaces import enter as enter_namespaces
from .plain import MAX_TEXT, UnreadableError, to_plain
from .protocol import Job, Limits, fresh

FILE_SIZE_LIMIT = 16 << 20  # bytes any one file the child writes may reach
MAX_NOTES = 5  # of the loader's notes, sent (the parent cuts them again)
PR_SET_PDEATHSIG = 1
_GRADING_DIR = str(Path(__file__).resolve().parents[1])


def child_main(
    job: Job,
    conn: Any,
    out: str | int,
    limits: Limits,
    first: int,
    own_namespaces: bool = True,
    parent: int | None = None,
) -> None:
    """The child: isolate, load the function, answer the cases from ``first`` on.

    ``out`` is where its output goes: a file descriptor it inherited, or a file's path.
    With ``own_namespaces`` the child first enters namespaces of its own where Linux
    allows it (:mod:`.namespaces`; not needed inside a bubblewrap sandbox). ``parent``
    is the PID of the process that started it (None: not known, as under spawn).
    """
    try:
        die_with_parent(parent)
        os.setpgrp()  # what it starts, namespaces and all, is killed with its group
        if own_namespaces:
            enter_namespaces()
        _isolate(limits, out)
        block(job.blocked, job.name)
        send = functools.partial(_send, conn)
        try:
            func, notes = job.load()
        except BaseException as exc:  # the loader itself failed (e.g. an unreadable file)
            send(("load-error", *_raised(exc, None), safe_text(exc)))
            return
        send(("loaded", callable(func), _notes(notes)))
        if not callable(func):
            return
        for index in range(first, len(job.args)):
            _answer(send, job, func, index)
    finally:
        _flush_quietly()
        os._exit(0)


def _notes(notes: Any) -> list[str]:
    """The first :data:`MAX_NOTES` notes as text, and how many more there were."""
    notes = list(notes)
    kept = [safe_text(note)[:500] for note in notes[:MAX_NOTES]]
    more = len(notes) - MAX_NOTES
    return kept + ([f"and {more} more cells raised"] if more > 0 else [])


def _answer(send: Callable[[Any], None], job: Job, func: Any, index: int) -> None:
    args = fresh(job.args[index])
    seed_globals(job.name, index)
    send(("begin", index))
    try:
        raw = job.call(func, args)
    except BaseException as exc:  # the learner's code may raise anything at all
        send(("raised", index, *_raised(exc, func)))
        send(("message", index, safe_text(exc)))
        return
    send(("returned", index))
    try:
        plain = to_plain(raw)
        payload = encode(("answer", index, plain))
    except ChannelError:
        send(("malformed", index, "its answer is too large to send (more than 16 MB)"))
        return
    except BaseException as exc:
        reason = f"its answer could not be read: {_reading_error(exc)}"
        send(("malformed", index, reason))
        return
    send(payload)


def seed_globals(name: str, index: int) -> None:
    """Seed Python's and NumPy's global generators from the case, before each call.

    A function that draws from ``random`` or ``np.random`` instead of the ``rng`` it is
    given then gets the same draws, and the same score, every time it is graded.
    """
    seed = zlib.crc32(f"{name}:{index}".encode())
    random.seed(seed)
    try:
        import numpy as np

        np.random.seed(seed)  # noqa: NPY002 (the global generator the learner may use)
    except Exception:  # the learner may have replaced numpy's module; its own problem
        pass


def _send(conn: Any, message: tuple[Any, ...] | bytes) -> None:
    """Send one message (a tuple, or one already encoded)."""
    conn.send_bytes(message if isinstance(message, bytes) else encode(message))


def die_with_parent(parent: int | None) -> None:
    """Be killed when the parent ends (``PR_SET_PDEATHSIG``); end now if it already has.

    The signal is set after the fork: a parent that ended in between would never send
    it, so the PID it had is checked again once it is set (Linux only).
    """
    if not sys.platform.startswith("linux"):
        return
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):
        return
    if parent is not None and os.getppid() != parent:
        os._exit(0)


def _reading_error(exc: BaseException) -> str:
    if isinstance(exc, UnreadableError):
        return str(exc)
    return f"{type_name(exc)} while reading it ({safe_text(exc)})"


def _isolate(limits: Limits, out: str | int) -> None:
    """Cut the child off from its parent's session: group, limits, output, caches."""
    os.setpgrp()
    signal.signal(signal.SIGINT, signal.default_int_handler)
    _limit_resources(limits)
    _redirect_output(out, limits)


def _limit_resources(limits: Limits) -> None:
    try:
        import resource
    except ImportError:  # pragma: no cover - not POSIX
        return
    try:
        with open("/proc/self/statm") as statm:
            in_use = int(statm.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError):
        in_use = 0
    if hasattr(signal, "SIGXFSZ"):
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a file too large fails, quietly
    for name, value in (
        ("RLIMIT_AS", in_use + (limits.memory_mb << 20) if in_use else -1),
        ("RLIMIT_FSIZE", FILE_SIZE_LIMIT),
        ("RLIMIT_CORE", 0),
    ):
        if hasattr(resource, name) and value >= 0:
            try:
                resource.setrlimit(getattr(resource, name), (value, value))
            except (ValueError, OSError):  # e.g. macOS refuses RLIMIT_AS
                pass


class _CappedWriter(io.TextIOBase):
    """A text stream that writes its first ``limit`` bytes to a file descriptor, then drops."""

    def __init__(self, fd: int, limit: int) -> None:
        self.fd, self.room = fd, limit

    def writable(self) -> bool:
        return True

    def write(self, text: str) -> int:
        if not isinstance(text, str):
            raise TypeError(f"write() argument must be str, not {type(text).__name__}")
        if self.room > 0:
            data = text.encode("utf-8", errors="replace")[: self.room]
            self.room -= len(data)
            try:
                os.write(self.fd, data)
            except OSError:
                self.room = 0
        return len(text)

    def isatty(self) -> bool:
        return False

    def fileno(self) -> int:
        return self.fd


def _redirect_output(out: str | int, limits: Limits) -> None:
    target = out if isinstance(out, int) else os.open(out, os.O_WRONLY | os.O_APPEND)
    os.dup2(target, 1)
    os.dup2(target, 2)
    if target not in (1, 2):
        os.close(target)
    sys.stdout = _CappedWriter(1, limits.kept_bytes)
    sys.stderr = _CappedWriter(2, limits.kept_bytes)
    # typeshed declares these Final; the learner's writes to them are capped too
    sys.__stdout__ = sys.stdout  # type: ignore[misc, assignment]
    sys.__stderr__ = sys.stderr  # type: ignore[misc, assignment]


def _flush_quietly() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BaseException:  # the learner may have replaced the streams
            pass


def type_name(exc: BaseException) -> str:
    name = type.__dict__["__name__"].__get__(type(exc))
    return str.__str__(name) if isinstance(name, str) else "Exception"


def _raised(exc: BaseException, func: Any) -> tuple[str, list[str], str]:
    """(class name, the built-in classes it derives from, the learner's line) of ``exc``."""
    kinds = [
        str.__str__(cls.__name__)
        for cls in type.__dict__["__mro__"].__get__(type(exc))
        if isinstance(cls, type) and cls.__module__ == "builtins"
    ]
    return type_name(exc), kinds, _where(exc, func)


def safe_text(value: Any) -> str:
    """``str(value)``, cut to :data:`MAX_TEXT`; a note if str() itself raises."""
    try:
        text = str(value)
    except BaseException as exc:  # even SystemExit: this is the learner's object
        return f"(its message could not be shown: str() of it raised {type_name(exc)})"
    text = str.__str__(text) if isinstance(text, str) else ""
    return text if len(text) <= MAX_TEXT else text[:MAX_TEXT] + " ..."


def _where(exc: BaseException, func: Any) -> str:
    """The line of the learner's own code that the exception came from, if any."""
    try:
        own = getattr(getattr(func, "__code__", None), "co_filename", None)
        frames = traceback.extract_tb(exc.__traceback__)
        mine = [f for f in frames if f.filename == own] or [
            f for f in frames if not f.filename.startswith(_GRADING_DIR)
        ]
        if not mine:
            return ""
        frame = mine[-1]
        line = frame.line or linecache.getline(frame.filename, frame.lineno or 0).strip()
        return f"line {frame.lineno} of {frame.name}: {line}" if line else f"line {frame.lineno}"
    except Exception:
        return ""
