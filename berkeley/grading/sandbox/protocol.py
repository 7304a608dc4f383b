"""What the checking process and its child agree on: the job, the limits, the messages.

The parent (:mod:`.parent`) sends a :class:`Job` under :class:`Limits`; the child
(:mod:`.child`) answers with messages in a bounded format (:mod:`.channel`), each
framed as :mod:`multiprocessing` frames them (a 4-byte big-endian length). The parent
builds the result of each case as an :class:`Outcome`: the learner's objects never
leave the child. This module imports nothing of the sandbox's.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

# How long one call of the learner's function may take, and all the calls of one check,
# in seconds.
DEFAULT_TIME_LIMIT = 2.0
DEFAULT_BUDGET = 20.0
MEMORY_MB = 2048  # address space a child may add to what it started with


@dataclass(frozen=True)
class Raised:
    """An exception the learner's code raised, as plain text (the object stays in the child).

    ``kinds`` names the built-in exception classes it derives from, so that a hint can
    ask ``raised.is_a(ZeroDivisionError)`` of a learner's own subclass too.
    """

    name: str  # its class's name, e.g. "ZeroDivisionError"
    kinds: tuple[str, ...]
    message: str
    where: str = ""  # the line of the learner's code that raised

    def is_a(self, *classes: type[BaseException]) -> bool:
        """Whether it is an instance of one of the built-in exception ``classes``."""
        return any(cls.__name__ in self.kinds for cls in classes)

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True)
class Opaque:
    """An answer that is not plain data (no number, sequence or array): its type and repr."""

    type_name: str
    text: str

    def __repr__(self) -> str:
        return self.text or f"<a {self.type_name} object>"


@dataclass(frozen=True)
class Outcome:
    """What the learner's function did on one case.

    Exactly one holds: ``value`` (the normalised answer; ``plain`` is what the child sent
    before normalising), ``error`` (an exception it raised), ``malformed`` (why its answer
    has the wrong form or could not be read), ``timed_out`` (the call, or with
    ``over_budget`` the whole check, ran past its limit), ``ended`` (how the process
    running it ended) or ``skipped`` (why the case was not tried). ``stuck`` marks an
    error or a malformed answer after which the process could not go on (it was still
    turning the exception or the answer into text when its time ran out).
    """

    value: Any = None
    plain: Any = None
    error: Raised | None = None
    malformed: str = ""
    timed_out: bool = False
    over_budget: bool = False
    ended: str = ""
    skipped: str = ""
    stuck: bool = False

    @property
    def answered(self) -> bool:
        """Whether the function returned an answer of the right form."""
        return (
            self.error is None
            and not self.malformed
            and not self.timed_out
            and not self.ended
            and not self.skipped
        )

    @property
    def stopped(self) -> bool:
        """Whether the run could not go on in the same process (a timeout, an ending, stuck)."""
        return self.timed_out or bool(self.ended) or self.stuck


def fresh(args: Sequence[Any]) -> tuple[Any, ...]:
    """Deep copies of ``args``, so no call sees what another call did to its inputs."""
    return tuple(copy.deepcopy(list(args)))


@dataclass(frozen=True)
class Limits:
    """The child's limits: seconds, megabytes of memory, bytes of output kept.

    ``call`` is one call of the learner's function, ``budget`` all of them together,
    ``load`` the loader (a notebook's own code), ``convert`` reading one answer or
    exception message.
    """

    call: float = DEFAULT_TIME_LIMIT
    budget: float = DEFAULT_BUDGET
    load: float = 60.0
    convert: float = 2.0
    memory_mb: int = MEMORY_MB
    output_bytes: int = 4096

    @property
    def kept_bytes(self) -> int:
        """Bytes of Python's stdout (and of its stderr) the child writes; the rest is dropped."""
        return 4 * self.output_bytes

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
