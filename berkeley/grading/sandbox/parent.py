"""The checking process's side: start the child, read its answers under deadlines, stop it.

The checking process (the *parent*: a notebook's kernel, or ``berkeley grade``) keeps the
cases, the library's reference and the comparison. A child process, forked from it on
Linux (elsewhere started afresh, the function sent by value with cloudpickle), runs the
learner's code on the cases and sends back each answer as plain data: builtin numbers,
strings, lists, tuples, dicts and NumPy arrays of numbers. Whatever the learner's code
does in the child (patch the registry, ``math.isclose`` or the library, rewrite the
checker's frames, call ``os._exit``, crash the interpreter, loop inside one C call)
stays in the child, which the parent kills when it runs past its time.

The child's set-up is in :mod:`.child`, the messages in :mod:`.protocol`.

Every wait of the parent has a deadline: the loader (a notebook's own code), each call
(:attr:`Limits.call`), turning an answer into plain data or an exception into text
(:attr:`Limits.convert`), and all the calls together (:attr:`Limits.budget`); and one
wall-clock budget for the whole run, restarts included (:attr:`Limits.load` +
:attr:`Limits.budget`). The parent reads the child's messages with its own framing and
the bounded decoder of :mod:`.channel` (no unpickling), so even a child that writes
crafted bytes into the pipe can neither run code in the parent nor hold it; the
child's output is read through a descriptor the parent opened itself. What the child
sends is data: the parent keeps at most :data:`MAX_NOTES` of the loader's notes, each
cut to :data:`NOTE_CHARS`.

Where Linux allows it the forked child enters namespaces of its own
(:mod:`.namespaces`: it cannot see or signal the parent, and the package is read-only
to it); elsewhere it runs as the same user, and could, say, signal its parent or delete
files. ``berkeley grade`` runs each student in a bubblewrap sandbox instead
(:mod:`.bwrap`), the children forked inside it.
"""

from __future__ import annotations

import contextlib
import functools
import multiprocessing
import os
import pickle
import select
import signal
import struct
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Generator, Iterator
from typing import TYPE_CHECKING, Any

from .blocking import resolve
from .channel import MAX_FRAME, ChannelError, decode, frame_size
from .child import child_main
from .protocol import Job, Limits, Outcome, Raised

if TYPE_CHECKING:  # ForkContext does not exist on Windows
    from multiprocessing.context import ForkContext, SpawnContext

# fork where it is safe (Linux: quick to start, the learner's function needs no pickling);
# spawn elsewhere (macOS' fork is unsafe), with the function sent by value (cloudpickle).
START_METHOD = "fork" if sys.platform.startswith("linux") else "spawn"
MAX_RESTARTS = 2  # child processes started again after one was stopped (keep_going)
MAX_NOTES, NOTE_CHARS = 5, 300  # of the loader's notes (a notebook's failing cells)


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

    def __init__(self, job: Job, limits: Limits, jail: Any = None) -> None:
        self.job, self.limits, self.jail = job, limits, jail
        self.notes: list[str] = []
        self.found = False  # until the child says it found the function
        self.load_failure: Outcome | None = None
        self.printed = ""
        self.printed_bytes = 0

    def outcomes(self, *, keep_going: bool = False) -> Generator[tuple[int, Outcome], None, None]:
        """``(index, outcome)`` of each case, in order (index 0-based).

        Without ``keep_going`` the run ends at the first case that stops its process
        (a timeout or an ending); the caller may also stop iterating at any time, which
        kills the child. With ``keep_going`` a new child takes up the next case, up to
        :data:`MAX_RESTARTS` times, and every case gets an outcome (``skipped`` for
        those not tried). Loads and calls, restarts included, end by one deadline,
        :attr:`Limits.load` + :attr:`Limits.budget` after the start.
        """
        n, first, restarts = len(self.job.args), 0, 0
        whole = time.monotonic() + self.limits.load + self.limits.budget
        deadline: float | None = None
        while first < n:
            try:
                child = _Child(self.job, self.limits, first, self.jail)
            except Exception as exc:  # e.g. a function cloudpickle cannot send, or no fork
                message = f"the check could not start its process: {exc}"
                self.load_failure = Outcome(error=Raised(type(exc).__name__, (), message))
                return
            try:
                if not self._load(child, first == 0, whole):
                    if first > 0:  # a restart whose loader failed this time
                        why = "its process could not be started again"
                        if time.monotonic() >= whole:
                            why = f"the notebook's {whole_seconds(self.limits):g} s were used up"
                        for index in range(first, n):
                            yield index, Outcome(skipped=why)
                    return
                if deadline is None:
                    deadline = min(time.monotonic() + self.limits.budget, whole)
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

    def _load(self, child: _Child, first_run: bool, whole: float) -> bool:
        limit = max(min(self.limits.load, whole - time.monotonic()), 0.0)
        found, notes, failure = child.loaded(limit)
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

    def __init__(self, job: Job, limits: Limits, first: int, jail: Any = None) -> None:
        self.limits = limits
        # the output goes to a file the parent reads through its own descriptor, opened
        # before the child starts: a child that replaces the file (or puts a FIFO in its
        # place) changes nothing the parent reads
        handle, out_path = tempfile.mkstemp(prefix="berkeley-check-", suffix=".txt")
        self.out_fd = os.open(out_path, os.O_RDONLY)
        if jail is not None:
            os.unlink(out_path)
            read_fd, write_fd = os.pipe()
            try:
                self.process = jail.run(job, limits, first, write_fd, handle)
            finally:
                os.close(write_fd)
                os.close(handle)
            self.reader: Any = _FdReader(read_fd)
            self.fd, self.buffer, self.dead = read_fd, bytearray(), False
            return
        if START_METHOD == "fork":  # import them here once, not in every child
            for name in job.blocked:
                try:
                    resolve(name)
                except (ImportError, AttributeError):
                    pass
        context: ForkContext | SpawnContext  # (a BaseContext has no Process)
        if START_METHOD == "fork":
            context = multiprocessing.get_context("fork")
        else:
            context = multiprocessing.get_context("spawn")
        self.reader, writer = context.Pipe(duplex=False)
        out: str | int = handle if START_METHOD == "fork" else out_path
        self.process = context.Process(
            target=child_main,
            args=(job, writer, out, limits, first, True, os.getpid()),
            name="berkeley-grading-child",
            daemon=True,
        )
        try:
            with warnings.catch_warnings():  # Python 3.12+ warns about fork with threads
                warnings.simplefilter("ignore", DeprecationWarning)
                self.process.start()
        finally:
            writer.close()
            os.close(handle)
            if START_METHOD == "fork":
                os.unlink(out_path)
        self.out_path = None if START_METHOD == "fork" else out_path
        self.fd = self.reader.fileno()
        self.buffer = bytearray()
        self.dead = False

    # -- reading ------------------------------------------------------------------------

    def receive(self, deadline: float) -> tuple[Any, ...] | None:
        """The next message, or None when ``deadline`` (time.monotonic) passes first."""
        while True:
            message = self._frame(max(deadline, time.monotonic() + 1.0))
            if message is not None:
                return message
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            sentinel = self.process.sentinel
            waiting = [self.fd] if self.dead or sentinel is None else [self.fd, sentinel]
            ready, _, _ = select.select(waiting, [], [], remaining)
            if self.fd in ready:
                chunk = os.read(self.fd, 1 << 20)
                if not chunk:
                    raise _EndedError(self._how_it_ended())
                self.buffer += chunk
                if len(self.buffer) > MAX_FRAME + 4:
                    raise _EndedError("sent more than the check reads at once")
            elif ready:  # the process ended; a message it sent last may still be in the pipe
                self.dead = True
                if not select.select([self.fd], [], [], 0)[0]:
                    raise _EndedError(self._how_it_ended())

    def _frame(self, deadline: float) -> tuple[Any, ...] | None:
        """One whole message from the buffer (multiprocessing's framing, then
        :mod:`.channel`'s), if there is one; decoded by ``deadline`` or refused."""
        if len(self.buffer) < 12:
            return None
        (size,) = struct.unpack("!i", self.buffer[:4])
        try:
            if size < 8 or frame_size(bytes(self.buffer[4:12])) != size:
                raise ChannelError("a frame of the wrong length")
            if len(self.buffer) < 4 + size:
                return None
            payload = bytes(self.buffer[4 : 4 + size])
            del self.buffer[: 4 + size]
            return decode(payload, deadline)
        except ChannelError:
            raise _EndedError("sent a message the check cannot read") from None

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
            notes = [n if len(n) <= NOTE_CHARS else n[:NOTE_CHARS] + " ..." for n in message[2]]
            return message[1], notes[: MAX_NOTES + 1], None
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
        if isinstance(self.process, multiprocessing.process.BaseProcess):
            _kill_group(self.process.pid)
            self.process.join(5.0)
        else:
            self.process.kill()
        self.reader.close()
        printed = _read_output(self.out_fd, self.limits.output_bytes)
        os.close(self.out_fd)
        out_path = getattr(self, "out_path", None)  # unset in a jail
        if out_path:
            with contextlib.suppress(OSError):
                os.unlink(out_path)
        return printed


class _FdReader:
    """The parent's end of a pipe, closed once."""

    def __init__(self, fd: int) -> None:
        self.fd: int | None = fd

    def close(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


def whole_seconds(limits: Limits) -> float:
    """The wall-clock budget of one run, restarts included: the load's and the calls'."""
    return limits.load + limits.budget


def _kill_group(pid: int | None) -> None:
    if pid is None:
        return
    for kill in (functools.partial(os.killpg, pid), functools.partial(os.kill, pid)):
        try:
            kill(signal.SIGKILL)
        except (ProcessLookupError, PermissionError, OSError):
            continue
        break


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


def _read_output(fd: int, limit: int) -> tuple[str, int]:
    """The first ``limit`` bytes of the child's output, and its size, through our own fd."""
    try:
        head = os.pread(fd, limit, 0)
        size = os.fstat(fd).st_size
    except OSError:
        return "", 0
    return head.decode("utf-8", errors="replace"), size
