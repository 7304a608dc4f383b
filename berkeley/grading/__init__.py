"""Autograded exercises: check a learner's function against the library's reference.

>>> from berkeley.grading import check
>>> check("pearson_r", my_pearson_r)          # doctest: +SKIP
✔ pearson_r: all 17 cases pass (within 1e-07 relative or 1e-09 absolute). Well done!

Each exercise (:data:`EXERCISES`) runs the learner's function on fixed and seeded random
cases and compares with :mod:`berkeley`'s own implementation, within a tolerance stated
once per exercise. :func:`check` returns a :class:`Report`: a notebook shows it as the
verdict (on failure one failing case, input, expected and got, and a hint for the
typical mistake behind it), and ``bool(report)`` says whether it passed.

The learner's function runs in a child process (:mod:`.sandbox`) with limits on time,
memory and output, and with the library's own answer to the exercise switched off; the
cases, the reference and the comparison stay in the checking process. ``berkeley
grade`` (:mod:`.classroom`) grades a class's notebooks on the same cases and on hidden
ones.

The exercise notebooks live in the repository's ``exercises/``; ``berkeley exercises
--source DIR --student DIR`` builds them from their sources (see
:mod:`berkeley.grading.generate`).
"""

from __future__ import annotations

from .registry import EXERCISES, Case, Exercise, Hint
from .runner import Report, check, grade

__all__ = ["EXERCISES", "Case", "Exercise", "Hint", "Report", "check", "grade"]
