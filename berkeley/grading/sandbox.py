"""Run a learner's function in a child process, so that nothing it does can reach the check.

The checking process (the *parent*: a notebook's kernel, or ``berkeley grade``) keeps the
cases, the library's reference and the comparison. A child process, forked from it on
Linux (elsewhere started afresh, the function sent by value with cloudpickle), runs the
learner's code on the cases and sends back each answer as plain data: builtin numbers,
strings, lists, tuples, dicts and NumPy arrays of numbers. Whatever the learner's code
does in the child (patch the registry, ``math.isclose`` or the library, rewrite the
checker's frames, call ``os._exit``, crash the interpreter, loop inside one C call)
stays in the child, which the parent kills when it runs past its time.

In the child, before any learner code runs:

- it leads its own process group (so that killing it kills what it started), dies
  with its parent, and may use :attr:`Limits.memory_mb` more address space than it
  started with;
- its stdout and stderr, Python's and the file descriptors', go to a file that the
  parent reads the first :attr:`Limits.output_bytes` of;
- the reference answers the parent cached are forgotten, and the library's own answer
  to the exercise (:attr:`Job.blocked`) raises :class:`ReferenceUnavailableError`; the
  functions of earlier exercises still work.

Every wait of the parent has a deadline: the loader (a notebook's own code), each call
(:attr:`Limits.call`), turning an answer into plain data or an exception into text
(:attr:`Limits.convert`), and all the calls together (:attr:`Limits.budget`). The parent
reads the child's messages with its own framing and a restricted unpickler that builds
nothing but plain data, so even a child that writes into the pipe cannot run code in
the parent. Not a security boundary against hostile code aimed at the operating system:
the child runs as the same user (it could, say, signal its parent or delete files).
"""

from __future__ import annotations

import ctypes
import dis
import functools
import importlib
import io
import linecache
import math
import multiprocessing
import os
import pickle
import select
import signal
import struct
import sys
import tempfile
import time
import traceback
import types
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import spec
from .plain import MAX_TEXT, SafeUnpickler, UnreadableError, is_plain, to_plain
from .spec import Outcome, Raised

# fork where it is safe (Linux: ~10-50 ms, the learner's function needs no pickling);
# spawn elsewhere (macOS' fork is unsafe), with the function sent by value (cloudpickle).
START_METHOD = "fork" if sys.platform.startswith("linux") else "spawn"
MAX_MESSAGE = 64 << 20  # bytes: a larger answer is refused as malformed
FILE_SIZE_LIMIT = 16 << 20  # bytes any one file the child writes may reach
MEMORY_MB = 2048  # address space a child may add to what it started with
MAX_RESTARTS = 2  # child processes started again after one was stopped (keep_going)
_GRADING_DIR = str(Path(__file__).resolve().parent)


class ReferenceUnavailableError(RuntimeError):
    """Raised in the child by the library's own answer to the exercise being checked."""


@dataclass(frozen=True)
class Limits:
    """The child's limits: seconds, megabytes of memory, bytes of output kept.

    ``call`` is one call of the learner's function, ``budget`` all of them together,
    ``load`` the loader (a notebook's own code), ``convert`` reading one answer or
    exception message.
    """

    call: float = spec.DEFAULT_TIME_LIMIT
    budget: float = spec.DEFAULT_BUDGET
    load: float = 60.0
    convert: float = 2.0
    memory_mb: int = MEMORY_MB
    output_bytes: int = 4096

    def __post_init__(self) -> None:
        for name in ("call", "budget", "load", "convert"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number of seconds, got {value!r}")
        for name in ("memory_mb", "output_bytes"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value > 0):
                raise ValueError(f"{name} must be a positive int, got {value!r}")


@dataclass(frozen=True)
class Job:
    """What the child runs.

    Attributes
    ----------
    load : callable
        ``() -> (function or None, notes)``, run in the child first: the learner's
        function (None when there is none) and notes to pass on (e.g. a notebook cell's
        error). Picklable when the start method is spawn.
    call : callable
        ``(function, args) -> raw answer``, the exercise's way of calling it.
    args : tuple of tuple
        The positional arguments of each case, in order (fresh copies per call).
    blocked : tuple of str
        Dotted names switched off in the child (the library's answer to the exercise).
    name : str
        The learner's function's name, for the messages.
    """

    load: Callable[[], tuple[Callable[..., Any] | None, list[str]]]
    call: Callable[[Callable[..., Any], tuple[Any, ...]], Any]
    args: tuple[tuple[Any, ...], ...]
    blocked: tuple[str, ...] = ()
    name: str = "your function"


class FunctionLoader:
    """A loader for a function the parent holds (a notebook's check).

    Under fork the child inherits the function itself; under spawn it travels by value
    (cloudpickle), with the globals it uses.
    """

    def __init__(self, func: Callable[..., Any]) -> None:
        self.func = func

    def __call__(self) -> tuple[Callable[..., Any], list[str]]:
        return self.func, []

    def __getstate__(self) -> dict[str, bytes]:
        import cloudpickle

        return {"payload": cloudpickle.dumps(self.func)}

    def __setstate__(self, state: dict[str, bytes]) -> None:
        self.func = pickle.loads(state["payload"])


# --------------------------------------------------------------------------------------
# the parent's side
# --------------------------------------------------------------------------------------


class Sandbox:
    """Run a :class:`Job` under :class:`Limits`; iterate :meth:`outcomes` for the answers.

    After (or during) the iteration, ``notes`` holds the loader's notes, ``found``
    whether it found the function, ``load_failure`` why the loader did not finish (an
    :class:`Outcome`, or None) and ``printed`` the start of what the child printed.
    """

    def __init__(self, job: Job, limits: Limits) -> None:
        self.job, self.limits = job, limits
        self.notes: list[str] = []
        self.found = True
        self.load_failure: Outcome | None = None
        self.printed = ""
        self.printed_bytes = 0

    def outcomes(self, *, keep_going: bool = False) -> Iterator[tuple[int, Outcome]]:
        """``(index, outcome)`` of each case, in order (index 0-based).

        Without ``keep_going`` the run ends at the first case that stops its process
        (a timeout or an ending); the caller may also stop iterating at any time, which
        kills the child. With ``keep_going`` a new child takes up the next case, up to
        :data:`MAX_RESTARTS` times, and every case gets an outcome (``skipped`` for
        those not tried).
        """
        n, first, restarts = len(self.job.args), 0, 0
        deadline: float | None = None
        while first < n:
            try:
                child = _Child(self.job, self.limits, first)
            except Exception as exc:  # e.g. a function cloudpickle cannot send, or no fork
                message = f"the check could not start its process: {exc}"
                self.load_failure = Outcome(error=Raised(type(exc).__name__, (), message))
                return
            try:
                if not self._load(child, first == 0):
                    if first > 0:  # a restart whose loader failed this time
                        for index in range(first, n):
                            yield index, Outcome(skipped="its process could not be started again")
                    return
                if deadline is None:
                    deadline = time.monotonic() + self.limits.budget
                last: Outcome | None = None
                for index, outcome in child.answers(first, n, deadline):
                    yield index, outcome
                    first, last = index + 1, outcome
                if last is None or not last.stopped:
                    return  # all done (or the child ended between two cases: see answers)
            finally:
                self._collect(child.stop())
            if not keep_going:
                return
            if last.over_budget or restarts >= MAX_RESTARTS:
                why = (
                    f"the check's {self.limits.budget:g} s were used up"
                    if last.over_budget
                    else f"{self.job.name} stopped its process {restarts + 1} times"
                )
                for index in range(first, n):
                    yield index, Outcome(skipped=why, over_budget=last.over_budget)
                return
            restarts += 1

    def _load(self, child: _Child, first_run: bool) -> bool:
        found, notes, failure = child.loaded(self.limits.load)
        if first_run:
            self.found, self.notes, self.load_failure = found, notes, failure
        return failure is None and found

    def _collect(self, printed: tuple[str, int]) -> None:
        text, size = printed
        room = self.limits.output_bytes - len(self.printed)
        if room > 0 and text:
            self.printed += text[:room]
        self.printed_bytes += size


class _EndedError(Exception):
    """The child ended (or sent what cannot be read); the message says how."""


class _Child:
    """One child process, and the parent's reading of its messages under deadlines."""

    def __init__(self, job: Job, limits: Limits, first: int) -> None:
        self.limits = limits
        if START_METHOD == "fork":  # import them here once, not in every child
            for name in job.blocked:
                try:
                    resolve(name)
                except (ImportError, AttributeError):
                    pass
        context = multiprocessing.get_context(START_METHOD)
        self.reader, writer = context.Pipe(duplex=False)
        handle, self.out_path = tempfile.mkstemp(prefix="berkeley-check-", suffix=".txt")
        os.close(handle)
        self.process = context.Process(
            target=_child_main,
            args=(job, writer, self.out_path, limits, first),
            name="berkeley-grading-child",
            daemon=True,
        )
        with warnings.catch_warnings():  # Python 3.12+ warns about fork with threads
            warnings.simplefilter("ignore", DeprecationWarning)
            self.process.start()
        writer.close()
        self.fd = self.reader.fileno()
        self.buffer = bytearray()
        self.dead = False

    # -- reading ------------------------------------------------------------------------

    def receive(self, deadline: float) -> tuple[Any, ...] | None:
        """The next message, or None when ``deadline`` (time.monotonic) passes first."""
        while True:
            message = self._frame()
            if message is not None:
                return message
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            waiting = [self.fd] if self.dead else [self.fd, self.process.sentinel]
            ready, _, _ = select.select(waiting, [], [], remaining)
            if self.fd in ready:
                chunk = os.read(self.fd, 1 << 20)
                if not chunk:
                    raise _EndedError(self._how_it_ended())
                self.buffer += chunk
                if len(self.buffer) > MAX_MESSAGE + 64:
                    raise _EndedError("sent more than the check reads at once")
            elif ready:  # the process ended; a message it sent last may still be in the pipe
                self.dead = True
                if not select.select([self.fd], [], [], 0)[0]:
                    raise _EndedError(self._how_it_ended())

    def _frame(self) -> tuple[Any, ...] | None:
        """One whole message from the buffer (multiprocessing's framing), if there is one."""
        if len(self.buffer) < 4:
            return None
        (size,) = struct.unpack("!i", self.buffer[:4])
        if not 0 <= size <= MAX_MESSAGE:
            raise _EndedError("sent a message the check cannot read")
        if len(self.buffer) < 4 + size:
            return None
        payload = bytes(self.buffer[4 : 4 + size])
        del self.buffer[: 4 + size]
        try:
            message = SafeUnpickler(io.BytesIO(payload)).load()
            _check_message(message)
        except Exception:
            raise _EndedError("sent a message the check cannot read") from None
        return message

    def _how_it_ended(self) -> str:
        self.process.join(1.0)
        return describe_exit(self.process.exitcode)

    # -- the protocol -------------------------------------------------------------------

    def loaded(self, limit: float) -> tuple[bool, list[str], Outcome | None]:
        """Wait for the loader: (found the function, notes, why it failed or None)."""
        try:
            message = self.receive(time.monotonic() + limit)
        except _EndedError as ended:
            return False, [], Outcome(ended=str(ended))
        if message is None:
            return False, [], Outcome(timed_out=True)
        if message[0] == "loaded":
            return message[1], list(message[2]), None
        if message[0] == "load-error":
            name, kinds, where, text = message[1:]
            return False, [], Outcome(error=Raised(name, kinds, text, where))
        return False, [], Outcome(ended="sent a message the check did not expect")

    def answers(self, first: int, n: int, deadline: float) -> Iterator[tuple[int, Outcome]]:
        """The outcome of cases ``first..n-1``; stops after one that stops the process."""
        for index in range(first, n):
            outcome = self._one(index, deadline)
            yield index, outcome
            if outcome.stopped:
                return

    def _one(self, index: int, deadline: float) -> Outcome:
        limits = self.limits
        try:
            begin = self._expect(("begin",), index, deadline)
            if begin is None:
                return Outcome(timed_out=True, over_budget=True)
            started = time.monotonic()
            done = self._expect(("raised", "returned"), index, min(started + limits.call, deadline))
            if done is None:
                over = time.monotonic() >= deadline and started + limits.call > deadline
                return Outcome(timed_out=True, over_budget=over)
            read_by = min(time.monotonic() + limits.convert, deadline)
            if done[0] == "raised":
                name, kinds, where = done[2:]
                message = self._expect(("message",), index, read_by)
                text = message[2] if message else _UNREADABLE_MESSAGE.format(limits.convert)
                return Outcome(error=Raised(name, kinds, text, where), stuck=message is None)
            answer = self._expect(("answer", "malformed"), index, read_by)
            if answer is None:
                return Outcome(malformed=_UNREADABLE_ANSWER.format(limits.convert), stuck=True)
            if answer[0] == "malformed":
                return Outcome(malformed=answer[2])
            return Outcome(plain=answer[2])
        except _EndedError as ended:
            return Outcome(ended=str(ended))

    def _expect(self, tags: tuple[str, ...], index: int, deadline: float) -> tuple[Any, ...] | None:
        message = self.receive(deadline)
        if message is None:
            return None
        if message[0] not in tags or message[1] != index:
            raise _EndedError("sent a message the check did not expect")
        return message

    # -- stopping -----------------------------------------------------------------------

    def stop(self) -> tuple[str, int]:
        """Kill the child and all it started; return (start of its output, its size)."""
        pid = self.process.pid
        if pid is not None:
            for kill in (functools.partial(os.killpg, pid), functools.partial(os.kill, pid)):
                try:
                    kill(signal.SIGKILL)
                except (ProcessLookupError, PermissionError, OSError):
                    continue
                break
            self.process.join(5.0)
        self.reader.close()
        return _read_output(self.out_path, self.limits.output_bytes)


_UNREADABLE_MESSAGE = "(its message could not be shown: str() of it did not finish within {:g} s)"
_UNREADABLE_ANSWER = (
    "its answer could not be read within {:g} s (does a __float__, __array__, __len__, "
    "__iter__ or __repr__ of it never return?)"
)


def describe_exit(code: int | None) -> str:
    """How a child process ended, from its exit code (negative: the signal)."""
    if code is None:
        return "stopped answering"
    if code >= 0:
        return f"ended the process (exit code {code}: a call of os._exit() or similar)"
    number = -code
    if number == signal.SIGSEGV:
        return (
            "crashed the process (a segmentation fault; often a recursion far too deep, "
            "after sys.setrecursionlimit was raised)"
        )
    if number == signal.SIGKILL:
        return "had its process killed (SIGKILL; by the system, if it used too much memory)"
    try:
        name = signal.Signals(number).name
    except ValueError:
        name = f"signal {number}"
    return f"ended the process with {name}"


def _read_output(path: str, limit: int) -> tuple[str, int]:
    try:
        with open(path, "rb") as file:
            head = file.read(limit)
            size = os.fstat(file.fileno()).st_size
        os.unlink(path)
    except OSError:
        return "", 0
    return head.decode("utf-8", errors="replace"), size


def _check_message(message: Any) -> None:
    """A message is a tuple: a tag, then (mostly) a case index, then plain data."""
    if type(message) is not tuple or not message or not is_plain(message):
        raise ValueError("not a message")
    tag = message[0]
    shapes = {
        "loaded": (bool, list),
        "load-error": (str, tuple, str, str),
        "begin": (int,),
        "returned": (int,),
        "raised": (int, str, tuple, str),
        "message": (int, str),
        "answer": (int, object),
        "malformed": (int, str),
    }
    if tag not in shapes or len(message) != 1 + len(shapes[tag]):
        raise ValueError("not a message")
    for part, kind in zip(message[1:], shapes[tag], strict=True):
        if kind is not object and type(part) is not kind:
            raise ValueError("not a message")


# --------------------------------------------------------------------------------------
# the child's side
# --------------------------------------------------------------------------------------


def _child_main(job: Job, conn: Any, out_path: str, limits: Limits, first: int) -> None:
    """The child: isolate, load the function, answer the cases from ``first`` on."""
    try:
        _isolate(limits, out_path)
        block(job.blocked, job.name)
        send = functools.partial(_send, conn)
        try:
            func, notes = job.load()
        except BaseException as exc:  # the loader itself failed (e.g. an unreadable file)
            send(("load-error", *_raised(exc, None), safe_text(exc)))
            return
        send(("loaded", callable(func), [safe_text(note) for note in notes]))
        if not callable(func):
            return
        for index in range(first, len(job.args)):
            _answer(send, job, func, index)
    finally:
        _flush_quietly()
        os._exit(0)


def _answer(send: Callable[[Any], None], job: Job, func: Any, index: int) -> None:
    args = spec.fresh(job.args[index])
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
        payload = _dumps(("answer", index, plain))
    except BaseException as exc:
        reason = f"its answer could not be read: {_reading_error(exc)}"
        send(("malformed", index, reason))
        return
    if len(payload) > MAX_MESSAGE:
        send(("malformed", index, f"its answer is too large (more than {MAX_MESSAGE >> 20} MB)"))
        return
    send(payload)


def _send(conn: Any, message: tuple[Any, ...] | bytes) -> None:
    """Send one message (a tuple, or one already pickled)."""
    conn.send_bytes(message if isinstance(message, bytes) else _dumps(message))


def _dumps(message: tuple[Any, ...]) -> bytes:
    return pickle.dumps(message, protocol=5)


def _reading_error(exc: BaseException) -> str:
    if isinstance(exc, UnreadableError):
        return str(exc)
    return f"{type_name(exc)} while reading it ({safe_text(exc)})"


def _isolate(limits: Limits, out_path: str) -> None:
    """Cut the child off from its parent's session: group, limits, output, caches."""
    os.setpgrp()
    if sys.platform.startswith("linux"):
        try:  # die with the parent (PR_SET_PDEATHSIG = 1)
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass
    signal.signal(signal.SIGINT, signal.default_int_handler)
    _limit_resources(limits)
    _redirect_output(out_path, limits)
    spec.forget_expected()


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
        ("RLIMIT_AS", in_use + (limits.memory_mb << 20)),
        ("RLIMIT_FSIZE", FILE_SIZE_LIMIT),
        ("RLIMIT_CORE", 0),
    ):
        if hasattr(resource, name):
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


def _redirect_output(out_path: str, limits: Limits) -> None:
    target = os.open(out_path, os.O_WRONLY | os.O_APPEND)
    os.dup2(target, 1)
    os.dup2(target, 2)
    os.close(target)
    sys.stdout = sys.__stdout__ = _CappedWriter(1, 4 * limits.output_bytes)  # type: ignore[misc]
    sys.stderr = sys.__stderr__ = _CappedWriter(2, 4 * limits.output_bytes)  # type: ignore[misc]


def _flush_quietly() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BaseException:  # the learner may have replaced the streams
            pass


def type_name(exc: BaseException) -> str:
    name = type.__dict__["__name__"].__get__(type(exc))
    return str.__str__(name) if isinstance(name, str) else "Exception"


def _raised(exc: BaseException, func: Any) -> tuple[str, tuple[str, ...], str]:
    """(class name, the built-in classes it derives from, the learner's line) of ``exc``."""
    kinds = tuple(
        str.__str__(cls.__name__)
        for cls in type.__dict__["__mro__"].__get__(type(exc))
        if isinstance(cls, type) and cls.__module__ == "builtins"
    )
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
        line = frame.line or linecache.getline(frame.filename, frame.lineno).strip()
        return f"line {frame.lineno} of {frame.name}: {line}" if line else f"line {frame.lineno}"
    except Exception:
        return ""


# --- the library's answer, switched off -----------------------------------------------


def resolve(dotted: str) -> Any:
    """The object a dotted name ``package.module.Class.attribute`` names."""
    parts = dotted.split(".")
    for split in range(len(parts), 0, -1):
        try:
            obj: Any = importlib.import_module(".".join(parts[:split]))
        except ImportError:
            continue
        for attribute in parts[split:]:
            obj = getattr(obj, attribute)
        return obj
    raise ImportError(f"no module in {dotted!r}")


def block(names: tuple[str, ...], learner: str) -> None:
    """Make each function named in ``names`` raise :class:`ReferenceUnavailableError`.

    The function object itself changes (its code is replaced), so every name bound to
    it, ``from berkeley.chimerge import chimerge`` included, and every library function that
    calls it, raises. Only ever done in a child process.
    """
    for dotted in names:
        try:
            func = resolve(dotted)
        except (ImportError, AttributeError):
            continue
        func = getattr(func, "__func__", func)
        if isinstance(func, types.FunctionType):
            message = (
                f"{dotted} is the library's own answer to this exercise, so it is switched "
                f"off while {learner} is checked: write {learner} yourself (the functions "
                "of earlier exercises still work)."
            )
            func.__code__ = _blocker(func, message)


def _blocker(func: types.FunctionType, message: str) -> types.CodeType:
    """Code with the free variables of ``func`` that raises ReferenceUnavailableError(message)."""
    free = func.__code__.co_freevars
    lines = ["def outer():"]
    lines += [f"    {name} = None" for name in free]
    lines += ["    def blocked(*args, **kwargs):"]
    if free:
        lines += [f"        ({', '.join(free)},)"]
    lines += [
        "        raise __import__('berkeley.grading.sandbox', fromlist=['x'])"
        f".ReferenceUnavailableError({message!r})",
        "    return blocked",
    ]
    namespace: dict[str, Any] = {}
    exec("\n".join(lines), namespace)  # our own text, no learner input
    return namespace["outer"]().__code__


def imported_by(func: Callable[..., Any]) -> set[str]:
    """Dotted names ``module.name`` that ``func``'s body imports (``from module import name``)."""
    names, module = set(), None
    for instruction in dis.get_instructions(func):
        if instruction.opname == "IMPORT_NAME":
            module = instruction.argval
        elif instruction.opname == "IMPORT_FROM" and module:
            names.add(f"{module}.{instruction.argval}")
    return names
