"""Run a learner's function in a child process, so that nothing it does can reach the check.

:mod:`.protocol` is what the two processes agree on (the job, the limits, the outcomes),
:mod:`.plain` the answers as plain data, :mod:`.channel` the bounded format they travel
in (no pickle), :mod:`.child` the child's set-up and its work,
:mod:`.blocking` the library's own answer switched off, :mod:`.namespaces` the forked
child's own namespaces, :mod:`.parent` the checking process's side (:class:`Sandbox`),
:mod:`.bwrap` and :mod:`.zygote` the bubblewrap sandbox ``berkeley grade`` runs each
student in.
"""

from __future__ import annotations

from .blocking import ReferenceUnavailableError, block, imported_by, resolve
from .child import safe_text, type_name
from .parent import START_METHOD, FunctionLoader, Sandbox, describe_exit
from .protocol import MEMORY_MB, Job, Limits

__all__ = [
    "MEMORY_MB",
    "START_METHOD",
    "FunctionLoader",
    "Job",
    "Limits",
    "ReferenceUnavailableError",
    "Sandbox",
    "block",
    "describe_exit",
    "imported_by",
    "resolve",
    "safe_text",
    "type_name",
]
